/* One UV sphere, three programs: the displaced planet, its cloud shell, its atmosphere. */
#include "render/planets.h"

#include <math.h>

#include "data/render.h"
#include "gl/programs.h"
#include "core/params.h"
#include "data/params.h"
#include "procgen/sphere.h"
#include "render/meshes.h"

static GpuMesh sphere;
static GLuint planet_program, cloud_program, atmosphere_program, caster_program;
static GLuint planet_vao, cloud_vao, atmosphere_vao, caster_vao;

int planets_init(void) {
    planet_program = program_named("planet");
    cloud_program = program_named("clouds");
    atmosphere_program = program_named("atmosphere");
    caster_program = program_named("planet_caster"); /* the shadow map's (shadows.py) */
    if (!planet_program || !cloud_program || !atmosphere_program || !caster_program) return 1;
    Mesh mesh = {0};
    if (uv_sphere(&mesh, render_constants.planet_stacks, render_constants.planet_slices, 1.0))
        return 1;
    gpu_mesh_upload(&sphere, &mesh, ATTR_POSITIONS | ATTR_NORMALS | ATTR_UVS);
    mesh_free(&mesh);
    planet_vao = gpu_mesh_vao(&sphere, planet_program, 0);
    cloud_vao = gpu_mesh_vao(&sphere, cloud_program, 0);
    atmosphere_vao = gpu_mesh_vao(&sphere, atmosphere_program, 0);
    caster_vao = gpu_mesh_vao(&sphere, caster_program, 0);
    return 0;
}

/* material_of: chosen by the release (the planet's id, else its texture name, else the first
 * material: sandbox/render/planets.py material_for). */
static const Material *material_of(const ObjectState *planet) {
    return &planet_materials[planet->material];
}

static void model_of(Mat4 out, const ObjectState *planet) {
    model_matrix(out, planet->position, planet->rotation, planet->radius * planet->scale);
}

static int draw_with(GLuint p, GLuint vao, const Frame *frame, const ObjectState *const *planets,
                     int count) {
    if (!count) return 0;
    glUseProgram(p);
    frame_uniforms(frame, p);
    uniform_1f(p, "u_shell", render_constants.atmosphere_shell);
    uniform_1f(p, "u_depth", render_constants.atmosphere_depth);
    uniform_1i(p, "u_texture", 0);
    for (int i = 0; i < count; ++i) {
        Mat4 model;
        model_of(model, planets[i]);
        uniform_params(p, material_of(planets[i])->uniforms);
        uniform_mat4(p, "u_model", model);
        uniform_1f(p, "u_opacity", fmin(planets[i]->opacity, 1.0));
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, frame_texture(planets[i]->texture));
        gpu_mesh_draw(&sphere, vao, 0);
    }
    return count;
}

int planets_draw(const Frame *frame, const ObjectState *const *planets, int count) {
    return draw_with(planet_program, planet_vao, frame, planets, count);
}

int planets_draw_casters(const Frame *frame, const ObjectState *const *planets, int count) {
    return draw_with(caster_program, caster_vao, frame, planets, count);
}

int planets_draw_clouds(const Frame *frame, const ObjectState *const *planets, int count) {
    int cloudy = 0;
    for (int i = 0; i < count; ++i) cloudy += planets[i]->clouds != 0;
    double opacity = param("clouds.opacity");
    if (!cloudy || opacity <= 0.0) return 0;
    GLuint p = cloud_program;
    glUseProgram(p);
    frame_uniforms(frame, p);
    /* Clouds are lit but not shiny. */
    uniform_1f(p, "u_ambient", 1.0);
    uniform_1f(p, "u_diffuse", 1.0);
    uniform_1f(p, "u_specular", 0.0);
    uniform_1f(p, "u_shininess", 1.0);
    uniform_1i(p, "u_texture", 0);
    float height = (float)param("clouds.height");
    double spin = param("clouds.spin") * frame->time;
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, frame_texture("clouds"));
    static const Vec3f Y = {0, 1, 0};
    const Vec3f shell = {height, height, height};
    for (int i = 0; i < count; ++i) {
        if (!planets[i]->clouds) continue;
        Mat4 model;
        model_of(model, planets[i]);
        mat4_rotate(model, radians(spin), Y);
        mat4_scale(model, shell);
        uniform_mat4(p, "u_model", model);
        uniform_1f(p, "u_opacity", opacity * fmin(planets[i]->opacity, 1.0));
        gpu_mesh_draw(&sphere, cloud_vao, 0);
    }
    return cloudy;
}

int planets_draw_atmospheres(const Frame *frame, const ObjectState *const *planets, int count) {
    const ObjectState *lit[MAX_OBJECTS];
    const double *colours[MAX_OBJECTS];
    int n = 0;
    for (int i = 0; i < count; ++i) {
        const double *c = intro_params[material_of(planets[i])->atmosphere].v;
        if (fmax(c[0], fmax(c[1], c[2])) > 0.0) {
            colours[n] = c;
            lit[n++] = planets[i];
        }
    }
    if (!n) return 0;
    GLuint p = atmosphere_program;
    glUseProgram(p);
    frame_uniforms(frame, p);
    uniform_1f(p, "u_depth", render_constants.atmosphere_depth);
    glCullFace(GL_FRONT); /* the far side of the shell: seen from inside and out */
    float k = (float)render_constants.atmosphere_shell;
    const Vec3f shell = {k, k, k};
    for (int i = 0; i < n; ++i) {
        double radius = lit[i]->radius * lit[i]->scale;
        Mat4 model;
        model_of(model, lit[i]);
        mat4_scale(model, shell);
        uniform_mat4(p, "u_model", model);
        uniform_3f(p, "u_center", lit[i]->position);
        uniform_1f(p, "u_radius", radius);
        uniform_1f(p, "u_shell", radius * render_constants.atmosphere_shell);
        uniform_3f(p, "u_atmosphere", colours[i]);
        uniform_1f(p, "u_opacity", fmin(lit[i]->opacity, 1.0));
        gpu_mesh_draw(&sphere, atmosphere_vao, 0);
    }
    glCullFace(GL_BACK);
    return n;
}

void planets_free(void) {
    glDeleteVertexArrays(1, &planet_vao);
    glDeleteVertexArrays(1, &cloud_vao);
    glDeleteVertexArrays(1, &atmosphere_vao);
    glDeleteVertexArrays(1, &caster_vao);
    gpu_mesh_free(&sphere);
}
