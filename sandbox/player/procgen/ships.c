/* Seeded alien spaceships (mirrors sandbox/procgen/ships.py, which explains the design): a
 * box split along y into parts (hull, engine, joint, wing), each lofted from Bézier profiles
 * as one quarter (x >= 0, z >= 0), then mirrored across x = 0 and z = 0. Every draw from the
 * LCG and every float64 operation happens in Python's order, so the meshes agree. */
#include "procgen/ships.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/params.h"
#include "procgen/bezier.h"
#include "procgen/lcg.h"
#include "procgen/loft.h"

enum { HULL, ENGINE, JOINT, WING, DOME };

#define MAX_PARTS 12                 /* ships.parts_max's upper bound */
#define MAX_RINGS (8 * 8 + 1)        /* ships.segments_max * ships.rings at their bounds, + 1 */
#define STATION_CAP (MAX_RINGS + 4)  /* + an intake cone and a three-station nozzle */

static const double LENGTH_SHARE[4] = {1.6, 1.0, 0.35, 0.8}; /* hull, engine, joint, wing */

typedef struct {
    int count;
    double y[STATION_CAP], rx[STATION_CAP], rz[STATION_CAP];
} Stations;

typedef struct {
    int kind;
    double front; /* y of the front end (the larger y) */
    double length;
    int segments;
} Part;

typedef struct {
    const ShipSpec *spec;
    Lcg rng;
    TriangleList quarter;
    int failed;
} Builder;

static double uniform(Builder *b, const double range[2]) {
    return lcg_uniform(&b->rng, range[0], range[1]);
}

static double draw(Builder *b, double low, double high) { return lcg_uniform(&b->rng, low, high); }

static double max_of(const double *values, int count) {
    double m = values[0];
    for (int i = 1; i < count; i++)
        if (values[i] > m) m = values[i];
    return m;
}

static Section section_of(double centre_x, double centre_z, double start, double end, int steps,
                          double exponent) {
    return (Section){centre_x, centre_z, start, end, steps, exponent};
}

static Section quarter_section(int steps, double exponent) {
    return section_of(0.0, 0.0, 0.0, M_PI / 2, steps, exponent);
}

static void add(Builder *b, const Stations *s, Section section, int part) {
    if (b->failed) return;
    b->failed = loft(s->y, s->rx, s->rz, s->count, &section, (unsigned char)part, &b->quarter);
}

/* Stations (y, rx, rz) along the part, or along the slice start..end of it. */
static void stations_along(Stations *out, const Part *part, const double *t, const double *rx,
                           const double *rz, int count, double start, double end) {
    out->count = count;
    for (int i = 0; i < count; i++) {
        out->y[i] = part->front - part->length * (start + (end - start) * t[i]);
        out->rx[i] = rx[i];
        out->rz[i] = rz[i];
    }
}

static void push_front(Stations *s, double y, double rx, double rz) {
    memmove(s->y + 1, s->y, sizeof(double) * s->count);
    memmove(s->rx + 1, s->rx, sizeof(double) * s->count);
    memmove(s->rz + 1, s->rz, sizeof(double) * s->count);
    s->y[0] = y, s->rx[0] = rx, s->rz[0] = rz;
    s->count++;
}

static void push_back(Stations *s, double y, double rx, double rz) {
    s->y[s->count] = y, s->rx[s->count] = rx, s->rz[s->count] = rz;
    s->count++;
}

/* A tip `length` in front of the first ring (direction 1) or behind the last (-1). */
static void cone(Stations *s, int first, double length, double direction) {
    int ring = first ? 0 : s->count - 1;
    double y = s->y[ring] + direction * length;
    if (first)
        push_front(s, y, 0.0, 0.0);
    else
        push_back(s, y, 0.0, 0.0);
}

/* Nose-cone tips of relative length `front` and `back` on the first and last station. */
static void capped(Stations *s, double front, double back) {
    double head = front * sqrt(s->rx[0] * s->rz[0]);
    double tail = back * sqrt(s->rx[s->count - 1] * s->rz[s->count - 1]);
    cone(s, 1, head, 1.0);
    cone(s, 0, tail, -1.0);
}

/* A cone intake in front and a recessed nozzle at the back. */
static void nozzle(Stations *s, double front, double inset, double depth) {
    int last = s->count - 1;
    double y = s->y[last], rx = s->rx[last], rz = s->rz[last];
    double recess = depth * sqrt(rx * rz);
    double head = front * sqrt(s->rx[0] * s->rz[0]);
    push_back(s, y, rx * inset, rz * inset);
    push_back(s, y + recess, rx * inset, rz * inset);
    push_back(s, y + recess, 0.0, 0.0);
    cone(s, 1, head, 1.0);
}

/* A Bézier profile over t, peak 1: tapered ends, bulging inner control points. */
static void profile(Builder *b, const double *t, int count, double inner, double *out) {
    double bulge = uniform(b, b->spec->bulge);
    double end0 = uniform(b, b->spec->taper);
    double end1 = uniform(b, b->spec->taper);
    double control[4] = {end0, inner, 1.0, end1}, weights[4] = {1.0, bulge, bulge, 1.0};
    bezier(control, 4, 1, weights, t, count, out);
    double peak = max_of(out, count);
    for (int i = 0; i < count; i++) out[i] /= peak;
}

/* Ring positions t (0 front .. 1 back) of the part's sub-segments and their rib factors
 * (widened on the boundaries between sub-segments); returns the ring count. */
static int sub_segments(Builder *b, const Part *part, double *t, double *rib) {
    int rings = b->spec->rings, count = part->segments * rings + 1;
    linspace(t, 0.0, 1.0, count);
    for (int i = 0; i < count; i++) rib[i] = 1.0;
    double widen = uniform(b, b->spec->rib);
    for (int i = rings; i < count - 1; i += rings) rib[i] += widen;
    return count;
}

static void rim(Builder *b, const Part *part, const double *planform, int count,
                double half_width, double half_height) {
    double reach = draw(b, 0.06, 0.14); /* how far it sticks out, relative to the radius */
    double grow = 1.0 + reach;
    double start = -reach * half_width / part->length;
    double end = 1.0 + reach * half_width / part->length;
    double thickness = half_height * draw(b, 0.15, 0.3);
    double t[MAX_RINGS], rx[MAX_RINGS], rz[MAX_RINGS];
    linspace(t, 0.0, 1.0, count);
    for (int i = 0; i < count; i++) {
        rx[i] = grow * half_width * planform[i];
        rz[i] = thickness * sqrt(planform[i]);
    }
    Stations s;
    stations_along(&s, part, t, rx, rz, count, start, end);
    capped(&s, 0.5, 0.5);
    add(b, &s, quarter_section(b->spec->sides, 2.0), JOINT);
}

/* A saucer: a wide, flat lens-shaped disc, sometimes ringed by a rim; its (uncapped)
 * stations go to *out so that a dome can sit on it. */
static void hull(Builder *b, const Part *part, double width, double height, Stations *out) {
    double t[MAX_RINGS], rib[MAX_RINGS], planform[MAX_RINGS], rx[MAX_RINGS], rz[MAX_RINGS];
    int count = sub_segments(b, part, t, rib);
    double wide = width * draw(b, 0.8, 1.0);
    double long_ = part->length * draw(b, 0.5, 0.6);
    double half_width = long_ < wide ? long_ : wide;
    double thick = half_width * draw(b, 0.15, 0.3);
    double half_height = thick < height ? thick : height;
    profile(b, t, count, 1.0, planform);
    double lens = draw(b, 1.2, 2.0);
    for (int i = 0; i < count; i++) {
        rx[i] = half_width * planform[i] * rib[i];
        rz[i] = half_height * pow(planform[i], lens) * rib[i];
    }
    Section section = quarter_section(b->spec->sides, draw(b, 1.3, 2.0));
    stations_along(out, part, t, rx, rz, count, 0.0, 1.0);
    Stations s = *out;
    double front = draw(b, 0.2, 0.8);
    double back = draw(b, 0.2, 0.8);
    capped(&s, front, back);
    add(b, &s, section, HULL);
    if (lcg_chance(&b->rng, 0.6)) rim(b, part, planform, count, half_width, half_height);
}

/* Either one big central engine, or two pods on pylons around a spine. */
static void engine(Builder *b, const Part *part, double width, double height) {
    double t[MAX_RINGS], rib[MAX_RINGS], shape[MAX_RINGS], rx[MAX_RINGS], rz[MAX_RINGS];
    int count = sub_segments(b, part, t, rib), sides = b->spec->sides;
    double intake = draw(b, 0.3, 1.2), inset = draw(b, 0.55, 0.8), depth = draw(b, 0.2, 0.6);
    Stations s;
    if (lcg_chance(&b->rng, 0.35)) {
        double radius = height * draw(b, 0.6, 1.0);
        profile(b, t, count, 0.8, shape);
        double stretch = draw(b, 1.0, 1.8);
        for (int i = 0; i < count; i++) {
            shape[i] *= rib[i];
            rx[i] = radius * stretch * shape[i];
            rz[i] = radius * shape[i];
        }
        stations_along(&s, part, t, rx, rz, count, 0.0, 1.0);
        nozzle(&s, intake, inset, depth);
        add(b, &s, quarter_section(sides, 1.0), ENGINE);
        return;
    }
    double offset = width * draw(b, 0.3, 0.6);
    double pod = height * draw(b, 0.5, 0.9);
    double radius = pod < 0.8 * offset ? pod : 0.8 * offset;
    profile(b, t, count, 0.9, shape);
    for (int i = 0; i < count; i++) {
        shape[i] *= rib[i];
        rx[i] = rz[i] = radius * shape[i];
    }
    stations_along(&s, part, t, rx, rz, count, 0.0, 1.0);
    nozzle(&s, intake, inset, depth);
    add(b, &s, section_of(offset, 0.0, 0.0, M_PI, 2 * sides, 1.0), ENGINE);
    double spine = height * draw(b, 0.2, 0.4);
    double line[2] = {0.0, 1.0}, spine_r[2] = {spine, spine};
    stations_along(&s, part, line, spine_r, spine_r, 2, 0.0, 1.0);
    capped(&s, 0.2, 0.2);
    add(b, &s, quarter_section(sides, 1.0), JOINT);
    double pylon_x[2] = {offset, offset}, pylon_z[2] = {0.3 * radius, 0.3 * radius};
    stations_along(&s, part, line, pylon_x, pylon_z, 2, 0.2, 0.8);
    capped(&s, 0.3, 0.3);
    add(b, &s, quarter_section(1, 1.0), JOINT);
}

/* A narrow neck between two parts, pinched in the middle. */
static void joint(Builder *b, const Part *part, double height) {
    double t[MAX_RINGS], rib[MAX_RINGS], waist[MAX_RINGS], rx[MAX_RINGS], rz[MAX_RINGS];
    int count = sub_segments(b, part, t, rib);
    double radius = height * draw(b, 0.2, 0.45);
    double bulge = uniform(b, b->spec->bulge);
    double control[4] = {1.0, 0.6, 0.6, 1.0}, weights[4] = {1.0, bulge, 1.0, 1.0};
    bezier(control, 4, 1, weights, t, count, waist);
    double wide = radius * draw(b, 0.8, 1.5);
    for (int i = 0; i < count; i++) {
        waist[i] *= rib[i];
        rx[i] = wide * waist[i];
        rz[i] = radius * waist[i];
    }
    Stations s;
    stations_along(&s, part, t, rx, rz, count, 0.0, 1.0);
    Section section = quarter_section(b->spec->sides, draw(b, 0.5, 1.0));
    capped(&s, 0.1, 0.1);
    add(b, &s, section, JOINT);
}

/* np.interp(x, xp, fp) for increasing xp and x inside them. */
static double interp(double x, const double *xp, const double *fp, int count) {
    int j = 0;
    while (j < count - 2 && xp[j + 1] <= x) j++;
    if (x == xp[j]) return fp[j];
    double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
    return slope * (x - xp[j]) + fp[j];
}

/* A thin swept wing through the axis, sometimes with fins at its tips. */
static void wing(Builder *b, const Part *part, double width, double height) {
    double t[MAX_RINGS], rib[MAX_RINGS], plan[MAX_RINGS], rx[MAX_RINGS], rz[MAX_RINGS];
    int count = sub_segments(b, part, t, rib);
    double span = width * draw(b, 0.85, 1.0);
    double thickness = height * draw(b, 0.06, 0.15);
    double control[4];
    control[0] = draw(b, 0.05, 0.3);
    control[1] = draw(b, 0.2, 1.0);
    control[2] = 1.0;
    control[3] = draw(b, 0.3, 1.0);
    double weights[4] = {1.0, 0.0, 0.0, 1.0};
    weights[1] = uniform(b, b->spec->bulge);
    weights[2] = uniform(b, b->spec->bulge);
    bezier(control, 4, 1, weights, t, count, plan);
    double peak = max_of(plan, count);
    for (int i = 0; i < count; i++) {
        plan[i] /= peak;
        rx[i] = span * plan[i] * rib[i];
        rz[i] = thickness * (0.4 + 0.6 * plan[i]);
    }
    Stations s;
    stations_along(&s, part, t, rx, rz, count, 0.0, 1.0);
    Section section = quarter_section(b->spec->sides, draw(b, 1.5, 2.5));
    capped(&s, 0.3, 0.3);
    add(b, &s, section, WING);
    if (!lcg_chance(&b->rng, 0.5)) return;
    double tip = 0.9 * span * interp(0.7, t, plan, count);
    double fin_t[4], fin_plan[4], fin_x[4], fin_z[4];
    double fin_control[4] = {0.3, 1.0, 1.0, 0.6};
    linspace(fin_t, 0.0, 1.0, 4);
    bezier(fin_control, 4, 1, NULL, fin_t, 4, fin_plan);
    double fin_height = height * draw(b, 0.6, 1.2);
    for (int i = 0; i < 4; i++) {
        fin_x[i] = 0.6 * thickness * fin_plan[i];
        fin_z[i] = fin_height * fin_plan[i];
    }
    stations_along(&s, part, fin_t, fin_x, fin_z, 4, 0.45, 0.95);
    capped(&s, 0.5, 0.5);
    add(b, &s, section_of(tip, 0.0, 0.0, M_PI, 2, 2.0), WING);
}

/* A cockpit dome on top of the widest hull (and, mirrored in z, under it). */
static void dome(Builder *b, const Part *part, const Stations *hull) {
    int peak = 0;
    for (int i = 1; i < hull->count; i++)
        if (hull->rx[i] > hull->rx[peak]) peak = i;
    double centre_z = 0.8 * hull->rz[peak];
    double share = draw(b, 0.3, 0.5);
    double peak_t = (part->front - hull->y[peak]) / part->length;
    double start = peak_t - share / 2;
    if (0.05 > start) start = 0.05; /* min(max(start, 0.05), 0.95 - share), Python's ties */
    if (0.95 - share < start) start = 0.95 - share;
    int rings = 2 * b->spec->rings + 1, count = rings > 4 ? rings : 4;
    double t[MAX_RINGS], shape[MAX_RINGS], rx[MAX_RINGS], rz[MAX_RINGS];
    double control[4] = {0.15, 1.0, 1.0, 0.15}, weights[4] = {1.0, 3.0, 3.0, 1.0};
    linspace(t, 0.0, 1.0, count);
    bezier(control, 4, 1, weights, t, count, shape);
    double radius = hull->rx[peak] * draw(b, 0.25, 0.45);
    double above = hull->rz[peak] * draw(b, 0.6, 1.0);
    double bubble = radius * draw(b, 0.5, 0.8);
    double rise = bubble > above ? bubble : above;
    for (int i = 0; i < count; i++) {
        rx[i] = radius * shape[i];
        rz[i] = rise * shape[i];
    }
    Stations s;
    stations_along(&s, part, t, rx, rz, count, start, start + share);
    capped(&s, 0.3, 0.3);
    add(b, &s, section_of(0.0, centre_z, -M_PI / 2, M_PI / 2, 2 * b->spec->sides, 1.0), DOME);
}

/* The parts front to back: kinds by weight, no kind twice in a row, no joint at an end. */
static int layout(Builder *b, double length, Part *parts) {
    const ShipSpec *spec = b->spec;
    int count = lcg_integer(&b->rng, spec->parts[0], spec->parts[1]), kinds[MAX_PARTS];
    int has_hull = 0;
    for (int index = 0; index < count; index++) {
        double weights[4] = {spec->weight_hull, spec->weight_engine, spec->weight_joint,
                             spec->weight_wing};
        if (index == 0 || index == count - 1) weights[JOINT] = 0.0;
        double sum = 0.0 + weights[0] + weights[1] + weights[2] + weights[3];
        if (index > 0 && sum > weights[kinds[index - 1]]) {
            weights[kinds[index - 1]] = 0.0; /* no kind twice in a row while another can follow */
            sum = 0.0 + weights[0] + weights[1] + weights[2] + weights[3];
        }
        kinds[index] = sum > 0 ? lcg_pick(&b->rng, weights, 4) : HULL;
        has_hull |= kinds[index] == HULL;
    }
    if (!has_hull) kinds[count / 2] = HULL;
    double shares[MAX_PARTS], total = 0.0;
    for (int i = 0; i < count; i++) {
        shares[i] = draw(b, 0.7, 1.3) * LENGTH_SHARE[kinds[i]];
        total += shares[i];
    }
    double scale = length / total, front = length / 2;
    for (int i = 0; i < count; i++) {
        parts[i] = (Part){kinds[i], front, shares[i] * scale,
                          lcg_integer(&b->rng, spec->segments[0], spec->segments[1])};
        front -= shares[i] * scale;
    }
    return count;
}

/* A thin spine through all the parts, so that they read as one craft. */
static void keel(Builder *b, const Part *parts, int count, double height) {
    double front = parts[0].front - 0.2 * parts[0].length;
    double back = parts[count - 1].front - 0.8 * parts[count - 1].length;
    double radius = height * draw(b, 0.15, 0.3);
    Part spine = {JOINT, front, front - back, 1};
    double t[2] = {0.0, 1.0}, flat[2] = {radius, radius};
    Stations s;
    stations_along(&s, &spine, t, flat, flat, 2, 0.0, 1.0);
    capped(&s, 0.5, 0.5);
    add(b, &s, quarter_section(b->spec->sides, 1.0), JOINT);
}

/* The whole ship from its quarter: mirrored across x = 0, then both halves across z = 0. */
static int mirror(const TriangleList *quarter, Mesh *out) {
    int count = quarter->count, whole = 4 * count;
    double *corners = malloc(sizeof(double) * 9 * (whole ? whole : 1));
    double *uvs = malloc(sizeof(double) * 6 * (whole ? whole : 1));
    unsigned char *part = malloc(whole ? whole : 1);
    int status = 1;
    if (!corners || !uvs || !part) {
        fputs("intro: out of memory for a ship\n", stderr);
        goto done;
    }
    memcpy(corners, quarter->corners, sizeof(double) * 9 * count);
    mirror_triangles(corners + 9 * count, corners, count, 0);
    mirror_triangles(corners + 18 * count, corners, 2 * count, 2);
    for (int k = 0; k < 9 * whole; k++) corners[k] += 0.0; /* no -0.0 on the planes */
    /* Uvs follow their corners: a mirrored triangle lists its corners in reverse order, and
     * the last quarter is mirrored twice. */
    for (int copy = 0; copy < 4; copy++) {
        int flipped = copy == 1 || copy == 2;
        for (int t = 0; t < count; t++) {
            const double *src = quarter->uvs + 6 * t;
            double *dst = uvs + 6 * (copy * count + t);
            for (int k = 0; k < 3; k++) {
                int from = flipped ? 2 - k : k;
                dst[2 * k] = src[2 * from];
                dst[2 * k + 1] = src[2 * from + 1];
            }
        }
        memcpy(part + copy * count, quarter->part, (size_t)count);
    }
    status = flat_mesh(out, corners, uvs, part, whole);
done:
    free(corners);
    free(uvs);
    free(part);
    return status;
}

static int spec_problem(const char *message) {
    fprintf(stderr, "intro: ships: %s\n", message);
    return 1;
}

/* ShipSpec's own checks (ships.py's __post_init__), and the bounds the fixed buffers assume. */
static int check_spec(const ShipSpec *spec) {
    const double *ranges[6] = {spec->length, spec->width, spec->height,
                               spec->bulge,  spec->taper, spec->rib};
    static const char *names[6] = {"length", "width", "height", "bulge", "taper", "rib"};
    for (int i = 0; i < 6; i++)
        if (!(ranges[i][0] <= ranges[i][1])) {
            fprintf(stderr, "intro: ships.%s: range %g..%g is empty\n", names[i], ranges[i][0],
                    ranges[i][1]);
            return 1;
        }
    if (spec->parts[0] > spec->parts[1] || spec->segments[0] > spec->segments[1])
        return spec_problem("the parts or segments range is empty");
    if (spec->parts[0] < 1 || spec->segments[0] < 1 || spec->sides < 1 || spec->rings < 1)
        return spec_problem("parts, segments, sides and rings must be at least 1");
    if (spec->parts[1] > MAX_PARTS || spec->segments[1] * spec->rings + 1 > MAX_RINGS ||
        2 * spec->rings + 1 > MAX_RINGS)
        return spec_problem("more parts, segments or rings than the parameters allow");
    if (!(spec->length[0] > 0 && spec->width[0] > 0 && spec->height[0] > 0))
        return spec_problem("box sizes must be positive");
    if (!(spec->taper[0] > 0))
        return spec_problem("ships.taper_min must be positive (a zero radius pinches the hull)");
    if (!(spec->bulge[0] > 0))
        return spec_problem("ships.bulge_min must be positive (it is a Bézier weight)");
    double w[4] = {spec->weight_hull, spec->weight_engine, spec->weight_joint, spec->weight_wing};
    if (w[0] < 0 || w[1] < 0 || w[2] < 0 || w[3] < 0 || !(w[0] + w[1] + w[2] + w[3] > 0))
        return spec_problem("part weights must be >= 0 and not all zero");
    return 0;
}

int ship_spec_from_params(ShipSpec *spec, int seed) {
    *spec = (ShipSpec){
        .seed = seed,
        .length = {param("ships.length_min"), param("ships.length_max")},
        .width = {param("ships.width_min"), param("ships.width_max")},
        .height = {param("ships.height_min"), param("ships.height_max")},
        .parts = {(int)param("ships.parts_min"), (int)param("ships.parts_max")},
        .segments = {(int)param("ships.segments_min"), (int)param("ships.segments_max")},
        .weight_hull = param("ships.weight_hull"),
        .weight_engine = param("ships.weight_engine"),
        .weight_joint = param("ships.weight_joint"),
        .weight_wing = param("ships.weight_wing"),
        .bulge = {param("ships.bulge_min"), param("ships.bulge_max")},
        .taper = {param("ships.taper_min"), param("ships.taper_max")},
        .rib = {param("ships.rib_min"), param("ships.rib_max")},
        .dome_chance = param("ships.dome_chance"),
        .sides = (int)param("ships.sides"),
        .rings = (int)param("ships.rings"),
    };
    return check_spec(spec);
}

int generate_ship(const ShipSpec *spec, Mesh *out) {
    *out = (Mesh){0};
    if (check_spec(spec)) return 1;
    Builder b = {spec, {0}, {0}, 0};
    lcg_init(&b.rng, spec->seed);
    double width = uniform(&b, spec->width);
    double length = uniform(&b, spec->length);
    double height = uniform(&b, spec->height);
    Part parts[MAX_PARTS];
    Stations hulls[MAX_PARTS];
    int hull_part[MAX_PARTS], hull_count = 0;
    int count = layout(&b, length, parts);
    keel(&b, parts, count, height);
    for (int i = 0; i < count; i++) {
        const Part *part = parts + i;
        if (part->kind == HULL) {
            hull(&b, part, width, height, &hulls[hull_count]);
            hull_part[hull_count++] = i;
        } else if (part->kind == ENGINE) {
            engine(&b, part, width, height);
        } else if (part->kind == JOINT) {
            joint(&b, part, height);
        } else {
            wing(&b, part, width, height);
        }
    }
    if (lcg_chance(&b.rng, spec->dome_chance)) {
        int widest = 0; /* the first of the widest, as Python's max() */
        for (int h = 1; h < hull_count; h++)
            if (max_of(hulls[h].rx, hulls[h].count) > max_of(hulls[widest].rx, hulls[widest].count))
                widest = h;
        dome(&b, &parts[hull_part[widest]], &hulls[widest]);
    }
    int status = b.failed || mirror(&b.quarter, out);
    triangle_list_free(&b.quarter);
    return status;
}

int ship_mesh(int seed, Mesh *out) {
    ShipSpec spec;
    *out = (Mesh){0};
    return ship_spec_from_params(&spec, seed) || generate_ship(&spec, out);
}
