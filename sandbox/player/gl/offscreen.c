/* Offscreen helpers: sandbox/gl/offscreen.py's target (multisampled colour + depth, resolved
 * by a blit) and the single-sample depth copy that the flare and the post chain read
 * (DepthCopy in sandbox/render/flare.py). */
#include "gl/offscreen.h"

#include <stdio.h>

#include "data/render.h"
#include "gl/gl.h"

static GLuint renderbuffer(GLenum format, int samples, int width, int height) {
    GLuint rb;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    if (samples)
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, width, height);
    else
        glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
    return rb;
}

static GLuint framebuffer(GLuint colour, GLuint depth) {
    GLuint fb;
    glGenFramebuffers(1, &fb);
    glBindFramebuffer(GL_FRAMEBUFFER, fb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    if (depth)
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    return fb;
}

int offscreen_create(Offscreen *target, int width, int height) {
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    int samples = render_constants.samples < max_samples ? render_constants.samples : max_samples;
    target->width = width;
    target->height = height;
    target->colour = renderbuffer(GL_RGBA8, samples, width, height);
    target->depth = renderbuffer(GL_DEPTH_COMPONENT24, samples, width, height);
    target->msaa = framebuffer(target->colour, target->depth);
    GLenum msaa_status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    target->plain = renderbuffer(GL_RGBA8, 0, width, height);
    target->resolved = framebuffer(target->plain, 0);
    if (msaa_status != GL_FRAMEBUFFER_COMPLETE ||
        glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        fprintf(stderr, "intro: the %dx%d offscreen target is not complete\n", width, height);
        return 1;
    }
    return 0;
}

void offscreen_use(const Offscreen *target) { glBindFramebuffer(GL_FRAMEBUFFER, target->msaa); }

void offscreen_read(const Offscreen *target, unsigned char *rgb) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, target->msaa);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target->resolved);
    glBlitFramebuffer(0, 0, target->width, target->height, 0, 0, target->width, target->height,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, target->resolved);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, target->width, target->height, GL_RGB, GL_UNSIGNED_BYTE, rgb);
}

void offscreen_free(Offscreen *target) {
    GLuint framebuffers[] = {target->msaa, target->resolved};
    GLuint renderbuffers[] = {target->colour, target->depth, target->plain};
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(2, framebuffers);
    glDeleteRenderbuffers(3, renderbuffers);
}

void depth_copy(DepthCopy *copy, int width, int height) {
    GLint source = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &source);
    if (!copy->texture || width != copy->width || height != copy->height) {
        if (!copy->texture) {
            glGenTextures(1, &copy->texture);
            glGenFramebuffers(1, &copy->framebuffer);
        }
        glBindTexture(GL_TEXTURE_2D, copy->texture);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, width, height, 0,
                     GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, 0);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
        glBindFramebuffer(GL_FRAMEBUFFER, copy->framebuffer);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, copy->texture,
                               0);
        glDrawBuffer(GL_NONE);
        glReadBuffer(GL_NONE);
        copy->width = width;
        copy->height = height;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, (GLuint)source);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, copy->framebuffer);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)source);
}

void depth_copy_free(DepthCopy *copy) {
    glDeleteFramebuffers(1, &copy->framebuffer);
    glDeleteTextures(1, &copy->texture);
    *copy = (DepthCopy){0};
}
