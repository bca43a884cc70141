/* Easing curves (mirrors sandbox/timeline/easing.py, same formulas in the same order; Python's
 * x**3 is pow, so pow here too). */
#include <math.h>

#include "timeline/easing.h"

static const double PI = 3.141592653589793;

static double curve_at(Easing curve, double p) {
    switch (curve) {
    case EASING_LINEAR: return p;
    case EASING_IN_QUAD: return p * p;
    case EASING_OUT_QUAD: return 1.0 - (1.0 - p) * (1.0 - p);
    case EASING_IN_OUT_QUAD: return p < 0.5 ? 2.0 * p * p : 1.0 - 2.0 * pow(1.0 - p, 2.0);
    case EASING_IN_CUBIC: return pow(p, 3.0);
    case EASING_OUT_CUBIC: return 1.0 - pow(1.0 - p, 3.0);
    case EASING_IN_OUT_CUBIC: return p < 0.5 ? 4.0 * pow(p, 3.0) : 1.0 - 4.0 * pow(1.0 - p, 3.0);
    case EASING_IN_SINE: return 1.0 - cos(p * PI / 2.0);
    case EASING_OUT_SINE: return sin(p * PI / 2.0);
    case EASING_IN_OUT_SINE: return 0.5 - 0.5 * cos(p * PI);
    case EASING_SMOOTHSTEP: return p * p * (3.0 - 2.0 * p);
    case EASING_SMOOTHERSTEP: return pow(p, 3.0) * (p * (6.0 * p - 15.0) + 10.0);
    }
    return p; /* unreachable: -Wswitch checks every curve is handled */
}

double ease(Easing curve, double p) {
    if (p <= 0.0) return 0.0;
    if (p >= 1.0) return 1.0;
    return curve_at(curve, p);
}
