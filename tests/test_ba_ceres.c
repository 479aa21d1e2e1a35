/* The Ceres backends of the bundle adjustments (trn_bundle_adjust_ceres and
 * trn_network_bundle_adjust_ceres, libtrinocular_ceres) against the own ones from the same
 * start: the same minimum (three views: 1e-8 relative cost; m views: 1e-6 relative RMSE, measured 8e-12),
 * the same argument checks. Links the shared libraries only (the backends run on
 * libtrinocular's public API). */
#include "trinocular.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { N = 60 };

/* A scene with 1 px noise, and a start: the true cameras perturbed by 1e-3 relative. */
static void start(uint64_t seed, int collinear, double P0[36], double t[6 * N])
{
    trn_scene_options o;
    trn_scene_options_init(&o);
    o.noise = 1.0;
    o.collinear = collinear;
    double P[36];
    ck_assert_int_eq(trn_scene_generate(&o, seed, N, P, NULL, t), TRN_OK);
    for (int i = 0; i < 36; ++i)
        P0[i] = P[i] * (1.0 + 1e-3 * sin(3.0 * i + (double)seed));
}

START_TEST(test_same_minimum)
{
    for (uint64_t seed = 0; seed < 6; ++seed) {
        double P0[36], t[6 * N], Po[36], Pc[36], Xo[4 * N], Xc[4 * N], go, gc;
        trn_lm_report ro, rc;
        start(seed, seed % 3 == 2, P0, t);
        trn_lm_options o;
        trn_lm_options_init(&o);
        o.max_iterations = 200;
        o.function_tolerance = 1e-14;
        o.parameter_tolerance = 1e-14;
        o.gradient_tolerance = 1e-14;
        ck_assert_int_eq(trn_bundle_adjust(P0, N, t, 6, &o, Po, Xo, &go, &ro), TRN_OK);
        ck_assert_int_eq(trn_bundle_adjust_ceres(P0, N, t, 6, &o, Pc, Xc, &gc, &rc), TRN_OK);
        /* the bound: the same result to 1e-8 relative cost (measured ~1e-12) */
        ck_assert_msg(fabs(rc.final_cost - ro.final_cost) <= 1e-8 * ro.final_cost, "seed %d: Ceres %.15g own %.15g",
                      (int)seed, rc.final_cost, ro.final_cost);
        ck_assert_double_eq_tol(rc.initial_cost, ro.initial_cost, 1e-9 * ro.initial_cost);
        ck_assert_double_eq_tol(gc, go, 1e-8 * go);
        ck_assert_double_eq_tol(gc, sqrt(2.0 * rc.final_cost / (3.0 * N)), 1e-6 * gc);
        ck_assert_int_gt(rc.iterations, 0);
        ck_assert_int_le(rc.termination, TRN_LM_MAX_ITERATIONS);
        for (int j = 0; j < 3; ++j) { /* unit cameras, largest entry positive */
            double s = 0.0, big = 0.0;
            for (int i = 0; i < 12; ++i) {
                s += Pc[12 * j + i] * Pc[12 * j + i];
                if (fabs(Pc[12 * j + i]) > fabs(big))
                    big = Pc[12 * j + i];
            }
            ck_assert_double_eq_tol(s, 1.0, 1e-12);
            ck_assert_double_gt(big, 0.0);
        }
    }
}
END_TEST

START_TEST(test_bad_input)
{
    double P0[36], t[6 * N], out[36];
    start(1, 0, P0, t);
    ck_assert_int_eq(trn_bundle_adjust_ceres(NULL, N, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, N, NULL, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, N, t, 6, NULL, NULL, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, N, t, 5, NULL, out, NULL, NULL, NULL), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, 6, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, 0, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_TOO_FEW_POINTS);
    t[8] = NAN;
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, N, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_NONFINITE);
    t[8] = 100.0;
    double Pbad[36];
    memcpy(Pbad, P0, sizeof Pbad);
    memset(Pbad + 12, 0, 12 * sizeof(double)); /* a camera of rank 0 */
    ck_assert_int_eq(trn_bundle_adjust_ceres(Pbad, N, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_DEGENERATE);
    trn_lm_options o;
    trn_lm_options_init(&o);
    o.function_tolerance = -1.0;
    ck_assert_int_eq(trn_bundle_adjust_ceres(P0, N, t, 6, &o, out, NULL, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    /* the own backend agrees on every status */
    ck_assert_int_eq(trn_bundle_adjust(P0, 6, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_bundle_adjust(Pbad, N, t, 6, NULL, out, NULL, NULL, NULL), TRN_ERR_DEGENERATE);
}
END_TEST

/* A 12-view ring, 400 tracks, 0.5 px; the start: the true cameras perturbed by 1e-3. */
START_TEST(test_network_same_minimum)
{
    enum { M = 12, T = 400 };
    static double P[12 * M], Po[12 * M], Pc[12 * M], Xo[4 * T], Xc[4 * T], tracks[2 * M * T];
    trn_ring_scene_options so;
    trn_ring_scene_options_init(&so);
    for (uint64_t seed = 0; seed < 2; ++seed) {
        ck_assert_int_eq(trn_network_ring_scene(&so, 3 + seed, M, T, P, NULL, tracks), TRN_OK);
        for (int i = 0; i < 12 * M; ++i)
            Po[i] = Pc[i] = P[i] * (1.0 + 1e-3 * sin(1.7 * i + (double)seed));
        trn_network_ba_report ro, rc;
        ck_assert_int_eq(trn_network_bundle_adjust(M, T, tracks, Po, Xo, 200, &ro), TRN_OK);
        ck_assert_int_eq(trn_network_bundle_adjust_ceres(M, T, tracks, Pc, Xc, 200, &rc), TRN_OK);
        ck_assert_double_eq_tol(rc.rmse_initial, ro.rmse_initial, 1e-12 * ro.rmse_initial);
        ck_assert_int_eq(rc.observations, ro.observations);
        ck_assert_msg(fabs(rc.rmse_final - ro.rmse_final) <= 1e-6 * ro.rmse_final, "seed %d: Ceres %.12g own %.12g",
                      (int)seed, rc.rmse_final, ro.rmse_final);
        ck_assert_double_lt(rc.rmse_final, rc.rmse_initial);
        ck_assert_int_gt(rc.iterations, 0);
        /* max_iterations 0: the start, measured */
        ck_assert_int_eq(trn_network_bundle_adjust_ceres(M, T, tracks, Pc, NULL, 0, &rc), TRN_OK);
        ck_assert_int_eq(rc.iterations, 0);
    }
    /* the own backend's checks */
    ck_assert_int_eq(trn_network_bundle_adjust_ceres(M, T, NULL, Pc, NULL, 5, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_network_bundle_adjust_ceres(M, T, tracks, NULL, NULL, 5, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_network_bundle_adjust_ceres(1, T, tracks, Pc, NULL, 5, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_bundle_adjust_ceres(M, T, tracks, Pc, NULL, -1, NULL), TRN_ERR_INVALID_ARGUMENT);
    Pc[5] = NAN;
    ck_assert_int_eq(trn_network_bundle_adjust_ceres(M, T, tracks, Pc, NULL, 5, NULL), TRN_ERR_NONFINITE);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("ba_ceres");
    TCase *tc = tcase_create("ba_ceres");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_same_minimum);
    tcase_add_test(tc, test_bad_input);
    tcase_add_test(tc, test_network_same_minimum);
    suite_add_tcase(s, tc);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
