/* The linear initialisation (trinocular/estimate.h). Oracle: the projections of the
 * synthetic scene's points — the estimated cameras must explain the data. */
#include "test_util.h"
#include "trinocular.h"
#include "estimate/full_chart.h"

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define N 20

static double max_abs(const double *v, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; ++i)
        m = fmax(m, fabs(v[i]));
    return m;
}

/* Worst epipolar and trinocular distance (px) of the data for cameras P. */
static void worst_distances(const double *P, int collinear, const double *t, size_t n, double *e, double *d)
{
    trn_model m;
    trn_model_options o;
    trn_model_options_init(&o);
    o.collinear = collinear;
    ck_assert_int_eq(trn_model_from_cameras(P, &o, &m), TRN_OK);
    static double epi[6 * 1000], tri[6 * 1000];
    const int nt = trn_model_trinocular_count(&m);
    ck_assert_int_eq(trn_model_distances(&m, n, t, 6, epi, 6, tri, (size_t)nt), TRN_OK);
    *e = max_abs(epi, 6 * n);
    *d = max_abs(tri, (size_t)nt * n);
}

START_TEST(test_noiseless_scenes)
{
    const int collinear = _i;
    double worst = 0.0;
    for (uint64_t seed = 0; seed < 30; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.collinear = collinear;
        double P[36], t[6 * N], L[36], e, d;
        ck_assert_int_eq(trn_scene_generate(&so, seed, N, P, NULL, t), TRN_OK);
        ck_assert_int_eq(trn_linear_cameras(N, t, 6, L), TRN_OK);
        for (int j = 0; j < 3; ++j)
            ck_assert_double_eq_tol(tu_norm(L + 12 * j, 12), 1.0, 1e-14);
        /* the recovered cameras explain the noiseless data: every distance < 1e-8 px */
        worst_distances(L, collinear, t, N, &e, &d);
        worst = fmax(worst, fmax(e, d));
    }
    ck_assert_double_lt(worst, 1e-8);
}
END_TEST

START_TEST(test_noisy_scenes)
{
    /* 1 px noise on 100 points: the linear cameras' epipolar distances stay at the noise level */
    for (uint64_t seed = 0; seed < 10; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36], t[6 * 100], L[36];
        ck_assert_int_eq(trn_scene_generate(&so, seed, 100, P, NULL, t), TRN_OK);
        ck_assert_int_eq(trn_linear_cameras(100, t, 6, L), TRN_OK);
        trn_model m;
        ck_assert_int_eq(trn_model_from_cameras(L, NULL, &m), TRN_OK);
        static double epi[6 * 100];
        ck_assert_int_eq(trn_model_distances(&m, 100, t, 6, epi, 6, NULL, 0), TRN_OK);
        double ss = 0.0;
        for (int i = 0; i < 600; ++i)
            ss += epi[i] * epi[i];
        const double rms = sqrt(ss / 600.0);
        ck_assert_msg(rms < 5.0, "seed %d: epipolar RMS %.3f px", (int)seed, rms); /* sqrt(2) px for the truth */
        ck_assert_double_gt(rms, 0.1);
    }
}
END_TEST

START_TEST(test_bad_input)
{
    trn_scene_options so;
    trn_scene_options_init(&so);
    double P[36], t[6 * N], L[36] = {12345.0};
    ck_assert_int_eq(trn_scene_generate(&so, 1, N, P, NULL, t), TRN_OK);
    ck_assert_int_eq(trn_linear_cameras(N, NULL, 6, L), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_linear_cameras(N, t, 6, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_linear_cameras(N, t, 5, L), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_linear_cameras(6, t, 6, L), TRN_ERR_TOO_FEW_POINTS);
    t[13] = NAN;
    ck_assert_int_eq(trn_linear_cameras(N, t, 6, L), TRN_ERR_NONFINITE);
    t[13] = INFINITY;
    ck_assert_int_eq(trn_linear_cameras(N, t, 6, L), TRN_ERR_NONFINITE);
    ck_assert_double_eq(L[0], 12345.0);
    /* the same triplet seven times, or seven copies of three: the tensor is not fixed */
    double d[6 * 7];
    for (int k = 0; k < 7; ++k)
        for (int c = 0; c < 6; ++c)
            d[6 * k + c] = t[6 * (k % 3) + c + 18];
    ck_assert_int_eq(trn_linear_cameras(7, d, 6, L), TRN_ERR_DEGENERATE);
    ck_assert_ptr_nonnull(strstr(trn_status_string(TRN_ERR_TOO_FEW_POINTS), "TOO_FEW_POINTS"));
}
END_TEST

/* ---------------------------------------------------------------- six points */

static void project6(const double *P, const double *X, double *t)
{
    for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 3; ++j) {
            double y[3];
            for (int r = 0; r < 3; ++r)
                y[r] = tu_dot(P + 12 * j + 4 * r, X + 4 * k, 4);
            t[6 * k + 2 * j] = y[0] / y[2];
            t[6 * k + 2 * j + 1] = y[1] / y[2];
        }
}

/* F12 up to scale and sign: projectively invariant, so a true solution has the truth's. */
static void unit_F12(const double *P, double F[9])
{
    trn_model m;
    ck_assert_int_eq(trn_model_from_cameras(P, NULL, &m), TRN_OK);
    ck_assert_int_eq(trn_model_fundamental(&m, 1, 2, F), TRN_OK);
    const double n = tu_norm(F, 9);
    int big = 0;
    for (int i = 1; i < 9; ++i)
        if (fabs(F[i]) > fabs(F[big]))
            big = i;
    for (int i = 0; i < 9; ++i)
        F[i] *= (F[big] < 0 ? -1.0 : 1.0) / n;
}

START_TEST(test_six_point_recovers_the_scene)
{
    for (uint64_t seed = 0; seed < 40; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = (seed % 2) ? 1.0 : 0.0;
        double P[36], X[24], t[36], C[108], Xs[72];
        int n = -1;
        ck_assert_int_eq(trn_scene_generate(&so, seed, 6, P, X, t), TRN_OK);
        ck_assert_int_eq(trn_six_point(t, 6, C, Xs, &n), TRN_OK);
        ck_assert(n >= 1 && n <= 3);
        /* minimal: every solution reproduces the six triplets, noisy or not (< 1e-8 px) */
        double worst = 0.0, t2[36];
        for (int s = 0; s < n; ++s) {
            project6(C + 36 * s, Xs + 24 * s, t2);
            for (int i = 0; i < 36; ++i)
                worst = fmax(worst, fabs(t2[i] - t[i]));
        }
        ck_assert_msg(worst < 1e-8, "seed %d: reprojection %g px", (int)seed, worst);
        if (so.noise == 0.0) { /* one of them is the truth (its F12 to 1e-8) */
            double Ft[9], best = 1e300;
            unit_F12(P, Ft);
            for (int s = 0; s < n; ++s) {
                double Fs[9], d = 0.0;
                unit_F12(C + 36 * s, Fs);
                for (int i = 0; i < 9; ++i)
                    d = fmax(d, fabs(Fs[i] - Ft[i]));
                best = fmin(best, d);
            }
            ck_assert_msg(best < 1e-8, "seed %d: no solution has the true F12 (%g)", (int)seed, best);
        }
    }
}
END_TEST

START_TEST(test_six_point_degenerate)
{
    trn_rng rng;
    trn_rng_seed(&rng, 99);
    for (uint64_t seed = 0; seed < 30; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        double P[36], X[24], t[36], C[108];
        int n = -1;
        ck_assert_int_eq(trn_scene_generate(&so, seed, 6, P, X, t), TRN_OK);
        /* four coplanar points: point q moved into the plane of three others */
        int idx[6] = {0, 1, 2, 3, 4, 5};
        for (int i = 5; i > 0; --i) { /* a random quadruple */
            const int j = (int)(trn_rng_uniform(&rng) * (i + 1));
            const int tmp = idx[i];
            idx[i] = idx[j], idx[j] = tmp;
        }
        double w[3] = {0.2 + trn_rng_uniform(&rng), 0.2 + trn_rng_uniform(&rng), 0.2 + trn_rng_uniform(&rng)};
        const double sw = w[0] + w[1] + w[2];
        double Xc[24];
        memcpy(Xc, X, sizeof Xc);
        for (int c = 0; c < 4; ++c)
            Xc[4 * idx[3] + c] = (w[0] * X[4 * idx[0] + c] + w[1] * X[4 * idx[1] + c] + w[2] * X[4 * idx[2] + c]) / sw;
        project6(P, Xc, t);
        ck_assert_int_eq(trn_six_point(t, 6, C, NULL, &n), TRN_ERR_DEGENERATE);
        /* three collinear image points in view 2 */
        project6(P, X, t);
        t[6 * 2 + 2] = 0.5 * (t[6 * 0 + 2] + t[6 * 1 + 2]);
        t[6 * 2 + 3] = 0.5 * (t[6 * 0 + 3] + t[6 * 1 + 3]);
        ck_assert_int_eq(trn_six_point(t, 6, C, NULL, &n), TRN_ERR_DEGENERATE);
    }
    double t[36] = {0}, C[108];
    int n;
    ck_assert_int_eq(trn_six_point(NULL, 6, C, NULL, &n), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_six_point(t, 5, C, NULL, &n), TRN_ERR_BAD_STRIDE);
    t[7] = NAN;
    ck_assert_int_eq(trn_six_point(t, 6, C, NULL, &n), TRN_ERR_NONFINITE);
    t[7] = 0.0;
    ck_assert_int_eq(trn_six_point(t, 6, C, NULL, &n), TRN_ERR_DEGENERATE); /* all points equal */
}
END_TEST

/* ---------------------------------------------------------------- RANSAC */

START_TEST(test_ransac_with_outliers)
{
    enum { M = 200 };
    static double t[6 * M];
    for (uint64_t seed = 0; seed < 5; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 0.5;
        double P[36];
        ck_assert_int_eq(trn_scene_generate(&so, seed, M, P, NULL, t), TRN_OK);
        trn_rng rng;
        trn_rng_seed(&rng, 1000 + seed);
        unsigned char truth[M];
        for (int k = 0; k < M; ++k) { /* 30% outliers: image 3 replaced by a random point */
            truth[k] = trn_rng_uniform(&rng) >= 0.3;
            if (!truth[k]) {
                t[6 * k + 4] = 500.0 * trn_rng_uniform(&rng);
                t[6 * k + 5] = 500.0 * trn_rng_uniform(&rng);
            }
        }
        trn_ransac_options o;
        trn_ransac_options_init(&o);
        o.seed = seed;
        double C[36], C2[36];
        unsigned char in[M], in2[M];
        trn_ransac_report rep;
        ck_assert_int_eq(trn_ransac_six_point(M, t, 6, &o, C, in, &rep), TRN_OK);
        /* the reference: the triplets the true cameras accept at the threshold RANSAC ended
         * with (the first-order distance, from the data: 3.58 sigma, sigma 0.5 here) */
        ck_assert(rep.threshold >= 0.05 && rep.threshold <= o.max_threshold);
        ck_assert_msg(rep.noise > 0.3 && rep.noise < 1.0, "seed %d: noise %g px (0.5 px)", (int)seed, rep.noise);
        trn_model mt;
        ck_assert_int_eq(trn_model_from_cameras(P, NULL, &mt), TRN_OK);
        static double rs[3 * M];
        ck_assert_int_eq(trn_residuals(&mt, TRN_ERROR_SAMPSON, M, t, 6, rs, 3), TRN_OK);
        int tp = 0, fp = 0, ninl = 0, ref = 0;
        for (int k = 0; k < M; ++k) {
            const double d2 = rs[3 * k] * rs[3 * k] + rs[3 * k + 1] * rs[3 * k + 1] + rs[3 * k + 2] * rs[3 * k + 2];
            ref += d2 <= rep.threshold * rep.threshold && truth[k];
            ninl += truth[k];
            tp += in[k] && truth[k];
            fp += in[k] && !truth[k];
        }
        /* >= 90% of what the true cameras accept (the LO-refitted linear cameras are not the
         * optimum), no more than 1% of the outliers (a random point can land within the
         * threshold of the true manifold) */
        ck_assert_msg(tp >= 0.90 * ref, "seed %d: %d inliers, the truth accepts %d of %d", (int)seed, tp, ref, ninl);
        ck_assert_msg(fp <= 0.01 * (M - ninl) + 1, "seed %d: %d outliers accepted", (int)seed, fp);
        ck_assert_uint_eq(rep.inliers, (size_t)(tp + fp));
        ck_assert_int_le(rep.iterations, o.max_iterations);
        /* deterministic for a seed */
        ck_assert_int_eq(trn_ransac_six_point(M, t, 6, &o, C2, in2, NULL), TRN_OK);
        ck_assert_int_eq(memcmp(C, C2, sizeof C), 0);
        ck_assert_int_eq(memcmp(in, in2, sizeof in), 0);
    }
}
END_TEST

START_TEST(test_ransac_bad_input)
{
    double t[6 * 20], C[36] = {12345.0};
    trn_scene_options so;
    trn_scene_options_init(&so);
    double P[36];
    ck_assert_int_eq(trn_scene_generate(&so, 1, 20, P, NULL, t), TRN_OK);
    trn_ransac_options o;
    trn_ransac_options_init(&o);
    ck_assert_int_eq(trn_ransac_six_point(5, t, 6, &o, C, NULL, NULL), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_ransac_six_point(20, NULL, 6, &o, C, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ransac_six_point(20, t, 4, &o, C, NULL, NULL), TRN_ERR_BAD_STRIDE);
    o.threshold = -1.0; /* 0 is "from the data" */
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_ransac_options_init(&o);
    o.max_threshold = 0.0;
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_ransac_options_init(&o);
    o.min_inlier_ratio = 1.5;
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_ransac_options_init(&o);
    o.threshold = NAN;
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_ransac_options_init(&o);
    o.confidence = 1.0;
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_ransac_options_init(&o);
    t[11] = NAN;
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, NULL), TRN_ERR_NONFINITE);
    /* every image point on one line: every sample is degenerate, no model */
    for (int k = 0; k < 20; ++k)
        for (int j = 0; j < 3; ++j)
            t[6 * k + 2 * j] = 10.0 * k, t[6 * k + 2 * j + 1] = 3.0 * k + j;
    trn_ransac_report rep;
    o.max_iterations = 50;
    ck_assert_int_eq(trn_ransac_six_point(20, t, 6, &o, C, NULL, &rep), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(rep.degenerate, rep.iterations);
    ck_assert_double_eq(C[0], 12345.0);
}
END_TEST

/* ---------------------------------------------------------------- the estimator */

/* The estimator's defaults with the linear start. */
/* The paper's error (TRI_EPI, x0 at the centre) from the linear start: this suite pins the
 * paper's estimator; the default error (SAMPSON) has tests/test_sampson.c. */
static trn_estimate_options linear_start(void)
{
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    o.init = TRN_INIT_LINEAR;
    o.error = TRN_ERROR_TRI_EPI;
    o.x0 = TRN_X0_CENTRE;
    return o;
}

/* A scene of N points (asserting that it was generated). */
static void scene(uint64_t seed, int collinear, double noise, double P[36], double t[6 * N])
{
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.collinear = collinear;
    so.noise = noise;
    ck_assert_int_eq(trn_scene_generate(&so, seed, N, P, NULL, t), TRN_OK);
}


START_TEST(test_estimate_noiseless)
{
    /* both pinhole kinds, both parameterisations, trinocular-epipolar error, linear start:
     * every distance of the data below 1e-8 px */
    const int collinear = _i;
    for (int params = 0; params <= 1; ++params)
        for (uint64_t seed = 0; seed < 10; ++seed) {
            double P[36], t[6 * N], e, d;
            scene(seed, collinear, 0.0, P, t);
            trn_estimate_options o = linear_start();
            o.params = params;
            o.pinholes = collinear;
            trn_estimate_result r;
            r.inliers = NULL;
            ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
            ck_assert_int_eq(r.collinear, collinear);
            ck_assert_int_eq(r.table_count, collinear ? 12 : 9);
            /* the recovered cameras (with the default x0: the distances of the minimal fit's own
             * x0 are as exact but less well conditioned) */
            worst_distances(r.cameras, collinear, t, N, &e, &d);
            ck_assert_msg(e < 1e-8 && d < 1e-8, "collinear=%d params=%d seed=%d: %g %g px", collinear, params,
                          (int)seed, e, d);
        }
}
END_TEST

START_TEST(test_estimate_noisy_minimal)
{
    /* 1 px noise on 20 points: the trinocular-epipolar refinement (MINIMAL, linear start)
     * lowers the error of the initial estimate on every seed */
    for (uint64_t seed = 0; seed < 20; ++seed) {
        double P[36], t[6 * N];
        scene(seed, 0, 1.0, P, t);
        trn_estimate_options o = linear_start();
        o.params = TRN_PARAMS_MINIMAL;
        trn_estimate_result r;
        r.inliers = NULL;
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
        ck_assert_double_le(r.report.final_cost, r.report.initial_cost);
        ck_assert_msg(r.final_rms <= r.initial_rms, "seed %d: %g -> %g px", (int)seed, r.initial_rms, r.final_rms);
        ck_assert_int_ne(r.report.termination, TRN_LM_NUMERICAL_FAILURE);
    }
}
END_TEST

START_TEST(test_estimate_epi_full_equals_minimal)
{
    /* The epipolar error does not see x0: from the same linear start FULL and MINIMAL
     * minimise the same function and reach the same cost, 1e-9 relative (measured: 5e-14
     * over 100 non-collinear seeds and at n = 1000; 20 collinear seeds here agree to 1e-13,
     * while over 100 collinear seeds 3 linear starts at 50-120 px RMS end in different local
     * minima, one of them FULL's). 1 px noise on 20 points, function tolerance 1e-14. FULL
     * steps in the tangent space off the gauge and x0 orbits (see estimate.h); MINIMAL over
     * the atlas of normal forms, leaving a chart that degrades (before the atlas, with the
     * 27 column charts of the normalised frame, MINIMAL ended 0.2-37% above FULL on 8 of
     * these 20 non-collinear seeds). */
    const int collinear = _i;
    int recharted = 0;
    for (uint64_t seed = 0; seed < 20; ++seed) {
        double P[36], t[6 * N], cost[2];
        int term[2], charts = 0;
        scene(seed, collinear, 1.0, P, t);
        for (int params = 0; params <= 1; ++params) {
            trn_estimate_options o = linear_start();
            o.error = TRN_ERROR_EPI;
            o.params = params;
            o.pinholes = collinear;
            o.lm.function_tolerance = 1e-14;
            o.lm.max_iterations = 1000;
            trn_estimate_result r;
            r.inliers = NULL;
            ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
            cost[params] = r.report.final_cost;
            term[params] = r.report.termination;
            ck_assert_int_eq(r.collinear, collinear);
            if (params == TRN_PARAMS_MINIMAL)
                charts = r.charts;
            else
                ck_assert_int_eq(r.charts, 0);
        }
        ck_assert_msg(term[0] <= TRN_LM_CONVERGED_PARAMETER && term[1] <= TRN_LM_CONVERGED_PARAMETER,
                      "seed %d: terminations FULL %d MINIMAL %d", (int)seed, term[0], term[1]);
        const double rel = (cost[TRN_PARAMS_MINIMAL] - cost[TRN_PARAMS_FULL]) / cost[TRN_PARAMS_FULL];
        ck_assert_msg(fabs(rel) < 1e-9, "seed %d: FULL %.15g MINIMAL %.15g", (int)seed, cost[0], cost[1]);
        ck_assert_int_ge(charts, 1);
        recharted += charts > 1;
    }
    /* the re-charting path ran (measured: 3 of 20 non-collinear seeds; none collinear) */
    if (!collinear)
        ck_assert_int_ge(recharted, 1);
}
END_TEST

START_TEST(test_estimate_minimal_keeps_x0)
{
    /* TRI_EPI (which sees x0), non-collinear pinholes: MINIMAL starts in a chart whose
     * normal form keeps x0 where options.x0 put it (estimate/atlas.h), so its start is
     * FULL's: the same initial cost and table (normalised units; measured to 8e-13), for
     * both x0 choices. (SAMPSON is not compared: FULL moves its x0 along the orbits to the
     * balanced representative, as for EPI.) The fits then differ: each moves x0 with the
     * cameras its own way. */
    for (uint64_t seed = 0; seed < 10; ++seed) {
        double P[36], t[6 * N];
        scene(seed, 0, 1.0, P, t);
        for (int x0 = 0; x0 < 2; ++x0) {
            trn_estimate_result r[2];
            for (int params = 0; params <= 1; ++params) {
                trn_estimate_options o = linear_start();
                o.x0 = x0 ? TRN_X0_INFINITY : TRN_X0_CENTRE;
                o.params = params;
                o.pinholes = TRN_PINHOLES_NONCOLLINEAR;
                o.x0_motion = TRN_X0_HELD; /* one fit from that x0 (AUTO's FULL also tries others) */
                o.lm.max_iterations = 1; /* the start is what is compared */
                r[params].inliers = NULL;
                ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r[params]), TRN_OK);
            }
            ck_assert_int_eq(r[1].charts, 1);
            const double c0 = r[0].report.initial_cost, c1 = r[1].report.initial_cost;
            ck_assert_msg(fabs(c1 - c0) <= 1e-10 * c0, "seed %d x0 %d: %.17g vs %.17g", (int)seed, x0, c0, c1);
            for (int k = 0; k < r[0].table_count; ++k)
                ck_assert_double_eq_tol(r[1].initial_table[k], r[0].initial_table[k], 1e-9 * (1.0 + r[0].initial_table[k]));
        }
    }
}
END_TEST

START_TEST(test_estimate_full_tri_epi)
{
    /* FULL on the trinocular-epipolar error, 1 px noise on 20 points, both pinhole kinds,
     * 20 seeds each: a result lowers the error of its start, or the fit is refused as
     * degenerate (the iterate crept towards degenerate cameras). With x0 at the scene's
     * centre (the default) measured 0 of 40 refused per pinhole kind (x0 at infinity:
     * 5 of 40 non-collinear): at most 2 of the 40 here, whatever the ISA's rounding. */
    int refused = 0;
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (uint64_t seed = 0; seed < 20; ++seed) {
            double P[36], t[6 * N];
            scene(seed, collinear, 1.0, P, t);
            trn_estimate_options o = linear_start();
            o.params = TRN_PARAMS_FULL;
            o.pinholes = collinear;
            trn_estimate_result r;
            r.inliers = NULL;
            const trn_status st = trn_estimate(N, t, 6, &o, &r);
            if (st == TRN_ERR_DEGENERATE) {
                ++refused;
                continue;
            }
            ck_assert_int_eq(st, TRN_OK);
            ck_assert_msg(r.final_rms <= r.initial_rms, "collinear %d seed %d: %g -> %g px", collinear, (int)seed,
                          r.initial_rms, r.final_rms);
            ck_assert_int_ne(r.report.termination, TRN_LM_NUMERICAL_FAILURE);
        }
    ck_assert_int_le(refused, 2);
}
END_TEST

/* Determinism: with one ISA the same input and options give bit-identical
 * results run after run. Across ISAs the kernels round differently (FMA, the order of the
 * fused sums) and the LM path changes by rounding; the cameras also move along the
 * projective gauge, which no error sees (measured: unit-norm cameras differ by 6e-6 -
 * 2e-5 between scalar and sse2 / avx2 / avx512). What is bounded is what the fit
 * means: the three fundamental matrices of the cameras (gauge-free) and the residual
 * RMS. Measured (printed on stderr): F sines 1.6e-7 - 6.8e-7, relative RMS differences
 * 1.5e-6 - 2.0e-6 (the LM stops on its tolerances, not at the rounding floor); bounds here
 * 1e-5 and 1e-4. */
static double f_sine(const double *a, const double *b)
{
    const double c = tu_abs_cos(a, b, 9);
    return sqrt(fmax(0.0, 1.0 - c * c));
}

START_TEST(test_estimate_deterministic_across_isas)
{
    double P[36], t[6 * N];
    scene(3, 0, 0.5, P, t);
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    char list[128];
    snprintf(list, sizeof list, "%s", trn_kernel_isa_list());
    const char *names[8];
    int count = 0;
    names[count++] = "scalar";
    for (char *w = strtok(list, " "); w && count < 8; w = strtok(NULL, " "))
        if (strcmp(w, "scalar") != 0)
            names[count++] = w;
    double refF[3][9], ref_rms = 0.0, worst_f = 0.0, worst_rms = 0.0;
    int have_ref = 0;
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < count; ++k) {
        if (!trn_kernel_isa_available(names[k]))
            continue;
        ck_assert_int_eq(trn_kernel_force_isa(names[k]), TRN_OK);
        trn_estimate_result a, b;
        a.inliers = b.inliers = NULL;
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &a), TRN_OK);
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &b), TRN_OK);
        ck_assert_msg(memcmp(a.cameras, b.cameras, sizeof a.cameras) == 0, "%s: two runs differ", names[k]);
        ck_assert_int_eq(a.report.iterations, b.report.iterations);
        double F[3][9];
        for (int q = 0; q < 3; ++q)
            tu_fundamental_from_cameras(a.cameras + 12 * pairs[q][0], a.cameras + 12 * pairs[q][1], F[q]);
        if (!have_ref) {
            memcpy(refF, F, sizeof refF);
            ref_rms = a.final_rms;
            have_ref = 1;
            continue;
        }
        double df = 0.0;
        for (int q = 0; q < 3; ++q)
            df = fmax(df, f_sine(F[q], refF[q]));
        const double dr = fabs(a.final_rms - ref_rms) / ref_rms;
        fprintf(stderr, "isa %s vs scalar: F sine %.2e, relative RMS difference %.2e\n", names[k], df, dr);
        worst_f = fmax(worst_f, df);
        worst_rms = fmax(worst_rms, dr);
    }
    ck_assert_int_eq(trn_kernel_force_isa("auto"), TRN_OK);
    ck_assert_int_eq(have_ref, 1);
    ck_assert_double_le(worst_f, 1e-5);
    ck_assert_double_le(worst_rms, 1e-4);
}
END_TEST

START_TEST(test_estimate_geometric_error)
{
    /* The geometric error (Eq. 15, trn_geometric_error) of the fits, 1 px noise on 20
     * points, linear start, 18 seeds, non-collinear: EPI FULL stays below 1.2 px on every
     * seed (measured 0.71-1.04 px) and lowers the start's mean (measured 2.12 -> 0.86 px;
     * not on every seed: seed 15 starts at 0.84 and ends at 0.89, the epipolar minimiser is
     * not the geometric one); two noiseless seeds reach < 1e-8 px. (TRI_EPI: see
     * docs/estimate.md.) */
    double sum0 = 0.0, sum = 0.0;
    for (uint64_t seed = 0; seed < 20; ++seed) {
        double P[36], t[6 * N], g0, g;
        scene(seed, 0, seed < 18 ? 1.0 : 0.0, P, t);
        trn_estimate_options o = linear_start();
        o.error = TRN_ERROR_EPI;
        ck_assert_int_eq(o.params, TRN_PARAMS_FULL); /* the default */
        trn_estimate_result r;
        r.inliers = NULL;
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
        ck_assert_int_eq(trn_geometric_error(r.initial_cameras, N, t, 6, &g0, NULL), TRN_OK);
        ck_assert_int_eq(trn_geometric_error(r.cameras, N, t, 6, &g, NULL), TRN_OK);
        if (seed < 18) {
            ck_assert_msg(g < 1.2, "seed %d: %g -> %g px", (int)seed, g0, g);
            sum0 += g0, sum += g;
        } else {
            ck_assert_msg(g < 1e-8, "seed %d: noiseless %g px", (int)seed, g);
        }
    }
    ck_assert_msg(sum < 0.8 * sum0, "mean %g -> %g px", sum0 / 18.0, sum / 18.0);
}
END_TEST

START_TEST(test_estimate_geometric)
{
    /* error GEOMETRIC = the bundle adjustment from the estimator's start: 1 px noise on 20
     * points, 10 seeds per pinhole kind; its final_rms is the geometric error of its
     * cameras (Eq. 15) and never above the EPI or TRI_EPI fits' from the same start (the
     * collinear case caught cameras forced back to collinear pinholes after the
     * adjustment); a loss is refused. */
    for (uint64_t seed = 0; seed < 20; ++seed) {
        double P[36], t[6 * N], g[3];
        const int collinear = seed >= 10;
        scene(seed, collinear, 1.0, P, t);
        for (int e = 0; e < 3; ++e) {
            trn_estimate_options o = linear_start();
            o.pinholes = collinear;
            o.error = e == 0 ? TRN_ERROR_GEOMETRIC : e == 1 ? TRN_ERROR_EPI : TRN_ERROR_TRI_EPI;
            trn_estimate_result r;
            r.inliers = NULL;
            ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
            ck_assert_int_eq(trn_geometric_error(r.cameras, N, t, 6, &g[e], NULL), TRN_OK);
            if (e == 0) {
                ck_assert_double_eq_tol(r.final_rms, g[0], 1e-9 * g[0]);
                ck_assert_double_le(r.final_rms, r.initial_rms);
                ck_assert_int_le(r.report.termination, TRN_LM_CONVERGED_PARAMETER);
            }
        }
        ck_assert_msg(g[0] <= g[1] * (1 + 1e-9) && g[0] <= g[2] * (1 + 1e-9), "seed %d: BA %g EPI %g TRI_EPI %g",
                      (int)seed, g[0], g[1], g[2]);
    }
    double P[36], t[6 * N];
    scene(1, 0, 1.0, P, t);
    trn_estimate_options o = linear_start();
    o.error = TRN_ERROR_GEOMETRIC;
    o.loss = TRN_LOSS_HUBER;
    trn_estimate_result r;
    r.inliers = NULL;
    ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
}
END_TEST

/* Mean of the trinocular columns of a collinear result's table (px). */
static double mean_trinocular(const trn_estimate_result *r)
{
    double sum = 0.0;
    for (int k = 0; k < r->table_count; ++k)
        if (trn_table_column_name(1, k)[0] == 'T')
            sum += r->table[k];
    return sum / 6.0;
}

/* FULL's retraction with x0 held (EPI, SAMPSON) is a projection: retracting a retracted
 * point leaves it where it is. Once the gauge balance's block scales undid part of the x0
 * balance, each retraction moved the point by up to 1e-8, and SAMPSON's LM spent its tail
 * in that drift of the cost (docs/speed.md). Random rows, both pinhole kinds, far from the
 * balanced gauge (norms 0.1-10) and near it. */
START_TEST(test_full_retraction_is_a_projection)
{
    unsigned x = 4242u;
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (int trial = 0; trial < 40; ++trial) {
            double p[27], q[27];
            const double scale = trial % 2 ? 1.0 : pow(10.0, (double)(trial % 5) - 2.0);
            for (int i = 0; i < 27; ++i) {
                x = x * 1103515245u + 12345u;
                p[i] = scale * ((double)(x >> 8) / 16777216.0 - 0.5) * (i < 9 ? 3.0 : 1.0);
            }
            ck_assert_int_eq(trn_est_full_retract(p, collinear, 1), TRN_OK);
            memcpy(q, p, sizeof q);
            ck_assert_int_eq(trn_est_full_retract(q, collinear, 1), TRN_OK);
            double moved = 0.0, size = 0.0;
            for (int i = 0; i < 27; ++i)
                moved = fmax(moved, fabs(q[i] - p[i])), size = fmax(size, fabs(p[i]));
            ck_assert_msg(moved <= 1e-14 * size, "collinear %d trial %d: moved %g", collinear, trial, moved / size);
        }
}
END_TEST

START_TEST(test_estimate_collinear_epi_vs_tri)
{
    /* collinear pinholes, 1 px noise: an epipolar fit leaves larger trinocular distances
     * (the epipolar error does not see pi21, pi12, omega3 and x0), the trinocular-epipolar
     * one does not. Measured over these seeds, mean trinocular distance, EPI / TRI_EPI:
     * FULL 1.5-13.3 / 1.2-1.9 px (ratio 1.15-8.7, 3.4 overall; where EPI leaves x0 is
     * arbitrary, so the smallest ratio moves with rounding: 1.21 with AVX2, 1.15 with
     * SSE2 on seed 4, 1.6 before the x0 balance was made a projection,
     * trn_est_full_retract; hence a per-seed bound of 1.05 and the overall one of 2),
     * MINIMAL 2.1-9.5 / 1.2-1.8 px
     * (ratio 1.4-5.4, 3.1 overall; x0 and x3 where its chart puts them, so these move with
     * the atlas). Before MINIMAL's atlas of charts (x0 where a poorly conditioned chart put
     * it) MINIMAL's EPI fits left 8-818 px. */
    const int params = _i;
    double sum_epi = 0.0, sum_tri = 0.0;
    for (uint64_t seed = 0; seed < 8; ++seed) {
        double P[36], t[6 * N];
        scene(seed, 1, 1.0, P, t);
        trn_estimate_options o = linear_start();
        o.pinholes = TRN_PINHOLES_COLLINEAR;
        o.params = params;
        trn_estimate_result tri, epi;
        tri.inliers = epi.inliers = NULL;
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &tri), TRN_OK);
        o.error = TRN_ERROR_EPI;
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &epi), TRN_OK);
        ck_assert_int_eq(tri.collinear, 1);
        ck_assert_double_lt(mean_trinocular(&tri), 4.0);
        ck_assert_msg(mean_trinocular(&epi) > 1.05 * mean_trinocular(&tri), "seed %d: EPI %g px, TRI_EPI %g px",
                      (int)seed, mean_trinocular(&epi), mean_trinocular(&tri));
        sum_epi += mean_trinocular(&epi), sum_tri += mean_trinocular(&tri);
    }
    ck_assert_double_gt(sum_epi, 2.0 * sum_tri);
}
END_TEST

START_TEST(test_epi_blind_rows_collinear)
{
    /* Collinear pinholes: the epipolar error (F12, F13, F23 of PHT Prop. 6) does not see
     * pi21, pi12 or omega3, so an EPI fit holds them where the start put them: their
     * Jacobian columns (FULL order: 0-2, 9-11, 18-20) are exactly zero for EPI and not for
     * TRI_EPI, whose trilinearities use them. */
    double P[36], t[6 * N];
    scene(2, 1, 1.0, P, t);
    trn_model_options mo;
    trn_model_options_init(&mo);
    mo.collinear = 1;
    trn_model m;
    ck_assert_int_eq(trn_model_from_cameras(P, &mo, &m), TRN_OK);
    static double r[12 * N], J[12 * N * 27];
    for (int error = 0; error < 2; ++error) {
        const int e = error ? TRN_ERROR_EPI : TRN_ERROR_TRI_EPI, k = trn_residual_count(&m, e);
        ck_assert_int_eq(trn_residuals_jacobian(&m, e, TRN_PARAMS_FULL, NULL, N, t, 6, r, J), TRN_OK);
        for (int c = 0; c < 27; ++c) {
            double col = 0.0;
            for (int i = 0; i < k * N; ++i)
                col = fmax(col, fabs(J[27 * i + c]));
            const int blind = c < 3 || (c >= 9 && c < 12) || (c >= 18 && c < 21);
            if (error && blind)
                ck_assert_msg(col == 0.0, "EPI column %d: %g", c, col);
            else
                ck_assert_msg(col > 1e-6, "%s column %d: %g", error ? "EPI" : "TRI_EPI", c, col);
        }
    }
}
END_TEST

START_TEST(test_estimate_ransac_and_bad_input)
{
    enum { M = 100 };
    static double t[6 * M];
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 0.5;
    double P[36];
    ck_assert_int_eq(trn_scene_generate(&so, 3, M, P, NULL, t), TRN_OK);
    for (int k = 0; k < M; k += 5) /* 20% outliers */
        t[6 * k + 4] += 60.0, t[6 * k + 5] -= 45.0;
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    unsigned char in[M];
    trn_estimate_result r;
    r.inliers = in;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_OK);
    int out_in = 0, count = 0;
    for (int k = 0; k < M; ++k) {
        out_in += (k % 5 == 0) && in[k];
        count += in[k];
    }
    ck_assert_int_eq(out_in, 0); /* no outlier used by the fit */
    ck_assert_uint_eq(r.inlier_count, (size_t)count);
    ck_assert_int_gt(r.ransac.iterations, 0);
    ck_assert_double_le(r.report.final_cost, r.report.initial_cost);
    /* bad input */
    r.inliers = NULL;
    ck_assert_int_eq(trn_estimate(M, NULL, 6, &o, &r), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_estimate(5, t, 6, &o, &r), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_estimate(M, t, 5, &o, &r), TRN_ERR_BAD_STRIDE);
    o.init = TRN_INIT_GIVEN;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
    trn_estimate_options_init(&o);
    o.error = 9;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
    trn_estimate_options_init(&o);
    o.x0 = 3;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
    /* x0_motion: -1..1; FREE needs FULL (MINIMAL's normal form fixes x0) */
    const int bad_motions[2] = {-2, 2};
    for (int k = 0; k < 2; ++k) {
        trn_estimate_options_init(&o);
        o.x0_motion = bad_motions[k];
        ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
    }
    trn_estimate_options_init(&o);
    o.x0_motion = TRN_X0_FREE;
    o.params = TRN_PARAMS_MINIMAL;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
    /* a loss needs a finite scale > 0 (was accepted, ending in a numerical failure) */
    const double bad_scales[3] = {-1.0, 0.0, NAN};
    for (int k = 0; k < 3; ++k) {
        trn_estimate_options_init(&o);
        o.loss = k == 2 ? TRN_LOSS_CAUCHY : TRN_LOSS_HUBER;
        o.loss_scale = bad_scales[k];
        ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
    }
    double Pnan[36];
    for (int i = 0; i < 36; ++i)
        Pnan[i] = i % 5 == 0 ? 1.0 : 0.0;
    Pnan[7] = NAN;
    trn_estimate_options_init(&o);
    o.init = TRN_INIT_GIVEN;
    o.cameras = Pnan;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_NONFINITE);
    trn_estimate_options_init(&o);
    t[17] = NAN;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_NONFINITE);
    /* all image points on one line: RANSAC finds no model */
    for (int k = 0; k < M; ++k)
        for (int j = 0; j < 3; ++j)
            t[6 * k + 2 * j] = 3.0 * k, t[6 * k + 2 * j + 1] = 2.0 * k + 7.0 * j;
    o.ransac.max_iterations = 50;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_DEGENERATE);
    /* duplicated triplets: the linear start is not fixed */
    for (int k = 0; k < M; ++k)
        memcpy(t + 6 * k, t, 6 * sizeof(double));
    o.init = TRN_INIT_LINEAR;
    ck_assert_int_eq(trn_estimate(M, t, 6, &o, &r), TRN_ERR_DEGENERATE);
    ck_assert_str_eq(trn_table_column_name(0, 2), "Tr1");
    ck_assert_str_eq(trn_table_column_name(1, 3), "Tr1B");
    ck_assert_str_eq(trn_table_column_name(0, 9), "unknown");
}
END_TEST

int main(void)
{
    Suite *s = suite_create("estimate");
    TCase *t = tcase_create("linear");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, test_noiseless_scenes, 0, 2);
    tcase_add_test(t, test_noisy_scenes);
    tcase_add_test(t, test_bad_input);
    tcase_add_test(t, test_six_point_recovers_the_scene);
    tcase_add_test(t, test_six_point_degenerate);
    tcase_add_test(t, test_ransac_with_outliers);
    tcase_add_test(t, test_ransac_bad_input);
    tcase_add_loop_test(t, test_estimate_noiseless, 0, 2);
    tcase_add_test(t, test_estimate_noisy_minimal);
    tcase_add_loop_test(t, test_estimate_epi_full_equals_minimal, 0, 2);
    tcase_add_test(t, test_estimate_minimal_keeps_x0);
    tcase_add_test(t, test_estimate_full_tri_epi);
    tcase_add_test(t, test_estimate_geometric_error);
    tcase_add_test(t, test_estimate_geometric);
    tcase_add_test(t, test_estimate_deterministic_across_isas);
    tcase_add_loop_test(t, test_estimate_collinear_epi_vs_tri, 0, 2);
    tcase_add_test(t, test_full_retraction_is_a_projection);
    tcase_add_test(t, test_epi_blind_rows_collinear);
    tcase_add_test(t, test_estimate_ransac_and_bad_input);
    suite_add_tcase(s, t);
    return tu_run(s);
}
