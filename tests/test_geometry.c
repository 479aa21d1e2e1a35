/* Line geometry of PHT §2: each test asserts numbers against a stated tolerance
 * or an exact status code. Oracles are independent formulas (determinants,
 * cofactors, 2x2 minors) from test_util.h, not the library's own helpers. */
#include "test_util.h"
#include "trinocular.h"

#include <check.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>

#define TOL 1e-9
#define SENTINEL 12345.0

static void random_line(trn_rng *rng, double xi[6])
{
    double x[4], y[4];
    tu_random(rng, x, 4);
    tu_random(rng, y, 4);
    ck_assert_int_eq(trn_plucker(x, y, xi), TRN_OK);
}

/* ---------------------------------------------------------------- Eq. 1 and the bilinear form */

START_TEST(test_plucker_matches_minors)
{
    trn_rng rng;
    trn_rng_seed(&rng, 1);
    for (int trial = 0; trial < 200; ++trial) {
        double x[4], y[4], xi[6], ref[6];
        tu_random(&rng, x, 4);
        tu_random(&rng, y, 4);
        ck_assert_int_eq(trn_plucker(x, y, xi), TRN_OK);
        tu_plucker_minors(x, y, ref);
        for (int i = 0; i < 6; ++i)
            ck_assert_double_eq_tol(xi[i], ref[i], 1e-14 * tu_norm(ref, 6));
    }
}
END_TEST

START_TEST(test_plucker_scales_and_swaps)
{
    trn_rng rng;
    trn_rng_seed(&rng, 2);
    double x[4], y[4], xs[4], ys[4], xi[6], xis[6], yx[6];
    tu_random(&rng, x, 4);
    tu_random(&rng, y, 4);
    const double a = -3.5, b = 0.02;
    for (int i = 0; i < 4; ++i) {
        xs[i] = a * x[i];
        ys[i] = b * y[i];
    }
    ck_assert_int_eq(trn_plucker(x, y, xi), TRN_OK);
    ck_assert_int_eq(trn_plucker(xs, ys, xis), TRN_OK);
    ck_assert_int_eq(trn_plucker(y, x, yx), TRN_OK);
    for (int i = 0; i < 6; ++i) {
        ck_assert_double_eq_tol(xis[i], a * b * xi[i], 1e-14 * fabs(a * b) * tu_norm(xi, 6));
        ck_assert_double_eq_tol(yx[i], -xi[i], 1e-15 * tu_norm(xi, 6));
    }
}
END_TEST

START_TEST(test_klein_on_random_lines)
{
    trn_rng rng;
    trn_rng_seed(&rng, 3);
    for (int trial = 0; trial < 500; ++trial) {
        double xi[6], b;
        int is_line = -1;
        random_line(&rng, xi);
        ck_assert_int_eq(trn_bilinear(xi, xi, &b), TRN_OK);
        ck_assert_double_le(fabs(b), 4 * DBL_EPSILON * tu_norm(xi, 6) * tu_norm(xi, 6));
        ck_assert_int_eq(trn_is_line(xi, TOL, &is_line), TRN_OK);
        ck_assert_int_eq(is_line, 1);
    }
    /* A generic 6-vector is not a line. */
    double v[6] = {1, 2, 3, 4, 5, 6};
    int is_line = -1;
    ck_assert_int_eq(trn_is_line(v, TOL, &is_line), TRN_OK);
    ck_assert_int_eq(is_line, 0);
}
END_TEST

START_TEST(test_bilinear_is_minus_det)
{
    /* (x∨y | z∨w) = -det[x y z w]: the form vanishes iff the four points are coplanar. */
    trn_rng rng;
    trn_rng_seed(&rng, 4);
    for (int trial = 0; trial < 200; ++trial) {
        double p[4][4], l[6], m[6], M[16], b;
        for (int k = 0; k < 4; ++k)
            tu_random(&rng, p[k], 4);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                M[4 * r + c] = p[c][r];
        ck_assert_int_eq(trn_plucker(p[0], p[1], l), TRN_OK);
        ck_assert_int_eq(trn_plucker(p[2], p[3], m), TRN_OK);
        ck_assert_int_eq(trn_bilinear(l, m, &b), TRN_OK);
        ck_assert_double_eq_tol(b, -tu_det4(M), 1e-13 * tu_norm(l, 6) * tu_norm(m, 6));
    }
}
END_TEST

START_TEST(test_coplanar_and_skew_pairs)
{
    trn_rng rng;
    trn_rng_seed(&rng, 5);
    for (int trial = 0; trial < 200; ++trial) {
        double A[4], x[4], y[4], l[6], m[6], s[6];
        int cop = -1;
        tu_random(&rng, A, 4);
        tu_random(&rng, x, 4);
        tu_random(&rng, y, 4);
        ck_assert_int_eq(trn_plucker(A, x, l), TRN_OK);
        ck_assert_int_eq(trn_plucker(y, A, m), TRN_OK);
        ck_assert_int_eq(trn_lines_coplanar(l, m, TOL, &cop), TRN_OK);
        ck_assert_int_eq(cop, 1);
        random_line(&rng, s);
        ck_assert_int_eq(trn_lines_coplanar(l, s, TOL, &cop), TRN_OK);
        ck_assert_int_eq(cop, 0);
    }
}
END_TEST

/* ---------------------------------------------------------------- Eq. 2 */

START_TEST(test_join_matrix_kills_points_of_the_line)
{
    trn_rng rng;
    trn_rng_seed(&rng, 6);
    for (int trial = 0; trial < 100; ++trial) {
        double x[4], y[4], xi[6], J[16];
        tu_random(&rng, x, 4);
        tu_random(&rng, y, 4);
        ck_assert_int_eq(trn_plucker(x, y, xi), TRN_OK);
        ck_assert_int_eq(trn_join_matrix(xi, J), TRN_OK);
        const double a = trn_rng_normal(&rng), b = trn_rng_normal(&rng);
        double z[4], Jz[4];
        for (int i = 0; i < 4; ++i)
            z[i] = a * x[i] + b * y[i];
        tu_apply4(J, z, Jz);
        ck_assert_double_le(tu_norm(Jz, 4), 1e-14 * tu_norm(xi, 6) * tu_norm(z, 4));
        /* skew symmetric */
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                ck_assert_double_eq(J[4 * r + c], -J[4 * c + r]);
        int on = -1;
        ck_assert_int_eq(trn_point_on_line(xi, z, TOL, &on), TRN_OK);
        ck_assert_int_eq(on, 1);
        double w[4];
        tu_random(&rng, w, 4);
        ck_assert_int_eq(trn_point_on_line(xi, w, TOL, &on), TRN_OK);
        ck_assert_int_eq(on, 0);
    }
}
END_TEST

START_TEST(test_plane_through_line_and_point)
{
    trn_rng rng;
    trn_rng_seed(&rng, 7);
    for (int trial = 0; trial < 100; ++trial) {
        double x[4], y[4], z[4], xi[6], p[4], ref[4];
        tu_random(&rng, x, 4);
        tu_random(&rng, y, 4);
        tu_random(&rng, z, 4);
        ck_assert_int_eq(trn_plucker(x, y, xi), TRN_OK);
        ck_assert_int_eq(trn_plane_through_line_point(xi, z, p), TRN_OK);
        tu_plane3(x, y, z, ref);
        /* the same plane as the cofactor formula, and it contains x, y, z */
        ck_assert_double_ge(tu_abs_cos(p, ref, 4), 1.0 - 1e-13);
        const double *pts[3] = {x, y, z};
        for (int k = 0; k < 3; ++k) {
            const double d = p[0] * pts[k][0] + p[1] * pts[k][1] + p[2] * pts[k][2] + p[3] * pts[k][3];
            ck_assert_double_le(fabs(d), 1e-14 * tu_norm(p, 4) * tu_norm(pts[k], 4));
        }
        /* Singular values of [xi∨] are (‖xi‖, ‖xi‖, 0, 0): ‖[xi∨] z‖ <= ‖xi‖ ‖z‖. */
        ck_assert_double_le(tu_norm(p, 4), tu_norm(xi, 6) * tu_norm(z, 4) * (1 + 1e-14));
    }
    /* A point on the line spans no plane. */
    double x[4] = {1, 2, 3, 4}, y[4] = {0, 1, 0, 1}, xi[6], p[4] = {SENTINEL, 0, 0, 0};
    ck_assert_int_eq(trn_plucker(x, y, xi), TRN_OK);
    ck_assert_int_eq(trn_plane_through_line_point(xi, x, p), TRN_ERR_DEGENERATE);
    ck_assert_double_eq(p[0], SENTINEL);
}
END_TEST

/* ---------------------------------------------------------------- rays */

START_TEST(test_ray_contains_pinhole_and_retinal_point)
{
    trn_rng rng;
    trn_rng_seed(&rng, 8);
    for (int trial = 0; trial < 100; ++trial) {
        double c[4], Pi[12], u[3], y[4], xi[6], ref[6];
        tu_random(&rng, c, 4);
        tu_random(&rng, Pi, 12);
        tu_random(&rng, u, 3);
        for (int r = 0; r < 4; ++r)
            y[r] = Pi[3 * r] * u[0] + Pi[3 * r + 1] * u[1] + Pi[3 * r + 2] * u[2];
        ck_assert_int_eq(trn_ray(c, Pi, u, xi), TRN_OK);
        tu_plucker_minors(c, y, ref);
        for (int i = 0; i < 6; ++i)
            ck_assert_double_eq_tol(xi[i], ref[i], 1e-14 * tu_norm(ref, 6));
        int on = -1;
        ck_assert_int_eq(trn_point_on_line(xi, c, TOL, &on), TRN_OK);
        ck_assert_int_eq(on, 1);
        ck_assert_int_eq(trn_point_on_line(xi, y, TOL, &on), TRN_OK);
        ck_assert_int_eq(on, 1);
    }
}
END_TEST

START_TEST(test_ray_degenerate_camera)
{
    /* First column of Pi is the pinhole: the image point (1,0,0) sits on it. */
    double c[4] = {1, 2, 3, 1};
    double Pi[12] = {1, 0, 0, 2, 1, 0, 3, 0, 1, 1, 0, 0};
    double u[3] = {1, 0, 0}, xi[6] = {SENTINEL};
    ck_assert_int_eq(trn_ray(c, Pi, u, xi), TRN_ERR_DEGENERATE);
    ck_assert_double_eq(xi[0], SENTINEL);
    double zero_pi[12] = {0};
    double u2[3] = {0.5, 0.1, 1};
    ck_assert_int_eq(trn_ray(c, zero_pi, u2, xi), TRN_ERR_ZERO_VECTOR);
    double u0[3] = {0, 0, 0};
    ck_assert_int_eq(trn_ray(c, Pi, u0, xi), TRN_ERR_ZERO_VECTOR);
}
END_TEST

/* ---------------------------------------------------------------- Eq. 3, Lemma 3 */

/* D_ijk by Sarrus on rows i, j, k (1-based) of [xi1 xi2 xi3]. */
static double ref_minor(const double *a, const double *b, const double *c, int i, int j, int k)
{
    const int rows[3] = {i - 1, j - 1, k - 1};
    double m[9];
    for (int r = 0; r < 3; ++r) {
        m[3 * r] = a[rows[r]];
        m[3 * r + 1] = b[rows[r]];
        m[3 * r + 2] = c[rows[r]];
    }
    return tu_det3(m);
}

static void ref_minors(const double *a, const double *b, const double *c, double T[4])
{
    T[0] = ref_minor(a, b, c, 4, 5, 6);
    T[1] = ref_minor(a, b, c, 2, 3, 4);
    T[2] = ref_minor(a, b, c, 3, 1, 5);
    T[3] = ref_minor(a, b, c, 1, 2, 6);
}

START_TEST(test_minors_match_determinants)
{
    trn_rng rng;
    trn_rng_seed(&rng, 9);
    for (int trial = 0; trial < 300; ++trial) {
        double a[6], b[6], c[6], T[4], ref[4];
        /* any 6-vectors, not only lines */
        tu_random(&rng, a, 6);
        tu_random(&rng, b, 6);
        tu_random(&rng, c, 6);
        ck_assert_int_eq(trn_line_minors(a, b, c, T), TRN_OK);
        ref_minors(a, b, c, ref);
        const double scale = tu_norm(a, 6) * tu_norm(b, 6) * tu_norm(c, 6);
        for (int j = 0; j < 4; ++j)
            ck_assert_double_eq_tol(T[j], ref[j], 1e-14 * scale);
    }
}
END_TEST

START_TEST(test_minors_batch_matches_single)
{
    enum { N = 37, S1 = 7, S2 = 6, S3 = 9, ST = 5 };
    trn_rng rng;
    trn_rng_seed(&rng, 10);
    double a[N * S1], b[N * S2], c[N * S3], T[N * ST], bc[6];
    tu_random(&rng, a, N * S1);
    tu_random(&rng, b, N * S2);
    tu_random(&rng, c, N * S3);
    tu_random(&rng, bc, 6);
    for (int k = 0; k < N * ST; ++k)
        T[k] = SENTINEL;
    ck_assert_int_eq(trn_line_minors_batch(N, a, S1, b, S2, c, S3, T, ST), TRN_OK);
    for (int k = 0; k < N; ++k) {
        double ref[4];
        ck_assert_int_eq(trn_line_minors(a + k * S1, b + k * S2, c + k * S3, ref), TRN_OK);
        for (int j = 0; j < 4; ++j)
            ck_assert_double_eq(T[k * ST + j], ref[j]); /* same arithmetic: bit-identical */
        ck_assert_double_eq(T[k * ST + 4], SENTINEL);  /* the gap is not written */
    }
    /* stride 0 broadcasts one line */
    ck_assert_int_eq(trn_line_minors_batch(N, a, S1, bc, 0, c, S3, T, 4), TRN_OK);
    for (int k = 0; k < N; ++k) {
        double ref[4];
        ck_assert_int_eq(trn_line_minors(a + k * S1, bc, c + k * S3, ref), TRN_OK);
        for (int j = 0; j < 4; ++j)
            ck_assert_double_eq(T[k * 4 + j], ref[j]);
    }
    /* empty batch */
    ck_assert_int_eq(trn_line_minors_batch(0, a, 6, b, 6, c, 6, T, 4), TRN_OK);
}
END_TEST

/* Lemma 3: a transversal through x_j makes T_j = 0 while the other minors are generically non-zero. */
START_TEST(test_lemma3_transversal_through_fundamental_point)
{
    const int j = _i;
    trn_rng rng;
    trn_rng_seed(&rng, 100 + (uint64_t)j);
    double xj[4] = {0, 0, 0, 0};
    xj[j == 0 ? 3 : j - 1] = 1.0; /* x0 = (0,0,0,1), x1 = (1,0,0,0), ... */
    for (int trial = 0; trial < 50; ++trial) {
        double P[4], lines[3][6];
        tu_random(&rng, P, 4);
        for (int k = 0; k < 3; ++k) {
            /* A_k on the transversal x_j ∨ P, B_k anywhere */
            double A[4], B[4];
            const double s = trn_rng_normal(&rng), t = trn_rng_normal(&rng);
            for (int i = 0; i < 4; ++i)
                A[i] = s * xj[i] + t * P[i];
            tu_random(&rng, B, 4);
            ck_assert_int_eq(trn_plucker(A, B, lines[k]), TRN_OK);
        }
        double T[4];
        ck_assert_int_eq(trn_line_minors(lines[0], lines[1], lines[2], T), TRN_OK);
        const double scale = tu_norm(lines[0], 6) * tu_norm(lines[1], 6) * tu_norm(lines[2], 6);
        for (int m = 0; m < 4; ++m) {
            if (m == j)
                ck_assert_double_le(fabs(T[m]) / scale, 1e-14);
            else
                ck_assert_double_ge(fabs(T[m]) / scale, 1e-8);
        }
    }
}
END_TEST

/* ---------------------------------------------------------------- Lemma 1: six configurations */

/* Each configuration built from explicit points, independent of trn_line_config_example. */
static void build_config(int config, trn_rng *rng, const double H[16], int scale, double out[3][6])
{
    double p[6][4], q[6][4];
    for (int k = 0; k < 6; ++k)
        tu_random(rng, p[k], 4);
    /* points derived linearly, before the change of coordinates */
    for (int i = 0; i < 4; ++i) {
        const double a = 0.7, b = -1.3;
        p[5][i] = a * p[1][i] + b * p[2][i]; /* in the plane of p0, p1, p2 with p0 */
    }
    for (int k = 0; k < 6; ++k)
        tu_apply4(H, p[k], q[k]);
    static const int pairs[7][3][2] = {
        {{0, 1}, {2, 3}, {0, 1}}, /* 0: first line repeated */
        {{0, 1}, {0, 2}, {0, 3}}, /* 1: bundle through p0 */
        {{0, 1}, {0, 2}, {0, 5}}, /* 2: flat pencil through p0 in plane p0 p1 p2 */
        {{0, 1}, {1, 2}, {2, 0}}, /* 3: triangle */
        {{3, 0}, {0, 1}, {1, 4}}, /* 4: chain */
        {{0, 3}, {0, 4}, {1, 2}}, /* 5: two through p0, one skew */
        {{0, 1}, {2, 3}, {4, 5}}, /* 6: generic (p5 is not special for p4) */
    };
    for (int k = 0; k < 3; ++k) {
        ck_assert_int_eq(trn_plucker(q[pairs[config][k][0]], q[pairs[config][k][1]], out[k]), TRN_OK);
        if (scale) {
            const double s = tu_random_scale(rng);
            for (int i = 0; i < 6; ++i)
                out[k][i] *= s;
        }
    }
}

START_TEST(test_six_configurations)
{
    const int config = _i;
    trn_rng rng;
    trn_rng_seed(&rng, 200 + (uint64_t)config);
    const double I[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (int trial = 0; trial < 60; ++trial) {
        double H[16], l[3][6];
        /* a third of the trials in the original frame, the rest after a random
         * projective change of coordinates; half of those also randomly rescaled */
        const int mode = trial % 3;
        if (mode == 0)
            memcpy(H, I, sizeof H);
        else
            tu_random_homography(&rng, H);
        build_config(config, &rng, H, mode == 2, l);
        trn_line_config got = (trn_line_config)-1;
        ck_assert_int_eq(trn_classify_lines(l[0], l[1], l[2], TOL, &got), TRN_OK);
        ck_assert_msg((int)got == config, "trial %d: built %d, classified %d", trial, config, (int)got);
        int conv = -1;
        double pt[4];
        if (config == 0) {
            ck_assert_int_eq(trn_lines_converge(l[0], l[1], l[2], TOL, &conv, pt), TRN_ERR_DEGENERATE);
            continue;
        }
        ck_assert_int_eq(trn_lines_converge(l[0], l[1], l[2], TOL, &conv, pt), TRN_OK);
        ck_assert_int_eq(conv, config <= 2);
    }
}
END_TEST

START_TEST(test_config_examples_classify)
{
    for (int config = 0; config <= 6; ++config)
        for (uint64_t seed = 0; seed < 100; ++seed) {
            double a[6], b[6], c[6];
            trn_line_config got;
            ck_assert_int_eq(trn_line_config_example(config, seed, a, b, c), TRN_OK);
            ck_assert_int_eq(trn_classify_lines(a, b, c, TOL, &got), TRN_OK);
            ck_assert_int_eq((int)got, config);
        }
    double a[6], b[6], c[6];
    ck_assert_int_eq(trn_line_config_example(7, 0, a, b, c), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_line_config_example(-1, 0, a, b, c), TRN_ERR_INVALID_ARGUMENT);
}
END_TEST

START_TEST(test_config_strings)
{
    for (int k = 0; k <= 6; ++k) {
        ck_assert_ptr_nonnull(trn_line_config_string(k));
        ck_assert_ptr_nonnull(trn_transversal_family_string(k));
        for (int m = 0; m < k; ++m) {
            ck_assert_str_ne(trn_line_config_string(k), trn_line_config_string(m));
            ck_assert_str_ne(trn_transversal_family_string(k), trn_transversal_family_string(m));
        }
    }
    ck_assert_str_eq(trn_transversal_family_string(1), "a bundle of lines");
    ck_assert_str_eq(trn_line_config_string(7), "unknown");
    ck_assert_str_eq(trn_transversal_family_string(-1), "unknown");
}
END_TEST

/* ---------------------------------------------------------------- Prop. 2 */

START_TEST(test_converge_returns_common_point)
{
    trn_rng rng;
    trn_rng_seed(&rng, 300);
    for (int trial = 0; trial < 100; ++trial) {
        double P[4], l[3][6], pt[4];
        tu_random(&rng, P, 4);
        for (int k = 0; k < 3; ++k) {
            double B[4];
            tu_random(&rng, B, 4);
            ck_assert_int_eq(trn_plucker(P, B, l[k]), TRN_OK);
        }
        int conv = -1;
        ck_assert_int_eq(trn_lines_converge(l[0], l[1], l[2], TOL, &conv, pt), TRN_OK);
        ck_assert_int_eq(conv, 1);
        ck_assert_double_eq_tol(tu_norm(pt, 4), 1.0, 1e-14);
        ck_assert_double_ge(tu_abs_cos(pt, P, 4), 1.0 - 1e-12);
        /* the point is optional */
        ck_assert_int_eq(trn_lines_converge(l[0], l[1], l[2], TOL, &conv, NULL), TRN_OK);
        ck_assert_int_eq(conv, 1);
    }
}
END_TEST

/* Fig. 1 right: three rays in the trifocal plane are pairwise coplanar yet not convergent. */
START_TEST(test_trifocal_plane_counterexample)
{
    trn_rng rng;
    trn_rng_seed(&rng, 400);
    for (int trial = 0; trial < 50; ++trial) {
        double c[3][4], Pi[3][12], tau[4], rays[3][6];
        for (int j = 0; j < 3; ++j) {
            tu_random(&rng, c[j], 4);
            tu_random(&rng, Pi[j], 12);
        }
        tu_plane3(c[0], c[1], c[2], tau);
        for (int j = 0; j < 3; ++j) {
            /* u on the image line Pi^T tau: Pi u is in the trifocal plane */
            double line[3], r[3], u[3];
            for (int k = 0; k < 3; ++k)
                line[k] = Pi[j][k] * tau[0] + Pi[j][3 + k] * tau[1] + Pi[j][6 + k] * tau[2] +
                          Pi[j][9 + k] * tau[3];
            tu_random(&rng, r, 3);
            u[0] = line[1] * r[2] - line[2] * r[1];
            u[1] = line[2] * r[0] - line[0] * r[2];
            u[2] = line[0] * r[1] - line[1] * r[0];
            ck_assert_int_eq(trn_ray(c[j], Pi[j], u, rays[j]), TRN_OK);
        }
        for (int a = 0; a < 3; ++a)
            for (int b = a + 1; b < 3; ++b) {
                int cop = -1;
                ck_assert_int_eq(trn_lines_coplanar(rays[a], rays[b], TOL, &cop), TRN_OK);
                ck_assert_int_eq(cop, 1);
            }
        trn_line_config cfg;
        ck_assert_int_eq(trn_classify_lines(rays[0], rays[1], rays[2], TOL, &cfg), TRN_OK);
        ck_assert_int_eq(cfg, TRN_LINES_TRIANGLE);
        int conv = -1;
        double pt[4] = {SENTINEL, 0, 0, 0};
        ck_assert_int_eq(trn_lines_converge(rays[0], rays[1], rays[2], TOL, &conv, pt), TRN_OK);
        ck_assert_int_eq(conv, 0);
        ck_assert_double_eq(pt[0], SENTINEL);
    }
}
END_TEST

/* ---------------------------------------------------------------- scale and magnitude */

START_TEST(test_huge_and_tiny_magnitudes)
{
    double a[6], b[6], c[6];
    ck_assert_int_eq(trn_line_config_example(TRN_LINES_CONCURRENT, 7, a, b, c), TRN_OK);
    for (int i = 0; i < 6; ++i) {
        a[i] *= 1e300;
        b[i] *= 1e-300;
        c[i] *= 1e150;
    }
    trn_line_config cfg;
    int conv = -1;
    double pt[4];
    ck_assert_int_eq(trn_classify_lines(a, b, c, TOL, &cfg), TRN_OK);
    ck_assert_int_eq(cfg, TRN_LINES_CONCURRENT);
    ck_assert_int_eq(trn_lines_converge(a, b, c, TOL, &conv, pt), TRN_OK);
    ck_assert_int_eq(conv, 1);
    /* the minors themselves overflow: reported, not returned as Inf */
    double T[4] = {SENTINEL, SENTINEL, SENTINEL, SENTINEL};
    double b2[6];
    for (int i = 0; i < 6; ++i)
        b2[i] = b[i] * 1e300 * 1e300; /* |b2| ~ 1e300: the product of norms is ~1e750 */
    ck_assert_int_eq(trn_line_minors(a, b2, c, T), TRN_ERR_RANGE);
    ck_assert_double_eq(T[0], SENTINEL);
    /* Plücker vectors of huge and tiny points */
    double x[4] = {1e200, 2e200, -1e200, 3e200}, y[4] = {1e200, 0, 1e200, 1e200}, xi[6];
    ck_assert_int_eq(trn_plucker(x, y, xi), TRN_ERR_RANGE);
    double xt[4] = {1e-200, 2e-200, -1e-200, 3e-200}, yt[4] = {1e-200, 0, 1e-200, 1e-200};
    xi[0] = SENTINEL;
    ck_assert_int_eq(trn_plucker(xt, yt, xi), TRN_ERR_RANGE); /* ~1e-400 underflows to zero */
    ck_assert_double_eq(xi[0], SENTINEL);
    double xs[4] = {1e-100, 2e-100, -1e-100, 3e-100}, ys[4] = {1e-100, 0, 1e-100, 1e-100}, ref[6];
    ck_assert_int_eq(trn_plucker(xs, ys, xi), TRN_OK);
    tu_plucker_minors(xs, ys, ref);
    for (int i = 0; i < 6; ++i) { /* compare at unit scale: tu_norm would underflow */
        xi[i] *= 1e200;
        ref[i] *= 1e200;
    }
    for (int i = 0; i < 6; ++i)
        ck_assert_double_eq_tol(xi[i], ref[i], 1e-14 * tu_norm(ref, 6));
}
END_TEST

/* ---------------------------------------------------------------- bad input */

START_TEST(test_bad_input_null)
{
    double p[4] = {1, 0, 0, 1}, q[4] = {0, 1, 0, 1}, l[6], m[6], n6[6], out4[4], J[16], b;
    double Pi[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, u[3] = {1, 1, 1};
    int flag;
    trn_line_config cfg;
    ck_assert_int_eq(trn_line_config_example(6, 1, l, m, n6), TRN_OK);
    ck_assert_int_eq(trn_plucker(NULL, q, l), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_plucker(p, NULL, l), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_plucker(p, q, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bilinear(NULL, m, &b), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_bilinear(l, m, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_is_line(NULL, TOL, &flag), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_is_line(l, TOL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_lines_coplanar(l, NULL, TOL, &flag), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_lines_coplanar(l, m, TOL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_join_matrix(NULL, J), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_join_matrix(l, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_plane_through_line_point(l, NULL, out4), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_plane_through_line_point(l, p, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_point_on_line(NULL, p, TOL, &flag), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_point_on_line(l, p, TOL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ray(NULL, Pi, u, l), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ray(p, NULL, u, l), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ray(p, Pi, NULL, l), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ray(p, Pi, u, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_line_minors(l, m, NULL, out4), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_line_minors(l, m, n6, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_line_minors_batch(1, NULL, 6, m, 6, n6, 6, out4, 4), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_line_minors_batch(0, l, 6, m, 6, n6, 6, NULL, 4), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_classify_lines(l, m, n6, TOL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_classify_lines(NULL, m, n6, TOL, &cfg), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_lines_converge(l, m, n6, TOL, NULL, out4), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_lines_converge(l, NULL, n6, TOL, &flag, out4), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_line_config_example(1, 0, NULL, m, n6), TRN_ERR_NULL_POINTER);
}
END_TEST

START_TEST(test_bad_input_nonfinite)
{
    const double bad_values[3] = {NAN, INFINITY, -INFINITY};
    for (int v = 0; v < 3; ++v)
        for (int pos = 0; pos < 6; ++pos) {
            double l[6], m[6], n6[6], x[4] = {1, 2, 3, 4}, y[4] = {0, 1, 0, 1};
            double out4[4] = {SENTINEL}, out6[6] = {SENTINEL}, J[16] = {SENTINEL}, b = SENTINEL;
            double Pi[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, u[3] = {1, 1, 1};
            int flag = -7;
            trn_line_config cfg = (trn_line_config)-7;
            ck_assert_int_eq(trn_line_config_example(1, 3, l, m, n6), TRN_OK);
            l[pos] = bad_values[v];
            ck_assert_int_eq(trn_bilinear(l, m, &b), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_is_line(l, TOL, &flag), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_lines_coplanar(m, l, TOL, &flag), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_join_matrix(l, J), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_plane_through_line_point(l, x, out4), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_point_on_line(l, x, TOL, &flag), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_line_minors(m, n6, l, out4), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_line_minors_batch(1, m, 6, l, 6, n6, 6, out4, 4), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_classify_lines(m, l, n6, TOL, &cfg), TRN_ERR_NONFINITE);
            ck_assert_int_eq(trn_lines_converge(m, n6, l, TOL, &flag, out4), TRN_ERR_NONFINITE);
            if (pos < 4) {
                x[pos] = bad_values[v];
                ck_assert_int_eq(trn_plucker(x, y, out6), TRN_ERR_NONFINITE);
                ck_assert_int_eq(trn_plucker(y, x, out6), TRN_ERR_NONFINITE);
                ck_assert_int_eq(trn_ray(x, Pi, u, out6), TRN_ERR_NONFINITE);
                ck_assert_int_eq(trn_point_on_line(m, x, TOL, &flag), TRN_ERR_NONFINITE);
            }
            if (pos < 3) {
                u[pos] = bad_values[v];
                ck_assert_int_eq(trn_ray(y, Pi, u, out6), TRN_ERR_NONFINITE);
            }
            Pi[2 * pos] = bad_values[v];
            ck_assert_int_eq(trn_ray(y, Pi, (double[3]){1, 1, 1}, out6), TRN_ERR_NONFINITE);
            /* nothing was written */
            ck_assert_double_eq(out4[0], SENTINEL);
            ck_assert_double_eq(out6[0], SENTINEL);
            ck_assert_double_eq(J[0], SENTINEL);
            ck_assert_double_eq(b, SENTINEL);
            ck_assert_int_eq(flag, -7);
            ck_assert_int_eq((int)cfg, -7);
        }
}
END_TEST

START_TEST(test_bad_input_zero_and_not_a_line)
{
    double zero[6] = {0}, l[6], m[6], n6[6], x[4] = {1, 2, 3, 4}, out4[4], J[16], out6[6];
    int flag;
    trn_line_config cfg;
    ck_assert_int_eq(trn_line_config_example(1, 3, l, m, n6), TRN_OK);
    double zero4[4] = {0};
    ck_assert_int_eq(trn_plucker(zero4, x, out6), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_plucker(x, x, out6), TRN_ERR_DEGENERATE);
    double x2[4] = {-2, -4, -6, -8}; /* the same point of P^3 */
    ck_assert_int_eq(trn_plucker(x, x2, out6), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_is_line(zero, TOL, &flag), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_join_matrix(zero, J), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_classify_lines(l, zero, n6, TOL, &cfg), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_lines_converge(l, m, zero, TOL, &flag, out4), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_point_on_line(l, zero4, TOL, &flag), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_plane_through_line_point(l, zero4, out4), TRN_ERR_ZERO_VECTOR);
    /* a 6-vector that fails the Klein test where a line is required */
    double v[6] = {1, 0, 0, 1, 0, 0};
    ck_assert_int_eq(trn_join_matrix(v, J), TRN_ERR_NOT_A_LINE);
    ck_assert_int_eq(trn_lines_coplanar(v, l, TOL, &flag), TRN_ERR_NOT_A_LINE);
    ck_assert_int_eq(trn_point_on_line(v, x, TOL, &flag), TRN_ERR_NOT_A_LINE);
    ck_assert_int_eq(trn_plane_through_line_point(v, x, out4), TRN_ERR_NOT_A_LINE);
    ck_assert_int_eq(trn_classify_lines(l, m, v, TOL, &cfg), TRN_ERR_NOT_A_LINE);
    ck_assert_int_eq(trn_lines_converge(v, m, n6, TOL, &flag, out4), TRN_ERR_NOT_A_LINE);
    /* minors and the bilinear form are defined on any 6-vectors */
    ck_assert_int_eq(trn_line_minors(v, m, n6, out4), TRN_OK);
    /* the Klein test is relative: a line off by 1e-6 passes at 1e-5 and fails at 1e-7 */
    double w[6];
    for (int i = 0; i < 6; ++i)
        w[i] = l[i];
    w[0] += 1e-6 * tu_norm(l, 6);
    double bw;
    ck_assert_int_eq(trn_bilinear(w, w, &bw), TRN_OK);
    const double rel = fabs(bw) / (tu_norm(w, 6) * tu_norm(w, 6));
    ck_assert_double_gt(rel, 1e-7);
    ck_assert_double_lt(rel, 1e-5);
    ck_assert_int_eq(trn_is_line(w, 1e-5, &flag), TRN_OK);
    ck_assert_int_eq(flag, 1);
    ck_assert_int_eq(trn_is_line(w, 1e-7, &flag), TRN_OK);
    ck_assert_int_eq(flag, 0);
}
END_TEST

START_TEST(test_bad_input_tolerance_and_strides)
{
    double l[6], m[6], n6[6], out4[8], x[4] = {1, 2, 3, 4};
    int flag;
    trn_line_config cfg;
    ck_assert_int_eq(trn_line_config_example(1, 3, l, m, n6), TRN_OK);
    const double bad_tol[3] = {-1e-9, NAN, INFINITY};
    for (int k = 0; k < 3; ++k) {
        ck_assert_int_eq(trn_is_line(l, bad_tol[k], &flag), TRN_ERR_INVALID_ARGUMENT);
        ck_assert_int_eq(trn_lines_coplanar(l, m, bad_tol[k], &flag), TRN_ERR_INVALID_ARGUMENT);
        ck_assert_int_eq(trn_point_on_line(l, x, bad_tol[k], &flag), TRN_ERR_INVALID_ARGUMENT);
        ck_assert_int_eq(trn_classify_lines(l, m, n6, bad_tol[k], &cfg), TRN_ERR_INVALID_ARGUMENT);
        ck_assert_int_eq(trn_lines_converge(l, m, n6, bad_tol[k], &flag, out4), TRN_ERR_INVALID_ARGUMENT);
    }
    for (size_t s = 1; s < 6; ++s) {
        ck_assert_int_eq(trn_line_minors_batch(1, l, s, m, 6, n6, 6, out4, 4), TRN_ERR_BAD_STRIDE);
        ck_assert_int_eq(trn_line_minors_batch(1, l, 6, m, s, n6, 6, out4, 4), TRN_ERR_BAD_STRIDE);
        ck_assert_int_eq(trn_line_minors_batch(1, l, 6, m, 6, n6, s, out4, 4), TRN_ERR_BAD_STRIDE);
    }
    for (size_t s = 0; s < 4; ++s)
        ck_assert_int_eq(trn_line_minors_batch(1, l, 6, m, 6, n6, 6, out4, s), TRN_ERR_BAD_STRIDE);
}
END_TEST

static Suite *geometry_suite(void)
{
    Suite *s = suite_create("geometry");
    TCase *t;

    t = tcase_create("plucker");
    tcase_add_test(t, test_plucker_matches_minors);
    tcase_add_test(t, test_plucker_scales_and_swaps);
    tcase_add_test(t, test_klein_on_random_lines);
    tcase_add_test(t, test_bilinear_is_minus_det);
    tcase_add_test(t, test_coplanar_and_skew_pairs);
    suite_add_tcase(s, t);

    t = tcase_create("join");
    tcase_add_test(t, test_join_matrix_kills_points_of_the_line);
    tcase_add_test(t, test_plane_through_line_and_point);
    tcase_add_test(t, test_ray_contains_pinhole_and_retinal_point);
    tcase_add_test(t, test_ray_degenerate_camera);
    suite_add_tcase(s, t);

    t = tcase_create("minors");
    tcase_add_test(t, test_minors_match_determinants);
    tcase_add_test(t, test_minors_batch_matches_single);
    tcase_add_loop_test(t, test_lemma3_transversal_through_fundamental_point, 0, 4);
    suite_add_tcase(s, t);

    t = tcase_create("configurations");
    tcase_add_loop_test(t, test_six_configurations, 0, 7);
    tcase_add_test(t, test_config_examples_classify);
    tcase_add_test(t, test_config_strings);
    tcase_add_test(t, test_converge_returns_common_point);
    tcase_add_test(t, test_trifocal_plane_counterexample);
    tcase_add_test(t, test_huge_and_tiny_magnitudes);
    suite_add_tcase(s, t);

    t = tcase_create("bad_input");
    tcase_add_test(t, test_bad_input_null);
    tcase_add_test(t, test_bad_input_nonfinite);
    tcase_add_test(t, test_bad_input_zero_and_not_a_line);
    tcase_add_test(t, test_bad_input_tolerance_and_strides);
    suite_add_tcase(s, t);
    return s;
}

int main(void)
{
    return tu_run(geometry_suite());
}
