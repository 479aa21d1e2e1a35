/* PHT Appendices I and II: the join-matrix system (Eq. 19), the reduced minors
 * (Eq. 20-21), Prop. B and the ambiguity family of Prop. A (Eq. 23-29).
 * Oracles: 4x4 determinants by cofactors, 3x3 minors by Sarrus (test_util.h), the
 * paper's own printed identities, and the construction of each configuration. */
#include "test_util.h"
#include "trinocular.h"

#include <check.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#define TOL 1e-9

static const double fundamental[4][4] = {{0, 0, 0, 1}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
/* The example pinholes of Prop. A (Eq. 26, Fig. 14). */
static const double paper_c[3][4] = {{1, 0, 1, 1}, {0, 1, 1, 1}, {1, 1, 0, 1}};

static void random_line(trn_rng *rng, double xi[6])
{
    double x[4], y[4];
    tu_random(rng, x, 4);
    tu_random(rng, y, 4);
    tu_plucker_minors(x, y, xi);
}

/* Row r of the join matrix [[u]x, v; -v^T, 0] written out here (rows 1..3 first, 0 last). */
static void join_row(const double xi[6], int r, double p[4])
{
    const double *u = xi, *v = xi + 3;
    const double J[16] = {0, -u[2], u[1], v[0], u[2], 0, -u[0], v[1],
                          -u[1], u[0], 0, v[2], -v[0], -v[1], -v[2], 0};
    const int row = r == 0 ? 3 : r - 1;
    memcpy(p, J + 4 * row, 4 * sizeof(double));
}

static double literal_det(const double *l, const double *m, const double *n, int i, int j, int k, int q)
{
    double M[16];
    join_row(l, i, M);
    join_row(l, j, M + 4);
    join_row(m, k, M + 8);
    join_row(n, q, M + 12);
    return tu_det4(M);
}

/* D_abc (1-based rows) of [l m n] by Sarrus. */
static double D(const double *l, const double *m, const double *n, int a, int b, int c)
{
    const double M[9] = {l[a - 1], m[a - 1], n[a - 1], l[b - 1], m[b - 1], n[b - 1],
                         l[c - 1], m[c - 1], n[c - 1]};
    return tu_det3(M);
}

static double bil(const double *l, const double *m)
{
    return tu_dot(l, m + 3, 3) + tu_dot(l + 3, m, 3);
}

/* The divisor table of trn_reduced_minor: (λ | x_i ∨ x_j) as a Plücker coordinate. */
static double divisor(const double *l, int i, int j)
{
    const int a = i < j ? i : j, b = i < j ? j : i;
    const double sign = i < j ? 1.0 : -1.0;
    double c = 0.0;
    if (a == 0)
        c = l[2 + b]; /* v_b */
    else if (a == 1 && b == 2)
        c = l[2];
    else if (a == 1 && b == 3)
        c = -l[1];
    else
        c = l[0];
    return sign * c;
}

/* ---------------------------------------------------------------- Eq. 20-21 */

START_TEST(test_reduced_minor_eq21)
{
    trn_rng rng;
    trn_rng_seed(&rng, 101);
    for (int trial = 0; trial < 300; ++trial) {
        double l[6], m[6], n[6];
        random_line(&rng, l);
        random_line(&rng, m);
        random_line(&rng, n);
        const double scale = tu_norm(l, 6) * tu_norm(m, 6) * tu_norm(n, 6);
        double A[4][4];
        for (int k = 0; k < 4; ++k)
            for (int q = 0; q < 4; ++q) {
                ck_assert_int_eq(trn_reduced_minor(l, m, n, 1, 2, k, q, &A[k][q]), TRN_OK);
                ck_assert_double_le(fabs(A[k][q]), (1 + 1e-12) * scale);
                /* Eq. 20 as printed: Det / λ3 */
                const double lit = literal_det(l, m, n, 1, 2, k, q) / l[2];
                ck_assert_double_eq_tol(A[k][q], lit, 1e-11 * scale * tu_norm(l, 6) / fabs(l[2]));
            }
        /* Eq. 21 */
        const double e = 1e-12 * scale;
        ck_assert_double_eq_tol(A[1][1], -D(l, m, n, 2, 3, 4), e);
        ck_assert_double_eq_tol(A[2][2], -D(l, m, n, 3, 1, 5), e);
        ck_assert_double_eq_tol(A[1][2] + A[2][1], D(l, m, n, 1, 3, 4) - D(l, m, n, 2, 3, 5), e);
        ck_assert_double_eq_tol(A[1][2] - A[2][1],
                                l[2] * bil(m, n) - m[2] * bil(n, l) - n[2] * bil(l, m), e);
        /* Every other pair of rows of [λ∨], divided by its own coordinate, gives the same value. */
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                if (i == j)
                    continue;
                const int k = (i + j) % 4, q = (3 * i + j) % 4;
                double a;
                ck_assert_int_eq(trn_reduced_minor(l, m, n, i, j, k, q, &a), TRN_OK);
                ck_assert_double_eq_tol(a, A[k][q], 1e-13 * scale);
                const double lit = literal_det(l, m, n, i, j, k, q) / divisor(l, i, j);
                ck_assert_double_eq_tol(a, lit, 1e-11 * scale * tu_norm(l, 6) / fabs(divisor(l, i, j)));
            }
    }
}
END_TEST

/* A_12kl = 0 iff the meet of μ̄_k and ν̄_l is a transversal (Fig. 13): λ through a point of it. */
START_TEST(test_reduced_minor_vanishes_on_transversal)
{
    trn_rng rng;
    trn_rng_seed(&rng, 102);
    for (int trial = 0; trial < 200; ++trial) {
        const int k = trial % 4, q = (trial / 4) % 4;
        double m[6], n[6], pk[4], pl[4], z[4], y[4], l[6];
        random_line(&rng, m);
        random_line(&rng, n);
        join_row(m, k, pk);
        join_row(n, q, pl);
        /* a point z on both planes: the null vector of [pk; pl; r1; r2] minus two random rows,
         * taken as the plane-plane-plane-plane cofactor point of pk, pl and a random plane */
        double r[4];
        tu_random(&rng, r, 4);
        tu_plane3(pk, pl, r, z); /* duality: the "plane" through three planes is their common point */
        tu_random(&rng, y, 4);
        tu_plucker_minors(z, y, l);
        const double scale = tu_norm(l, 6) * tu_norm(m, 6) * tu_norm(n, 6);
        double a;
        ck_assert_int_eq(trn_reduced_minor(l, m, n, 1, 2, k, q, &a), TRN_OK);
        ck_assert_double_le(fabs(a), 1e-13 * scale);
        ck_assert_double_le(fabs(tu_dot(pk, z, 4)), 1e-12 * tu_norm(pk, 4) * tu_norm(z, 4));
    }
}
END_TEST

START_TEST(test_reduced_minor_bad_input)
{
    trn_rng rng;
    trn_rng_seed(&rng, 103);
    double l[6], m[6], n[6], a = 7.0;
    random_line(&rng, l);
    random_line(&rng, m);
    random_line(&rng, n);
    ck_assert_int_eq(trn_reduced_minor(NULL, m, n, 1, 2, 1, 1, &a), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_reduced_minor(l, m, n, 1, 2, 1, 1, NULL), TRN_ERR_NULL_POINTER);
    const int bad[][4] = {{1, 1, 0, 0}, {-1, 2, 0, 0}, {1, 4, 0, 0}, {1, 2, 4, 0}, {1, 2, 0, -1}};
    for (size_t b = 0; b < sizeof bad / sizeof bad[0]; ++b)
        ck_assert_int_eq(trn_reduced_minor(l, m, n, bad[b][0], bad[b][1], bad[b][2], bad[b][3], &a),
                         TRN_ERR_INVALID_ARGUMENT);
    double x[6];
    memcpy(x, m, sizeof x);
    x[4] = NAN;
    ck_assert_int_eq(trn_reduced_minor(l, x, n, 1, 2, 1, 1, &a), TRN_ERR_NONFINITE);
    x[4] = INFINITY;
    ck_assert_int_eq(trn_reduced_minor(l, x, n, 1, 2, 1, 1, &a), TRN_ERR_NONFINITE);
    const double zero[6] = {0}, notline[6] = {1, 2, 3, 4, 5, 6};
    ck_assert_int_eq(trn_reduced_minor(l, m, zero, 1, 2, 1, 1, &a), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_reduced_minor(notline, m, n, 1, 2, 1, 1, &a), TRN_ERR_NOT_A_LINE);
    /* The product of three 1e120 lines does not fit a double. */
    double big[3][6];
    for (int i = 0; i < 6; ++i)
        big[0][i] = 1e120 * l[i], big[1][i] = 1e120 * m[i], big[2][i] = 1e120 * n[i];
    ck_assert_int_eq(trn_reduced_minor(big[0], big[1], big[2], 1, 2, 1, 2, &a), TRN_ERR_RANGE);
    ck_assert_double_eq(a, 7.0);
}
END_TEST

/* ---------------------------------------------------------------- Eq. 19 */

START_TEST(test_join_system_cases)
{
    int conv = -1;
    double p[4], r = -1.0;
    /* Three lines through x0 = (0,0,0,1): the axes. */
    const double ax[3][6] = {{1, 0, 0, 0, 0, 0}, {0, 2, 0, 0, 0, 0}, {0, 0, -3, 0, 0, 0}};
    ck_assert_int_eq(trn_join_system_converges(ax[0], ax[1], ax[2], TOL, &conv, p, &r), TRN_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_double_le(r, 1e-15);
    for (int i = 0; i < 4; ++i)
        ck_assert_double_eq_tol(p[i], fundamental[0][i], 1e-15);
    /* Two equal lines and a third meeting them at a point: convergent, unique point. */
    trn_rng rng;
    trn_rng_seed(&rng, 104);
    double X[4], Y[4], Z[4], l[6], m[6], l2[6];
    tu_random(&rng, X, 4);
    tu_random(&rng, Y, 4);
    tu_random(&rng, Z, 4);
    tu_plucker_minors(X, Y, l);
    tu_plucker_minors(X, Z, m);
    for (int i = 0; i < 6; ++i)
        l2[i] = -4.0 * l[i];
    ck_assert_int_eq(trn_join_system_converges(l, l2, m, TOL, &conv, p, &r), TRN_OK);
    ck_assert_int_eq(conv, 1);
    ck_assert_double_ge(tu_abs_cos(p, X, 4), 1.0 - 1e-14);
    /* The same line three times: no unique common point. */
    conv = -1;
    ck_assert_int_eq(trn_join_system_converges(l, l2, l, TOL, &conv, p, &r), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(conv, -1);
    /* Two equal lines and a skew third: not convergent, residual away from 0. */
    double n[6];
    tu_random(&rng, X, 4);
    tu_random(&rng, Z, 4);
    tu_plucker_minors(X, Z, n);
    ck_assert_int_eq(trn_join_system_converges(l, l2, n, TOL, &conv, NULL, &r), TRN_OK);
    ck_assert_int_eq(conv, 0);
    ck_assert_double_gt(r, 1e-6);
    ck_assert_double_le(r, 1.0);
    /* Bad input */
    ck_assert_int_eq(trn_join_system_converges(NULL, l, m, TOL, &conv, p, &r), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_join_system_converges(l, l, m, TOL, NULL, p, &r), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_join_system_converges(l, n, m, -1.0, &conv, p, &r), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_join_system_converges(l, n, m, NAN, &conv, p, &r), TRN_ERR_INVALID_ARGUMENT);
    const double bad[6] = {1, 2, 3, 4, 5, 6}, nan6[6] = {NAN, 0, 0, 0, 0, 0}, zero[6] = {0};
    ck_assert_int_eq(trn_join_system_converges(l, bad, m, TOL, &conv, p, &r), TRN_ERR_NOT_A_LINE);
    ck_assert_int_eq(trn_join_system_converges(l, nan6, m, TOL, &conv, p, &r), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_join_system_converges(l, zero, m, TOL, &conv, p, &r), TRN_ERR_ZERO_VECTOR);
}
END_TEST

/* ---------------------------------------------------------------- Prop. B */

START_TEST(test_prop_b_pairs)
{
    trn_rng rng;
    trn_rng_seed(&rng, 105);
    double A[4], B[4], C[4], E[4], l[6], m[6], n[6];
    tu_random(&rng, A, 4);
    tu_random(&rng, B, 4);
    tu_random(&rng, C, 4);
    tu_random(&rng, E, 4);
    tu_plucker_minors(A, B, l);
    tu_plucker_minors(A, C, m);
    tu_plucker_minors(A, E, n);
    int conv = -1, pair[2] = {-5, -5};
    for (int j = 0; j < 4; ++j)
        for (int k = j + 1; k < 4; ++k) {
            ck_assert_int_eq(trn_reduced_minors_converge(l, m, n, j, k, TOL, &conv, pair), TRN_OK);
            ck_assert_int_eq(conv, 1);
            ck_assert_int_eq(pair[0], j);
            ck_assert_int_eq(pair[1], k);
        }
    /* μ through a point of the line x1 x2, (1, 2, 0, 0): pair (1, 2) fails the hypothesis. */
    const double on12[4] = {1, 2, 0, 0};
    double mu[6];
    tu_plucker_minors(on12, C, mu);
    conv = -1;
    ck_assert_int_eq(trn_reduced_minors_converge(l, mu, n, 1, 2, TOL, &conv, pair), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(conv, -1);
    ck_assert_int_eq(trn_reduced_minors_converge(l, mu, n, -1, -1, TOL, &conv, pair), TRN_OK);
    ck_assert_int_eq(conv, 0);
    ck_assert(!(pair[0] == 1 && pair[1] == 2));
    ck_assert_int_eq(trn_reduced_minors_converge(l, mu, n, 0, 3, TOL, &conv, NULL), TRN_OK);
    /* Bad pairs, equal lines, NULL */
    const int badpair[][2] = {{2, 1}, {1, 1}, {0, 4}, {-1, 2}, {-1, 0}, {-2, -2}};
    for (size_t b = 0; b < sizeof badpair / sizeof badpair[0]; ++b)
        ck_assert_int_eq(trn_reduced_minors_converge(l, m, n, badpair[b][0], badpair[b][1], TOL, &conv, pair),
                         TRN_ERR_INVALID_ARGUMENT);
    double l3[6];
    for (int i = 0; i < 6; ++i)
        l3[i] = 3.0 * l[i];
    ck_assert_int_eq(trn_reduced_minors_converge(l, m, l3, -1, -1, TOL, &conv, pair), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_reduced_minors_converge(l, NULL, n, -1, -1, TOL, &conv, pair), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_reduced_minors_converge(l, m, n, -1, -1, TOL, NULL, pair), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_reduced_minors_converge(l, m, n, -1, -1, INFINITY, &conv, pair), TRN_ERR_INVALID_ARGUMENT);
    /* Lines meeting no edge x_j x_k in general position for no pair: μ = the line x0 x1
     * (coordinate u1 only) and ν at infinity with v2 only. */
    const double mu0[6] = {1, 0, 0, 0, 0, 0}, nu0[6] = {0, 0, 0, 0, 1, 0};
    ck_assert_int_eq(trn_reduced_minors_converge(l, mu0, nu0, -1, -1, TOL, &conv, pair), TRN_ERR_DEGENERATE);
}
END_TEST

/* ---------------------------------------------------------------- Prop. A */

START_TEST(test_quadric_family_eq26)
{
    double Q[18];
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], paper_c[1], paper_c[2], Q), TRN_OK);
    /* Orthonormal rows, zero at the pinholes (Eq. 23). */
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b)
            ck_assert_double_eq_tol(tu_dot(Q + 6 * a, Q + 6 * b, 6), a == b ? 1.0 : 0.0, 1e-14);
        for (int k = 0; k < 3; ++k) {
            const double *c = paper_c[k];
            const double r[6] = {c[0] * c[1], c[0] * c[2], c[0] * c[3], c[1] * c[2], c[1] * c[3], c[2] * c[3]};
            ck_assert_double_le(fabs(tu_dot(Q + 6 * a, r, 6)), 1e-14);
        }
    }
    /* Eq. 26: (a, b, c) -> (a, b, c, a+b+2c, -a-c, -b-c); each paper generator lies in span Q. */
    const double gen[3][6] = {{1, 0, 0, 1, -1, 0}, {0, 1, 0, 1, 0, -1}, {0, 0, 1, 2, -1, -1}};
    for (int g = 0; g < 3; ++g) {
        double res[6];
        memcpy(res, gen[g], sizeof res);
        for (int a = 0; a < 3; ++a) {
            const double d = tu_dot(Q + 6 * a, gen[g], 6);
            for (int i = 0; i < 6; ++i)
                res[i] -= d * Q[6 * a + i];
        }
        ck_assert_double_le(tu_norm(res, 6), 1e-14 * tu_norm(gen[g], 6));
    }
    /* Eq. 25 and the paper's a0 = 4c(a+c)(b+c)(a+b+c) on the family; det by cofactors. */
    trn_rng rng;
    trn_rng_seed(&rng, 106);
    for (int trial = 0; trial < 100; ++trial) {
        double p[3];
        tu_random(&rng, p, 3);
        const double a = p[0], b = p[1], c = p[2], d = a + b + 2 * c, e = -a - c, f = -b - c;
        const double M[16] = {0, a, b, c, a, 0, d, e, b, d, 0, f, c, e, f, 0};
        const double a0 = a * a * f * f + b * b * e * e + c * c * d * d - 2 * a * b * e * f -
                          2 * a * c * d * f - 2 * b * c * d * e;
        const double paper = 4 * c * (a + c) * (b + c) * (a + b + c);
        ck_assert_double_eq_tol(tu_det4(M), a0, 1e-12 * (1 + fabs(a0)));
        ck_assert_double_eq_tol(paper, a0, 1e-12 * (1 + fabs(a0)));
    }
}
END_TEST

/* The quadric of span Q through every point of the three rays, as (a..f): the null
 * vector of the conditions at three points of each ray (c_j, its point at infinity
 * (u, 0) and their sum); returns |R alpha| of the best unit alpha. */
static double quadric_through_rays(const double Q[18], const double c[3][4], const double *rays, double q[6])
{
    double R[9 * 3];
    for (int r = 0; r < 3; ++r) {
        const double *u = rays + 6 * r;
        double pts[3][4], cu[4], du[4] = {u[0], u[1], u[2], 0.0};
        memcpy(cu, c[r], sizeof cu);
        const double nc = tu_norm(cu, 4), nd = tu_norm(du, 4);
        for (int i = 0; i < 4; ++i) {
            pts[0][i] = cu[i] / nc;
            pts[1][i] = du[i] / nd;
            pts[2][i] = cu[i] / nc + du[i] / nd;
        }
        for (int s = 0; s < 3; ++s) {
            const double *x = pts[s];
            const double row[6] = {x[0] * x[1], x[0] * x[2], x[0] * x[3], x[1] * x[2], x[1] * x[3], x[2] * x[3]};
            for (int a = 0; a < 3; ++a)
                R[(3 * r + s) * 3 + a] = tu_dot(row, Q + 6 * a, 6);
        }
    }
    /* N = R^T R is singular: its null vector is the cross product of two of its rows */
    double N[9] = {0};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 9; ++k)
                N[3 * i + j] += R[3 * k + i] * R[3 * k + j];
    double best = INFINITY, alpha[3] = {0};
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3;
        double v[3] = {N[3 * a + 1] * N[3 * b + 2] - N[3 * a + 2] * N[3 * b + 1],
                       N[3 * a + 2] * N[3 * b] - N[3 * a] * N[3 * b + 2],
                       N[3 * a] * N[3 * b + 1] - N[3 * a + 1] * N[3 * b]};
        const double nv = tu_norm(v, 3);
        if (nv == 0.0)
            continue;
        double Rv[9];
        for (int k = 0; k < 9; ++k)
            Rv[k] = tu_dot(R + 3 * k, v, 3) / nv;
        if (tu_norm(Rv, 9) < best) {
            best = tu_norm(Rv, 9);
            for (int i = 0; i < 3; ++i)
                alpha[i] = v[i] / nv;
        }
    }
    for (int i = 0; i < 6; ++i)
        q[i] = alpha[0] * Q[i] + alpha[1] * Q[6 + i] + alpha[2] * Q[12 + i];
    return best;
}

static void check_ambiguous(const double c[3][4], uint64_t seed, size_t n, int check_eq27)
{
    double Q[18];
    ck_assert_int_eq(trn_fundamental_quadrics(c[0], c[1], c[2], Q), TRN_OK);
    double *xi = malloc(n * 18 * sizeof(double));
    ck_assert_ptr_nonnull(xi);
    ck_assert_int_eq(trn_ambiguous_ray_triples(c[0], c[1], c[2], n, seed, xi), TRN_OK);
    for (size_t t = 0; t < n; ++t) {
        const double *r = xi + 18 * t;
        double T[4];
        ck_assert_int_eq(trn_line_minors(r, r + 6, r + 12, T), TRN_OK);
        for (int j = 0; j < 4; ++j)
            ck_assert_double_le(fabs(T[j]), 1e-10);
        for (int a = 0; a < 3; ++a) {
            ck_assert_double_eq_tol(tu_norm(r + 6 * a, 6), 1.0, 1e-14);
            ck_assert_double_le(fabs(bil(r + 6 * a, r + 6 * a)), 1e-14);
            int on = 0;
            ck_assert_int_eq(trn_point_on_line(r + 6 * a, c[a], TOL, &on), TRN_OK);
            ck_assert_int_eq(on, 1);
            for (int b = a + 1; b < 3; ++b)
                ck_assert_double_ge(fabs(bil(r + 6 * a, r + 6 * b)), 1e-3);
        }
        /* The three routes all say "not convergent". */
        int conv = -1;
        ck_assert_int_eq(trn_lines_converge(r, r + 6, r + 12, TOL, &conv, NULL), TRN_OK);
        ck_assert_int_eq(conv, 0);
        conv = -1;
        ck_assert_int_eq(trn_join_system_converges(r, r + 6, r + 12, TOL, &conv, NULL, NULL), TRN_OK);
        ck_assert_int_eq(conv, 0);
        conv = -1;
        ck_assert_int_eq(trn_reduced_minors_converge(r, r + 6, r + 12, -1, -1, TOL, &conv, NULL), TRN_OK);
        ck_assert_int_eq(conv, 0);
        if (!check_eq27)
            continue;
        /* The rays lie on one ruled quadric of the family, and their directions satisfy Eq. 27. */
        double q[6];
        ck_assert_double_le(quadric_through_rays(Q, c, r, q), 1e-10);
        const double a0 = q[0] * q[0] * q[5] * q[5] + q[1] * q[1] * q[4] * q[4] + q[2] * q[2] * q[3] * q[3] -
                          2 * q[0] * q[1] * q[4] * q[5] - 2 * q[0] * q[2] * q[3] * q[5] - 2 * q[1] * q[2] * q[3] * q[4];
        ck_assert_double_gt(a0, 0.0);
        const double A[16] = {0, q[0], q[1], q[2], q[0], 0, q[3], q[4], q[1], q[3], 0, q[5], q[2], q[4], q[5], 0};
        for (int a = 0; a < 3; ++a) {
            double xp[4];
            tu_apply4(A, c[a], xp);
            const double *v = r + 6 * a; /* direction u of the ray: its point at infinity */
            const double s = tu_norm(xp, 4) * tu_norm(v, 3);
            ck_assert_double_le(fabs(xp[0] * v[0] + xp[1] * v[1] + xp[2] * v[2]), 1e-10 * s);
            ck_assert_double_le(fabs(q[0] * v[0] * v[1] + q[1] * v[0] * v[2] + q[3] * v[1] * v[2]),
                                1e-10 * tu_norm(q, 6) * tu_dot(v, v, 3));
        }
    }
    free(xi);
}

START_TEST(test_ambiguous_paper_pinholes)
{
    check_ambiguous(paper_c, 7, 10000, 1);
}
END_TEST

START_TEST(test_ambiguous_random_pinholes)
{
    trn_rng rng;
    trn_rng_seed(&rng, 107);
    for (int trial = 0; trial < 20; ++trial) {
        double c[3][4];
        for (int k = 0; k < 3; ++k)
            tu_random(&rng, c[k], 4);
        check_ambiguous((const double(*)[4])c, (uint64_t)trial, 100, 1);
    }
}
END_TEST

START_TEST(test_ambiguous_deterministic_and_bad_input)
{
    double a[5 * 18], b[5 * 18], d[5 * 18];
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], paper_c[2], 5, 3, a), TRN_OK);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], paper_c[2], 5, 3, b), TRN_OK);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], paper_c[2], 5, 4, d), TRN_OK);
    ck_assert(memcmp(a, b, sizeof a) == 0);
    ck_assert(memcmp(a, d, sizeof a) != 0);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], paper_c[2], 0, 3, a), TRN_OK);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], paper_c[2], 0, 3, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ambiguous_ray_triples(NULL, paper_c[1], paper_c[2], 1, 3, a), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], paper_c[2], SIZE_MAX / 8, 3, a), TRN_ERR_RANGE);
    const double nanc[4] = {1, NAN, 0, 1}, zero[4] = {0}, x1[4] = {5, 0, 0, 0};
    double Q[18];
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], nanc, paper_c[2], Q), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], zero, paper_c[2], Q), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], paper_c[1], NULL, Q), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], paper_c[1], paper_c[2], NULL), TRN_ERR_NULL_POINTER);
    /* a pinhole at a fundamental point, or two equal pinholes: dependent equations */
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], x1, paper_c[2], Q), TRN_ERR_DEGENERATE);
    const double c0s[4] = {-2, 0, -2, -2};
    ck_assert_int_eq(trn_fundamental_quadrics(paper_c[0], c0s, paper_c[2], Q), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], c0s, paper_c[2], 2, 3, a), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_ambiguous_ray_triples(paper_c[0], paper_c[1], nanc, 2, 3, a), TRN_ERR_NONFINITE);
}
END_TEST

/* ---------------------------------------------------------------- the three routes agree */

START_TEST(test_three_routes_agree)
{
    const int config = _i; /* 0..6: Lemma 1 configurations (0: two lines the same) */
    const int expect = config == TRN_LINES_CONCURRENT || config == TRN_LINES_FLAT_PENCIL;
    int prop_b_skipped = 0;
    for (int seed = 0; seed < 10000; ++seed) {
        double l[6], m[6], n[6];
        ck_assert_int_eq(trn_line_config_example(config, (uint64_t)(1000003 * config + seed), l, m, n), TRN_OK);
        int c2 = -1, c19 = -1, cb = -1;
        const trn_status s2 = trn_lines_converge(l, m, n, TOL, &c2, NULL);
        const trn_status s19 = trn_join_system_converges(l, m, n, TOL, &c19, NULL, NULL);
        const trn_status sb = trn_reduced_minors_converge(l, m, n, -1, -1, TOL, &cb, NULL);
        ck_assert_int_eq(s19, TRN_OK);
        if (config == TRN_LINES_NOT_DISTINCT) {
            /* Prop. 2 and Prop. B need distinct lines; Eq. 19 does not (l, m random: skew). */
            ck_assert_int_eq(s2, TRN_ERR_DEGENERATE);
            ck_assert_int_eq(sb, TRN_ERR_DEGENERATE);
            ck_assert_int_eq(c19, 0);
            continue;
        }
        ck_assert_int_eq(s2, TRN_OK);
        ck_assert_int_eq(c2, expect);
        ck_assert_int_eq(c19, expect);
        if (sb == TRN_ERR_DEGENERATE) { /* no pair in general position: outside Prop. B */
            ++prop_b_skipped;
            continue;
        }
        ck_assert_int_eq(sb, TRN_OK);
        ck_assert_int_eq(cb, expect);
    }
    /* random lines are in general position for some pair with probability 1 */
    ck_assert_int_eq(prop_b_skipped, 0);
}
END_TEST

static Suite *appendix_suite(void)
{
    Suite *s = suite_create("appendix");
    TCase *t = tcase_create("reduced_minors");
    tcase_add_test(t, test_reduced_minor_eq21);
    tcase_add_test(t, test_reduced_minor_vanishes_on_transversal);
    tcase_add_test(t, test_reduced_minor_bad_input);
    suite_add_tcase(s, t);

    t = tcase_create("join_system");
    tcase_add_test(t, test_join_system_cases);
    tcase_add_test(t, test_prop_b_pairs);
    suite_add_tcase(s, t);

    t = tcase_create("prop_a");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, test_quadric_family_eq26);
    tcase_add_test(t, test_ambiguous_paper_pinholes);
    tcase_add_test(t, test_ambiguous_random_pinholes);
    tcase_add_test(t, test_ambiguous_deterministic_and_bad_input);
    suite_add_tcase(s, t);

    t = tcase_create("routes");
    tcase_set_timeout(t, 120);
    tcase_add_loop_test(t, test_three_routes_agree, 0, 7);
    suite_add_tcase(s, t);
    return s;
}

int main(void)
{
    return tu_run(appendix_suite());
}
