/* Shader objects: programs built once per render_programs entry a shader object names (the
 * release writes each object's program index, and the index of its shadow caster), meshes
 * made on first use, the GL state by blend mode and mesh as shader_objects.py sets it. */
#include "render/objects.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/bake.h"
#include "data/render.h"
#include "data/timeline.h"
#include "gl/programs.h"
#include "gl/textures.h"
#include "procgen/sphere.h"
#include "render/constants.h"
#include "render/meshes.h"

#define MAX_VAOS 64

static GLuint *programs, *casters; /* by render_programs index, 0: none */
static GpuMesh quad;
static struct {
    int segments;
    GpuMesh mesh;
} spheres[MAX_SPHERES];
static int sphere_count;
static struct {
    GLuint program, vao;
    int mesh, key; /* mesh kind and its segments or seed */
} vaos[MAX_VAOS];
static int vao_count;

int objects_init(void) {
    programs = calloc((size_t)render_program_count, sizeof *programs);
    casters = calloc((size_t)render_program_count, sizeof *casters);
    if (!programs || !casters) return 1;
    for (int i = 0; i < timeline_object_count; ++i) {
        const TimelineObject *o = &timeline_objects[i];
        if (o->type != OBJECT_SHADER) continue;
        int p = o->props.program;
        int caster = render_programs[p].caster;
        if (!programs[p] && !(programs[p] = program_at(p))) return 1;
        if (!casters[p] && caster >= 0 && !(casters[p] = program_at(caster))) return 1;
    }
    Mesh mesh = {0};
    if (unit_quad(&mesh)) return 1;
    gpu_mesh_upload(&quad, &mesh, ATTR_POSITIONS | ATTR_NORMALS | ATTR_UVS);
    mesh_free(&mesh);
    return 0;
}

GLuint objects_program(const ObjectState *object) { return programs[object->program]; }

int objects_programs(GLuint *out, int capacity) {
    int n = 0;
    for (int i = 0; i < render_program_count; ++i)
        if (programs[i] && n < capacity) out[n++] = programs[i];
    return n;
}

static const GpuMesh *sphere(int segments) {
    for (int i = 0; i < sphere_count; ++i)
        if (spheres[i].segments == segments) return &spheres[i].mesh;
    if (sphere_count == MAX_SPHERES) return NULL;
    Mesh mesh = {0};
    if (uv_sphere(&mesh, segments, 2 * segments, 1.0)) return NULL;
    spheres[sphere_count].segments = segments;
    gpu_mesh_upload(&spheres[sphere_count].mesh, &mesh, ATTR_POSITIONS | ATTR_NORMALS | ATTR_UVS);
    mesh_free(&mesh);
    return &spheres[sphere_count++].mesh;
}

static const GpuMesh *mesh_of(const ObjectState *o) {
    if (o->mesh == MESH_QUAD) return &quad;
    if (o->mesh == MESH_SPHERE) return sphere(o->segments);
    return ship_gpu_mesh(o->seed);
}

/* The VAO of `program` over the object's mesh (fullscreen: the corners; points: none). */
static GLuint vao_of(GLuint program, int mesh, int key, const GpuMesh *gpu) {
    for (int i = 0; i < vao_count; ++i)
        if (vaos[i].program == program && vaos[i].mesh == mesh && vaos[i].key == key)
            return vaos[i].vao;
    GLuint vao = 0;
    if (mesh == MESH_FULLSCREEN)
        vao = fullscreen_quad(glGetAttribLocation(program, "in_position"));
    else if (mesh == MESH_POINTS)
        glGenVertexArrays(1, &vao);
    else
        vao = gpu_mesh_vao(gpu, program, 0);
    if (vao_count < MAX_VAOS) {
        vaos[vao_count].program = program;
        vaos[vao_count].vao = vao;
        vaos[vao_count].mesh = mesh;
        vaos[vao_count++].key = key;
    }
    return vao;
}

void objects_draw_fullscreen(GLuint program) {
    glBindVertexArray(vao_of(program, MESH_FULLSCREEN, 0, NULL));
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glBindVertexArray(0);
}

void objects_uniforms(const Frame *frame, const ObjectState *o, GLuint program) {
    frame_uniforms(frame, program);
    Mat4 model;
    model_matrix(model, o->position, o->rotation, o->scale);
    uniform_mat4(program, "u_model", model);
    uniform_1f(program, "u_opacity", fmin(o->opacity, 1.0));
    uniform_1i(program, "u_count", o->count);
    uniform_1i(program, "u_seed", o->seed);
    const double resolution[3] = {frame->width, frame->height, 1.0};
    uniform_3f(program, "iResolution", resolution);
    uniform_1f(program, "iTime", frame->time);
    uniform_1f(program, "iTimeDelta", 1.0 / FRAME_RATE);
    uniform_1i(program, "iFrame", (int)floor(frame->time * FRAME_RATE));
    glUniform4f(glGetUniformLocation(program, "iMouse"), 0.0f, 0.0f, 0.0f, 0.0f);
    glUniform4f(glGetUniformLocation(program, "iDate"), 0.0f, 0.0f, 0.0f, 0.0f);
    uniform_1f(program, "iSampleRate", SAMPLE_RATE);
}

static int by_name(const void *a, const void *b) {
    return strcmp((const char *)a, (const char *)b);
}

/* The texture a sampler reads (bind_samplers' choice), or 0: left unbound. */
static GLuint sampler_texture(const char *name, const int *channels, GLuint scene, GLuint depth) {
    if (!strcmp(name, "u_scene") && scene) return scene;
    if (!strcmp(name, "u_depth") && depth) return depth;
    if (!strncmp(name, "u_tex_", 6)) return frame_texture(name + 6);
    if (!strncmp(name, "iChannel", 8) && name[8] >= '0' && name[8] <= '3' && !name[9]) {
        int channel = channels[name[8] - '0'];
        if (channel == TEXTURE_SCENE) return scene;
        if (channel >= 0) return frame_texture(bake_passes[channel].name);
    }
    return 0;
}

void objects_bind_samplers(GLuint program, const int *channels, GLuint scene, GLuint depth) {
    char names[MAX_SAMPLERS][64];
    int count = 0;
    GLint uniforms = 0;
    glGetProgramiv(program, GL_ACTIVE_UNIFORMS, &uniforms);
    for (GLint i = 0; i < uniforms && count < MAX_SAMPLERS; ++i) {
        GLint size = 0;
        GLenum type = 0;
        glGetActiveUniform(program, (GLuint)i, sizeof names[0], NULL, &size, &type, names[count]);
        if (type == GL_SAMPLER_2D) ++count;
    }
    qsort(names, (size_t)count, sizeof names[0], by_name);
    float resolutions[12] = {0};
    int unit = FIRST_TEXTURE_UNIT;
    for (int i = 0; i < count; ++i) {
        GLuint texture = sampler_texture(names[i], channels, scene, depth);
        if (!texture) continue;
        glActiveTexture(GL_TEXTURE0 + (GLenum)unit);
        glBindTexture(GL_TEXTURE_2D, texture);
        if (!strncmp(names[i], "iChannel", 8)) {
            GLint w = 0, h = 0;
            glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &w);
            glGetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_HEIGHT, &h);
            float *r = resolutions + 3 * (names[i][8] - '0');
            r[0] = (float)w, r[1] = (float)h, r[2] = 1.0f;
        }
        uniform_1i(program, names[i], unit++);
    }
    glActiveTexture(GL_TEXTURE0);
    glUniform3fv(glGetUniformLocation(program, "iChannelResolution"), 4, resolutions);
}

/* shader_objects.py _state: the GL state of the object's blend mode and mesh. */
static void state_of(const ObjectState *o) {
    glEnable(GL_BLEND);
    if (o->mesh == MESH_FULLSCREEN) glDisable(GL_DEPTH_TEST);
    else glEnable(GL_DEPTH_TEST);
    if (o->mesh == MESH_SPHERE || o->mesh == MESH_SHIP) glEnable(GL_CULL_FACE);
    else glDisable(GL_CULL_FACE);
    if (o->mesh == MESH_POINTS) glEnable(GL_PROGRAM_POINT_SIZE);
    else glDisable(GL_PROGRAM_POINT_SIZE);
    if (o->blend == BLEND_ADD) glBlendFunc(GL_ONE, GL_ONE);
    else glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(o->blend == BLEND_OPAQUE && o->mesh != MESH_FULLSCREEN);
}

int objects_draw(const Frame *frame, const ObjectState *const *objects, int count, int caster) {
    int calls = 0;
    for (int i = 0; i < count; ++i) {
        const ObjectState *o = objects[i];
        GLuint program = caster ? casters[o->program] : programs[o->program];
        if (!program) continue;
        const GpuMesh *gpu = NULL;
        if (o->mesh != MESH_FULLSCREEN && o->mesh != MESH_POINTS && !(gpu = mesh_of(o))) continue;
        if (!caster) state_of(o);
        glUseProgram(program);
        objects_uniforms(frame, o, program);
        objects_bind_samplers(program, o->channels, 0, 0);
        int key = o->mesh == MESH_SPHERE ? o->segments : o->mesh == MESH_SHIP ? o->seed : 0;
        GLuint vao = vao_of(program, o->mesh, key, gpu);
        if (o->mesh == MESH_FULLSCREEN) {
            objects_draw_fullscreen(program);
        } else if (o->mesh == MESH_POINTS) {
            glBindVertexArray(vao);
            glDrawArrays(GL_POINTS, 0, o->count);
            glBindVertexArray(0);
        } else {
            gpu_mesh_draw(gpu, vao, o->count);
        }
        ++calls;
    }
    return calls;
}

void objects_free(void) {
    for (int i = 0; i < vao_count; ++i) glDeleteVertexArrays(1, &vaos[i].vao);
    vao_count = 0;
    for (int i = 0; i < sphere_count; ++i) gpu_mesh_free(&spheres[i].mesh);
    sphere_count = 0;
    gpu_mesh_free(&quad);
    free(programs);
    free(casters);
    programs = casters = NULL;
}
