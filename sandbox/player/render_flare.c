/* Lens flare: the depth of the bound framebuffer blitted (GL_NEAREST: one sample per pixel)
 * into a depth texture, which the flare's vertex shader samples over the sun's disc; then one
 * instanced quad per glare and ghost, no vertex buffer, as sandbox/render/flare.py draws. */
#include "render_flare.h"

#include <math.h>
#include <stddef.h>

#include "data_render.h"
#include "gl_programs.h"
#include "params.h"

#define DEPTH_UNIT 5 /* flare.py DEPTH_UNIT */

/* flare.py FLARE_PARAMS: uniform, parameter, components (1: float, 3: colour). */
static const struct {
    const char *uniform, *param;
    int components;
} UNIFORMS[] = {{"u_spacing", "flare.spacing", 1},       {"u_ghost_size", "flare.ghost_size", 1},
                {"u_size_spread", "flare.size_spread", 1},
                {"u_ghost_strength", "flare.ghost_strength", 1},
                {"u_tint", "flare.tint", 3},               {"u_glare", "flare.glare", 1},
                {"u_glare_size", "flare.glare_size", 1}};

static GLuint program, vao, depth_texture, depth_framebuffer;
static int depth_width, depth_height;

int flare_init(void) {
    program = program_named("flare");
    if (!program) return 1;
    glGenVertexArrays(1, &vao);
    return 0;
}

/* DepthCopy: a single-sample depth texture the size of the frame. */
static void copy_depth(int width, int height) {
    GLint source = 0;
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &source);
    if (!depth_texture || width != depth_width || height != depth_height) {
        if (!depth_texture) {
            glGenTextures(1, &depth_texture);
            glGenFramebuffers(1, &depth_framebuffer);
        }
        glBindTexture(GL_TEXTURE_2D, depth_texture);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, width, height, 0,
                     GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, 0);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
        glBindFramebuffer(GL_FRAMEBUFFER, depth_framebuffer);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth_texture,
                               0);
        glDrawBuffer(GL_NONE);
        glReadBuffer(GL_NONE);
        depth_width = width;
        depth_height = height;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, (GLuint)source);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, depth_framebuffer);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)source);
}

int flare_draw(const Frame *frame, const SunState *sun, int width, int height) {
    if (sun->opacity <= 0.0 || sun->size <= 0.0) return 0;
    if (param("flare.glare") <= 0.0 && param("flare.ghost_strength") <= 0.0) return 0; /* off */
    copy_depth(width, height);
    double distance = render_constants.sun_distance;
    /* sun_placement(sun, camera, 1.0): the sun quad's centre, in float as glm computes it */
    Vec3f direction, centre;
    vec3f_normalize(direction, sun->direction);
    float step = (float)distance;
    for (int i = 0; i < 3; ++i) centre[i] = (float)frame->camera_pos[i] + direction[i] * step;
    glUseProgram(program);
    frame_uniforms(frame, program);
    for (size_t i = 0; i < sizeof UNIFORMS / sizeof UNIFORMS[0]; ++i) {
        if (UNIFORMS[i].components == 3)
            uniform_3f(program, UNIFORMS[i].uniform, param_values(UNIFORMS[i].param));
        else
            uniform_1f(program, UNIFORMS[i].uniform, param(UNIFORMS[i].param));
    }
    int ghosts = (int)param("flare.ghosts");
    uniform_1i(program, "u_ghosts", ghosts);
    uniform_3fv(program, "u_center", centre);
    uniform_1f(program, "u_radius", distance * sun->size / fmax(sun->distance, 1e-3));
    uniform_1f(program, "u_opacity", fmin(sun->opacity, 1.0));
    uniform_1i(program, "u_depth", DEPTH_UNIT);
    glActiveTexture(GL_TEXTURE0 + DEPTH_UNIT);
    glBindTexture(GL_TEXTURE_2D, depth_texture);
    glActiveTexture(GL_TEXTURE0);
    glDisable(GL_DEPTH_TEST);
    glBindVertexArray(vao);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, 1 + ghosts);
    glBindVertexArray(0);
    return 1;
}

void flare_free(void) {
    glDeleteVertexArrays(1, &vao);
    glDeleteFramebuffers(1, &depth_framebuffer);
    glDeleteTextures(1, &depth_texture);
    vao = depth_framebuffer = depth_texture = 0;
    depth_width = depth_height = 0;
}
