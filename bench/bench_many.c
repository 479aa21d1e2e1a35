/* trn_estimate_many on one thread and on two (the defaults of trn_estimate, 24 sets of 300
 * triplets, 1 px noise, 10% wrong matches), rounds alternating 1 2 1 2, the best time of
 * each kept; the results of both compared bitwise; and, in the same rounds, two plain
 * threads calling trn_estimate with OpenBLAS as the process has it (the pool holds it to
 * one thread during the call).
 * usage: bench_many [sets [n [rounds]]]   JSON lines on stdout, a summary on stderr. */
#define _POSIX_C_SOURCE 200809L
#include "trinocular.h"
#include "common/rng.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The same sets on two plain threads calling trn_estimate (no pool, OpenBLAS as the
 * process has it): what a user's own threads get. */
typedef struct half {
    double **t;
    size_t *ns, first, step, sets;
    trn_estimate_result *r;
} half;

static void *run_half(void *arg)
{
    half *h = (half *)arg;
    for (size_t i = h->first; i < h->sets; i += h->step)
        h->r[i].status = trn_estimate(h->ns[i], h->t[i], 6, NULL, &h->r[i]);
    return NULL;
}

static void run_plain_threads(double **t, size_t *ns, size_t sets, trn_estimate_result *r)
{
    pthread_t th;
    half a = {t, ns, 0, 2, sets, r}, b = {t, ns, 1, 2, sets, r};
    const int started = pthread_create(&th, NULL, run_half, &b) == 0;
    run_half(&a);
    if (started)
        pthread_join(th, NULL);
    else
        run_half(&b);
}

int main(int argc, char **argv)
{
    const size_t sets = argc > 1 ? strtoul(argv[1], NULL, 10) : 24, n = argc > 2 ? strtoul(argv[2], NULL, 10) : 300;
    const int rounds = argc > 3 ? atoi(argv[3]) : 3;
    if (sets == 0 || n < 20) {
        fprintf(stderr, "usage: bench_many [sets >= 1 [n >= 20 [rounds]]]\n");
        return 2;
    }
    double **t = malloc(sets * sizeof *t);
    size_t *ns = malloc(sets * sizeof *ns);
    trn_estimate_result *r1 = calloc(sets, sizeof *r1), *r2 = calloc(sets, sizeof *r2), *r3 = calloc(sets, sizeof *r3);
    if (!t || !ns || !r1 || !r2 || !r3)
        return 1;
    trn_rng rng;
    trn_rng_seed(&rng, 5);
    for (size_t i = 0; i < sets; ++i) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36];
        t[i] = malloc(6 * n * sizeof **t);
        ns[i] = n;
        if (!t[i] || trn_scene_generate(&so, 100 + i, n, P, NULL, t[i]) != TRN_OK)
            return 1;
        for (size_t k = 0; k < n / 10; ++k) { /* 10% wrong matches: image 3 of a random row */
            const size_t row = (size_t)(trn_rng_uniform(&rng) * (double)n) % n;
            for (int c = 4; c < 6; ++c)
                t[i][6 * row + (size_t)c] = 200.0 + 400.0 * trn_rng_uniform(&rng);
        }
    }
    double best[3] = {1e300, 1e300, 1e300};
    int status[2] = {0, 0};
    for (int round = 0; round < rounds; ++round)
        for (int k = 0; k < 3; ++k) {
            trn_estimate_result *r = k == 0 ? r1 : k == 1 ? r2 : r3;
            const double t0 = now();
            if (k < 2)
                status[k] = trn_estimate_many(sets, (const double *const *)t, ns, 6, NULL, k + 1, r);
            else
                run_plain_threads(t, ns, sets, r);
            const double dt = now() - t0;
            if (dt < best[k])
                best[k] = dt;
        }
    int same = 1, plain_same = 1; /* the pool on 1 and 2 threads; the plain threads against it */
    for (size_t i = 0; i < sets; ++i) {
        same &= r1[i].status == r2[i].status && memcmp(r1[i].cameras, r2[i].cameras, sizeof r1[i].cameras) == 0 &&
                r1[i].report.final_cost == r2[i].report.final_cost;
        plain_same &= memcmp(r1[i].cameras, r3[i].cameras, sizeof r1[i].cameras) == 0;
    }
    printf("{\"bench\":\"estimate_many\",\"sets\":%zu,\"n\":%zu,\"threads1_s\":%.6g,\"threads2_s\":%.6g,"
           "\"speedup\":%.3f,\"plain_threads2_s\":%.6g,\"plain_speedup\":%.3f,\"identical\":%d,\"plain_identical\":%d,"
           "\"status1\":%d,\"status2\":%d}\n",
           sets, n, best[0], best[1], best[0] / best[1], best[2], best[0] / best[2], same, plain_same, status[0],
           status[1]);
    fprintf(stderr,
            "%zu sets of %zu: 1 thread %.1f ms, 2 threads %.1f ms: %.2fx (two plain threads calling trn_estimate: "
            "%.2fx, results %s), pool results %s\n",
            sets, n, 1e3 * best[0], 1e3 * best[1], best[0] / best[1], best[0] / best[2],
            plain_same ? "the same" : "not bitwise the same", same ? "identical" : "DIFFER");
    for (size_t i = 0; i < sets; ++i)
        free(t[i]);
    free(t), free(ns), free(r1), free(r2), free(r3);
    return same ? 0 : 1;
}
