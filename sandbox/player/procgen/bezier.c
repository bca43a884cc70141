/* Rational Bézier curves (mirrors sandbox/procgen/bezier.py): basis
 * C(n-1, i) * t^i * (1 - t)^(n-1-i) times the weights, normalised per t, then applied to the
 * control points, in Python's order of operations. */
#include "procgen/bezier.h"

#include <math.h>

#define BEZIER_MAX_POINTS 16

static double binomial(int n, int k) {
    double c = 1.0;
    for (int i = 1; i <= k; i++) c = c * (n - k + i) / i; /* exact for these small n */
    return c;
}

void bezier(const double *control, int n, int dim, const double *weights, const double *t,
            int count, double *out) {
    double basis[BEZIER_MAX_POINTS];
    int degree = n - 1;
    for (int k = 0; k < count; k++) {
        double sum = 0.0;
        for (int i = 0; i < n; i++) {
            double b = binomial(degree, i) * pow(t[k], i) * pow(1.0 - t[k], degree - i);
            basis[i] = b * (weights ? weights[i] : 1.0);
            sum += basis[i];
        }
        for (int i = 0; i < n; i++) basis[i] /= sum;
        for (int d = 0; d < dim; d++) {
            double point = 0.0;
            for (int i = 0; i < n; i++) point += basis[i] * control[i * dim + d];
            out[k * dim + d] = point;
        }
    }
}
