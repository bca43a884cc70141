/* Shadows: orthographic depth maps along the sunlight over the bounding sphere of the view
 * frustum out to shadows.distance, snapped to whole texels; drawn with the caster programs
 * (planet.frag and ship.frag with SHADOW_CASTER: the scene's vertices, no shading), sampled by
 * shaders/lib/shadow.glsl. Two maps, as shadows.py: every caster (ships read it, with
 * shadows.bias) and every caster but the planets (planets read it, with no bias). The matrix is
 * shadows.py's shadow_matrix, in double and in the same order, handed to GL as float. */
#include "render/shadows.h"

#include <math.h>

#include "data/render.h"
#include "gl/programs.h"
#include "core/params.h"
#include "render/constants.h"
#include "render/fleets.h"
#include "render/objects.h"
#include "render/planets.h"


enum { ALL, GROUND, MAPS };
static const GLenum UNITS[MAPS] = {SHADOW_UNIT, GROUND_UNIT};
#define MAX_RECEIVERS 64 /* planet, ship, then the shader objects' programs */
static GLuint maps[MAPS], framebuffers[MAPS], lit, receivers[MAX_RECEIVERS];
static int map_size, receiver_count;

static GLuint depth_texture(int size, const float *data) {
    GLuint texture;
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, size, size, 0, GL_DEPTH_COMPONENT,
                 GL_FLOAT, data);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    return texture;
}

int shadows_init(void) {
    receivers[0] = program_named("planet"); /* shadows.py RECEIVERS, then the shader objects */
    receivers[1] = program_named("ship");
    if (!receivers[0] || !receivers[1]) return 1;
    receiver_count = 2 + objects_programs(receivers + 2, MAX_RECEIVERS - 2);
    static const float one = 1.0f;
    lit = depth_texture(1, &one);
    return 0;
}

static double dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(double out[3], const double a[3], const double b[3]) {
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    for (int i = 0; i < 3; ++i) out[i] = c[i];
}

static void unit(double a[3]) {
    double k = 1.0 / sqrt(dot(a, a));
    for (int i = 0; i < 3; ++i) a[i] *= k;
}

/* shadow_matrix: world -> the map's clip space (m[4 * column + row]); the texel size. */
static double shadow_matrix(Mat4 out, const Frame *frame, int resolution, double distance) {
    double tan_x = 1.0 / (double)frame->proj[0], tan_y = 1.0 / (double)frame->proj[5];
    double forward[3] = {-(double)frame->view[2], -(double)frame->view[6],
                         -(double)frame->view[10]};
    double near = render_constants.near;
    double k2 = tan_x * tan_x + tan_y * tan_y;
    double along = fmin(0.5 * (distance + near) * (1.0 + k2), distance);
    double radius = sqrt((distance - along) * (distance - along) + distance * distance * k2);
    double centre[3], light[3], up[3] = {0.0, 1.0, 0.0}, right[3];
    for (int i = 0; i < 3; ++i) {
        centre[i] = frame->camera_pos[i] + forward[i] * along;
        light[i] = (double)frame->light_dir[i];
    }
    unit(light);
    if (!(fabs(light[1]) < 0.99)) {
        up[0] = 1.0;
        up[1] = 0.0;
    }
    cross(right, up, light);
    unit(right);
    cross(up, light, right);
    double texel = 2.0 * radius / resolution;
    const double *axes[2] = {right, up};
    for (int a = 0; a < 2; ++a) {
        double offset = dot(axes[a], centre);
        double shift = floor(offset / texel) * texel - offset;
        for (int i = 0; i < 3; ++i) centre[i] = centre[i] + axes[a][i] * shift;
    }
    double depth = SHADOW_REACH + radius;
    double m[4][4] = {{0}};
    for (int i = 0; i < 3; ++i) {
        m[0][i] = right[i] * (1.0 / radius);
        m[1][i] = up[i] * (1.0 / radius);
        m[2][i] = light[i] * (-2.0 / depth);
    }
    m[0][3] = -dot(right, centre) / radius;
    m[1][3] = -dot(up, centre) / radius;
    m[2][3] = 2.0 * (SHADOW_REACH + dot(light, centre)) / depth - 1.0;
    m[3][3] = 1.0;
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) out[4 * col + row] = (float)m[row][col];
    return texel;
}

/* The receivers' uniforms (matrix 0: shadows off): the planet reads the map without planets,
 * unbiased; the ship the map of every caster, with shadows.bias (shadows.py RECEIVERS). */
static void receiver_uniforms(const Mat4 matrix, double texel, double strength) {
    for (int r = 0; r < receiver_count; ++r) {
        GLuint p = receivers[r];
        glUseProgram(p);
        uniform_1i(p, "u_shadow_map", (int)UNITS[r ? ALL : GROUND]);
        uniform_1f(p, "u_shadow_bias", r ? param("shadows.bias") : 0.0);
        uniform_1f(p, "u_shadow_strength", strength);
        if (!matrix) continue;
        uniform_mat4(p, "u_shadow_matrix", matrix);
        uniform_1f(p, "u_shadow_texel", texel);
        uniform_1f(p, "u_shadow_softness", param("shadows.softness"));
    }
}

static void free_maps(void) {
    for (int m = 0; m < MAPS; ++m) {
        glDeleteFramebuffers(1, &framebuffers[m]);
        glDeleteTextures(1, &maps[m]);
        framebuffers[m] = maps[m] = 0;
    }
    map_size = 0;
}

/* `all` bound to both units, or each map to its own (all == 0). */
static void bind_units(GLuint all) {
    for (int m = 0; m < MAPS; ++m) {
        glActiveTexture(GL_TEXTURE0 + UNITS[m]);
        glBindTexture(GL_TEXTURE_2D, all ? all : maps[m]);
    }
    glActiveTexture(GL_TEXTURE0);
}

int shadows_render(const Frame *frame, const WorldState *world,
                   const ObjectState *const *planets, int planet_count,
                   const ObjectState *const *fleets, int fleet_count,
                   const ObjectState *const *objects, int object_count) {
    double strength = param("shadows.strength");
    if (strength <= 0.0) {
        bind_units(lit);
        receiver_uniforms(0, 0.0, 0.0);
        return 0;
    }
    GLint target = 0; /* bound again after the maps are drawn */
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
    int resolution = (int)param("shadows.resolution");
    if (!maps[ALL] || map_size != resolution) {
        free_maps();
        map_size = resolution;
        for (int m = 0; m < MAPS; ++m) {
            maps[m] = depth_texture(resolution, 0);
            glGenFramebuffers(1, &framebuffers[m]);
            glBindFramebuffer(GL_FRAMEBUFFER, framebuffers[m]);
            glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, maps[m], 0);
            glDrawBuffer(GL_NONE);
            glReadBuffer(GL_NONE);
        }
    }
    Mat4 matrix;
    double texel = shadow_matrix(matrix, frame, resolution, param("shadows.distance"));
    bind_units(lit); /* no map is bound while it is written */
    Frame caster = *frame;
    for (int i = 0; i < 16; ++i) caster.view[i] = matrix[i];
    mat4_identity(caster.proj);
    int calls = 0;
    for (int m = 0; m < MAPS; ++m) {
        glBindFramebuffer(GL_FRAMEBUFFER, framebuffers[m]);
        glViewport(0, 0, resolution, resolution);
        glDepthMask(GL_TRUE);
        glClearDepth(1.0);
        glClear(GL_DEPTH_BUFFER_BIT);
        glEnable(GL_DEPTH_TEST); /* every face casts: no culling, no blending */
        glDisable(GL_CULL_FACE);
        glDisable(GL_BLEND);
        if (m == ALL) calls += planets_draw_casters(&caster, planets, planet_count);
        calls += fleets_draw_casters(&caster, fleets, fleet_count, world);
        calls += objects_draw(&caster, objects, object_count, 1);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, (GLuint)target);
    receiver_uniforms(matrix, texel, strength);
    bind_units(0);
    return calls;
}

void shadows_free(void) {
    free_maps();
    glDeleteTextures(1, &lit);
    lit = 0;
}
