/* Rational Bézier curves through Bernstein polynomials (mirrors sandbox/procgen/bezier.py). */
#ifndef PROCGEN_BEZIER_H
#define PROCGEN_BEZIER_H

/* Points of the curve with `n` (2..16) control points of `dim` components (control: n * dim,
 * weights: n positive values or NULL for all 1) at the `count` parameters t, into
 * out[count * dim]. dim 1 is a scalar profile. */
void bezier(const double *control, int n, int dim, const double *weights, const double *t,
            int count, double *out);
#endif
