/* `intro --still`: sandbox/gl/offscreen.py's target (multisampled colour + depth, resolved
 * by a blit) and `sandbox still`'s one frame, written as binary PPM. */
#include "gl_offscreen.h"

#include <stdio.h>
#include <stdlib.h>

#include "data_render.h"
#include "gl.h"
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

static int write_ppm(const char *path, const unsigned char *rgb, int width, int height) {
    FILE *out = fopen(path, "wb");
    if (!out) {
        perror(path);
        return 1;
    }
    fprintf(out, "P6\n%d %d\n255\n", width, height);
    for (int row = height - 1; row >= 0; --row) /* GL's rows run bottom-up */
        fwrite(rgb + (size_t)row * width * 3, 3, (size_t)width, out);
    if (fclose(out)) {
        perror(path);
        return 1;
    }
    return 0;
}

int offscreen_still(double t, int width, int height, const char *path) {
    static WorldState world;
    calendar_init();
    calendar_evaluate(t, &world);
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    int samples = render_constants.samples < max_samples ? render_constants.samples : max_samples;
    GLuint colour = renderbuffer(GL_RGBA8, samples, width, height);
    GLuint depth = renderbuffer(GL_DEPTH_COMPONENT24, samples, width, height);
    GLuint msaa = framebuffer(colour, depth);
    GLuint plain = renderbuffer(GL_RGBA8, 0, width, height);
    GLuint resolved = framebuffer(plain, 0);
    if (scene_renderer_init()) return 1;
    glBindFramebuffer(GL_FRAMEBUFFER, msaa);
    scene_renderer_draw(&world, width, height);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, resolved);
    unsigned char *rgb = malloc((size_t)width * height * 3);
    if (!rgb) return 1;
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb);
    GLenum error = glGetError();
    int rc = error ? (fprintf(stderr, "intro: GL error 0x%x\n", error), 1)
                   : write_ppm(path, rgb, width, height);
    free(rgb);
    scene_renderer_free();
    GLuint fbs[] = {msaa, resolved}, rbs[] = {colour, depth, plain};
    glDeleteFramebuffers(2, fbs);
    glDeleteRenderbuffers(3, rbs);
    return rc;
}
