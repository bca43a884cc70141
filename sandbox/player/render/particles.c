/* Particles: per-instance data of ships and exploding planets, six vertices per particle. */
#include "render/particles.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl/programs.h"
#include "core/params.h"
#include "render/constants.h"
#include "timeline/formations.h"

static const ParticleKind KINDS[] = PARTICLE_KINDS;

/* One instance buffer (ships or planets), its VAO and this frame's data. */
typedef struct {
    GLuint buffer, vao;
    float *data;
    int count, capacity;
} Instances;

static Instances sets[2];
static GLuint program;

static void attribute(const char *name, int size, int offset) {
    GLint location = glGetAttribLocation(program, name);
    if (location < 0) return; /* removed by the compiler: skip_errors */
    int columns = size == 16 ? 4 : 1;
    for (int c = 0; c < columns; ++c) {
        GLuint at = (GLuint)location + (GLuint)c;
        glEnableVertexAttribArray(at);
        glVertexAttribPointer(at, columns == 4 ? 4 : size, GL_FLOAT, GL_FALSE,
                              (GLsizei)(PARTICLE_INSTANCE_FLOATS * sizeof(float)),
                              (const void *)(sizeof(float) * (size_t)(offset + 4 * c)));
        glVertexAttribDivisor(at, 1);
    }
}

int particles_init(void) {
    program = program_named("particles");
    if (!program) return 1;
    for (int s = 0; s < 2; ++s) {
        glGenVertexArrays(1, &sets[s].vao);
        glBindVertexArray(sets[s].vao);
        glGenBuffers(1, &sets[s].buffer);
        glBindBuffer(GL_ARRAY_BUFFER, sets[s].buffer);
        attribute("in_model", 16, 0);
        attribute("in_ship", 4, 16);
        attribute("in_ground", 4, 20);
        attribute("in_target", 3, 24);
    }
    glBindVertexArray(0);
    return 0;
}

/* A zeroed row appended to `set`. */
static float *row(Instances *set) {
    if (set->count == set->capacity) {
        set->capacity = set->capacity ? 2 * set->capacity : 64;
        set->data = realloc(set->data, sizeof(float) * PARTICLE_INSTANCE_FLOATS * (size_t)set->capacity);
        if (!set->data) {
            fputs("intro: out of memory for particle instances\n", stderr);
            exit(1);
        }
    }
    float *r = set->data + PARTICLE_INSTANCE_FLOATS * set->count++;
    memset(r, 0, sizeof(float) * PARTICLE_INSTANCE_FLOATS);
    return r;
}

/* ship_instances: every ship of `fleets`, in fleet then ship order. */
static void ship_instances(const ObjectState *const *fleets, int count, const WorldState *world) {
    for (int f = 0; f < count; ++f) {
        const ObjectState *fleet = fleets[f];
        if (fleet->count <= 0 || fleet->seed_count <= 0) continue;
        float *matrices = malloc(sizeof(float) * 16 * (size_t)fleet->count);
        if (!matrices) {
            fputs("intro: out of memory for ship matrices\n", stderr);
            exit(1);
        }
        fleet_instance_matrices(fleet, world, matrices);
        double opacity = fleet->opacity < 0.0 ? 0.0 : fleet->opacity > 1.0 ? 1.0 : fleet->opacity;
        const ObjectState *planet =
            fleet->lift.planet >= 0 && world->objects[fleet->lift.planet].type == OBJECT_PLANET
                ? &world->objects[fleet->lift.planet]
                : NULL;
        for (int s = 0; s < fleet->count; ++s) {
            float *r = row(&sets[PARTICLES_OF_SHIPS]);
            memcpy(r, matrices + 16 * s, sizeof(float) * 16);
            r[16] = (float)fleet_colour_variation(fleet->seed, s);
            r[17] = (float)opacity;
            r[18] = (float)fleet->launch.arc;
            r[19] = (float)fleet->launch.progress;
            if (planet) { /* the radius ships rest at: above the ground by half a ship */
                for (int k = 0; k < 3; ++k) r[20 + k] = (float)planet->position[k];
                r[23] = (float)(planet->radius * planet->scale + 0.5 * fleet->scale);
            }
            for (int k = 0; k < 3; ++k) r[24 + k] = (float)fleet->launch.target[k];
        }
        free(matrices);
    }
}

/* planet_instances: planets whose explosion is under way, faded out or not, in scene order;
 * returns the first (its texture colours every planet's debris). */
static const ObjectState *planet_instances(const WorldState *world) {
    const ObjectState *first = NULL;
    for (int i = 0; i < world->object_count; ++i) {
        const ObjectState *o = &world->objects[i];
        if (o->type != OBJECT_PLANET || !(o->explosion > 0.0 && o->explosion < 1.0)) continue;
        float *r = row(&sets[PARTICLES_OF_PLANETS]);
        model_matrix(r, o->position, o->rotation, o->radius * o->scale);
        r[17] = 1.0f;
        r[19] = (float)o->explosion;
        if (!first) first = o;
    }
    return first;
}

static double knob(const ParticleKind *kind, const char *name) {
    char id[64];
    snprintf(id, sizeof id, "%s.%s", kind->name, name);
    return param(id);
}

/* The uniform as one literal: the release renames it (sandbox/release/names.py). */
static void colour(const ParticleKind *kind, const char *name, const char *uniform) {
    char id[64];
    snprintf(id, sizeof id, "%s.%s", kind->name, name);
    uniform_3f(program, uniform, param_values(id));
}

int particles_draw(const Frame *frame, const ObjectState *const *fleets, int count,
                   const WorldState *world) {
    sets[PARTICLES_OF_SHIPS].count = sets[PARTICLES_OF_PLANETS].count = 0;
    ship_instances(fleets, count, world);
    const ObjectState *blast = planet_instances(world);
    int launching = 0, landed = 0;
    for (int f = 0; f < count; ++f) {
        launching |= fleets[f]->launch.progress > 0.0 && fleets[f]->launch.progress < 1.0;
        landed |= fleets[f]->lift.planet >= 0;
    }
    glUseProgram(program);
    frame_uniforms(frame, program);
    uniform_1f(program, "u_time", frame->time);
    uniform_1i(program, "u_texture", 0);
    int written[2] = {0, 0}, calls = 0;
    for (size_t k = 0; k < sizeof KINDS / sizeof KINDS[0]; ++k) {
        const ParticleKind *kind = &KINDS[k];
        Instances *set = &sets[kind->of];
        int particles = kind->counted ? (int)knob(kind, "count") : FLASH_PARTICLES;
        int wanted = kind->index == 1 ? landed : kind->index == 2 ? launching : 1;
        if (!set->count || particles <= 0 || !wanted || knob(kind, "intensity") <= 0.0) continue;
        if (!written[kind->of]) {
            glBindBuffer(GL_ARRAY_BUFFER, set->buffer);
            glBufferData(GL_ARRAY_BUFFER,
                         (GLsizeiptr)(sizeof(float) * PARTICLE_INSTANCE_FLOATS * (size_t)set->count),
                         set->data, GL_DYNAMIC_DRAW);
            written[kind->of] = 1;
        }
        uniform_1i(program, "u_kind", kind->index);
        uniform_1f(program, "u_lifetime", knob(kind, "lifetime"));
        uniform_1f(program, "u_speed", knob(kind, "speed"));
        uniform_1f(program, "u_spread", knob(kind, "spread"));
        uniform_2f(program, "u_size", knob(kind, "size_birth"), knob(kind, "size_death"));
        uniform_1f(program, "u_intensity", knob(kind, "intensity"));
        colour(kind, "color_birth", "u_color_birth");
        colour(kind, "color_mid", "u_color_mid");
        colour(kind, "color_death", "u_color_death");
        uniform_1i(program, "u_count", particles);
        if (kind->index == 3) {
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_2D, frame_texture(blast->texture));
        }
        glBindVertexArray(set->vao);
        glDrawArraysInstanced(GL_TRIANGLES, 0, VERTICES_PER_PARTICLE * particles, set->count);
        ++calls;
    }
    glBindVertexArray(0);
    return calls;
}

void particles_free(void) {
    for (int s = 0; s < 2; ++s) {
        glDeleteVertexArrays(1, &sets[s].vao);
        glDeleteBuffers(1, &sets[s].buffer);
        free(sets[s].data);
        memset(&sets[s], 0, sizeof sets[s]);
    }
}
