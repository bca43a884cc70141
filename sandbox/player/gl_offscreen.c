/* `intro --still`: sandbox/gl/offscreen.py's target (multisampled colour + depth, resolved
 * by a blit) and `sandbox still`'s one frame, written as binary PPM. */
#include "gl_offscreen.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data_render.h"
#include "gl.h"
#include "platform.h"
#include "render_scene.h"
#include "timeline_calendar.h"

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

/* Written beside `path` and renamed over it once complete: a full disk keeps the old file. */
static int write_ppm(const char *path, const unsigned char *rgb, int width, int height) {
    char temp[4096];
    if (snprintf(temp, sizeof temp, "%s.partial", path) >= (int)sizeof temp) {
        fprintf(stderr, "%s: cannot write the image: the name is too long\n", path);
        return 1;
    }
    FILE *out = fopen(temp, "wb");
    int ok = out && fprintf(out, "P6\n%d %d\n255\n", width, height) > 0;
    for (int row = height - 1; ok && row >= 0; --row) /* GL's rows run bottom-up */
        ok = fwrite(rgb + (size_t)row * width * 3, 3, (size_t)width, out) == (size_t)width;
    int saved = errno;
    if (out && fclose(out)) ok = 0, saved = errno;
    if (ok && platform_replace_file(temp, path)) ok = 0, saved = errno;
    if (!ok) {
        if (out) remove(temp);
        fprintf(stderr, "%s: cannot write the image: %s\n", path, strerror(saved));
    }
    return !ok;
}

int offscreen_still(double t, int width, int height, const char *path) {
    static WorldState world;
    calendar_init();
    calendar_evaluate(t, &world);
    Offscreen target;
    unsigned char *rgb = malloc((size_t)width * height * 3);
    if (!rgb) {
        fprintf(stderr, "intro: no memory for a %dx%d image\n", width, height);
        return 1;
    }
    if (offscreen_create(&target, width, height) || scene_renderer_init()) {
        free(rgb);
        return 1;
    }
    offscreen_use(&target);
    scene_renderer_draw(&world, width, height);
    offscreen_read(&target, rgb);
    GLenum error = glGetError();
    int rc = error ? (fprintf(stderr, "intro: GL error 0x%x\n", error), 1)
                   : write_ppm(path, rgb, width, height);
    free(rgb);
    scene_renderer_free();
    offscreen_free(&target);
    return rc;
}
