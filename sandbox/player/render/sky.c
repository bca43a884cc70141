/* Skydome (far plane, sampled by direction) and the sun quad at SUN_DISTANCE. */
#include "render/sky.h"

#include <math.h>
#include <stddef.h>

#include "data/render.h"
#include "gl/programs.h"
#include "core/params.h"
#include "procgen/sphere.h"
#include "render/meshes.h"

static GpuMesh dome, quad;
static GLuint sky_program, sun_program, dome_vao, quad_vao;

int sky_init(void) {
    sky_program = program_named("sky");
    sun_program = program_named("sun");
    if (!sky_program || !sun_program) return 1;
    Mesh mesh = {0};
    /* Sampled by direction, so a coarse sphere is enough: it only has to cover the view. */
    if (skydome(&mesh, 16, 32, 1.0)) return 1;
    gpu_mesh_upload(&dome, &mesh, ATTR_POSITIONS);
    mesh_free(&mesh);
    Mesh square = {0};
    if (unit_quad(&square)) return 1;
    gpu_mesh_upload(&quad, &square, ATTR_POSITIONS);
    mesh_free(&square);
    dome_vao = gpu_mesh_vao(&dome, sky_program, 0);
    quad_vao = gpu_mesh_vao(&quad, sun_program, 0);
    return 0;
}

int sky_draw_dome(const Frame *frame, const ObjectState *object) {
    static const double origin[3] = {0, 0, 0};
    Mat4 model;
    model_matrix(model, origin, object->rotation, 1.0);
    glUseProgram(sky_program);
    frame_uniforms(frame, sky_program);
    uniform_mat4(sky_program, "u_model", model);
    uniform_1f(sky_program, "u_opacity", fmin(object->opacity, 1.0));
    uniform_1i(sky_program, "u_texture", 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, frame_texture("sky"));
    gpu_mesh_draw(&dome, dome_vao, 0);
    return 1;
}

int sky_draw_sun(const Frame *frame, const SunState *sun) {
    if (sun->opacity <= 0.0 || sun->size <= 0.0) return 0;
    double factor = param("sun.billboard_size");
    double distance = render_constants.sun_distance;
    /* sun_placement: same apparent size, moved out to SUN_DISTANCE from the camera */
    Vec3f direction;
    vec3f_normalize(direction, sun->direction);
    float step = (float)distance;
    Vec3f centre;
    for (int i = 0; i < 3; ++i)
        centre[i] = (float)frame->camera_pos[i] + direction[i] * step;
    double half = distance * sun->size * factor / fmax(sun->distance, 1e-3);
    glUseProgram(sun_program);
    frame_uniforms(frame, sun_program);
    uniform_3fv(sun_program, "u_center", centre);
    uniform_1f(sun_program, "u_size", half);
    uniform_1f(sun_program, "u_opacity", fmin(sun->opacity, 1.0));
    uniform_1f(sun_program, "u_intensity", param("sun.intensity"));
    uniform_1i(sun_program, "u_texture", 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, frame_texture("sun"));
    gpu_mesh_draw(&quad, quad_vao, 0);
    return 1;
}

void sky_free(void) {
    glDeleteVertexArrays(1, &dome_vao);
    glDeleteVertexArrays(1, &quad_vao);
    gpu_mesh_free(&dome);
    gpu_mesh_free(&quad);
}
