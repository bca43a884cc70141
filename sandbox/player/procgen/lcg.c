/* The thesis's LCG with Numerical Recipes' constants (mirrors sandbox/procgen/lcg.py). uint32
 * arithmetic wraps mod 2^32, which is Python's `% M`. */
#include "procgen/lcg.h"

#define LCG_A 1664525u
#define LCG_C 1013904223u

void lcg_init(Lcg *rng, long long seed) {
    /* One scrambling step so that neighbouring seeds do not start with neighbouring draws. */
    rng->state = (uint32_t)((uint64_t)seed * 2654435761u + LCG_C);
    lcg_next_u32(rng);
}

uint32_t lcg_next_u32(Lcg *rng) {
    rng->state = LCG_A * rng->state + LCG_C;
    return rng->state;
}

double lcg_random(Lcg *rng) {
    /* The high 24 bits: the low bits of an LCG are weak. */
    return (double)(lcg_next_u32(rng) >> 8) / (double)(1 << 24);
}

double lcg_uniform(Lcg *rng, double low, double high) {
    return low + (high - low) * lcg_random(rng);
}

int lcg_integer(Lcg *rng, int low, int high) {
    int drawn = (int)(lcg_random(rng) * (high - low + 1));
    return low + (drawn < high - low ? drawn : high - low);
}

int lcg_chance(Lcg *rng, double probability) {
    return lcg_random(rng) < probability;
}

int lcg_pick(Lcg *rng, const double *weights, int count) {
    double total = 0.0;
    for (int i = 0; i < count; i++) total += weights[i];
    double target = lcg_random(rng) * total;
    for (int i = 0; i < count; i++) {
        target -= weights[i];
        if (target < 0 && weights[i] > 0) return i;
    }
    for (int i = count - 1; i >= 0; i--)
        if (weights[i] > 0) return i; /* rounding left target at 0: the last positive weight */
    return 0;
}
