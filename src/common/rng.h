/* Internal: deterministic pseudo-random numbers (xoshiro256** seeded by splitmix64).
 * Used by generators of synthetic data, examples and tests; never global state. */
#ifndef TRN_RNG_H
#define TRN_RNG_H

#include <stddef.h>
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

/* k distinct indices in [0, n) (n >= k), uniformly. */
void trn_rng_distinct(trn_rng *rng, size_t n, int k, size_t *pick);

/* RANSAC's adaptive bound: samples of `size` needed to draw an all-inlier one with the
 * confidence at inlier ratio w (1 when w = 1, INFINITY when w = 0). */
double trn_ransac_samples_needed(double w, int size, double confidence);

#endif
