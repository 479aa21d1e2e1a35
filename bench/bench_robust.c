/* The robust default's cost: trn_estimate with trn_estimate_options_init's
 * defaults (the robust pipeline) against the refinement alone (init TRN_INIT_LINEAR: the
 * linear start on every triplet and the same LM fit, no robustness), on the same clean
 * scene (1 px noise), and the robust default on the scene with 20% wrong matches. Rounds
 * alternate A B C A B C; the best time of each is kept. JSON lines on stdout, a table on
 * stderr. usage: bench_robust [n ...]   (default 20 100 1000 100000) */
#define _POSIX_C_SOURCE 199309L
#include "trinocular.h"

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

static double run(const double *t, size_t n, int init, trn_estimate_result *r, int *status)
{
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    o.init = init;
    memset(r, 0, sizeof *r);
    const double t0 = now();
    *status = trn_estimate(n, t, 6, &o, r);
    return now() - t0;
}

int main(int argc, char **argv)
{
    size_t sizes[16] = {20, 100, 1000, 100000};
    int count = 4;
    if (argc > 1) {
        count = 0;
        for (int a = 1; a < argc && count < 16; ++a)
            sizes[count++] = (size_t)strtoul(argv[a], NULL, 10);
    }
    fprintf(stderr, "%8s %12s %12s %12s %8s %14s\n", "n", "robust ms", "refine ms", "robust-part", "ratio",
            "20% wrong ms");
    for (int c = 0; c < count; ++c) {
        const size_t n = sizes[c];
        double *t = malloc(6 * n * sizeof *t), *w = malloc(6 * n * sizeof *w), P[36];
        if (!t || !w)
            return 1;
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        if (trn_scene_generate(&so, 17, n, P, NULL, t) != TRN_OK)
            return 1;
        memcpy(w, t, 6 * n * sizeof *w);
        for (size_t k = 0; k < n; k += 5) /* every fifth: image 3 a point of another triplet */
            w[6 * k + 4] = t[6 * ((k + n / 2 + 1) % n) + 4], w[6 * k + 5] = t[6 * ((k + n / 2 + 1) % n) + 5];
        const int rounds = n >= 100000 ? 3 : n >= 1000 ? 7 : 21;
        double best[3] = {1e30, 1e30, 1e30};
        int st[3] = {0, 0, 0};
        size_t inl[3] = {0, 0, 0};
        int cand = 0, winner = 0;
        for (int r = 0; r < rounds; ++r) {
            trn_estimate_result res;
            double s = run(t, n, TRN_INIT_SIX_POINT_RANSAC, &res, &st[0]);
            best[0] = s < best[0] ? s : best[0];
            inl[0] = res.inlier_count, cand = res.ransac.candidates, winner = res.ransac.winner;
            s = run(t, n, TRN_INIT_LINEAR, &res, &st[1]);
            best[1] = s < best[1] ? s : best[1];
            inl[1] = res.inlier_count;
            s = run(w, n, TRN_INIT_SIX_POINT_RANSAC, &res, &st[2]);
            best[2] = s < best[2] ? s : best[2];
            inl[2] = res.inlier_count;
        }
        printf("{\"bench\":\"robust\",\"n\":%zu,\"robust_ms\":%.4f,\"refine_ms\":%.4f,\"robust_part_ms\":%.4f,"
               "\"robust_over_refine\":%.3f,\"status\":[%d,%d,%d],\"inliers\":[%zu,%zu,%zu],\"candidates\":%d,"
               "\"winner\":%d,\"wrong20_ms\":%.4f,\"rounds\":%d}\n",
               n, 1e3 * best[0], 1e3 * best[1], 1e3 * (best[0] - best[1]), best[0] / best[1], st[0], st[1], st[2],
               inl[0], inl[1], inl[2], cand, winner, 1e3 * best[2], rounds);
        fprintf(stderr, "%8zu %12.3f %12.3f %12.3f %8.2f %14.3f\n", n, 1e3 * best[0], 1e3 * best[1],
                1e3 * (best[0] - best[1]), best[0] / best[1], 1e3 * best[2]);
        free(t), free(w);
    }
    return 0;
}
