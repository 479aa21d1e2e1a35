#include "common/rng.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void trn_rng_seed(trn_rng *rng, uint64_t seed)
{
    for (int i = 0; i < 4; ++i)
        rng->s[i] = splitmix64(&seed);
}

uint64_t trn_rng_next(trn_rng *rng)
{
    uint64_t *s = rng->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double trn_rng_uniform(trn_rng *rng)
{
    return (double)(trn_rng_next(rng) >> 11) * 0x1.0p-53;
}

double trn_rng_normal(trn_rng *rng)
{
    for (;;) {
        double a = 2.0 * trn_rng_uniform(rng) - 1.0;
        double b = 2.0 * trn_rng_uniform(rng) - 1.0;
        double r = a * a + b * b;
        if (r > 0.0 && r < 1.0)
            return a * sqrt(-2.0 * log(r) / r);
    }
}

void trn_rng_normal_vector(trn_rng *rng, double *out, int n)
{
    for (int i = 0; i < n; ++i)
        out[i] = trn_rng_normal(rng);
}

void trn_rng_distinct(trn_rng *rng, size_t n, int k, size_t *pick)
{
    for (int a = 0; a < k; ++a) {
        int fresh;
        do {
            pick[a] = (size_t)(trn_rng_uniform(rng) * (double)n) % n;
            fresh = 1;
            for (int b = 0; b < a; ++b)
                fresh &= pick[b] != pick[a];
        } while (!fresh);
    }
}

double trn_ransac_samples_needed(double w, int size, double confidence)
{
    const double p = pow(w, (double)size);
    if (p >= 1.0)
        return 1.0;
    /* log1p: for a tiny p, log(1 - p) rounds to 0 and the bound to -inf (seen: 2 inliers of
     * 312 pairs stopped the eight-point RANSAC before its first sample) */
    const double l = log1p(-p);
    if (!(p > 0.0) || !(l < 0.0))
        return INFINITY;
    return log(1.0 - confidence) / l;
}
