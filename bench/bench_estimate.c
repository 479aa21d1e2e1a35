/* Time and iterations of trn_estimate (TRI_EPI, MINIMAL and FULL; EPI FULL; SAMPSON FULL and
 * MINIMAL; from the same initial cameras) for several n, and, in the same run, the same MINIMAL problem solved by Ceres
 * (same residuals, same normalised data, same start, DENSE_NORMAL_CHOLESKY) when Ceres
 * was found, and the bundle adjustment (trinocular/ba.h, error in px^2 / 2 of the
 * geometric distances; own and, with Ceres, trn_bundle_adjust_ceres) from the same start. Rounds alternate A B C D A B C D; the best
 * time of each is kept. JSON lines on
 * stdout, a table on stderr.
 * usage: bench_estimate [--tight] [n ...]   (default 20 1000 100000; non-collinear scenes, 1 px
 * noise). --tight: every trn_estimate and Ceres estimate run with function tolerance 1e-13 and at most 5000
 * iterations instead of the estimator's defaults, so that runs that crawl (TRI_EPI with x0
 * held) end at the same minimum and the times compare at equal final cost. */
#define _POSIX_C_SOURCE 199309L
#include "trinocular.h"
#include "estimate/normalise.h"
#include "estimate/atlas.h"
#include "common/linalg.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef TRN_BENCH_CERES
#include "bench_estimate_ceres.h"
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct run {
    double seconds, initial_cost, final_cost, rms_px, geometric_px;
    int iterations, status;
} run;

/* --tight: LM's function tolerance and iteration limit for every solver (0: the defaults) */
static double tight_tolerance;
static int tight_iterations;

static void run_trinocular(size_t n, const double *t, const double *P0, int params, int error, run *out)
{
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    if (tight_iterations)
        o.lm.function_tolerance = tight_tolerance, o.lm.max_iterations = tight_iterations;
    o.error = error;
    o.init = TRN_INIT_GIVEN;
    o.cameras = P0;
    o.params = params;
    o.pinholes = TRN_PINHOLES_NONCOLLINEAR;
    trn_estimate_result r;
    memset(&r, 0, sizeof r);
    const double t0 = now();
    out->status = trn_estimate(n, t, 6, &o, &r);
    out->seconds = now() - t0;
    out->initial_cost = r.report.initial_cost;
    out->final_cost = r.report.final_cost;
    out->iterations = r.report.iterations;
    out->rms_px = r.final_rms;
    out->geometric_px = NAN;
    if (out->status == TRN_OK && trn_geometric_error(r.cameras, n, t, 6, &out->geometric_px, NULL) != TRN_OK)
        out->geometric_px = INFINITY;
}

/* Ceres' time over ours on the same problem, and how far its start and final costs are
 * from ours (a JSON line and a line of the table). */
static void ceres_ratio(size_t n, const char *bench, const char *key, const char *label, const run *ours,
                        const run *ceres)
{
    const double same_start = fabs(ours->initial_cost - ceres->initial_cost) / ceres->initial_cost;
    const double rel_final = (ours->final_cost - ceres->final_cost) / ceres->final_cost;
    printf("{\"bench\":\"%s\",\"n\":%zu,\"%s\":%.3f,\"start_cost_rel_diff\":%.3g,\"final_cost_rel_diff\":%.3g}\n",
           bench, n, key, ceres->seconds / ours->seconds, same_start, rel_final);
    fprintf(stderr, "%8zu Ceres / %s: %.1fx time; start costs agree to %.1e, final costs differ by %.1e\n", n, label,
            ceres->seconds / ours->seconds, same_start, rel_final);
}

#ifdef TRN_BENCH_CERES
/* A Ceres run as a row: its times and costs, and the geometric error of its cameras (the
 * 27 rows x in the frame H and, when given, the image frames of an atlas chart; back in
 * pixels by Si). */
static void ceres_run(const bench_ceres_result *cr, size_t n, const double *u, double s, double Si[3][9],
                      const double x[27], const double H[16], const trn_est_atlas_chart *frames, run *r)
{
    r->seconds = cr->seconds;
    r->initial_cost = cr->initial_cost;
    r->final_cost = cr->final_cost;
    r->iterations = cr->iterations;
    r->rms_px = s * sqrt(2.0 * cr->final_cost / (9.0 * (double)n));
    r->status = cr->usable ? TRN_OK : TRN_ERR_DEGENERATE;
    r->geometric_px = INFINITY;
    trn_model mc;
    double Pc[36], Pcn[36];
    const int ok = trn_model_from_params(TRN_PARAMS_FULL, 0, NULL, x, H, &mc) == TRN_OK;
    if (ok && frames)
        trn_est_atlas_unframe(frames, &mc);
    if (ok && trn_model_cameras(&mc, Pcn) == TRN_OK) {
        for (int j = 0; j < 3; ++j)
            trn_la_matmul(3, 3, 4, Si[j], Pcn + 12 * j, Pc + 12 * j);
        if (trn_geometric_error(Pc, n, u, 6, &r->geometric_px, NULL) != TRN_OK)
            r->geometric_px = INFINITY;
    }
}
#endif

int main(int argc, char **argv)
{
    size_t ns[16] = {20, 1000, 100000};
    int count = 3;
    int first = 1;
    if (argc > 1 && strcmp(argv[1], "--tight") == 0)
        tight_tolerance = 1e-13, tight_iterations = 5000, first = 2;
    if (argc > first) {
        count = 0;
        for (int a = first; a < argc && count < 16; ++a)
            ns[count++] = strtoul(argv[a], NULL, 10);
    }
    fprintf(stderr, "%8s %-9s %10s %6s %12s %14s %10s %10s\n", "n", "solver", "ms", "iters", "us/iter/1k", "final cost",
            "rms px", "geom px");
    for (int c = 0; c < count; ++c) {
        const size_t n = ns[c];
        if (n < 7) {
            fprintf(stderr, "n = %zu: need >= 7\n", n);
            return 2;
        }
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36], P0[36], Pn[36], S[3][9], Si[3][9], s;
        double *u = malloc(6 * n * sizeof *u), *t = malloc(6 * n * sizeof *t);
        if (!u || !t || trn_scene_generate(&so, 7, n, P, NULL, u) != TRN_OK ||
            trn_normalise_triplets(n, u, 6, t, S, Si, &s) != 0 || trn_linear_cameras(n, t, 6, Pn) != TRN_OK) {
            fprintf(stderr, "n = %zu: scene or linear start failed\n", n);
            return 1;
        }
        for (int j = 0; j < 3; ++j) /* the linear start, in pixels: every solver starts here */
            trn_la_matmul(3, 3, 4, Si[j], Pn + 12 * j, P0 + 12 * j);
        run best[9];
        for (int k = 0; k < 9; ++k)
            best[k].seconds = 1e300;
        int have_ceres = 0;
        for (int round = 0; round < 2; ++round) {
            run r;
            /* trn_estimate's rows: {slot of best[], params, error} */
            static const int ours[5][3] = {{0, TRN_PARAMS_MINIMAL, TRN_ERROR_TRI_EPI},
                                           {1, TRN_PARAMS_FULL, TRN_ERROR_TRI_EPI},
                                           {5, TRN_PARAMS_FULL, TRN_ERROR_EPI},
                                           {6, TRN_PARAMS_FULL, TRN_ERROR_SAMPSON},
                                           {7, TRN_PARAMS_MINIMAL, TRN_ERROR_SAMPSON}};
            for (int k = 0; k < 5; ++k) {
                run_trinocular(n, u, P0, ours[k][1], ours[k][2], &r);
                if (r.seconds < best[ours[k][0]].seconds)
                    best[ours[k][0]] = r;
            }
            { /* bundle adjustment (trinocular/ba.h) from the same start */
                double C[36];
                trn_lm_report rep;
                const double t0 = now();
                r.status = trn_bundle_adjust(P0, n, u, 6, NULL, C, NULL, &r.geometric_px, &rep);
                r.seconds = now() - t0;
                r.iterations = rep.iterations;
                r.initial_cost = rep.initial_cost, r.final_cost = rep.final_cost;
                r.rms_px = r.geometric_px;
                if (r.seconds < best[3].seconds)
                    best[3] = r;
            }
#ifdef TRN_BENCH_CERES
            /* the same start as trn_estimate's MINIMAL: normalised cameras, the best chart of
             * the atlas (estimate/atlas.h: image frames and column chart), its normal form; the
             * data in the chart's frames. TRI_EPI keeps its first chart (estimate.h). */
            trn_model m0, start;
            trn_est_atlas_chart ac;
            int idx[27];
            double x[27];
            for (int j = 0; j < 3; ++j)
                trn_la_matmul(3, 3, 4, S[j], P0 + 12 * j, Pn + 12 * j);
            trn_model_options mo;
            trn_model_options_init(&mo);
            mo.collinear = 0;
            /* x0 where trn_estimate puts it for TRI_EPI (TRN_X0_CENTRE; MATCHED is SAMPSON
             * only): the start-cost check below says whether this still matches */
            double xc[4];
            if (trn_estimate_centre_x0(Pn, xc) == TRN_OK)
                mo.x0 = xc;
            double *tc = malloc(6 * n * sizeof *tc);
            if (!tc || trn_model_from_cameras(Pn, &mo, &m0) != TRN_OK ||
                !(trn_est_atlas_best(&m0, 1, &ac, &start) >= TRN_CHART_MIN_QUALITY) ||
                trn_model_to_params(&start, TRN_PARAMS_FULL, NULL, x) != TRN_OK) {
                fprintf(stderr, "n = %zu: no normal form for the start\n", n);
                return 1;
            }
            trn_est_atlas_data(&ac, n, t, tc);
            const int nfree = trn_param_map(TRN_PARAMS_MINIMAL, 0, ac.chart, idx);
            trn_estimate_options eo;
            trn_estimate_options_init(&eo);
            if (tight_iterations)
                eo.lm.function_tolerance = tight_tolerance, eo.lm.max_iterations = tight_iterations;
            bench_ceres_result cr;
            bench_estimate_ceres(n, tc, x, idx, nfree, eo.lm.max_iterations, eo.lm.function_tolerance, &cr);
            free(tc);
            ceres_run(&cr, n, u, s, Si, x, start.H, &ac, &r);
            if (r.seconds < best[2].seconds)
                best[2] = r;
            have_ceres = 1;
            { /* FULL through Ceres: trn_estimate's FULL start (the model of the same cameras, x0
               * at the centre, no normal form) on FULL's manifold */
                double xf[27];
                if (trn_model_to_params(&m0, TRN_PARAMS_FULL, NULL, xf) != TRN_OK) {
                    fprintf(stderr, "n = %zu: no FULL start\n", n);
                    return 1;
                }
                bench_estimate_ceres_full(n, t, xf, eo.lm.max_iterations, eo.lm.function_tolerance, &cr);
                ceres_run(&cr, n, u, s, Si, xf, m0.H, NULL, &r);
                if (r.seconds < best[8].seconds)
                    best[8] = r;
            }
            { /* the bundle adjustment through Ceres (trn_bundle_adjust_ceres, libtrinocular_ceres),
               * same start, in the normalised frame the estimator gives its BA (on raw pixels
               * Ceres took 3x the iterations) */
                double Pb[36], C[36], Pp[36];
                trn_lm_report rep;
                for (int j = 0; j < 3; ++j)
                    trn_la_matmul(3, 3, 4, S[j], P0 + 12 * j, Pb + 12 * j);
                const double t0 = now();
                r.status = trn_bundle_adjust_ceres(Pb, n, t, 6, NULL, C, NULL, NULL, &rep);
                r.seconds = now() - t0;
                r.iterations = rep.iterations;
                r.initial_cost = rep.initial_cost, r.final_cost = rep.final_cost;
                for (int j = 0; j < 3; ++j)
                    trn_la_matmul(3, 3, 4, Si[j], C + 12 * j, Pp + 12 * j);
                if (r.status != TRN_OK || trn_geometric_error(Pp, n, u, 6, &r.geometric_px, NULL) != TRN_OK)
                    r.geometric_px = INFINITY;
                r.rms_px = r.geometric_px;
                if (r.seconds < best[4].seconds)
                    best[4] = r;
            }
#endif
        }
        static const char *const names[9] = {"minimal", "full", "ceres", "ba", "ba_ceres", "epi_full",
                                             "samp_full", "samp_min", "ceres_full"};
        static const char *const errs[9] = {"tri-epi", "tri-epi", "tri-epi", "geometric", "geometric", "epi",
                                            "sampson", "sampson", "tri-epi"};
        for (int k = 0; k < 9; ++k) {
            if ((k == 2 || k == 4 || k == 8) && !have_ceres)
                continue;
            const run *r = &best[k];
            const double per = r->iterations > 0 ? r->seconds / r->iterations : 0.0;
            printf("{\"bench\":\"estimate\",\"error\":\"%s\",\"n\":%zu,\"solver\":\"%s\",\"status\":%d,"
                   "\"seconds\":%.6g,\"iterations\":%d,\"seconds_per_iteration\":%.6g,\"initial_cost\":%.12g,"
                   "\"final_cost\":%.12g,\"rms_px\":%.6g,\"geometric_px\":%.6g,\"isa\":\"%s\"}\n",
                   errs[k], n, names[k], r->status, r->seconds, r->iterations, per, r->initial_cost, r->final_cost, r->rms_px,
                   r->geometric_px, trn_kernel_isa());
            fprintf(stderr, "%8zu %-9s %10.3f %6d %12.3f %14.8g %10.4f %10.4f%s\n", n, names[k], 1e3 * r->seconds,
                    r->iterations, 1e9 * per / (double)n, r->final_cost, r->rms_px, r->geometric_px,
                    r->status == TRN_OK ? "" : "  (failed)");
        }
        { /* the targets: time and geometric error of SAMPSON (FULL) against BA, one run */
            const run *a = &best[6], *b = &best[3];
            printf("{\"bench\":\"estimate_sampson_vs_ba\",\"n\":%zu,\"ba_over_sampson_time\":%.3f,"
                   "\"sampson_over_ba_geometric\":%.6f}\n",
                   n, b->seconds / a->seconds, a->geometric_px / b->geometric_px);
            fprintf(stderr, "%8zu BA / Sampson: %.1fx time; Sampson's geometric error %+.2f%% of BA's\n", n,
                    b->seconds / a->seconds, 100.0 * (a->geometric_px / b->geometric_px - 1.0));
        }
        if (have_ceres) {
            ceres_ratio(n, "estimate_ratio", "ceres_over_minimal", "minimal", &best[0], &best[2]);
            ceres_ratio(n, "estimate_ratio_full", "ceres_over_full", "full", &best[1], &best[8]);
        }
        free(u), free(t);
    }
    return 0;
}
