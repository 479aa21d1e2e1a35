/* Projective bundle adjustment (trinocular/ba.h). Oracles: the true cameras and the
 * epipolar fit (BA minimises Eq. 15, both are feasible), central finite differences of
 * the Eq. 15 cost computed through trn_triangulate (stationarity at the result), and the
 * noiseless scene (exact recovery). */
#include "trinocular.h"
#include "test_util.h"
#include "common/rng.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { N = 20 };

static void scene(uint64_t seed, int collinear, double noise, double P[36], double t[6 * N])
{
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.collinear = collinear;
    so.noise = noise;
    ck_assert_int_eq(trn_scene_generate(&so, seed, N, P, NULL, t), TRN_OK);
}

/* 1/2 sum_k delta_k at cameras C */
static double cost(const double C[36], const double *t)
{
    double d[N], X[4 * N], s = 0.0;
    ck_assert_int_eq(trn_triangulate(C, N, t, 6, X, d), TRN_OK);
    for (int k = 0; k < N; ++k)
        s += 0.5 * d[k];
    return s;
}

static double max_fd_gradient(const double C[36], const double *t)
{
    double g = 0.0;
    for (int i = 0; i < 36; ++i) {
        double Cp[36], Cm[36];
        memcpy(Cp, C, sizeof Cp);
        memcpy(Cm, C, sizeof Cm);
        const double h = 1e-7;
        Cp[i] += h, Cm[i] -= h;
        g = fmax(g, fabs(cost(Cp, t) - cost(Cm, t)) / (2.0 * h));
    }
    return g;
}

START_TEST(test_noisy_scenes)
{
    /* 1 px noise on 20 points, linear start, 10 seeds per pinhole kind: BA converges and
     * ends at or below the true cameras' and the EPI fit's geometric error (measured
     * 0.69-1.00 px against truth 0.89-1.22 px, in 4-22 iterations); the finite-difference
     * gradient of the cost at the result is below 1e-4 of the start's. */
    const int collinear = _i;
    for (uint64_t seed = 0; seed < 10; ++seed) {
        double P[36], t[6 * N], C[36], g, gt, ge;
        scene(seed, collinear, 1.0, P, t);
        trn_estimate_options o;
        trn_estimate_options_init(&o);
        o.init = TRN_INIT_LINEAR;
        o.error = TRN_ERROR_EPI;
        o.pinholes = collinear;
        trn_estimate_result r;
        r.inliers = NULL;
        ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
        trn_lm_report rep;
        ck_assert_int_eq(trn_bundle_adjust(r.initial_cameras, N, t, 6, NULL, C, NULL, &g, &rep), TRN_OK);
        ck_assert_int_le(rep.termination, TRN_LM_CONVERGED_PARAMETER);
        ck_assert_int_eq(trn_geometric_error(P, N, t, 6, &gt, NULL), TRN_OK);
        ck_assert_int_eq(trn_geometric_error(r.cameras, N, t, 6, &ge, NULL), TRN_OK);
        ck_assert_msg(g <= gt * (1.0 + 1e-9) && g <= ge * (1.0 + 1e-9), "seed %d: BA %g truth %g EPI %g", (int)seed,
                      g, gt, ge);
        ck_assert_double_eq_tol(rep.final_cost, 0.5 * 3.0 * N * g * g, 1e-9 * rep.final_cost);
        const double g0 = max_fd_gradient(r.initial_cameras, t), g1 = max_fd_gradient(C, t);
        ck_assert_msg(g1 < 1e-4 * g0, "seed %d: gradient %g at the start, %g at the end", (int)seed, g0, g1);
    }
}
END_TEST

START_TEST(test_noiseless_recovery)
{
    /* true cameras perturbed by 1e-3 (relative, per entry): BA returns to an exact fit */
    double P[36], t[6 * N], C0[36], C[36], X[4 * N], g;
    scene(3, 0, 0.0, P, t);
    trn_rng rng;
    trn_rng_seed(&rng, 77);
    for (int i = 0; i < 36; ++i)
        C0[i] = P[i] * (1.0 + 1e-3 * trn_rng_normal(&rng));
    ck_assert_int_eq(trn_bundle_adjust(C0, N, t, 6, NULL, C, X, &g, NULL), TRN_OK);
    ck_assert_double_lt(g, 1e-8);
    /* the points returned are the optimal ones: they reproject onto the data */
    double gx;
    ck_assert_int_eq(trn_geometric_error(C, N, t, 6, &gx, NULL), TRN_OK);
    ck_assert_double_eq_tol(gx, g, 1e-12);
}
END_TEST

START_TEST(test_bad_input)
{
    double P[36], t[6 * N], C[36];
    scene(1, 0, 0.5, P, t);
    for (int i = 0; i < 36; ++i)
        C[i] = -3.0;
    ck_assert_int_eq(trn_bundle_adjust(NULL, N, t, 6, NULL, C, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bundle_adjust(P, N, NULL, 6, NULL, C, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bundle_adjust(P, N, t, 6, NULL, NULL, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bundle_adjust(P, N, t, 4, NULL, C, NULL, NULL, NULL), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_bundle_adjust(P, 6, t, 6, NULL, C, NULL, NULL, NULL), TRN_ERR_TOO_FEW_POINTS);
    trn_lm_options lo;
    trn_lm_options_init(&lo);
    lo.initial_damping = -1.0;
    ck_assert_int_eq(trn_bundle_adjust(P, N, t, 6, &lo, C, NULL, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    double Pb[36];
    memcpy(Pb, P, sizeof Pb);
    Pb[30] = INFINITY;
    ck_assert_int_eq(trn_bundle_adjust(Pb, N, t, 6, NULL, C, NULL, NULL, NULL), TRN_ERR_NONFINITE);
    memset(Pb + 24, 0, 12 * sizeof(double)); /* camera 3 zero */
    ck_assert_int_eq(trn_bundle_adjust(Pb, N, t, 6, NULL, C, NULL, NULL, NULL), TRN_ERR_DEGENERATE);
    for (int i = 0; i < 36; ++i)
        ck_assert_double_eq(C[i], -3.0); /* untouched */
}
END_TEST

int main(void)
{
    Suite *s = suite_create("ba");
    TCase *tc = tcase_create("ba");
    tcase_set_timeout(tc, 120);
    tcase_add_loop_test(tc, test_noisy_scenes, 0, 2);
    tcase_add_test(tc, test_noiseless_recovery);
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(s, tc);
    return tu_run(s);
}
