/* The linear initialisation (trinocular/estimate.h). Oracle: the projections of the
 * synthetic scene's points — the estimated cameras must explain the data. */
#include "test_util.h"
#include "trinocular.h"

#include <check.h>
#include <math.h>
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

int main(void)
{
    Suite *s = suite_create("estimate");
    TCase *t = tcase_create("linear");
    tcase_add_loop_test(t, test_noiseless_scenes, 0, 2);
    tcase_add_test(t, test_noisy_scenes);
    tcase_add_test(t, test_bad_input);
    suite_add_tcase(s, t);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
