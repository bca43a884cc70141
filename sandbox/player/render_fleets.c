/* Fleets: per-ship instance data (model matrix, colour variation, opacity) grouped by seed. */
#include "render_fleets.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data_render.h"
#include "gl_programs.h"
#include "procgen_ships.h"
#include "render_constants.h"
#include "render_meshes.h"
#include "timeline_formations.h"


/* A ship mesh on the GPU, its instance buffer and VAO, and this frame's instance data. */
typedef struct {
    int seed, ok;
    GpuMesh mesh;
    GLuint instances, vao, caster_vao; /* caster_vao: the shadow map's program */
    float *data;
    int count, capacity;
} Batch;

static Batch batches[MAX_SEEDS];
static int batch_count;
static GLuint ship_program, caster_program;

int fleets_init(void) {
    ship_program = program_named("ship");
    caster_program = program_named("ship_caster");
    return ship_program == 0 || caster_program == 0;
}

double fleet_colour_variation(int seed, int index) {
    uint64_t x = (uint64_t)index + (uint64_t)(uint32_t)seed * 0x9E3779B1u;
    x = ((x ^ (x >> 15)) * 0x2C1B3C6Du) & 0xFFFFFFFFu;
    x = ((x ^ (x >> 12)) * 0x297A2D39u) & 0xFFFFFFFFu;
    x = x ^ (x >> 15);
    return (double)(x & 0xFFFFFFu) / (double)(1 << 24);
}

/* The batch of `seed`, its mesh generated on first use (the release's parameters are fixed). */
static Batch *batch_of(int seed) {
    for (int i = 0; i < batch_count; ++i)
        if (batches[i].seed == seed) return &batches[i];
    if (batch_count == MAX_SEEDS) {
        fprintf(stderr, "intro: more than %d ship seeds\n", MAX_SEEDS);
        return NULL;
    }
    Batch *b = &batches[batch_count++];
    memset(b, 0, sizeof *b);
    b->seed = seed;
    Mesh mesh = {0};
    if (ship_mesh(seed, &mesh)) return b; /* reported by the generator; drawn as nothing */
    gpu_mesh_upload(&b->mesh, &mesh, ATTR_POSITIONS | ATTR_NORMALS | ATTR_PART);
    mesh_free(&mesh);
    glGenBuffers(1, &b->instances);
    b->vao = gpu_mesh_vao(&b->mesh, ship_program, b->instances);
    b->caster_vao = gpu_mesh_vao(&b->mesh, caster_program, b->instances);
    b->ok = 1;
    return b;
}

static void append(Batch *b, const float *instance) {
    if (b->count == b->capacity) {
        b->capacity = b->capacity ? 2 * b->capacity : 64;
        b->data = realloc(b->data, sizeof(float) * SHIP_INSTANCE_FLOATS * (size_t)b->capacity);
        if (!b->data) {
            fputs("intro: out of memory for ship instances\n", stderr);
            exit(1);
        }
    }
    memcpy(b->data + SHIP_INSTANCE_FLOATS * b->count++, instance, sizeof(float) * SHIP_INSTANCE_FLOATS);
}

static int draw_with(int caster, const Frame *frame, const ObjectState *const *fleets, int count,
                     const WorldState *world) {
    /* group_by_seed: seeds in first-seen order, ships in fleet then ship order */
    Batch *order[MAX_SEEDS];
    int groups = 0;
    for (int i = 0; i < batch_count; ++i) batches[i].count = 0;
    for (int f = 0; f < count; ++f) {
        const ObjectState *fleet = fleets[f];
        if (fleet->count <= 0 || fleet->seed_count <= 0) continue;
        float *matrices = malloc(sizeof(float) * 16 * (size_t)fleet->count);
        if (!matrices) return 0;
        fleet_instance_matrices(fleet, world, matrices);
        float opacity = (float)(fleet->opacity < 0.0 ? 0.0 : fleet->opacity > 1.0 ? 1.0
                                                                                 : fleet->opacity);
        for (int s = 0; s < fleet->count; ++s) {
            Batch *b = batch_of(fleet->seeds[s % fleet->seed_count]);
            if (!b) continue;
            int seen = 0;
            for (int g = 0; g < groups; ++g) seen |= order[g] == b;
            if (!seen) order[groups++] = b;
            float instance[SHIP_INSTANCE_FLOATS];
            memcpy(instance, matrices + 16 * s, sizeof(float) * 16);
            instance[16] = (float)fleet_colour_variation(fleet->seed, s);
            instance[17] = opacity;
            append(b, instance);
        }
        free(matrices);
    }
    if (!groups) return 0;
    GLuint program = caster ? caster_program : ship_program;
    glUseProgram(program);
    frame_uniforms(frame, program);
    int calls = 0;
    for (int g = 0; g < groups; ++g) {
        Batch *b = order[g];
        if (!b->ok || !b->count) continue;
        glBindBuffer(GL_ARRAY_BUFFER, b->instances);
        glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(sizeof(float) * SHIP_INSTANCE_FLOATS * b->count),
                     b->data, GL_DYNAMIC_DRAW);
        gpu_mesh_draw(&b->mesh, caster ? b->caster_vao : b->vao, b->count);
        ++calls;
    }
    return calls;
}

int fleets_draw(const Frame *frame, const ObjectState *const *fleets, int count,
                const WorldState *world) {
    return draw_with(0, frame, fleets, count, world);
}

int fleets_draw_casters(const Frame *frame, const ObjectState *const *fleets, int count,
                        const WorldState *world) {
    return draw_with(1, frame, fleets, count, world);
}

const GpuMesh *fleets_mesh(int seed) {
    const Batch *b = batch_of(seed);
    return b && b->ok ? &b->mesh : NULL;
}

void fleets_free(void) {
    for (int i = 0; i < batch_count; ++i) {
        Batch *b = &batches[i];
        glDeleteVertexArrays(1, &b->vao);
        glDeleteVertexArrays(1, &b->caster_vao);
        glDeleteBuffers(1, &b->instances);
        gpu_mesh_free(&b->mesh);
        free(b->data);
    }
    batch_count = 0;
}
