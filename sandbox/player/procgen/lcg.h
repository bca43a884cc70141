/* The thesis's linear congruential generator (mirrors sandbox/procgen/lcg.py): the same seed
 * gives the same stream of draws as Python, so C rebuilds the same ships. */
#ifndef PROCGEN_LCG_H
#define PROCGEN_LCG_H
#include <stdint.h>

typedef struct {
    uint32_t state;
} Lcg;

void lcg_init(Lcg *rng, long long seed);
uint32_t lcg_next_u32(Lcg *rng);
double lcg_random(Lcg *rng);                          /* uniform in [0, 1) */
double lcg_uniform(Lcg *rng, double low, double high); /* uniform in [low, high) */
int lcg_integer(Lcg *rng, int low, int high);          /* uniform in [low, high], both ends */
int lcg_chance(Lcg *rng, double probability);          /* 1 with the given probability */
/* An index drawn with probability proportional to weights[0..count) (not all zero). */
int lcg_pick(Lcg *rng, const double *weights, int count);
#endif
