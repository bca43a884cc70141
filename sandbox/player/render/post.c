/* The post chain: post.py's targets and passes. Every post program was built at init (the
 * release refuses a project whose shaders do not compile), so no pass is ever skipped. */
#include "render/post.h"

#include <stdio.h>

#include "data/render.h"
#include "gl/programs.h"
#include "gl/offscreen.h"
#include "render/objects.h"

static GLuint msaa, colour, depth_buffer;
static GLuint frames[2], framebuffers[2];
static int width, height;
static DepthCopy depth;

static void release_targets(void) {
    glDeleteFramebuffers(1, &msaa);
    glDeleteRenderbuffers(1, &colour);
    glDeleteRenderbuffers(1, &depth_buffer);
    glDeleteFramebuffers(2, framebuffers);
    glDeleteTextures(2, frames);
    msaa = colour = depth_buffer = 0;
    frames[0] = frames[1] = framebuffers[0] = framebuffers[1] = 0;
    width = height = 0;
}

int post_begin(int w, int h) {
    if (w != width || h != height) {
        release_targets();
        GLint max_samples = 0;
        glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
        int samples = render_constants.samples < max_samples ? render_constants.samples
                                                             : max_samples;
        glGenRenderbuffers(1, &colour);
        glBindRenderbuffer(GL_RENDERBUFFER, colour);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA16F, w, h);
        glGenRenderbuffers(1, &depth_buffer);
        glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
        glGenFramebuffers(1, &msaa);
        glBindFramebuffer(GL_FRAMEBUFFER, msaa);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                  depth_buffer);
        int complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
        glGenTextures(2, frames);
        glGenFramebuffers(2, framebuffers);
        for (int i = 0; i < 2; ++i) {
            glBindTexture(GL_TEXTURE_2D, frames[i]);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA16F, w, h, 0, GL_RGBA, GL_HALF_FLOAT, NULL);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glBindFramebuffer(GL_FRAMEBUFFER, framebuffers[i]);
            glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, frames[i],
                                   0);
            complete &= glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
        }
        if (!complete) {
            fprintf(stderr, "intro: the %dx%d post-processing target is not complete\n", w, h);
            release_targets();
            return 1;
        }
        width = w;
        height = h;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, msaa);
    return 0;
}

int post_finish(const Frame *frame, const ObjectState *const *passes, int count, GLuint target) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa); /* copy_framebuffer: the resolve */
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffers[0]);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, msaa);
    depth_copy(&depth, width, height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_PROGRAM_POINT_SIZE);
    glViewport(0, 0, width, height);
    int source = 0;
    for (int i = 0; i < count; ++i) {
        int last = i == count - 1;
        GLuint program = objects_program(passes[i]);
        glBindTexture(GL_TEXTURE_2D, frames[source]);
        glGenerateMipmap(GL_TEXTURE_2D);
        glBindFramebuffer(GL_FRAMEBUFFER, last ? target : framebuffers[1 - source]);
        glUseProgram(program);
        objects_uniforms(frame, passes[i], program);
        objects_bind_samplers(program, passes[i]->channels, frames[source], depth.texture);
        objects_draw_fullscreen(program);
        source = 1 - source;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, target);
    return count;
}

void post_free(void) {
    release_targets();
    depth_copy_free(&depth);
}
