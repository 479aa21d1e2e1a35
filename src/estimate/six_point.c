/* Projective reconstruction of six points in three views (Quan 1995; Schaffalitzky,
 * Zisserman, Hartley, Torr 2000), through Carlsson's duality: with the first four points
 * as the projective basis of each image and of space, a camera is "reduced" to
 * (a, b, c, d) and the images of the last two points become seven correspondences of a
 * dual two-view problem whose fundamental matrix is found by the 7-point method (a cubic,
 * up to three real roots). docs/estimate.md states the derivation. */
#include "trinocular/estimate.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <math.h>
#include <string.h>

#define COLLINEAR_RTOL 1e-9   /* three image points on a line: normalised determinant */
#define COPLANAR_RTOL 1e-7    /* four scene points on a plane: plane-parallax test */
#define NULLSPACE_RTOL 1e-12  /* the dual linear system has a null space of dimension > 2 */
#define REPROJECT_RTOL 1e-6   /* a solution must reproduce the six points (normalised units) */

static void cross3(const double *a, const double *b, double *c)
{
    trn_cross3(a, b, c);
}

/* T with T p_i ~ e_i (i = 0, 1, 2) and T p_3 ~ (1, 1, 1). Returns 0, or -1 if degenerate. */
static int basis_transform(double p[][3], double T[9])
{
    double A[9], l[3], M[9];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            A[3 * r + c] = p[c][r];
    double Ai[9];
    if (trn_la_inverse(3, A, Ai) != 0)
        return -1;
    for (int r = 0; r < 3; ++r)
        l[r] = trn_dot3(Ai + 3 * r, p[3]);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            M[3 * r + c] = A[3 * r + c] * l[c];
    return trn_la_inverse(3, M, T);
}

static void apply3(const double *M, const double *x, double *y)
{
    for (int r = 0; r < 3; ++r)
        y[r] = trn_dot3(M + 3 * r, x);
}

/* Normalised |det[a b c]|: 0 when the three image points are collinear. */
static double collinearity(const double *a, const double *b, const double *c)
{
    double n[3];
    cross3(b, c, n);
    const double s = trn_norm(a, 3) * trn_norm(b, 3) * trn_norm(c, 3);
    return s > 0.0 ? fabs(trn_dot3(a, n)) / s : 0.0;
}

/* Plane-parallax test of the quadruple S: with H_1v the homography of S from view 1 to
 * view v, the two other points k satisfy u_v(k) ~ H u_1(k) + beta_k e_v; the ratio
 * beta_b / beta_a is the same in views 2 and 3 iff S is coplanar (a projective invariant:
 * independent of the scales of H and e_v). Returns |r2 - r3| / (|r2| + |r3|). */
static double parallax_score(double u[3][6][3], const int S[4], const int other[2])
{
    double ratio[2];
    for (int v = 1; v <= 2; ++v) {
        double p1[4][3], pv[4][3], T1[9], Tv[9], Tvi[9], H[9];
        for (int k = 0; k < 4; ++k) {
            memcpy(p1[k], u[0][S[k]], sizeof p1[k]);
            memcpy(pv[k], u[v][S[k]], sizeof pv[k]);
        }
        if (basis_transform(p1, T1) != 0 || basis_transform(pv, Tv) != 0 || trn_la_inverse(3, Tv, Tvi) != 0)
            return 0.0;
        trn_la_matmul(3, 3, 3, Tvi, T1, H);
        double Hx[2][3], l[2][3], e[3];
        for (int i = 0; i < 2; ++i) {
            apply3(H, u[0][other[i]], Hx[i]);
            cross3(Hx[i], u[v][other[i]], l[i]);
        }
        cross3(l[0], l[1], e);
        double beta[2];
        for (int i = 0; i < 2; ++i) {
            /* u ~ alpha Hx + beta e: from the 2x2 least squares of the three coordinates */
            const double *x = u[v][other[i]];
            const double a11 = trn_dot3(Hx[i], Hx[i]), a12 = trn_dot3(Hx[i], e), a22 = trn_dot3(e, e);
            const double b1 = trn_dot3(Hx[i], x), b2 = trn_dot3(e, x);
            const double det = a11 * a22 - a12 * a12;
            if (det == 0.0)
                return 0.0;
            const double alpha = (a22 * b1 - a12 * b2) / det, b = (a11 * b2 - a12 * b1) / det;
            if (alpha == 0.0)
                return 0.0;
            beta[i] = b / alpha;
        }
        if (beta[0] == 0.0)
            return 0.0;
        ratio[v - 1] = beta[1] / beta[0];
    }
    const double den = fabs(ratio[0]) + fabs(ratio[1]);
    return den > 0.0 ? fabs(ratio[0] - ratio[1]) / den : 0.0;
}

/* Real roots of c3 x^3 + c2 x^2 + c1 x + c0, polished by Newton; returns their number. */
static int real_cubic_roots(const double c[4], double roots[3])
{
    const double scale = fmax(fmax(fabs(c[0]), fabs(c[1])), fmax(fabs(c[2]), fabs(c[3])));
    int n = 0;
    if (!(scale > 0.0))
        return 0;
    if (fabs(c[3]) <= 1e-12 * scale) { /* quadratic (a root went to infinity) */
        const double a = c[2], b = c[1], d = c[0];
        if (fabs(a) <= 1e-12 * scale) {
            if (b != 0.0)
                roots[n++] = -d / b;
            return n;
        }
        const double disc = b * b - 4 * a * d;
        if (disc < 0.0)
            return 0;
        const double q = -0.5 * (b + copysign(sqrt(disc), b));
        roots[n++] = q / a;
        if (q != 0.0)
            roots[n++] = d / q;
        return n;
    }
    const double a = c[2] / c[3], b = c[1] / c[3], d = c[0] / c[3];
    const double p = b - a * a / 3.0, q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + d;
    const double disc = 0.25 * q * q + p * p * p / 27.0;
    if (disc > 0.0) {
        const double s = sqrt(disc);
        roots[n++] = cbrt(-0.5 * q + s) + cbrt(-0.5 * q - s) - a / 3.0;
    } else {
        const double r = 2.0 * sqrt(-p / 3.0);
        const double arg = r > 0.0 ? fmax(-1.0, fmin(1.0, 3.0 * q / (p * r))) : 0.0;
        const double phi = acos(arg) / 3.0, tpi = 8.0 * atan(1.0);
        for (int k = 0; k < 3; ++k)
            roots[n++] = r * cos(phi - tpi * k / 3.0) - a / 3.0;
    }
    for (int k = 0; k < n; ++k)
        for (int it = 0; it < 2; ++it) {
            const double x = roots[k];
            const double f = ((c[3] * x + c[2]) * x + c[1]) * x + c[0], df = (3 * c[3] * x + 2 * c[2]) * x + c[1];
            if (df != 0.0 && isfinite(f / df))
                roots[k] = x - f / df;
        }
    return n;
}

/* The dual fundamental matrix F = [[0,p,q],[r,0,s],[t,v,0]] from its six entries. */
static void dual_F(const double *f, double F[9])
{
    F[0] = 0.0, F[1] = f[0], F[2] = f[1];
    F[3] = f[2], F[4] = 0.0, F[5] = f[3];
    F[6] = f[4], F[7] = f[5], F[8] = 0.0;
}

static double det3(const double *M)
{
    double c[3];
    cross3(M + 3, M + 6, c);
    return trn_dot3(M, c);
}

/* Per view the similarity N (centroid 0, mean distance sqrt 2: conditioning), its inverse Ni,
 * and the six normalised points u. TRN_ERR_DEGENERATE when a view's points coincide. */
static trn_status six_normalise(const double *triplets, size_t stride, double N[3][9], double Ni[3][9],
                                double u[3][6][3])
{
    for (int j = 0; j < 3; ++j) {
        if (trn_la_hartley(6, triplets + 2 * j, stride, N[j], Ni[j]) != 0)
            return TRN_ERR_DEGENERATE;
        for (int k = 0; k < 6; ++k) {
            const double h[3] = {triplets[k * stride + 2 * j], triplets[k * stride + 2 * j + 1], 1.0};
            apply3(N[j], h, u[j][k]);
        }
    }
    return TRN_OK;
}

/* The configurations with no unique solution: three collinear image points in any view, or
 * four coplanar scene points (any of the 15 quadruples, by their parallax). */
static int six_degenerate(double u[3][6][3])
{
    for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 6; ++a)
            for (int b = a + 1; b < 6; ++b)
                for (int c = b + 1; c < 6; ++c)
                    if (collinearity(u[j][a], u[j][b], u[j][c]) <= COLLINEAR_RTOL)
                        return 1;
    for (int m = 0; m < 64; ++m) {
        int S[4], O[2], ns = 0, no = 0;
        for (int k = 0; k < 6; ++k) {
            if (m >> k & 1) {
                if (ns < 4)
                    S[ns] = k;
                ++ns;
            } else if (no < 2) {
                O[no++] = k;
            }
        }
        if (ns == 4 && parallax_score(u, S, O) <= COPLANAR_RTOL)
            return 1;
    }
    return 0;
}

/* The candidate dual fundamental matrices: x5_j^T F x6_j = 0 (j = 1..3) with the off-diagonal
 * entries summing to 0 leave the pencil F1 + x F2; det = 0 is a cubic (from four samples,
 * Newton's divided differences), whose real roots (and the root at infinity, F2) give up to
 * four candidates. Returns their number, or -1 (LAPACK) / -2 (degenerate). */
static int six_candidates(double x5[3][3], double x6[3][3], double cand[4][9])
{
    static const int idx[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
    double A[24], s[6], vt[36];
    for (int j = 0; j < 3; ++j)
        for (int e = 0; e < 6; ++e)
            A[6 * j + e] = x5[j][idx[e][0]] * x6[j][idx[e][1]];
    for (int e = 0; e < 6; ++e)
        A[18 + e] = 1.0;
    if (trn_la_svd(4, 6, A, s, vt) != 0)
        return -1;
    if (!(s[3] > NULLSPACE_RTOL * s[0]))
        return -2;
    double F1[9], F2[9];
    dual_F(vt + 30, F1);
    dual_F(vt + 24, F2);
    double dv[4], coef[4];
    static const double xs[4] = {-1.0, 0.0, 1.0, 2.0};
    for (int k = 0; k < 4; ++k) {
        double F[9];
        for (int i = 0; i < 9; ++i)
            F[i] = F1[i] + xs[k] * F2[i];
        dv[k] = det3(F);
    }
    /* Newton's divided differences at -1, 0, 1, 2, expanded into monomials */
    const double d01 = dv[1] - dv[0], d12 = dv[2] - dv[1], d23 = dv[3] - dv[2];
    const double d012 = (d12 - d01) / 2.0, d123 = (d23 - d12) / 2.0, d0123 = (d123 - d012) / 3.0;
    /* p(x) = dv0 + d01 (x+1) + d012 (x+1) x + d0123 (x+1) x (x-1) */
    coef[3] = d0123;
    coef[2] = d012;
    coef[1] = d01 + d012 - d0123;
    coef[0] = dv[0] + d01;
    double roots[3];
    const int nr = real_cubic_roots(coef, roots);
    int nc = 0;
    for (int k = 0; k < nr; ++k)
        for (int i = 0; i < 9; ++i)
            cand[nc][i] = F1[i] + roots[k] * F2[i], nc += (i == 8);
    if (fabs(coef[3]) <= 1e-12 * fmax(fabs(coef[0]), fmax(fabs(coef[1]), fabs(coef[2]))))
        memcpy(cand[nc++], F2, sizeof F2); /* the root at infinity */
    return nc;
}

/* One candidate's cameras (pixels, Pout) and sixth point X6 (the first five are the basis and
 * (1, 1, 1, 1)): sigma_i = kappa e_i / ep_i = rho4 + lambda e_i from its epipoles, then each
 * camera from [x]x M(X) (a, b, c, d) = 0 for X5 and X6. */
static trn_status six_cameras(const double F[9], double x5[3][3], double x6[3][3], double Ni[3][9], double Ti[3][9],
                              double Pout[36], double X6[4])
{
    double e[3], ep[3], Ft[9], ratio;
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
            Ft[3 * r + q] = F[3 * q + r];
    if (trn_la_null_vector(3, 3, F, e, &ratio) != 0 || trn_la_null_vector(3, 3, Ft, ep, &ratio) != 0)
        return TRN_ERR_LAPACK;
    double M[9], sol[3];
    for (int i = 0; i < 3; ++i) {
        if (ep[i] == 0.0)
            return TRN_ERR_DEGENERATE;
        M[3 * i] = e[i] / ep[i], M[3 * i + 1] = -1.0, M[3 * i + 2] = -e[i];
    }
    if (trn_la_null_vector(3, 3, M, sol, &ratio) != 0)
        return TRN_ERR_LAPACK;
    static const double X5[4] = {1.0, 1.0, 1.0, 1.0};
    X6[0] = sol[0] * e[0] / ep[0], X6[1] = sol[0] * e[1] / ep[1], X6[2] = sol[0] * e[2] / ep[2], X6[3] = sol[1];
    if (!trn_all_finite(X6, 4))
        return TRN_ERR_DEGENERATE;
    for (int j = 0; j < 3; ++j) {
        double B[24], abcd[4];
        const double *X[2] = {X5, X6}, *x[2] = {x5[j], x6[j]};
        for (int w = 0; w < 2; ++w) {
            const double Mx[12] = {X[w][0], 0, 0, X[w][3], 0, X[w][1], 0, X[w][3], 0, 0, X[w][2], X[w][3]};
            const double *y = x[w];
            const double S[9] = {0, -y[2], y[1], y[2], 0, -y[0], -y[1], y[0], 0};
            trn_la_matmul(3, 3, 4, S, Mx, B + 12 * w);
        }
        if (trn_la_null_vector(6, 4, B, abcd, &ratio) != 0)
            return TRN_ERR_LAPACK;
        const double Ph[12] = {abcd[0], 0, 0, abcd[3], 0, abcd[1], 0, abcd[3], 0, 0, abcd[2], abcd[3]};
        double Pn[12], W[9];
        trn_la_matmul(3, 3, 3, Ni[j], Ti[j], W); /* pixels from the basis */
        trn_la_matmul(3, 3, 4, W, Ph, Pn);
        trn_la_canonical_sign_unit(Pn, 12);
        memcpy(Pout + 12 * j, Pn, sizeof Pn);
    }
    return TRN_OK;
}

/* The largest distance (normalised images) at which the cameras reproject the six points Xs. */
static double six_reprojection(const double Pout[36], double Xs[6][4], double N[3][9], double u[3][6][3])
{
    double worst = 0.0;
    for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 6; ++k) {
            double y[3], yn[3];
            for (int r = 0; r < 3; ++r)
                y[r] = trn_dot4(Pout + 12 * j + 4 * r, Xs[k]);
            apply3(N[j], y, yn); /* compare in the normalised image */
            if (!(fabs(yn[2]) > 0.0))
                return INFINITY;
            worst = fmax(worst, hypot(yn[0] / yn[2] - u[j][k][0], yn[1] / yn[2] - u[j][k][1]));
        }
    return worst;
}

trn_status trn_six_point(const double *triplets, size_t stride, double cameras[108], double points[72], int *count)
{
    if (!triplets || !cameras || !count)
        return TRN_ERR_NULL_POINTER;
    if (stride < 6)
        return TRN_ERR_BAD_STRIDE;
    for (int k = 0; k < 6; ++k)
        if (!trn_all_finite(triplets + (size_t)k * stride, 6))
            return TRN_ERR_NONFINITE;
    double N[3][9], Ni[3][9], u[3][6][3];
    if (six_normalise(triplets, stride, N, Ni, u) != TRN_OK || six_degenerate(u))
        return TRN_ERR_DEGENERATE;
    /* images of points 5, 6 in the basis of points 1..4 */
    double T[3][9], Ti[3][9], x5[3][3], x6[3][3];
    for (int j = 0; j < 3; ++j) {
        if (basis_transform(u[j], T[j]) != 0 || trn_la_inverse(3, T[j], Ti[j]) != 0)
            return TRN_ERR_DEGENERATE;
        apply3(T[j], u[j][4], x5[j]);
        apply3(T[j], u[j][5], x6[j]);
    }
    double cand[4][9];
    const int nc = six_candidates(x5, x6, cand);
    if (nc < 0)
        return nc == -1 ? TRN_ERR_LAPACK : TRN_ERR_DEGENERATE;
    int found = 0;
    for (int c = 0; c < nc && found < 3; ++c) {
        double Pout[36], Xs[6][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {1, 1, 1, 1}};
        const trn_status st = six_cameras(cand[c], x5, x6, Ni, Ti, Pout, Xs[5]);
        if (st != TRN_OK)
            return st;
        /* the solution must reproduce the six triplets (a minimal problem: exactly) */
        if (!(six_reprojection(Pout, Xs, N, u) <= REPROJECT_RTOL))
            return TRN_ERR_DEGENERATE;
        memcpy(cameras + 36 * found, Pout, sizeof Pout);
        if (points)
            for (int k = 0; k < 6; ++k)
                memcpy(points + 24 * found + 4 * k, Xs[k], 4 * sizeof(double));
        ++found;
    }
    if (found == 0)
        return TRN_ERR_DEGENERATE;
    *count = found;
    return TRN_OK;
}
