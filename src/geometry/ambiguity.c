/* PHT Appendix II, Prop. A: quadrics through the fundamental points and three pinholes
 * (Eq. 23-26) and the triples of pairwise skew rays in one of their rulings, which satisfy
 * every T_j = 0 without meeting (Eq. 27-29). */
#include "geometry/internal.h"
#include "common/linalg.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define MAX_DRAWS 1000
#define MIN_RULEDNESS 1e-3 /* det A / ‖q‖⁴ */
#define MIN_SKEW 1e-3      /* abs((ξ_a|ξ_b)) of unit rays */
#define MAX_MINOR 1e-10    /* max abs(T_j) of unit rays */

/* Eq. 23 at the point x: the coefficients of (a, b, c, d, e, f). */
static void quadric_row(const double x[4], double r[6])
{
    r[0] = x[0] * x[1];
    r[1] = x[0] * x[2];
    r[2] = x[0] * x[3];
    r[3] = x[1] * x[2];
    r[4] = x[1] * x[3];
    r[5] = x[2] * x[3];
}

/* The symmetric matrix of Eq. 24. */
static void quadric_matrix(const double q[6], double A[16])
{
    const double a = q[0], b = q[1], c = q[2], d = q[3], e = q[4], f = q[5];
    const double m[16] = {0, a, b, c, a, 0, d, e, b, d, 0, f, c, e, f, 0};
    memcpy(A, m, sizeof m);
}

/* a0 of Eq. 25: det A, the product of the eigenvalues. */
static double quadric_a0(const double q[6])
{
    const double a = q[0], b = q[1], c = q[2], d = q[3], e = q[4], f = q[5];
    return a * a * f * f + b * b * e * e + c * c * d * d - 2 * a * b * e * f - 2 * a * c * d * f -
           2 * b * c * d * e;
}

trn_status trn_fundamental_quadrics(const double c1[4], const double c2[4], const double c3[4],
                                    double Q[18])
{
    if (!c1 || !c2 || !c3 || !Q)
        return TRN_ERR_NULL_POINTER;
    const double *c[3] = {c1, c2, c3};
    double R[18];
    for (int k = 0; k < 3; ++k) {
        if (!trn_all_finite(c[k], 4))
            return TRN_ERR_NONFINITE;
        double u[4];
        if (trn_normalize(c[k], 4, u) == 0.0)
            return TRN_ERR_ZERO_VECTOR;
        quadric_row(u, R + 6 * k);
    }
    double s[6], vt[36];
    if (trn_la_svd(3, 6, R, s, vt) != 0)
        return TRN_ERR_LAPACK;
    if (!(s[2] > trn_default_tolerance() * s[0]))
        return TRN_ERR_DEGENERATE;
    memcpy(Q, vt + 18, 18 * sizeof(double));
    return TRN_OK;
}

/* The two lines through the unit point x of the quadric A (x^T A x = 0): x ∨ y with
 * (A x)·y = 0 and y^T A y = 0, y in the complement of span{x, A x}. Returns 0, or -1 when
 * the quadric is not ruled at x (the restricted form is definite or degenerate). */
static int rulings_through(const double A[16], const double x[4], double line[2][6])
{
    double xp[8], E[16];
    for (int i = 0; i < 4; ++i) {
        xp[i] = x[i];
        xp[4 + i] = A[4 * i] * x[0] + A[4 * i + 1] * x[1] + A[4 * i + 2] * x[2] + A[4 * i + 3] * x[3];
    }
    int rank = 0;
    if (trn_la_row_complement(2, 4, xp, 1e-12, E, &rank) != 2)
        return -1;
    double e[2][4], Ae[2][4];
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 4; ++i)
            e[k][i] = E[4 * i + k];
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 4; ++i)
            Ae[k][i] = trn_dot4(A + 4 * i, e[k]);
    /* p s² + 2 r s t + w t² = 0 for y = s e0 + t e1 */
    const double p = trn_dot4(e[0], Ae[0]), r = trn_dot4(e[0], Ae[1]), w = trn_dot4(e[1], Ae[1]);
    const double disc = r * r - p * w;
    if (!(disc > 1e-12 * (p * p + 2 * r * r + w * w)))
        return -1;
    double st[2][2]; /* (s, t) of the two roots */
    const double q = -(r + copysign(sqrt(disc), r));
    if (fabs(p) >= fabs(w)) { /* t = 1: p s² + 2 r s + w = 0, roots q/p and w/q */
        st[0][0] = q / p, st[0][1] = 1.0;
        st[1][0] = w / q, st[1][1] = 1.0;
    } else { /* s = 1: w t² + 2 r t + p = 0, roots q/w and p/q */
        st[0][0] = 1.0, st[0][1] = q / w;
        st[1][0] = 1.0, st[1][1] = p / q;
    }
    for (int k = 0; k < 2; ++k) {
        double y[4];
        for (int i = 0; i < 4; ++i)
            y[i] = st[k][0] * e[0][i] + st[k][1] * e[1][i];
        trn_geometry_join_points(x, y, line[k]);
        if (trn_normalize(line[k], 6, line[k]) == 0.0)
            return -1;
    }
    return 0;
}

/* One triple from the quadric q, or -1 when it is not acceptable. */
static int triple_on_quadric(const double q[6], const double c[3][4], trn_rng *rng, double out[18])
{
    double n2 = 0.0;
    for (int i = 0; i < 6; ++i)
        n2 += q[i] * q[i];
    if (!(quadric_a0(q) >= MIN_RULEDNESS * n2 * n2))
        return -1;
    double A[16], lines[3][2][6];
    quadric_matrix(q, A);
    for (int k = 0; k < 3; ++k)
        if (rulings_through(A, c[k], lines[k]) != 0)
            return -1;
    double ray[3][6];
    memcpy(ray[0], lines[0][trn_rng_next(rng) >> 63], sizeof ray[0]);
    for (int k = 1; k < 3; ++k) { /* the line of the first ray's ruling: skew to it */
        const double b0 = fabs(trn_geometry_bilinear(ray[0], lines[k][0]));
        const double b1 = fabs(trn_geometry_bilinear(ray[0], lines[k][1]));
        memcpy(ray[k], lines[k][b1 > b0], sizeof ray[k]);
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            if (!(fabs(trn_geometry_bilinear(ray[a], ray[b])) >= MIN_SKEW))
                return -1;
    double T[4];
    trn_geometry_minors(ray[0], ray[1], ray[2], T);
    if (!(trn_max_abs(T, 4) <= MAX_MINOR))
        return -1;
    for (int k = 0; k < 3; ++k)
        memcpy(out + 6 * k, ray[k], sizeof ray[k]);
    return 0;
}

trn_status trn_ambiguous_ray_triples(const double c1[4], const double c2[4], const double c3[4],
                                     size_t n, uint64_t seed, double *xi)
{
    if (!c1 || !c2 || !c3 || !xi)
        return TRN_ERR_NULL_POINTER;
    double Q[18];
    const trn_status st = trn_fundamental_quadrics(c1, c2, c3, Q);
    if (st != TRN_OK)
        return st;
    if (n > SIZE_MAX / (18 * sizeof(double)))
        return TRN_ERR_RANGE;
    double c[3][4];
    trn_normalize(c1, 4, c[0]);
    trn_normalize(c2, 4, c[1]);
    trn_normalize(c3, 4, c[2]);
    trn_rng rng;
    trn_rng_seed(&rng, seed);
    for (size_t t = 0; t < n; ++t) {
        int draws = 0;
        for (;;) {
            if (++draws > MAX_DRAWS) {
                memset(xi, 0, n * 18 * sizeof(double));
                return TRN_ERR_DEGENERATE;
            }
            double alpha[3], q[6];
            trn_rng_normal_vector(&rng, alpha, 3);
            for (int i = 0; i < 6; ++i)
                q[i] = alpha[0] * Q[i] + alpha[1] * Q[6 + i] + alpha[2] * Q[12 + i];
            if (triple_on_quadric(q, (const double(*)[4])c, &rng, xi + 18 * t) == 0)
                break;
        }
    }
    return TRN_OK;
}
