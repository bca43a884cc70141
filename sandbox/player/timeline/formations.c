/* Where each ship of a fleet is (mirrors sandbox/timeline/formations.py, same operations in
 * the same order, in double; stored as float as Python stores float32). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "procgen/lcg.h"
#include "timeline/formations.h"

static const double PI = 3.141592653589793;
static const double WOBBLE_HZ = 0.3;
enum { RANDOMS_PER_SHIP = 7 }; /* jitter xyz, tilt xyz, wobble phase */
/* Mesh axes → fleet axes: x → −x, y (nose) → +z, z → +y. */
static const double SHIP_BASIS[3][3] = {{-1.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, {0.0, 1.0, 0.0}};

typedef double Mat3[3][3];

static void *allocate(size_t bytes) {
    void *p = malloc(bytes ? bytes : 1);
    if (!p) {
        fputs("intro: out of memory\n", stderr);
        exit(1);
    }
    return p;
}

static double clamp(double x, double low, double high) {
    return x < low ? low : x > high ? high : x;
}

/* numpy's float %: the remainder takes the divisor's sign. */
static double py_mod(double a, double b) {
    double m = fmod(a, b);
    if (m != 0.0 && ((b < 0.0) != (m < 0.0))) m += b;
    return m;
}

/* Rz · Ry · Rx for Euler degrees. */
static void euler_matrix(const double *deg, Mat3 m) {
    double rx = deg[0] * (PI / 180.0), ry = deg[1] * (PI / 180.0), rz = deg[2] * (PI / 180.0);
    double cx = cos(rx), cy = cos(ry), cz = cos(rz), sx = sin(rx), sy = sin(ry), sz = sin(rz);
    m[0][0] = cz * cy;
    m[0][1] = cz * sy * sx - sz * cx;
    m[0][2] = cz * sy * cx + sz * sx;
    m[1][0] = sz * cy;
    m[1][1] = sz * sy * sx + cz * cx;
    m[1][2] = sz * sy * cx - cz * sx;
    m[2][0] = -sy;
    m[2][1] = cy * sx;
    m[2][2] = cy * cx;
}

static void mat3_mul(const Mat3 a, const Mat3 b, Mat3 out) {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out[i][j] = r[i][j];
}

/* Uniform [0, 1) numbers per ship from the thesis's LCG: count * 7, ship-major. */
static double *randoms(int seed, int count) {
    double *u = allocate(sizeof(double) * RANDOMS_PER_SHIP * (size_t)count);
    Lcg rng;
    lcg_init(&rng, seed);
    for (int i = 0; i < RANDOMS_PER_SHIP * count; ++i) u[i] = lcg_random(&rng);
    return u;
}

/* Each ship's rank in the lift-off order, a seeded permutation (Fisher–Yates). */
static double *lift_ranks(int seed, int count) {
    int *order = allocate(sizeof(int) * (size_t)count);
    double *ranks = allocate(sizeof(double) * (size_t)count);
    Lcg rng;
    lcg_init(&rng, seed ^ 0x1F7);
    for (int i = 0; i < count; ++i) order[i] = i;
    for (int i = count - 1; i > 0; --i) {
        int j = lcg_integer(&rng, 0, i);
        int swap = order[i];
        order[i] = order[j];
        order[j] = swap;
    }
    for (int k = 0; k < count; ++k) ranks[order[k]] = k;
    free(order);
    return ranks;
}

/* (yaw, pitch) in radians that turn +z towards d. */
static void facing_towards(const double *d, double *facing) {
    double length = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (length < 1e-12) length = 1e-12;
    facing[0] = atan2(d[0], d[2]);
    facing[1] = -asin(clamp(d[1] / length, -1.0, 1.0));
}

/* Slot offsets (count * 3) in the fleet's frame and facings (count * 2: yaw, pitch). */
static void formation_slots(const FormationState *f, int count, int seed, double *offsets,
                            double *facing) {
    double spacing = f->spacing;
    for (int k = 0; k < 2 * count; ++k) facing[k] = 0.0;
    switch (f->kind) {
    case FORMATION_GRID: {
        double cols = ceil(sqrt((double)count));
        double rows = ceil(count / cols);
        for (int i = 0; i < count; ++i) {
            double col = fmod(i, cols), row = floor(i / cols);
            offsets[3 * i] = (col - (cols - 1) / 2) * spacing;
            offsets[3 * i + 1] = 0.0;
            offsets[3 * i + 2] = ((rows - 1) / 2 - row) * spacing;
        }
        return;
    }
    case FORMATION_V:
        for (int i = 0; i < count; ++i) {
            double rank = ceil(i / 2.0), side = i % 2 == 1 ? -1.0 : 1.0;
            offsets[3 * i] = side * rank * spacing;
            offsets[3 * i + 1] = 0.0;
            offsets[3 * i + 2] = -rank * spacing;
        }
        return;
    case FORMATION_RING:
    case FORMATION_SPHERE: {
        double r = f->radius > 0 ? f->radius : count * spacing / (2 * PI);
        for (int i = 0; i < count; ++i) {
            double *o = offsets + 3 * i;
            if (f->kind == FORMATION_RING) {
                double angle = 2 * PI * i / count;
                o[0] = r * cos(angle);
                o[1] = 0.0;
                o[2] = r * sin(angle);
            } else {
                double y = 1 - 2 * (i + 0.5) / count;
                double ring = sqrt(1 - y * y);
                double angle = PI * (3 - sqrt(5.0)) * i;
                o[0] = r * (ring * cos(angle));
                o[1] = r * y;
                o[2] = r * (ring * sin(angle));
            }
            double towards_centre[3] = {-o[0], -o[1], -o[2]};
            facing_towards(towards_centre, facing + 2 * i);
        }
        return;
    }
    case FORMATION_SCATTER: {
        double r = f->radius > 0 ? f->radius : spacing * pow(count, 1.0 / 3.0);
        double *u = randoms(seed ^ 0x5CA7, count);
        for (int i = 0; i < count; ++i) {
            const double *ui = u + RANDOMS_PER_SHIP * i;
            double d[3] = {ui[0] * 2 - 1, ui[1] * 2 - 1, ui[2] * 2 - 1};
            double norm = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (norm < 1e-9) norm = 1e-9;
            double reach = r * cbrt(ui[3]);
            for (int k = 0; k < 3; ++k) offsets[3 * i + k] = d[k] / norm * reach;
        }
        free(u);
        return;
    }
    }
}

/* Slots of a formation, blended from its previous one while blend < 1. */
static void formation_layout(const FormationState *f, int count, int seed, double *offsets,
                             double *facing) {
    formation_slots(f, count, seed, offsets, facing);
    if (f->previous == NULL || f->blend >= 1.0) return;
    double *old_offsets = allocate(sizeof(double) * 3 * (size_t)count);
    double *old_facing = allocate(sizeof(double) * 2 * (size_t)count);
    formation_layout(f->previous, count, seed, old_offsets, old_facing);
    double b = f->blend;
    for (int k = 0; k < 3 * count; ++k) offsets[k] = old_offsets[k] * (1 - b) + offsets[k] * b;
    for (int k = 0; k < 2 * count; ++k) {
        double turn = py_mod(facing[k] - old_facing[k] + PI, 2 * PI) - PI; /* the short way */
        facing[k] = old_facing[k] + turn * b;
    }
    free(old_offsets);
    free(old_facing);
}

/* Ship positions between the surface under each slot and the slot itself. */
static void lifted(const ObjectState *fleet, const ObjectState *planet, double *positions) {
    int n = fleet->count;
    double stagger = clamp(fleet->lift.stagger, 0.0, 0.95);
    double *ranks = lift_ranks(fleet->seed, n);
    const double *centre = planet->position;
    /* Rest on the ground rather than half sunk into it. */
    double ground = planet->radius * planet->scale + 0.5 * fleet->scale;
    for (int i = 0; i < n; ++i) {
        double *slot = positions + 3 * i, outward[3];
        for (int k = 0; k < 3; ++k) outward[k] = slot[k] - centre[k];
        double norm =
            sqrt(outward[0] * outward[0] + outward[1] * outward[1] + outward[2] * outward[2]);
        if (norm < 1e-9) norm = 1e-9;
        double delay = stagger * ranks[i] / (n - 1 > 1 ? n - 1 : 1);
        double p = clamp((fleet->lift.progress - delay) / (1.0 - stagger), 0.0, 1.0);
        double s = p * p * (3 - 2 * p);
        for (int k = 0; k < 3; ++k) {
            double surface = centre[k] + outward[k] / norm * ground;
            slot[k] = surface * (1 - s) + slot[k] * s;
        }
    }
    free(ranks);
}

void fleet_instance_matrices(const ObjectState *fleet, const WorldState *world, float *out) {
    int n = fleet->count;
    double *u = randoms(fleet->seed, n);
    double *offsets = allocate(sizeof(double) * 3 * (size_t)n);
    double *facing = allocate(sizeof(double) * 2 * (size_t)n);
    double *positions = allocate(sizeof(double) * 3 * (size_t)n);
    Mat3 *rotations = allocate(sizeof(Mat3) * (size_t)n);
    formation_layout(&fleet->formation, n, fleet->seed, offsets, facing);

    Mat3 fleet_rotation;
    euler_matrix(fleet->rotation, fleet_rotation);
    for (int i = 0; i < n; ++i) {
        const double *ui = u + RANDOMS_PER_SHIP * i;
        double *o = offsets + 3 * i;
        for (int k = 0; k < 3; ++k) o[k] = o[k] + fleet->jitter * (ui[k] * 2 - 1);
        double phase = 2 * PI * ui[6];
        o[1] += fleet->wobble * sin(2 * PI * WOBBLE_HZ * fleet->time + phase);
        for (int j = 0; j < 3; ++j)
            positions[3 * i + j] = fleet->position[j] + (o[0] * fleet_rotation[j][0] +
                                                         o[1] * fleet_rotation[j][1] +
                                                         o[2] * fleet_rotation[j][2]);
        double ship_euler[3] = {facing[2 * i + 1] * (180.0 / PI), facing[2 * i] * (180.0 / PI),
                                0.0};
        double tilt_deg[3];
        for (int k = 0; k < 3; ++k) tilt_deg[k] = fleet->tilt_jitter * (ui[3 + k] * 2 - 1);
        Mat3 ship, tilt;
        euler_matrix(ship_euler, ship);
        euler_matrix(tilt_deg, tilt);
        mat3_mul(fleet_rotation, ship, rotations[i]);
        mat3_mul(rotations[i], tilt, rotations[i]);
        mat3_mul(rotations[i], SHIP_BASIS, rotations[i]);
    }

    int planet = fleet->lift.planet;
    if (planet >= 0 && planet < world->object_count &&
        world->objects[planet].type == OBJECT_PLANET && fleet->lift.progress < 1.0)
        lifted(fleet, &world->objects[planet], positions);

    for (int i = 0; i < n; ++i) {
        float *m = out + 16 * i; /* column-major: m[4 * col + row] */
        for (int col = 0; col < 3; ++col) {
            for (int row = 0; row < 3; ++row)
                m[4 * col + row] = (float)(rotations[i][row][col] * fleet->scale);
            m[4 * col + 3] = 0.0f;
        }
        for (int row = 0; row < 3; ++row) m[12 + row] = (float)positions[3 * i + row];
        m[15] = 1.0f;
    }
    free(u);
    free(offsets);
    free(facing);
    free(positions);
    free(rotations);
}

double fleet_colour_variation(int seed, int index) {
    uint64_t x = (uint64_t)index + (uint64_t)(uint32_t)seed * 0x9E3779B1u;
    x = ((x ^ (x >> 15)) * 0x2C1B3C6Du) & 0xFFFFFFFFu;
    x = ((x ^ (x >> 12)) * 0x297A2D39u) & 0xFFFFFFFFu;
    x = x ^ (x >> 15);
    return (double)(x & 0xFFFFFFu) / (double)(1 << 24);
}
