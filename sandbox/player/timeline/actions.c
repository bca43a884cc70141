/* The actions events perform (mirrors sandbox/timeline/actions.py): pure functions of the
 * channel's value at the event's start, the event's numbers and the eased progress e. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "procgen/bezier.h"
#include "timeline/actions.h"

static const double PI = 3.141592653589793;

/* a·(1−e) + b·e: exactly a at e = 0 and exactly b at e = 1. */
static double mix(double a, double b, double e) { return a * (1.0 - e) + b * e; }

static ChannelValue mix3(const ChannelValue *start, const double *to, double e) {
    ChannelValue out = *start;
    for (int k = 0; k < 3; ++k) out.v[k] = mix(start->v[k], to[k], e);
    return out;
}

static ChannelValue orbit(const ChannelValue *start, const double *p, double e) {
    double cx = p[0], cz = p[2], radius = p[3], sweep = p[4];
    double dx = start->v[0] - cx, dz = start->v[2] - cz;
    double r = hypot(dx, dz) * (1.0 - e) + radius * e;
    double angle = atan2(dz, dx) + sweep * (PI / 180.0) * e;
    ChannelValue out = *start;
    out.v[0] = cx + r * cos(angle);
    out.v[2] = cz + r * sin(angle);
    return out;
}

/* points[0..spans] (3 each) through which the curve passes, at e in (0, 1). */
static void catmull_rom(const double *points, int spans, double e, double *out) {
    double s = e * spans;
    int i = (int)s < spans - 1 ? (int)s : spans - 1;
    double u = s - i;
    const double *p0 = points + 3 * (i > 0 ? i - 1 : 0), *p1 = points + 3 * i;
    const double *p2 = points + 3 * (i + 1), *p3 = points + 3 * (i + 2 < spans ? i + 2 : spans);
    for (int k = 0; k < 3; ++k)
        out[k] = 0.5 * (2 * p1[k] + (p2[k] - p0[k]) * u +
                        (2 * p0[k] - 5 * p1[k] + 4 * p2[k] - p3[k]) * u * u +
                        (3 * p1[k] - p0[k] - 3 * p2[k] + p3[k]) * pow(u, 3.0));
}

static ChannelValue follow_path(const ChannelValue *start, const ActionCall *call, double e) {
    ChannelValue out = *start;
    if (e <= 0.0) return out;
    if (e >= 1.0) {
        for (int k = 0; k < 3; ++k) out.v[k] = call->params[call->param_count - 3 + k];
        return out;
    }
    int n = 1 + call->param_count / 3; /* the target's own position, then the event's points */
    double *points = malloc(sizeof(double) * 3 * (size_t)n);
    if (!points) {
        fputs("intro: out of memory\n", stderr);
        exit(1);
    }
    for (int k = 0; k < 3; ++k) points[k] = start->v[k];
    for (int k = 0; k < 3 * (n - 1); ++k) points[3 + k] = call->params[k];
    if (call->option == CURVE_BEZIER)
        bezier(points, n, 3, NULL, &e, 1, out.v);
    else
        catmull_rom(points, n - 1, e, out.v);
    free(points);
    return out;
}

ChannelValue action_apply(const ActionCall *call, const ChannelValue *start, double e) {
    const double *p = call->params;
    ChannelValue out = *start;
    switch (call->action) {
    case ACTION_MOVE_TO:
    case ACTION_ROTATE_TO:
    case ACTION_LOOK_AT:
    case ACTION_UP_TO: return mix3(start, p, e);
    case ACTION_SCALE_TO:
    case ACTION_FADE:
    case ACTION_FOV_TO: out.v[0] = mix(start->v[0], p[0], e); return out;
    case ACTION_ORBIT: return orbit(start, p, e);
    case ACTION_FOLLOW_PATH: return follow_path(start, call, e);
    case ACTION_FORMATION:
        /* Python's FormationState(kind, spacing, radius, e, start).settled() */
        out.formation.kind = (FormationKind)call->option;
        out.formation.spacing = p[0];
        out.formation.radius = p[1];
        out.formation.blend = e >= 1.0 ? 1.0 : e;
        out.formation.previous = e >= 1.0 ? NULL : &start->formation;
        return out;
    case ACTION_LIFT_OFF:
        out.lift.progress = mix(start->lift.progress, 1.0, e);
        out.lift.stagger = p[0];
        return out;
    case ACTION_LAUNCH:
        out.launch = (LaunchState){e, {p[0], p[1], p[2]}, p[3]};
        return out;
    case ACTION_EXPLODE: out.v[0] = e; return out;
    case ACTION_START_MUSIC:
        out.present = 1;
        out.v[0] = call->start;
        return out;
    }
    return out; /* unreachable: -Wswitch checks every action is handled */
}
