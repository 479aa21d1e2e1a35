/* Internal: deterministic pseudo-random numbers (xoshiro256** seeded by splitmix64).
 * Used by generators of synthetic data, examples and tests; never global state. */
#ifndef TRN_RNG_H
#define TRN_RNG_H

#include <stdint.h>

typedef struct trn_rng {
    uint64_t s[4];
} trn_rng;

void trn_rng_seed(trn_rng *rng, uint64_t seed);
uint64_t trn_rng_next(trn_rng *rng);
/* Uniform in [0, 1), 53 random bits. */
double trn_rng_uniform(trn_rng *rng);
/* Standard normal (Marsaglia's polar method). */
double trn_rng_normal(trn_rng *rng);
/* n independent standard normal entries. */
void trn_rng_normal_vector(trn_rng *rng, double *out, int n);

#endif
