/* Bake targets, the fullscreen quad and fallback textures. */
#include "gl/textures.h"

#include <stddef.h>

#include "core/loading.h"

static const GLenum INTERNAL[] = {GL_RGBA8, GL_RGBA16F, GL_RGBA32F};

int target_ensure(BakeTarget *target, int width, int height, TextureFormat format) {
    if (target->texture && target->width == width && target->height == height &&
        target->format == format)
        return 0;
    target_release(target);
    glGenTextures(1, &target->texture);
    glBindTexture(GL_TEXTURE_2D, target->texture);
    glTexImage2D(GL_TEXTURE_2D, 0, INTERNAL[format], width, height, 0, GL_RGBA,
                 format == FORMAT_RGBA8 ? GL_UNSIGNED_BYTE : GL_FLOAT, NULL);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    GLint previous = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
    glGenFramebuffers(1, &target->framebuffer);
    glBindFramebuffer(GL_FRAMEBUFFER, target->framebuffer);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target->texture,
                           0);
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)previous);
    target->width = width;
    target->height = height;
    target->format = format;
    return status != GL_FRAMEBUFFER_COMPLETE;
}

void target_render(const BakeTarget *target, GLuint quad, const GLuint *inputs, int count) {
    GLint previous = 0, viewport[4];
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous);
    glGetIntegerv(GL_VIEWPORT, viewport);
    glBindFramebuffer(GL_FRAMEBUFFER, target->framebuffer);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glViewport(0, 0, target->width, target->height);
    for (int unit = 0; unit < count; ++unit) {
        glActiveTexture(GL_TEXTURE0 + unit);
        glBindTexture(GL_TEXTURE_2D, inputs[unit]);
    }
    glBindVertexArray(quad);
    /* During the intro's start-up, in bands (each finished before the next, so the loading bar
     * follows a bake of seconds); rows of even height keep every 2x2 quad of fragments whole,
     * so derivatives and so every pixel are as one draw makes them. */
    int bands = loading_active() ? LOADING_BANDS : 1;
    for (int band = 0; band < bands; ++band) {
        int y0 = target->height * band / bands & ~1, y1 = target->height * (band + 1) / bands & ~1;
        if (band == bands - 1) y1 = target->height;
        glEnable(GL_SCISSOR_TEST); /* again: the loading bar's drawing leaves it off */
        glScissor(0, y0, target->width, y1 - y0);
        glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
        if (bands > 1) glFinish(), loading_step(1);
    }
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)previous);
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    /* build_mipmaps: levels 0..1000, then regenerate */
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, target->texture);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 1000);
    glGenerateMipmap(GL_TEXTURE_2D);
}

void target_release(BakeTarget *target) {
    glDeleteFramebuffers(1, &target->framebuffer);
    glDeleteTextures(1, &target->texture);
    target->framebuffer = target->texture = 0;
    target->width = target->height = 0;
}

static struct {
    unsigned rgba;
    GLuint texture;
} fallbacks[4];

GLuint fallback_texture(unsigned rgba) {
    int i = 0;
    for (; i < 4 && fallbacks[i].texture; ++i)
        if (fallbacks[i].rgba == rgba) return fallbacks[i].texture;
    if (i == 4) return fallbacks[0].texture; /* never: the table has three colours */
    unsigned char bytes[4] = {rgba >> 24, (rgba >> 16) & 255, (rgba >> 8) & 255, rgba & 255};
    glGenTextures(1, &fallbacks[i].texture);
    glBindTexture(GL_TEXTURE_2D, fallbacks[i].texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, bytes);
    /* moderngl's texture defaults: linear, no mipmaps, repeat */
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    fallbacks[i].rgba = rgba;
    return fallbacks[i].texture;
}

void fallback_textures_free(void) {
    for (int i = 0; i < 4; ++i) {
        glDeleteTextures(1, &fallbacks[i].texture);
        fallbacks[i].texture = 0;
    }
}

static GLuint quad_buffer;

GLuint fullscreen_quad(GLint location) {
    static const float corners[] = {-1, -1, 1, -1, -1, 1, 1, 1};
    GLuint vao;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    if (!quad_buffer) {
        glGenBuffers(1, &quad_buffer);
        glBindBuffer(GL_ARRAY_BUFFER, quad_buffer);
        glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    }
    glBindBuffer(GL_ARRAY_BUFFER, quad_buffer);
    if (location >= 0) {
        glEnableVertexAttribArray((GLuint)location);
        glVertexAttribPointer((GLuint)location, 2, GL_FLOAT, GL_FALSE, 0, NULL);
    }
    glBindVertexArray(0);
    return vao;
}

void fullscreen_quad_free(void) {
    glDeleteBuffers(1, &quad_buffer);
    quad_buffer = 0;
}
