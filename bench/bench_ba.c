/* Three-view projective bundle adjustment against the peer a user would pick: a plain Ceres
 * program (bench/ceres_ba.cc: autodiff, SphereManifold on cameras and points, DENSE_SCHUR,
 * points eliminated first, one thread) run on a scene file this benchmark writes, so that
 * both start from the same cameras and the same points. In one run, rounds alternating
 * A B C D E A B C D E (best time of each kept):
 *   own      trn_bundle_adjust, the call a user makes (its start points are the linear ones
 *            the scene file carries: trn_triangulate_linear)
 *   ceres    the plain program with our stop (function tolerance 1e-10, 100 iterations)
 *   ceres_d  the plain program with Ceres' defaults (function tolerance 1e-6, 50 iterations)
 *   backend  trn_bundle_adjust_ceres (Python: bundle_adjust(..., backend='ceres'))
 *   fit      trn_estimate with its defaults from the same cameras (init GIVEN), the
 *            point-free fit; its geometric error (trn_geometric_error) against BA's
 * Scenes: trn_scene_generate (seed 7, 1 px noise), start = the true cameras with each entry
 * perturbed so that the true points reproject 4 px RMS off.
 * usage: bench_ba [--ceres PATH] [--dir DIR] [--rounds R] [n ...]   (default 20 1000 100000)
 * JSON lines on stdout (one per solver and n, then the ratios), a table on stderr. */
#define _POSIX_C_SOURCE 200809L
#include "trinocular.h"
#include "common/rng.h"
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef TRN_CERES_BA_PATH
#define TRN_CERES_BA_PATH ""
#endif

#define now bench_now

typedef struct run {
    double seconds, initial_cost, final_cost, geometric_px;
    int iterations, status;
} run;

/* Rounds kept for the paired ratios (every round's solvers run back to back). */
#define MAX_ROUNDS 64

/* The median of the per-round ratios a[i] / b[i] over the rounds where both ran (> 0);
 * NAN when none did. Paired ratios cancel this shared machine's slow phases, which move
 * both sides of a round alike and the best-of-rounds of each side apart. */
static double median_ratio(const double *a, const double *b, int rounds)
{
    double q[MAX_ROUNDS];
    int m = 0;
    for (int i = 0; i < rounds; ++i)
        if (a[i] > 0.0 && b[i] > 0.0)
            q[m++] = a[i] / b[i];
    for (int i = 1; i < m; ++i) /* insertion sort: a few dozen values */
        for (int j = i; j > 0 && q[j - 1] > q[j]; --j) {
            const double t = q[j];
            q[j] = q[j - 1], q[j - 1] = t;
        }
    return m == 0 ? NAN : (m % 2 ? q[m / 2] : 0.5 * (q[m / 2 - 1] + q[m / 2]));
}

static void keep(run *best, const run *r)
{
    if (r->status == 0 && (best->status != 0 || r->seconds < best->seconds))
        *best = *r;
}

/* RMS px displacement of the true points between cameras P and Q */
static double displacement(const double *P, const double *Q, size_t n, const double *X)
{
    double s = 0.0;
    for (size_t k = 0; k < n; ++k)
        for (int j = 0; j < 3; ++j) {
            double a[3], b[3];
            for (int r = 0; r < 3; ++r) {
                a[r] = b[r] = 0.0;
                for (int c = 0; c < 4; ++c)
                    a[r] += P[12 * j + 4 * r + c] * X[4 * k + c], b[r] += Q[12 * j + 4 * r + c] * X[4 * k + c];
            }
            const double dx = a[0] / a[2] - b[0] / b[2], dy = a[1] / a[2] - b[1] / b[2];
            s += dx * dx + dy * dy;
        }
    return sqrt(s / (3.0 * (double)n));
}

/* the plain Ceres program on the scene file; 0 when it ran and printed its line */
static int run_ceres(const char *exe, const char *scene, double ftol, int iters, run *out)
{
    char cmd[9000];
    if (ftol > 0.0)
        snprintf(cmd, sizeof cmd, "'%s' '%s' --function-tolerance %g --max-iterations %d", exe, scene, ftol, iters);
    else
        snprintf(cmd, sizeof cmd, "'%s' '%s'", exe, scene);
    if (bench_run_peer(cmd, &out->seconds, &out->iterations, &out->initial_cost, &out->final_cost) != 0)
        return -1;
    out->status = 0;
    return 0;
}

int main(int argc, char **argv)
{
    const char *exe = TRN_CERES_BA_PATH, *dir = "/tmp";
    int rounds = 3;
    size_t ns[16];
    int count = 0;
    for (int a = 1; a < argc; ++a) {
        if (!strcmp(argv[a], "--ceres") && a + 1 < argc)
            exe = argv[++a];
        else if (!strcmp(argv[a], "--dir") && a + 1 < argc)
            dir = argv[++a];
        else if (!strcmp(argv[a], "--rounds") && a + 1 < argc)
            rounds = atoi(argv[++a]);
        else if (count < 16)
            ns[count++] = strtoul(argv[a], NULL, 10);
    }
    if (!count)
        ns[0] = 20, ns[1] = 1000, ns[2] = 100000, count = 3;
    const int have_ceres = exe[0] != '\0';
    fprintf(stderr, "%8s %-9s %10s %6s %16s %12s\n", "n", "solver", "ms", "iters", "final cost", "geom px");
    for (int c = 0; c < count; ++c) {
        const size_t n = ns[c];
        if (n < 7) {
            fprintf(stderr, "n = %zu: need >= 7\n", n);
            return 2;
        }
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36], P0[36];
        double *u = malloc(6 * n * sizeof *u), *Xt = malloc(4 * n * sizeof *Xt), *X0 = malloc(4 * n * sizeof *X0);
        if (!u || !Xt || !X0 || trn_scene_generate(&so, 7, n, P, Xt, u) != TRN_OK) {
            fprintf(stderr, "n = %zu: no scene\n", n);
            return 1;
        }
        /* the start: each entry perturbed by eps g, eps set for 4 px RMS off */
        trn_rng rng;
        trn_rng_seed(&rng, 11);
        double g[36], eps = 1e-3;
        for (int i = 0; i < 36; ++i)
            g[i] = trn_rng_normal(&rng);
        for (int pass = 0; pass < 3; ++pass) {
            for (int i = 0; i < 36; ++i)
                P0[i] = P[i] * (1.0 + eps * g[i]);
            eps *= 4.0 / displacement(P, P0, n < 1000 ? n : 1000, Xt);
        }
        for (int i = 0; i < 36; ++i)
            P0[i] = P[i] * (1.0 + eps * g[i]);
        const double off = displacement(P, P0, n < 1000 ? n : 1000, Xt);
        if (trn_triangulate_linear(P0, n, u, 6, X0) != TRN_OK) {
            fprintf(stderr, "n = %zu: no linear points\n", n);
            return 1;
        }
        char scene[1024];
        snprintf(scene, sizeof scene, "%s/trn_ba_scene_%zu.txt", dir, n);
        if (have_ceres && bench_write_full_scene(scene, 3, n, P0, X0, u) != 0) {
            fprintf(stderr, "cannot write %s\n", scene);
            return 1;
        }
        enum { OWN, CERES, CERES_D, BACKEND, FIT, SOLVERS };
        static const char *const names[SOLVERS] = {"own", "ceres", "ceres_d", "backend", "fit"};
        run best[SOLVERS];
        for (int k = 0; k < SOLVERS; ++k)
            memset(&best[k], 0, sizeof best[k]), best[k].status = -1;
        const int R = n >= 100000 ? (rounds < 2 ? rounds : 2) : (rounds < MAX_ROUNDS ? rounds : MAX_ROUNDS);
        double per[SOLVERS][MAX_ROUNDS]; /* each round's seconds (0: failed) */
        memset(per, 0, sizeof per);
        for (int round = 0; round < R; ++round) {
            run r;
            double C[36];
            trn_lm_report rep;
            { /* A: own */
                memset(&r, 0, sizeof r);
                const double t0 = now();
                r.status = trn_bundle_adjust(P0, n, u, 6, NULL, C, NULL, &r.geometric_px, &rep);
                r.seconds = now() - t0;
                r.iterations = rep.iterations, r.initial_cost = rep.initial_cost, r.final_cost = rep.final_cost;
                keep(&best[OWN], &r);
                per[OWN][round] = r.status == 0 ? r.seconds : 0.0;
            }
            if (have_ceres) { /* B, C: the plain Ceres program */
                memset(&r, 0, sizeof r);
                if (run_ceres(exe, scene, 1e-10, 100, &r) == 0) {
                    r.geometric_px = sqrt(2.0 * r.final_cost / (3.0 * (double)n));
                    keep(&best[CERES], &r);
                    per[CERES][round] = r.seconds;
                }
                memset(&r, 0, sizeof r);
                if (run_ceres(exe, scene, 0.0, 0, &r) == 0) {
                    r.geometric_px = sqrt(2.0 * r.final_cost / (3.0 * (double)n));
                    keep(&best[CERES_D], &r);
                    per[CERES_D][round] = r.seconds;
                }
#ifdef TRN_BENCH_CERES
                memset(&r, 0, sizeof r); /* D: the backend */
                const double t0 = now();
                r.status = trn_bundle_adjust_ceres(P0, n, u, 6, NULL, C, NULL, &r.geometric_px, &rep);
                r.seconds = now() - t0;
                r.iterations = rep.iterations, r.initial_cost = rep.initial_cost, r.final_cost = rep.final_cost;
                keep(&best[BACKEND], &r);
                per[BACKEND][round] = r.status == 0 ? r.seconds : 0.0;
#endif
            }
            { /* E: the point-free fit with the defaults from the same cameras */
                trn_estimate_options o;
                trn_estimate_options_init(&o);
                o.init = TRN_INIT_GIVEN;
                o.cameras = P0;
                trn_estimate_result er;
                memset(&er, 0, sizeof er);
                memset(&r, 0, sizeof r);
                const double t0 = now();
                r.status = trn_estimate(n, u, 6, &o, &er);
                r.seconds = now() - t0;
                r.iterations = er.report.iterations;
                r.initial_cost = er.report.initial_cost, r.final_cost = er.report.final_cost;
                if (r.status == TRN_OK && trn_geometric_error(er.cameras, n, u, 6, &r.geometric_px, NULL) != TRN_OK)
                    r.status = -1;
                keep(&best[FIT], &r);
                per[FIT][round] = r.status == 0 ? r.seconds : 0.0;
            }
        }
        for (int k = 0; k < SOLVERS; ++k) {
            const run *r = &best[k];
            if (r->status != 0)
                continue;
            printf("{\"bench\":\"ba\",\"n\":%zu,\"solver\":\"%s\",\"seconds\":%.6g,\"iterations\":%d,"
                   "\"initial_cost\":%.17g,\"final_cost\":%.17g,\"geometric_px\":%.9g,\"start_px_off\":%.3g}\n",
                   n, names[k], r->seconds, r->iterations, r->initial_cost, r->final_cost, r->geometric_px, off);
            fprintf(stderr, "%8zu %-9s %10.3f %6d %16.9g %12.6f\n", n, names[k], 1e3 * r->seconds, r->iterations,
                    r->final_cost, r->geometric_px);
        }
        const run *own = &best[OWN], *ce = &best[CERES], *cd = &best[CERES_D], *be = &best[BACKEND],
                  *fit = &best[FIT];
        if (own->status == 0 && ce->status == 0) {
            printf("{\"bench\":\"ba_ratio\",\"n\":%zu,\"ceres_over_own\":%.3f,\"ceres_over_own_paired\":%.3f,"
                   "\"ceres_defaults_over_own\":%.3f,"
                   "\"final_cost_rel_diff\":%.3g,\"ceres_defaults_final_cost_rel_diff\":%.3g,"
                   "\"start_cost_rel_diff\":%.3g}\n",
                   n, ce->seconds / own->seconds, median_ratio(per[CERES], per[OWN], R),
                   cd->status == 0 ? cd->seconds / own->seconds : NAN,
                   (own->final_cost - ce->final_cost) / ce->final_cost,
                   cd->status == 0 ? (cd->final_cost - own->final_cost) / own->final_cost : NAN,
                   (own->initial_cost - ce->initial_cost) / ce->initial_cost);
            fprintf(stderr, "%8zu Ceres DENSE_SCHUR / own BA: %.2fx (paired median %.2fx; Ceres defaults: %.2fx); final costs differ by %.1e\n",
                    n, ce->seconds / own->seconds, median_ratio(per[CERES], per[OWN], R), cd->status == 0 ? cd->seconds / own->seconds : NAN,
                    (own->final_cost - ce->final_cost) / ce->final_cost);
        }
        if (fit->status == 0 && ce->status == 0 && own->status == 0) {
            printf("{\"bench\":\"fit_ratio\",\"n\":%zu,\"ceres_over_fit\":%.3f,\"ceres_over_fit_paired\":%.3f,"
                   "\"geometric_rel_to_ba\":%.3g}\n",
                   n, ce->seconds / fit->seconds, median_ratio(per[CERES], per[FIT], R),
                   fit->geometric_px / own->geometric_px - 1.0);
            fprintf(stderr, "%8zu Ceres BA / point-free fit: %.2fx (paired median %.2fx), its geometric error %+.2f%% of BA's\n",
                    n, ce->seconds / fit->seconds, median_ratio(per[CERES], per[FIT], R),
                    100.0 * (fit->geometric_px / own->geometric_px - 1.0));
        }
        if (be->status == 0 && ce->status == 0) {
            printf("{\"bench\":\"backend_ratio\",\"n\":%zu,\"backend_over_ceres\":%.3f,"
                   "\"backend_over_ceres_paired\":%.3f,\"final_cost_rel_diff\":%.3g}\n",
                   n, be->seconds / ce->seconds, median_ratio(per[BACKEND], per[CERES], R),
                   (be->final_cost - ce->final_cost) / ce->final_cost);
            fprintf(stderr, "%8zu backend='ceres' / plain Ceres: %.2fx\n", n, be->seconds / ce->seconds);
        }
        if (have_ceres && !getenv("TRN_BENCH_KEEP_SCENE"))
            remove(scene);
        free(u), free(Xt), free(X0);
    }
    return 0;
}
