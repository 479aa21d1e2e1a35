#define _POSIX_C_SOURCE 199309L
/* Benchmark of the minors T0..T3 (PHT Eq. 3): batched call vs a loop of single calls.
 * Prints one JSON object per measurement and a summary line with the ratio; rounds
 * alternate A B A B so that both variants see the same machine noise.
 * usage: bench_geometry [n_triples] [rounds] */
#include "common/rng.h"
#include "trinocular.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

/* Flops of one triple: four 3x3 determinants as cross + dot, 14 flops each. */
#define FLOPS_PER_TRIPLE 56.0

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int run_batch(size_t n, const double *a, const double *b, const double *c, double *T)
{
    return trn_line_minors_batch(n, a, 6, b, 6, c, 6, T, 4) != TRN_OK;
}

static int run_single(size_t n, const double *a, const double *b, const double *c, double *T)
{
    for (size_t k = 0; k < n; ++k)
        if (trn_line_minors(a + 6 * k, b + 6 * k, c + 6 * k, T + 4 * k) != TRN_OK)
            return 1;
    return 0;
}

int main(int argc, char **argv)
{
    const size_t n = argc > 1 ? strtoull(argv[1], NULL, 10) : 200000;
    const int rounds = argc > 2 ? atoi(argv[2]) : 6;
    if (n == 0 || rounds <= 0) {
        fprintf(stderr, "usage: bench_geometry [n_triples > 0] [rounds > 0]\n");
        return 2;
    }
    double *a = malloc(6 * n * sizeof *a), *b = malloc(6 * n * sizeof *b);
    double *c = malloc(6 * n * sizeof *c), *T = malloc(4 * n * sizeof *T);
    if (!a || !b || !c || !T) {
        fprintf(stderr, "bench_geometry: out of memory\n");
        return 1;
    }
    trn_rng rng;
    trn_rng_seed(&rng, 1);
    trn_rng_normal_vector(&rng, a, (int)(6 * n));
    trn_rng_normal_vector(&rng, b, (int)(6 * n));
    trn_rng_normal_vector(&rng, c, (int)(6 * n));

    static const char *names[2] = {"line_minors_batch", "line_minors_loop"};
    double best[2] = {1e300, 1e300};
    double checksum = 0.0;
    for (int r = 0; r < 2 * rounds; ++r) {
        const int v = r % 2; /* A B A B ... */
        const double t0 = now();
        const int err = v == 0 ? run_batch(n, a, b, c, T) : run_single(n, a, b, c, T);
        const double dt = now() - t0;
        if (err) {
            fprintf(stderr, "bench_geometry: call failed\n");
            return 1;
        }
        checksum += T[4 * (n - 1)];
        if (dt < best[v])
            best[v] = dt;
        printf("{\"bench\":\"%s\",\"round\":%d,\"n\":%zu,\"seconds\":%.6e,\"ns_per_triple\":%.3f,"
               "\"gflops\":%.3f}\n",
               names[v], r / 2, n, dt, 1e9 * dt / (double)n, FLOPS_PER_TRIPLE * (double)n / dt * 1e-9);
    }
    printf("{\"summary\":\"line_minors\",\"n\":%zu,\"rounds\":%d,\"best_ns_batch\":%.3f,"
           "\"best_ns_loop\":%.3f,\"ratio_loop_over_batch\":%.3f,\"library\":\"%s\",\"checksum\":%.6e}\n",
           n, rounds, 1e9 * best[0] / (double)n, 1e9 * best[1] / (double)n, best[1] / best[0],
           trn_version_string(), checksum);
    free(a);
    free(b);
    free(c);
    free(T);
    return 0;
}
