/* The first-order (Sampson) error, TRN_ERROR_SAMPSON (trinocular/residual.h, res_sampson)
 * and trn_sampson_correct. Oracles: the optimal triangulation of trinocular/triangulate.h
 * (the geometric error the first-order one approximates), Richardson-extrapolated central
 * differences for the Jacobian, bundle adjustment (and, collinear, the true cameras) for
 * the estimator. The fused normal equations are checked with the other errors'
 * (test_kernels.c), the SIMD tables against the scalar one in test_kernels_isa.c. */
#include "test_util.h"
#include "trinocular.h"

#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXN 1000

static double g_t[6 * MAXN], g_t0[6 * MAXN], g_r[3 * MAXN], g_r1[3 * MAXN], g_c[6 * MAXN];
static char g_initial[16];

typedef struct sscene {
    double P[36];
    trn_model m;
} sscene;

/* n triplets with noise sigma px in g_t, the same noiseless in g_t0. */
static void make(int collinear, double slab, uint64_t seed, size_t n, double sigma, sscene *s)
{
    trn_scene_options o;
    trn_scene_options_init(&o);
    o.collinear = collinear;
    o.slab = slab;
    ck_assert_int_eq(trn_scene_generate(&o, seed, n, s->P, NULL, g_t0), TRN_OK);
    o.noise = sigma;
    ck_assert_int_eq(trn_scene_generate(&o, seed, n, s->P, NULL, g_t), TRN_OK);
    ck_assert_int_eq(trn_model_from_cameras(s->P, NULL, &s->m), TRN_OK);
}


/* On exactly corresponding triplets every residual vanishes (pixel data, 500 px images:
 * 1e-8 px; measured 1e-13 to 1.1e-9, the slabs' whitening amplifying rounding most). */
START_TEST(test_noiseless_zero)
{
    static const double slabs[3] = {-1.0, 0.3, 0.03};
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (int k = 0; k < 3; ++k) {
            if (collinear && k)
                continue;
            sscene s;
            make(collinear, slabs[k], 11 + (uint64_t)k, 200, 0.0, &s);
            ck_assert_int_eq(trn_residual_count(&s.m, TRN_ERROR_SAMPSON), 3);
            ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, 200, g_t0, 6, g_r, 3), TRN_OK);
            double worst = 0.0;
            for (int i = 0; i < 600; ++i)
                worst = fmax(worst, fabs(g_r[i]));
            ck_assert_msg(worst <= 1e-8, "collinear=%d slab=%g: max |r| %g px", collinear, slabs[k], worst);
        }
}
END_TEST

/* |r|^2 approximates the triplet's squared geometric distance (3 delta of Eq. 15 per
 * point, from the optimal triangulation) to first order: at 0.05 px of noise within 1%
 * for every triplet of general scenes and slabs; collinear pinholes (the variety is more
 * curved near the baseline) at 0.005 px, median within 0.1%, every triplet within 5%. */
START_TEST(test_first_order_geometric)
{
    static double X[4 * MAXN], delta[MAXN];
    const size_t n = 300;
    for (int c = 0; c < 3; ++c) {
        const int collinear = c == 2;
        const double sigma = collinear ? 0.005 : 0.05;
        sscene s;
        make(collinear, c == 1 ? 0.1 : -1.0, 40 + (uint64_t)c, n, sigma, &s);
        ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, n, g_t, 6, g_r, 3), TRN_OK);
        ck_assert_int_eq(trn_triangulate(s.P, n, g_t, 6, X, delta), TRN_OK);
        double worst = 0.0, ratio[MAXN];
        for (size_t k = 0; k < n; ++k) {
            const double s2 = g_r[3 * k] * g_r[3 * k] + g_r[3 * k + 1] * g_r[3 * k + 1] + g_r[3 * k + 2] * g_r[3 * k + 2];
            ratio[k] = s2 / delta[k];
            worst = fmax(worst, fabs(ratio[k] - 1.0));
        }
        /* median by selection sort of the first half (n is small) */
        for (size_t i = 0; i <= n / 2; ++i)
            for (size_t j = i + 1; j < n; ++j)
                if (ratio[j] < ratio[i]) {
                    const double tmp = ratio[i];
                    ratio[i] = ratio[j], ratio[j] = tmp;
                }
        const double median = ratio[n / 2];
        if (collinear) {
            ck_assert_msg(fabs(median - 1.0) <= 1e-3, "collinear: median ratio %.6f", median);
            ck_assert_msg(worst <= 0.05, "collinear: worst ratio off by %g", worst);
        } else {
            ck_assert_msg(worst <= 0.01, "case %d: worst ratio off by %g", c, worst);
        }
    }
}
END_TEST

static void shifted(const trn_model *m, int c, double h, size_t n, double *r)
{
    double p[27];
    trn_model mm;
    ck_assert_int_eq(trn_model_to_params(m, TRN_PARAMS_FULL, NULL, p), TRN_OK);
    p[c] += h;
    ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_FULL, m->collinear, NULL, p, m->H, &mm), TRN_OK);
    ck_assert_int_eq(trn_residuals(&mm, TRN_ERROR_SAMPSON, n, g_t, 6, r, 3), TRN_OK);
}

/* The analytic Jacobian against Richardson-extrapolated central differences, every ISA,
 * full and minimal parameters, general and slab scenes and collinear pinholes. */
START_TEST(test_jacobian_finite_differences)
{
    const char *names[8];
    const int ni = tu_isas(names);
    const size_t n = 13;
    static double J[13 * 3 * 27], Jm[13 * 3 * 27], rp[39], rm[39], rp2[39], rm2[39];
    for (int c = 0; c < 3; ++c) {
        sscene s;
        make(c == 2, c == 1 ? 0.05 : -1.0, 7 + (uint64_t)c, n, 1.0, &s);
        double p[27], pmax = 0.0;
        ck_assert_int_eq(trn_model_to_params(&s.m, TRN_PARAMS_FULL, NULL, p), TRN_OK);
        for (int q = 0; q < 27; ++q)
            pmax = fmax(pmax, fabs(p[q]));
        for (int i = 0; i < ni; ++i) {
            tu_force(names[i]);
            ck_assert_int_eq(trn_residuals_jacobian(&s.m, TRN_ERROR_SAMPSON, TRN_PARAMS_FULL, NULL, n, g_t, 6, g_r, J),
                             TRN_OK);
            double colmax[27] = {0};
            for (size_t row = 0; row < 3 * n; ++row)
                for (int q = 0; q < 27; ++q)
                    colmax[q] = fmax(colmax[q], fabs(J[row * 27 + q]));
            for (int q = 0; q < 27; ++q) {
                const double h = 1e-6 * fmax(fabs(p[q]), 1e-3 * pmax);
                shifted(&s.m, q, h, n, rp);
                shifted(&s.m, q, -h, n, rm);
                shifted(&s.m, q, h / 2, n, rp2);
                shifted(&s.m, q, -h / 2, n, rm2);
                double worst = 0.0;
                for (size_t row = 0; row < 3 * n; ++row) {
                    const double d1 = (rp[row] - rm[row]) / (2 * h), d2 = (rp2[row] - rm2[row]) / h;
                    worst = fmax(worst, fabs(J[row * 27 + q] - (4 * d2 - d1) / 3) / (colmax[q] + 1e-12));
                }
                ck_assert_msg(worst <= 1e-6, "%s case %d col %d: off by %g of the column", names[i], c, q, worst);
            }
            /* the residuals of the Jacobian call are those of trn_residuals */
            ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, n, g_t, 6, g_r1, 3), TRN_OK);
            ck_assert_int_eq(memcmp(g_r, g_r1, 3 * n * sizeof(double)), 0);
            /* minimal: the full columns of trn_param_map, in the normal form of the best chart */
            int chart[3], map[27];
            double quality;
            trn_model nf;
            ck_assert_int_eq(trn_model_best_chart(&s.m, chart, &quality), TRN_OK);
            ck_assert_int_eq(trn_model_normal_form(&s.m, chart, &nf), TRN_OK);
            const int pm = trn_param_map(TRN_PARAMS_MINIMAL, s.m.collinear, chart, map);
            ck_assert_int_eq(trn_residuals_jacobian(&nf, TRN_ERROR_SAMPSON, TRN_PARAMS_FULL, NULL, n, g_t, 6, g_r, J),
                             TRN_OK);
            ck_assert_int_eq(trn_residuals_jacobian(&nf, TRN_ERROR_SAMPSON, TRN_PARAMS_MINIMAL, chart, n, g_t, 6, g_r1,
                                                    Jm),
                             TRN_OK);
            for (size_t row = 0; row < 3 * n; ++row)
                for (int q = 0; q < pm; ++q)
                    ck_assert_double_eq(Jm[row * (size_t)pm + (size_t)q], J[row * 27 + (size_t)map[q]]);
        }
    }
    tu_force(g_initial);
}
END_TEST

/* The fused normal equations against the materialised J (the loss weighting a triplet's
 * three residuals by rho'(|r|^2)): test_kernels.c, test_normal_equations_match_materialised,
 * with the other errors. */

/* d(du) / dp of the first-order correction du = u - trn_sampson_correct(u) of one triplet
 * u, Richardson-extrapolated central differences: D (6 x 27, row-major). */
static void correction_differences(const trn_model *m, const double *u, double *D)
{
    double p[27], pmax = 0.0;
    ck_assert_int_eq(trn_model_to_params(m, TRN_PARAMS_FULL, NULL, p), TRN_OK);
    for (int q = 0; q < 27; ++q)
        pmax = fmax(pmax, fabs(p[q]));
    for (int q = 0; q < 27; ++q) {
        const double h = 1e-5 * fmax(fabs(p[q]), 1e-3 * pmax), steps[4] = {h, -h, h / 2, -h / 2};
        double c[4][6];
        for (int k = 0; k < 4; ++k) {
            double pq[27];
            trn_model mm;
            memcpy(pq, p, sizeof pq);
            pq[q] += steps[k];
            ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_FULL, m->collinear, NULL, pq, m->H, &mm), TRN_OK);
            ck_assert_int_eq(trn_sampson_correct(&mm, 1, u, 6, c[k], 6), TRN_OK);
        }
        for (int i = 0; i < 6; ++i) { /* du = u - u': its derivative is minus the corrected point's */
            const double d1 = (c[0][i] - c[1][i]) / (2 * h), d2 = (c[2][i] - c[3][i]) / h;
            D[i * 27 + q] = -(4 * d2 - d1) / 3;
        }
    }
}

/* SAMPSON's normal equations (residual.h): J^T J of the projected Jacobian Q d(du), one
 * triplet at a time, against independent quantities. Oracles: the exact Jacobian of r
 * (checked by differences above) for the gradient, which must be the same; the differences
 * D of the first-order correction du (trn_sampson_correct), whose change the projected J
 * is the in-plane part of: J^T r = D^T du, and D^T D - J^T J = D^T (I - P) D is positive
 * semi-definite; on exactly corresponding triplets (r = 0) it is the exact J's J^T J. */
START_TEST(test_normal_equations_projected)
{
    const size_t n = 9;
    static double J[3 * 27], r[3], H[27 * 27], g[27], D[6 * 27];
    for (int c = 0; c < 3; ++c) {
        sscene s;
        make(c == 2, c == 1 ? 0.1 : -1.0, 40 + (uint64_t)c, n, 1.0, &s);
        trn_normal_options o;
        trn_normal_options_init(&o);
        o.error = TRN_ERROR_SAMPSON;
        for (size_t k = 0; k < n; ++k) {
            for (int noisy = 0; noisy <= 1; ++noisy) {
                const double *u = (noisy ? g_t : g_t0) + 6 * k;
                double cost;
                ck_assert_int_eq(trn_normal_equations(&s.m, 1, u, 6, &o, &cost, H, g), TRN_OK);
                ck_assert_int_eq(trn_residuals_jacobian(&s.m, TRN_ERROR_SAMPSON, TRN_PARAMS_FULL, NULL, 1, u, 6, r, J),
                                 TRN_OK);
                double jmax = 0.0, hmax = 0.0, eg = 0.0, eh = 0.0;
                for (int a = 0; a < 3 * 27; ++a)
                    jmax = fmax(jmax, fabs(J[a]));
                for (int a = 0; a < 27 * 27; ++a)
                    hmax = fmax(hmax, fabs(H[a]));
                const double rn = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
                for (int a = 0; a < 27; ++a) {
                    const double jr = J[a] * r[0] + J[27 + a] * r[1] + J[54 + a] * r[2];
                    eg = fmax(eg, fabs(g[a] - jr));
                    for (int b = 0; noisy == 0 && b < 27; ++b) {
                        const double jj = J[a] * J[b] + J[27 + a] * J[27 + b] + J[54 + a] * J[54 + b];
                        eh = fmax(eh, fabs(H[a * 27 + b] - jj));
                    }
                }
                ck_assert_msg(eg <= 1e-10 * jmax * rn + 1e-300, "case %d triplet %zu: gradient off by %g", c, k, eg);
                /* noiseless: r ~ 1e-9 px, the projection's difference of that order */
                ck_assert_msg(eh <= 1e-6 * hmax, "case %d triplet %zu: noiseless J^T J off by %g of %g", c, k, eh, hmax);
                if (!noisy)
                    continue;
                double du[6];
                ck_assert_int_eq(trn_sampson_correct(&s.m, 1, u, 6, du, 6), TRN_OK);
                for (int i = 0; i < 6; ++i)
                    du[i] = u[i] - du[i];
                correction_differences(&s.m, u, D);
                double dmax = 0.0;
                for (int a = 0; a < 6 * 27; ++a)
                    dmax = fmax(dmax, fabs(D[a]));
                for (int a = 0; a < 27; ++a) {
                    double dd = 0.0;
                    for (int i = 0; i < 6; ++i)
                        dd += D[i * 27 + a] * du[i];
                    ck_assert_msg(fabs(g[a] - dd) <= 1e-6 * dmax * rn, "case %d triplet %zu: J^T r %g, D^T du %g", c,
                                  k, g[a], dd);
                }
                /* v^T (D^T D - J^T J) v >= 0 on random directions (and the J^T J part is not empty) */
                uint64_t state = 0x9E3779B97F4A7C15ULL * (k + 1) + (uint64_t)c;
                for (int trial = 0; trial < 16; ++trial) {
                    double v[27], Dv[6] = {0}, vHv = 0.0, dd = 0.0;
                    for (int a = 0; a < 27; ++a) {
                        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
                        v[a] = (double)(state >> 11) / 9007199254740992.0 - 0.5;
                    }
                    for (int i = 0; i < 6; ++i)
                        for (int a = 0; a < 27; ++a)
                            Dv[i] += D[i * 27 + a] * v[a];
                    for (int i = 0; i < 6; ++i)
                        dd += Dv[i] * Dv[i];
                    for (int a = 0; a < 27; ++a)
                        for (int b = 0; b < 27; ++b)
                            vHv += v[a] * H[a * 27 + b] * v[b];
                    ck_assert_msg(vHv > 0.0 && vHv <= dd * (1.0 + 1e-6), "case %d triplet %zu: v^T H v %g, |D v|^2 %g",
                                  c, k, vHv, dd);
                }
            }
        }
    }
}
END_TEST

/* A Levenberg–Marquardt fit on SAMPSON's normal equations with held subsets (the
 * estimator's path) converges like Gauss-Newton: from cameras ~4 px off, 1000 triplets, at
 * most 8 linearisations to the default tolerance (measured 5, and 11 iterations: the
 * balancing of x0 after each step costs rejected trial points, cost-only evaluations; with
 * the exact J's J^T J it took 12 linearisations in 30 iterations, and with the subsets
 * chosen anew at each evaluation 45 iterations: the rotation of r and the cost's jumps,
 * residual.h). Its geometric error within 0.1% of BA's. */
START_TEST(test_estimate_iterations)
{
    sscene s;
    const size_t n = 1000;
    make(0, -1.0, 7, n, 1.0, &s);
    double P0[36];
    uint64_t state = 11;
    for (int i = 0; i < 36; ++i) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        P0[i] = s.P[i] * (1.0 + 0.0068 * ((double)(state >> 11) / 9007199254740992.0 - 0.5));
    }
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    o.init = TRN_INIT_GIVEN;
    o.cameras = P0;
    trn_estimate_result res, rb;
    memset(&res, 0, sizeof res), memset(&rb, 0, sizeof rb);
    ck_assert_int_eq(trn_estimate(n, g_t, 6, &o, &res), TRN_OK);
    ck_assert_int_eq(res.ba_fallback, 0);
    ck_assert_msg(res.report.jacobian_evaluations <= 8, "%d linearisations", res.report.jacobian_evaluations);
    o.error = TRN_ERROR_GEOMETRIC;
    ck_assert_int_eq(trn_estimate(n, g_t, 6, &o, &rb), TRN_OK);
    double gs, gb;
    ck_assert_int_eq(trn_geometric_error(res.cameras, n, g_t, 6, &gs, NULL), TRN_OK);
    ck_assert_int_eq(trn_geometric_error(rb.cameras, n, g_t, 6, &gb, NULL), TRN_OK);
    ck_assert_double_le(gs, 1.001 * gb);
}
END_TEST

/* trn_sampson_correct: |u - u'| = |r|; the corrected triplets correspond to second order
 * (their residuals shrink with the noise: at 0.1 px below 1e-3 of the original ones; for
 * collinear pinholes, whose variety is more curved, at 0.01 px); in place gives the same;
 * the correction of a consistent triplet is 0. */
START_TEST(test_correct)
{
    const size_t n = 200;
    for (int collinear = 0; collinear <= 1; ++collinear) {
        sscene s;
        make(collinear, -1.0, 60 + (uint64_t)collinear, n, collinear ? 0.01 : 0.1, &s);
        ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, n, g_t, 6, g_r, 3), TRN_OK);
        static double out[8 * MAXN];
        ck_assert_int_eq(trn_sampson_correct(&s.m, n, g_t, 6, out, 8), TRN_OK);
        double worst_norm = 0.0, before = 0.0, after = 0.0;
        for (size_t k = 0; k < n; ++k) {
            double d2 = 0.0;
            for (int c = 0; c < 6; ++c) {
                const double d = g_t[6 * k + c] - out[8 * k + c];
                d2 += d * d;
                g_c[6 * k + c] = out[8 * k + c];
            }
            const double *r = g_r + 3 * k;
            const double rn = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
            worst_norm = fmax(worst_norm, fabs(sqrt(d2) - rn) / fmax(rn, 1e-12));
        }
        ck_assert_msg(worst_norm <= 1e-9, "collinear=%d: |u - u'| vs |r| off by %g", collinear, worst_norm);
        ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, n, g_c, 6, g_r1, 3), TRN_OK);
        for (size_t i = 0; i < 3 * n; ++i)
            before += g_r[i] * g_r[i], after += g_r1[i] * g_r1[i];
        /* measured 1.0e-4 (general) and 1.2e-3 (collinear) */
        ck_assert_msg(sqrt(after / before) <= (collinear ? 3e-3 : 1e-3), "collinear=%d: residuals after / before %g",
                      collinear, sqrt(after / before));
        /* in place */
        memcpy(g_c, g_t, 6 * n * sizeof(double));
        ck_assert_int_eq(trn_sampson_correct(&s.m, n, g_c, 6, g_c, 6), TRN_OK);
        for (size_t k = 0; k < n; ++k)
            for (int c = 0; c < 6; ++c)
                ck_assert_double_eq(g_c[6 * k + c], out[8 * k + c]);
        /* consistent triplets stay (to 1e-9 px) */
        ck_assert_int_eq(trn_sampson_correct(&s.m, n, g_t0, 6, g_c, 6), TRN_OK);
        for (size_t i = 0; i < 6 * n; ++i)
            ck_assert_double_le(fabs(g_c[i] - g_t0[i]), 1e-9);
    }
}
END_TEST

/* The projective frame of the cameras does not change the geometric error: cameras
 * P_j H^-1 with H sending the scene near the plane at infinity (a frame where the raw
 * DLT start lands beyond focal planes) give the same error to 1e-6. */
START_TEST(test_geometric_error_frame_invariant)
{
    const size_t n = 100;
    sscene s;
    make(0, -1.0, 5, n, 1.0, &s);
    double g0, g1;
    ck_assert_int_eq(trn_geometric_error(s.P, n, g_t, 6, &g0, NULL), TRN_OK);
    /* H^-1: a projective map whose plane at infinity (the last row of H) runs through the
     * scene centre, so that the points straddle infinity in the new frame */
    double X[4 * MAXN], delta[MAXN];
    ck_assert_int_eq(trn_triangulate(s.P, n, g_t, 6, X, delta), TRN_OK);
    double cen[4] = {0, 0, 0, 0};
    for (size_t k = 0; k < n; ++k)
        for (int c = 0; c < 4; ++c)
            cen[c] += X[4 * k + c] / X[4 * k + 3] / (double)n;
    /* H = [I3 0; v^T] with v . cen = 0 (plane through the centre), v = (1, 0.3, 0.2, -(cen . v)) */
    double v[4] = {1.0, 0.3, 0.2, 0.0};
    v[3] = -(v[0] * cen[0] + v[1] * cen[1] + v[2] * cen[2]);
    /* H^-1 of [I3 0; v^T]: [I3 0; -v_123^T / v4, 1 / v4] */
    double Hi[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -v[0] / v[3], -v[1] / v[3], -v[2] / v[3], 1.0 / v[3]};
    double P2[36];
    for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 4; ++b) {
                double acc = 0.0;
                for (int c = 0; c < 4; ++c)
                    acc += s.P[12 * j + 4 * a + c] * Hi[4 * c + b];
                P2[12 * j + 4 * a + b] = acc;
            }
    ck_assert_int_eq(trn_geometric_error(P2, n, g_t, 6, &g1, NULL), TRN_OK);
    ck_assert_msg(fabs(g1 - g0) <= 1e-6 * g0, "geometric error %.9g in the new frame, %.9g before", g1, g0);
}
END_TEST

/* The estimator with error SAMPSON from the linear start, against bundle adjustment from
 * the same start: within 1% on general scenes and slabs of 0.3 and 0.1 (measured: 0.0-0.5%,
 * docs/estimate.md; thinner slabs are decided by the start, 2 of 20 scenes at 0.03 are
 * not). Collinear pinholes: bundle adjustment does not keep them collinear (two more
 * degrees of freedom), so the oracle there is the true cameras, collinear like the fit:
 * the optimum over collinear cameras is below their error, and the fit must be too (to
 * 0.5%; measured against a BA that keeps the pinholes collinear, bench/error_variants.py:
 * within 0.1% on these scenes). Its final_rms is the RMS per image point of the
 * first-order distances. */
START_TEST(test_estimate_against_ba)
{
    static const struct {
        int collinear;
        double slab, tol;
    } cases[] = {{0, -1.0, 0.01}, {0, 0.3, 0.01}, {0, 0.1, 0.01}, {1, -1.0, 0.005}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        double sum_s = 0.0, sum_b = 0.0;
        for (uint64_t seed = 0; seed < 4; ++seed) {
            sscene s;
            make(cases[c].collinear, cases[c].slab, 300 + seed, 20, 1.0, &s);
            trn_estimate_options o;
            trn_estimate_options_init(&o);
            o.init = TRN_INIT_LINEAR;
            o.pinholes = cases[c].collinear;
            trn_estimate_result rs, rb;
            memset(&rs, 0, sizeof rs), memset(&rb, 0, sizeof rb);
            o.error = TRN_ERROR_SAMPSON;
            ck_assert_int_eq(trn_estimate(20, g_t, 6, &o, &rs), TRN_OK);
            double gs, gb;
            if (cases[c].collinear) {
                ck_assert_int_eq(trn_geometric_error(s.P, 20, g_t, 6, &gb, NULL), TRN_OK);
            } else {
                o.error = TRN_ERROR_GEOMETRIC;
                ck_assert_int_eq(trn_estimate(20, g_t, 6, &o, &rb), TRN_OK);
                ck_assert_int_eq(trn_geometric_error(rb.cameras, 20, g_t, 6, &gb, NULL), TRN_OK);
            }
            ck_assert_int_eq(trn_geometric_error(rs.cameras, 20, g_t, 6, &gs, NULL), TRN_OK);
            ck_assert_msg(gs <= (1.0 + cases[c].tol) * gb, "case %zu seed %d: Sampson %.4f px, BA %.4f px", c,
                          (int)seed, gs, gb);
            sum_s += gs, sum_b += gb;
            /* final_rms: sqrt(sum |r|^2 / 3n) at the returned model */
            ck_assert_int_eq(trn_residuals(&rs.model, TRN_ERROR_SAMPSON, 20, g_t, 6, g_r, 3), TRN_OK);
            double ss = 0.0;
            for (int i = 0; i < 60; ++i)
                ss += g_r[i] * g_r[i];
            ck_assert_double_eq_tol(rs.final_rms, sqrt(ss / 60.0), 1e-9 * rs.final_rms);
        }
        ck_assert_msg(sum_s <= (1.0 + cases[c].tol) * sum_b, "case %zu: mean Sampson %.4f, reference %.4f", c,
                      sum_s / 4, sum_b / 4);
    }
}
END_TEST

/* The first-order mismatch at the fit and the fallback to bundle adjustment: a slab scene
 * (0.03) whose SAMPSON fit from the linear start ended in a minimum of the first-order
 * cost where it underestimates (measured mismatch 0.75, geometric error 92% above BA's):
 * the result is BA's from the same start, to 1e-9. A general scene: no fallback, the
 * mismatch below 1% (measured 0.003). */
START_TEST(test_mismatch_and_fallback)
{
    for (int c = 0; c < 2; ++c) {
        sscene s;
        make(0, c == 0 ? 0.03 : -1.0, c == 0 ? 304 : 5, 20, 1.0, &s);
        trn_estimate_options o;
        trn_estimate_options_init(&o);
        o.init = TRN_INIT_LINEAR;
        o.pinholes = TRN_PINHOLES_NONCOLLINEAR;
        trn_estimate_result rs, rb;
        memset(&rs, 0, sizeof rs), memset(&rb, 0, sizeof rb);
        ck_assert_int_eq(trn_estimate(20, g_t, 6, &o, &rs), TRN_OK);
        o.error = TRN_ERROR_GEOMETRIC;
        ck_assert_int_eq(trn_estimate(20, g_t, 6, &o, &rb), TRN_OK);
        ck_assert_double_eq(rb.first_order_mismatch, -1.0);
        ck_assert_int_eq(rb.ba_fallback, 0);
        double gs, gb;
        ck_assert_int_eq(trn_geometric_error(rs.cameras, 20, g_t, 6, &gs, NULL), TRN_OK);
        ck_assert_int_eq(trn_geometric_error(rb.cameras, 20, g_t, 6, &gb, NULL), TRN_OK);
        if (c == 0) {
            ck_assert_msg(rs.first_order_mismatch > TRN_SAMPSON_MISMATCH_MAX, "mismatch %g", rs.first_order_mismatch);
            ck_assert_int_eq(rs.ba_fallback, 1);
            ck_assert_double_eq_tol(gs, gb, 1e-9 * gb);
            ck_assert_double_eq_tol(rs.final_rms, gs, 1e-9 * gs); /* Eq. 15, as for GEOMETRIC */
        } else {
            ck_assert_msg(rs.first_order_mismatch >= 0.0 && rs.first_order_mismatch < 0.01, "mismatch %g",
                          rs.first_order_mismatch);
            ck_assert_int_eq(rs.ba_fallback, 0);
            ck_assert_double_le(gs, 1.01 * gb);
        }
    }
}
END_TEST

START_TEST(test_bad_input)
{
    sscene s;
    make(0, -1.0, 1, 10, 1.0, &s);
    double r[30], J[30 * 27], out[60];
    float tf[60], rf[90];
    for (int i = 0; i < 60; ++i)
        tf[i] = (float)g_t[i];
    /* no float32 kernel for the first-order error */
    ck_assert_int_eq(trn_residuals_f32(&s.m, TRN_ERROR_SAMPSON, 10, tf, 6, rf, 9), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, 10, g_t, 6, r, 2), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_sampson_correct(NULL, 10, g_t, 6, out, 6), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_sampson_correct(&s.m, 10, NULL, 6, out, 6), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_sampson_correct(&s.m, 10, g_t, 6, NULL, 6), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_sampson_correct(&s.m, 10, g_t, 5, out, 6), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_sampson_correct(&s.m, 10, g_t, 6, out, 5), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_sampson_correct(&s.m, 0, g_t, 6, out, 6), TRN_OK);
    const double save = g_t[7];
    g_t[7] = NAN;
    out[0] = 12345.0;
    ck_assert_int_eq(trn_sampson_correct(&s.m, 10, g_t, 6, out, 6), TRN_ERR_NONFINITE);
    ck_assert_double_eq(out[0], 12345.0);
    ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_SAMPSON, 10, g_t, 6, r, 3), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_residuals_jacobian(&s.m, TRN_ERROR_SAMPSON, TRN_PARAMS_FULL, NULL, 10, g_t, 6, r, J),
                     TRN_ERR_NONFINITE);
    g_t[7] = save;
    /* a model whose rows vanish: every gradient is zero, the whitening undefined */
    trn_model z = s.m;
    memset(z.pi, 0, sizeof z.pi);
    ck_assert_int_eq(trn_residuals(&z, TRN_ERROR_SAMPSON, 10, g_t, 6, r, 3), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_sampson_correct(&z, 10, g_t, 6, out, 6), TRN_ERR_DEGENERATE);
    double cost, JtJ[27 * 27], Jtr[27];
    trn_normal_options o;
    trn_normal_options_init(&o);
    o.error = TRN_ERROR_SAMPSON;
    ck_assert_int_eq(trn_normal_equations(&z, 10, g_t, 6, &o, &cost, JtJ, Jtr), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_residuals_jacobian(&z, TRN_ERROR_SAMPSON, TRN_PARAMS_FULL, NULL, 10, g_t, 6, r, J),
                     TRN_ERR_DEGENERATE);
    /* the estimator refuses nothing new: SAMPSON with a loss is accepted */
    trn_estimate_options eo;
    trn_estimate_options_init(&eo);
    eo.error = TRN_ERROR_SAMPSON;
    eo.loss = TRN_LOSS_HUBER;
    eo.loss_scale = 2.0;
    trn_estimate_result res;
    memset(&res, 0, sizeof res);
    make(0, -1.0, 2, 50, 1.0, &s);
    ck_assert_int_eq(trn_estimate(50, g_t, 6, &eo, &res), TRN_OK);
    ck_assert(res.final_rms > 0.3 && res.final_rms < 2.0);
}
END_TEST

int main(void)
{
    snprintf(g_initial, sizeof g_initial, "%s", trn_kernel_isa());
    Suite *s = suite_create("sampson");
    TCase *t = tcase_create("sampson");
    tcase_set_timeout(t, 300);
    tcase_add_test(t, test_noiseless_zero);
    tcase_add_test(t, test_first_order_geometric);
    tcase_add_test(t, test_jacobian_finite_differences);
    tcase_add_test(t, test_normal_equations_projected);
    tcase_add_test(t, test_estimate_iterations);
    tcase_add_test(t, test_correct);
    tcase_add_test(t, test_geometric_error_frame_invariant);
    tcase_add_test(t, test_estimate_against_ba);
    tcase_add_test(t, test_mismatch_and_fallback);
    tcase_add_test(t, test_bad_input);
    suite_add_tcase(s, t);
    return tu_run(s);
}
