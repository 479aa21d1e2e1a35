/* Optimal triangulation and the geometric error of PHT Eq. 15 (trinocular/triangulate.h).
 * Oracles: the scene's true points (noiseless: recovered; noisy: never beaten), the
 * stationarity of the reprojection error by central finite differences on the sphere,
 * and the chi-square expectation of the error at the true cameras. */
#include "trinocular.h"
#include "test_util.h"
#include "estimate/triangulate_internal.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* sum of the three squared reprojection distances of X, computed here independently */
static double reprojection(const double *P, const double *u, const double X[4])
{
    double s = 0.0;
    for (int j = 0; j < 3; ++j) {
        double p[3];
        for (int a = 0; a < 3; ++a)
            p[a] = P[12 * j + 4 * a] * X[0] + P[12 * j + 4 * a + 1] * X[1] + P[12 * j + 4 * a + 2] * X[2] +
                   P[12 * j + 4 * a + 3] * X[3];
        const double dx = p[0] / p[2] - u[2 * j], dy = p[1] / p[2] - u[2 * j + 1];
        s += dx * dx + dy * dy;
    }
    return s;
}

START_TEST(test_noiseless)
{
    enum { N = 200 };
    for (int collinear = 0; collinear <= 1; ++collinear) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.collinear = collinear;
        double P[36], Xt[4 * N], t[6 * N], X[4 * N], d[N], rms, pv[3];
        ck_assert_int_eq(trn_scene_generate(&so, 4, N, P, Xt, t), TRN_OK);
        ck_assert_int_eq(trn_triangulate(P, N, t, 6, X, d), TRN_OK);
        for (int k = 0; k < N; ++k) {
            /* X parallel to the true point: |X ^ Xt| / (|X| |Xt|) */
            const double *a = X + 4 * k, *b = Xt + 4 * k;
            double cross = 0.0, nb = 0.0;
            for (int i = 0; i < 4; ++i) {
                nb += b[i] * b[i];
                for (int j = i + 1; j < 4; ++j)
                    cross += (a[i] * b[j] - a[j] * b[i]) * (a[i] * b[j] - a[j] * b[i]);
            }
            ck_assert_double_lt(sqrt(cross / nb), 1e-10);
            ck_assert_double_lt(d[k], 1e-18); /* px^2 */
            ck_assert_double_eq_tol(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3], 1.0, 1e-14);
        }
        ck_assert_int_eq(trn_geometric_error(P, N, t, 6, &rms, pv), TRN_OK);
        ck_assert_double_lt(rms, 1e-9);
    }
}
END_TEST

START_TEST(test_noisy_optimal)
{
    enum { N = 300 };
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 1.0;
    double P[36], Xt[4 * N], t[6 * N], X[4 * N], d[N];
    ck_assert_int_eq(trn_scene_generate(&so, 9, N, P, Xt, t), TRN_OK);
    ck_assert_int_eq(trn_triangulate(P, N, t, 6, X, d), TRN_OK);
    double gmax = 0.0;
    for (int k = 0; k < N; ++k) {
        const double *u = t + 6 * k, *x = X + 4 * k;
        const double f = reprojection(P, u, x);
        ck_assert_double_eq_tol(d[k], f, 1e-12 * (1.0 + f));
        /* never worse than the true point */
        ck_assert_double_le(f, reprojection(P, u, Xt + 4 * k) * (1.0 + 1e-12));
        /* stationary: central differences along the 4 coordinate directions projected on
         * the tangent space of the sphere, step 1e-6 */
        for (int i = 0; i < 4; ++i) {
            double e[4] = {0, 0, 0, 0}, xp[4], xm[4];
            e[i] = 1.0;
            const double dot = x[i];
            for (int c = 0; c < 4; ++c)
                e[c] -= dot * x[c];
            const double h = 1e-6;
            for (int c = 0; c < 4; ++c)
                xp[c] = x[c] + h * e[c], xm[c] = x[c] - h * e[c];
            const double g = (reprojection(P, u, xp) - reprojection(P, u, xm)) / (2.0 * h);
            gmax = fmax(gmax, fabs(g));
        }
    }
    /* measured 7.5e-5 px^2 per unit of X */
    ck_assert_double_lt(gmax, 1e-3);
}
END_TEST

START_TEST(test_geometric_error_statistics)
{
    /* At the true cameras with noise sigma, E[delta_k] = (6 - 3) sigma^2 (three dof fitted
     * per point): the RMS over 3n image points is sigma. n = 4000, sigma = 0.7 px: within
     * 3% (the standard error is about 0.6%). Per-view values combine to the total. */
    enum { N = 4000 };
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 0.7;
    double P[36], rms, pv[3];
    double *t = malloc(6 * N * sizeof *t);
    ck_assert_ptr_nonnull(t);
    ck_assert_int_eq(trn_scene_generate(&so, 2, N, P, NULL, t), TRN_OK);
    ck_assert_int_eq(trn_geometric_error(P, N, t, 6, &rms, pv), TRN_OK);
    ck_assert_double_eq_tol(rms, 0.7, 0.03 * 0.7);
    ck_assert_double_eq_tol(rms * rms * 3.0, pv[0] * pv[0] + pv[1] * pv[1] + pv[2] * pv[2], 1e-12);
    free(t);
}
END_TEST

/* The first-order checks' sample triangulation (Gauss-Newton from the corrected start)
 * against the optimal triangulation (two starts, LM to 1e-12): the same delta per point to
 * 1e-6 relative (measured: 3e-8) and in sum to 1e-7, at the true cameras and at cameras
 * 1e-3 off, both pinhole layouts, 1 px and 3 px of noise. */
START_TEST(test_sample_matches_optimal)
{
    enum { N = 150 };
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (int off = 0; off <= 1; ++off)
            for (int noisy = 0; noisy <= 1; ++noisy) {
                trn_scene_options so;
                trn_scene_options_init(&so);
                so.collinear = collinear;
                so.noise = noisy ? 3.0 : 1.0;
                double P[36], t[6 * N], X[4 * N], Xs[4 * N], d[N], ds[N], sa = 0.0, so_ = 0.0;
                ck_assert_int_eq(trn_scene_generate(&so, 21 + (uint64_t)(4 * collinear + 2 * off + noisy), N, P, NULL, t),
                                 TRN_OK);
                for (int i = 0; off && i < 36; ++i)
                    P[i] *= 1.0 + 1e-3 * sin(1.0 + 7.0 * i);
                trn_tri_all(P, N, t, 6, X, d);
                /* the corrections from a model of P with x0 elsewhere than the default */
                trn_model m;
                trn_model_options mo;
                trn_model_options_init(&mo);
                const double x0[4] = {0.3, -0.2, 0.5, 1.0};
                mo.x0 = x0;
                mo.collinear = collinear;
                ck_assert_int_eq(trn_model_from_cameras(P, &mo, &m), TRN_OK);
                trn_tri_sample(P, (off + noisy) % 2 ? &m : NULL, N, t, 6, 1e-4, Xs, ds);
                for (int k = 0; k < N; ++k) {
                    ck_assert_double_eq_tol(ds[k], d[k], 1e-6 * d[k] + 1e-18);
                    ck_assert_double_eq_tol(ds[k], reprojection(P, t + 6 * k, Xs + 4 * k), 1e-12 * (1.0 + ds[k]));
                    sa += d[k], so_ += ds[k];
                }
                ck_assert_double_eq_tol(so_, sa, 1e-7 * sa);
            }
}
END_TEST

START_TEST(test_bad_input)
{
    enum { N = 10 };
    trn_scene_options so;
    trn_scene_options_init(&so);
    double P[36], t[6 * N], X[4 * N], d[N], rms = -1.0;
    ck_assert_int_eq(trn_scene_generate(&so, 1, N, P, NULL, t), TRN_OK);
    for (int i = 0; i < 4 * N; ++i)
        X[i] = -7.0;
    ck_assert_int_eq(trn_triangulate(NULL, N, t, 6, X, d), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_triangulate(P, N, NULL, 6, X, d), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_triangulate(P, N, t, 6, NULL, d), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_triangulate(P, N, t, 5, X, d), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_triangulate(P, 0, t, 6, X, d), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_geometric_error(P, N, t, 6, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_geometric_error(P, 0, t, 6, &rms, NULL), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_geometric_error(P, N, t, 5, &rms, NULL), TRN_ERR_BAD_STRIDE);
    double Pbad[36];
    memcpy(Pbad, P, sizeof P);
    Pbad[5] = NAN;
    ck_assert_int_eq(trn_triangulate(Pbad, N, t, 6, X, d), TRN_ERR_NONFINITE);
    memcpy(Pbad, P, sizeof P);
    for (int c = 0; c < 4; ++c) /* camera 2 of rank 2: row 3 = row 1 */
        Pbad[12 + 8 + c] = Pbad[12 + c];
    ck_assert_int_eq(trn_triangulate(Pbad, N, t, 6, X, d), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_geometric_error(Pbad, N, t, 6, &rms, NULL), TRN_ERR_DEGENERATE);
    double tb[6 * N];
    memcpy(tb, t, sizeof t);
    tb[6 * 3 + 4] = INFINITY;
    ck_assert_int_eq(trn_triangulate(P, N, tb, 6, X, d), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_geometric_error(P, N, tb, 6, &rms, NULL), TRN_ERR_NONFINITE);
    for (int i = 0; i < 4 * N; ++i)
        ck_assert_double_eq(X[i], -7.0); /* untouched */
    ck_assert_double_eq(rms, -1.0);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("triangulate");
    TCase *tc = tcase_create("triangulate");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_noiseless);
    tcase_add_test(tc, test_noisy_optimal);
    tcase_add_test(tc, test_geometric_error_statistics);
    tcase_add_test(tc, test_sample_matches_optimal);
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(s, tc);
    return tu_run(s);
}
