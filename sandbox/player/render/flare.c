/* Lens flare: the depth of the bound framebuffer blitted (GL_NEAREST: one sample per pixel)
 * into a depth texture, which the flare's vertex shader samples over the sun's disc; then one
 * instanced quad per glare and ghost, no vertex buffer, as sandbox/render/flare.py draws. */
#include "render/flare.h"

#include <math.h>

#include "data/render.h"
#include "gl/offscreen.h"
#include "gl/programs.h"
#include "core/params.h"
#include "render/constants.h"


static GLuint program, vao;
static DepthCopy depth;

int flare_init(void) {
    program = program_named("flare");
    if (!program) return 1;
    glGenVertexArrays(1, &vao);
    return 0;
}

int flare_draw(const Frame *frame, const SunState *sun, int width, int height) {
    if (sun->opacity <= 0.0 || sun->size <= 0.0) return 0;
    if (param("flare.glare") <= 0.0 && param("flare.ghost_strength") <= 0.0) return 0; /* off */
    depth_copy(&depth, width, height);
    double distance = render_constants.sun_distance;
    /* sun_placement(sun, camera, 1.0): the sun quad's centre, in float as glm computes it */
    Vec3f direction, centre;
    vec3f_normalize(direction, sun->direction);
    float step = (float)distance;
    for (int i = 0; i < 3; ++i) centre[i] = (float)frame->camera_pos[i] + direction[i] * step;
    glUseProgram(program); /* its look: the @param lines of flare.vert/.frag, set at build */
    frame_uniforms(frame, program);
    int ghosts = (int)param("flare.ghosts");
    uniform_3fv(program, "u_center", centre);
    uniform_1f(program, "u_radius", distance * sun->size / fmax(sun->distance, 1e-3));
    uniform_1f(program, "u_opacity", fmin(sun->opacity, 1.0));
    uniform_1i(program, "u_depth", DEPTH_UNIT);
    glActiveTexture(GL_TEXTURE0 + DEPTH_UNIT);
    glBindTexture(GL_TEXTURE_2D, depth.texture);
    glActiveTexture(GL_TEXTURE0);
    glDisable(GL_DEPTH_TEST);
    glBindVertexArray(vao);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, 1 + ghosts);
    glBindVertexArray(0);
    return 1;
}

void flare_free(void) {
    glDeleteVertexArrays(1, &vao);
    depth_copy_free(&depth);
    vao = 0;
}
