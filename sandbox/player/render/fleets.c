/* Fleets: per-ship instance data (model matrix, colour variation, opacity) grouped by seed. */
#include "render/fleets.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data/render.h"
#include "gl/programs.h"
#include "render/constants.h"
#include "render/meshes.h"
#include "timeline/formations.h"


/* A seed's ship mesh (render/meshes.c keeps it), its instance buffer and VAOs, and this
 * frame's instance data. */
typedef struct {
    int seed, ok;
    const GpuMesh *mesh;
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

/* The batch of `seed`, made on first use. */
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
    b->mesh = ship_gpu_mesh(seed);
    if (!b->mesh) return b; /* reported by the generator; drawn as nothing */
    glGenBuffers(1, &b->instances);
    b->vao = gpu_mesh_vao(b->mesh, ship_program, b->instances);
    b->caster_vao = gpu_mesh_vao(b->mesh, caster_program, b->instances);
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
        gpu_mesh_draw(b->mesh, caster ? b->caster_vao : b->vao, b->count);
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

void fleets_free(void) {
    for (int i = 0; i < batch_count; ++i) {
        Batch *b = &batches[i];
        glDeleteVertexArrays(1, &b->vao);
        glDeleteVertexArrays(1, &b->caster_vao);
        glDeleteBuffers(1, &b->instances);
        free(b->data);
    }
    batch_count = 0;
}
