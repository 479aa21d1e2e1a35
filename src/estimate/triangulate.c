/* Optimal three-view triangulation and the geometric error of PHT Eq. 15
 * (trinocular/triangulate.h): DLT start, LM on the unit sphere of homogeneous points. */
#include "trinocular/triangulate.h"
#include "trinocular/lm.h"
#include "trinocular/model.h"
#include "trinocular/residual.h"
#include "common/linalg.h"
#include "common/vec.h"
#include "normalise.h"
#include "triangulate_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct point_problem {
    const double *P; /* 36 */
    const double *u; /* 6 */
} point_problem;

void trn_tri_tangent(const double X[4], double T[16])
{
    int rank;
    trn_la_row_complement(1, 4, X, 0.0, T, &rank);
}

int trn_tri_reproject(const double *P, const double *u, const double X[4], double r[6], double D[6][4])
{
    for (int j = 0; j < 3; ++j) {
        const double *Pj = P + 12 * j;
        double p[3];
        for (int a = 0; a < 3; ++a)
            p[a] = Pj[4 * a] * X[0] + Pj[4 * a + 1] * X[1] + Pj[4 * a + 2] * X[2] + Pj[4 * a + 3] * X[3];
        if (!(fabs(p[2]) > 1e-300) || !isfinite(p[0] / p[2]) || !isfinite(p[1] / p[2]))
            return 0;
        const double x = p[0] / p[2], y = p[1] / p[2];
        r[2 * j] = x - u[2 * j];
        r[2 * j + 1] = y - u[2 * j + 1];
        if (D)
            for (int c = 0; c < 4; ++c) {
                D[2 * j][c] = (Pj[c] - x * Pj[8 + c]) / p[2];
                D[2 * j + 1][c] = (Pj[4 + c] - y * Pj[8 + c]) / p[2];
            }
    }
    return 1;
}

/* Eq. 15's term of X for triplet u: the sum of its six squared residuals (px^2), +INFINITY
 * when X projects at infinity in a view. */
static double point_delta(const double *P, const double *u, const double X[4])
{
    double r[6];
    if (!trn_tri_reproject(P, u, X, r, NULL))
        return INFINITY;
    return r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3] + r[4] * r[4] + r[5] * r[5];
}

static trn_status point_eval(void *user, const double *X, double *r, double *J)
{
    const point_problem *pp = (const point_problem *)user;
    double D[6][4];
    if (!trn_tri_reproject(pp->P, pp->u, X, r, J ? D : NULL))
        return TRN_ERR_RANGE;
    if (J) {
        double T[16];
        trn_tri_tangent(X, T);
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 3; ++k)
                J[3 * i + k] = D[i][0] * T[k] + D[i][1] * T[4 + k] + D[i][2] * T[8 + k] + D[i][3] * T[12 + k];
    }
    return TRN_OK;
}

static trn_status point_plus(void *user, const double *X, const double *delta, double *Xn)
{
    (void)user;
    double T[16];
    trn_tri_tangent(X, T);
    for (int i = 0; i < 4; ++i)
        Xn[i] = X[i] + T[4 * i] * delta[0] + T[4 * i + 1] * delta[1] + T[4 * i + 2] * delta[2];
    const double nrm = trn_norm(Xn, 4);
    if (!(nrm > 0.0))
        return TRN_ERR_DEGENERATE;
    for (int i = 0; i < 4; ++i)
        Xn[i] /= nrm;
    return TRN_OK;
}

trn_status trn_tri_check(const double *cameras, size_t n, const double *triplets, size_t stride)
{
    if (!cameras || !triplets)
        return TRN_ERR_NULL_POINTER;
    const trn_status checked = trn_check_triplets(triplets, n, stride);
    if (checked != TRN_OK)
        return checked;
    if (n == 0)
        return TRN_ERR_TOO_FEW_POINTS;
    if (!trn_all_finite(cameras, 36))
        return TRN_ERR_NONFINITE;
    for (int j = 0; j < 3; ++j) {
        double s[3], vt[16];
        if (trn_la_svd(3, 4, cameras + 12 * j, s, vt) != 0)
            return TRN_ERR_LAPACK;
        if (!(s[2] > 1e-12 * s[0]))
            return TRN_ERR_DEGENERATE;
    }
    return TRN_OK;
}

/* The smallest eigenvector of the 4x4 normal matrix N = A^T A: the dominant one of
 * (N + tau I)^-1, by repeated squaring; 0 when a step is not finite (the caller then takes
 * the SVD). */
static int dlt_power_squaring(const double A[24], double X[4])
{
    double N[16] = {0};
    for (int i = 0; i < 6; ++i)
        for (int a = 0; a < 4; ++a)
            for (int b = a; b < 4; ++b)
                N[4 * a + b] += A[4 * i + a] * A[4 * i + b];
    const double tr = N[0] + N[5] + N[10] + N[15];
    if (!(tr > 0.0) || !isfinite(tr))
        return 0;
    /* Cholesky of N + tau I (upper triangle, in place in L, row-major lower) */
    double L[16] = {0};
    const double tau = 1e-13 * tr;
    for (int j = 0; j < 4; ++j) {
        double d = N[5 * j] + tau;
        for (int k = 0; k < j; ++k)
            d -= L[4 * j + k] * L[4 * j + k];
        if (!(d > 0.0))
            return 0;
        L[5 * j] = sqrt(d);
        for (int i = j + 1; i < 4; ++i) {
            double v = N[4 * j + i];
            for (int k = 0; k < j; ++k)
                v -= L[4 * i + k] * L[4 * j + k];
            L[4 * i + j] = v / L[5 * j];
        }
    }
    /* K^-1 = L^-T L^-1, then repeated squaring: the power method on K^-1 with the ratio of
     * its two largest eigenvalues squared at every step (2^6 = 64 steps' worth) */
    double Li[4][4] = {{0}}, M[4][4];
    for (int j = 0; j < 4; ++j) {
        Li[j][j] = 1.0 / L[5 * j];
        for (int i = j + 1; i < 4; ++i) {
            double v = 0.0;
            for (int k = j; k < i; ++k)
                v -= L[4 * i + k] * Li[k][j];
            Li[i][j] = v / L[5 * i];
        }
    }
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            double v = 0.0;
            for (int k = a > b ? a : b; k < 4; ++k)
                v += Li[k][a] * Li[k][b];
            M[a][b] = v;
        }
    for (int it = 0; it < 6; ++it) {
        double Q[4][4], big = 0.0;
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) {
                Q[a][b] = M[a][0] * M[0][b] + M[a][1] * M[1][b] + M[a][2] * M[2][b] + M[a][3] * M[3][b];
                big = fabs(Q[a][b]) > big ? fabs(Q[a][b]) : big;
            }
        const double ib = 1.0 / big;
        if (!(big > 0.0) || !isfinite(ib) || !isfinite(big))
            return 0;
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                M[a][b] = Q[a][b] * ib;
    }
    int col = 0;
    for (int a = 1; a < 4; ++a)
        if (M[a][a] > M[col][col])
            col = a;
    double x[4] = {M[0][col], M[1][col], M[2][col], M[3][col]};
    const double nx = trn_norm(x, 4);
    if (!(nx > 0.0) || !isfinite(nx))
        return 0;
    for (int i = 0; i < 4; ++i)
        X[i] = x[i] / nx;
    trn_la_canonical_sign_unit(X, 4);
    return 1;
}

/* The DLT system of a triplet, rows scaled to unit norm (the algebraic residuals then weigh
 * the views alike). */
static void dlt_rows(const double *P, const double *u, double A[24])
{
    for (int j = 0; j < 3; ++j)
        for (int c = 0; c < 4; ++c) {
            A[(2 * j) * 4 + c] = u[2 * j] * P[12 * j + 8 + c] - P[12 * j + c];
            A[(2 * j + 1) * 4 + c] = u[2 * j + 1] * P[12 * j + 8 + c] - P[12 * j + 4 + c];
        }
    for (int i = 0; i < 6; ++i) {
        const double nrm = trn_norm(A + 4 * i, 4);
        if (nrm > 0.0)
            for (int c = 0; c < 4; ++c)
                A[4 * i + c] /= nrm;
    }
}

void trn_tri_dlt_fast(const double *P, const double *u, double X[4])
{
    double A[6 * 4], ratio;
    dlt_rows(P, u, A);
    if (!dlt_power_squaring(A, X))
        trn_la_null_vector(6, 4, A, X, &ratio);
}

void trn_tri_refine(const double *P, const double *u, const double *start, double ftol, double X[4], double *delta)
{
    if (start) {
        memcpy(X, start, 4 * sizeof(double));
    } else {
        trn_tri_dlt_fast(P, u, X); /* a start: LM below makes it optimal */
    }
    point_problem pp = {P, u};
    trn_lm_problem pr = {3, 6, point_eval, NULL, NULL, &pp, point_plus, 4, NULL};
    trn_lm_options o;
    trn_lm_options_init(&o);
    o.max_iterations = 50;
    o.function_tolerance = ftol;
    double ws[2 * 9 + 7 * 3 + 4 + 6 + 18], Xs[4];
    trn_lm_report rep;
    memcpy(Xs, X, sizeof Xs);
    if (trn_lm_solve(&pr, &o, X, ws, sizeof ws / sizeof ws[0], &rep) != TRN_OK || !isfinite(rep.final_cost))
        memcpy(X, Xs, sizeof Xs); /* the start; its delta below says what it is worth */
    trn_la_canonical_sign_unit(X, 4);
    *delta = point_delta(P, u, X);
}

/* Triplets per chunk of the first-order corrections (stack only). */
#define TRI_CHUNK 64

/* One undamped Gauss-Newton step of the unit point X of triplet u: the 4-vector's normal
 * equations with tau X X^T added (tau their mean eigenvalue; the scale direction, which
 * changes no residual, gets a curvature and no step: the bundle adjustment's device, ba.c),
 * the new point unit. Its delta in *dn (+INFINITY when it projects at infinity); 0 when no
 * step can be made. */
static int point_gauss_newton(const double *P, const double *u, const double X[4], double Xn[4], double *dn)
{
    double r[6], D[6][4], A[16] = {0}, b[4] = {0};
    if (!trn_tri_reproject(P, u, X, r, D))
        return 0;
    for (int i = 0; i < 6; ++i)
        for (int a = 0; a < 4; ++a) {
            b[a] -= D[i][a] * r[i];
            for (int c = a; c < 4; ++c)
                A[4 * a + c] += D[i][a] * D[i][c];
        }
    const double tau = 0.25 * (A[0] + A[5] + A[10] + A[15]);
    for (int a = 0; a < 4; ++a)
        for (int c = a; c < 4; ++c)
            A[4 * c + a] = A[4 * a + c] += tau * X[a] * X[c];
    if (!(tau > 0.0) || trn_la_spd_solve(4, A, b) != 0)
        return 0;
    for (int a = 0; a < 4; ++a)
        Xn[a] = X[a] + b[a];
    *dn = trn_normalize(Xn, 4, Xn) == 0.0 ? INFINITY : point_delta(P, u, Xn);
    return 1;
}

/* Gauss-Newton steps a sample point takes at most (measured on 20-triplet fits: 1-2). */
#define SAMPLE_STEPS 5

void trn_tri_gauss_newton(const double *P, const double *u, const double *start, double ftol, double X[4],
                          double *delta)
{
    if (start)
        memcpy(X, start, 4 * sizeof(double));
    else
        trn_tri_dlt_fast(P, u, X);
    double d = point_delta(P, u, X);
    for (int it = 0; it < SAMPLE_STEPS && isfinite(d); ++it) {
        double Xn[4], dn;
        if (!point_gauss_newton(P, u, X, Xn, &dn) || !(dn < d))
            break;
        const int small = d - dn <= ftol * d;
        memcpy(X, Xn, sizeof Xn);
        d = dn;
        if (small)
            break;
    }
    if (!isfinite(d)) /* the LM of the optimal triangulation instead */
        trn_tri_refine(P, u, NULL, ftol, X, &d);
    trn_la_canonical_sign_unit(X, 4);
    *delta = d;
}

/* trn_tri_all (sample 0) and trn_tri_sample (sample 1, ftol its stop); model: one of P's
 * (NULL: built here). */
static void tri_points(const double *P, const trn_model *model, size_t n, const double *triplets, size_t stride,
                       int sample, double ftol, double *X, double *delta)
{
    /* A start from the DLT of the first-order corrected triplet (residual.h,
     * trn_sampson_correct): it corresponds exactly to first order, so its DLT point does not
     * depend on the projective frame, while the raw DLT's can land beyond a focal plane
     * in a badly conditioned frame (seen: 2824 px for a triplet whose optimum is 1 px). */
    trn_model built;
    const int have_model = model || trn_model_from_cameras(P, NULL, &built) == TRN_OK;
    const trn_model *m = model ? model : &built;
    double corr[6 * TRI_CHUNK];
    for (size_t k0 = 0; k0 < n; k0 += TRI_CHUNK) {
        const size_t c = n - k0 < TRI_CHUNK ? n - k0 : TRI_CHUNK;
        const int have_corr =
            have_model && trn_sampson_correct(m, c, triplets + k0 * stride, stride, corr, 6) == TRN_OK;
        for (size_t l = 0; l < c; ++l) {
            const double *u = triplets + (k0 + l) * stride;
            double *Xk = X + 4 * (k0 + l), d = INFINITY, S[4];
            if (have_corr)
                trn_tri_dlt_fast(P, corr + 6 * l, S);
            if (sample) {
                trn_tri_gauss_newton(P, u, have_corr ? S : NULL, ftol, Xk, &d);
            } else {
                trn_tri_refine(P, u, NULL, TRN_TRI_FTOL, Xk, &d);
                double X2[4], d2;
                if (have_corr) {
                    trn_tri_refine(P, u, S, TRN_TRI_FTOL, X2, &d2);
                    if (d2 < d || !isfinite(d)) {
                        memcpy(Xk, X2, sizeof X2);
                        d = d2;
                    }
                }
            }
            delta[k0 + l] = d;
        }
    }
}

void trn_tri_all(const double *P, size_t n, const double *triplets, size_t stride, double *X, double *delta)
{
    tri_points(P, NULL, n, triplets, stride, 0, TRN_TRI_FTOL, X, delta);
}

void trn_tri_sample(const double *P, const trn_model *model, size_t n, const double *triplets, size_t stride,
                    double ftol, double *X, double *delta)
{
    tri_points(P, model, n, triplets, stride, 1, ftol, X, delta);
}

trn_status trn_triangulate(const double cameras[36], size_t n, const double *triplets, size_t stride, double *points,
                           double *delta)
{
    if (!points)
        return TRN_ERR_NULL_POINTER;
    const trn_status st = trn_tri_check(cameras, n, triplets, stride);
    if (st != TRN_OK)
        return st;
    double *d = delta ? delta : malloc(n * sizeof *d);
    if (!d)
        return TRN_ERR_NO_MEMORY;
    trn_tri_all(cameras, n, triplets, stride, points, d);
    if (!delta)
        free(d);
    return TRN_OK;
}

trn_status trn_triangulate_linear(const double cameras[36], size_t n, const double *triplets, size_t stride,
                                  double *points)
{
    if (!points)
        return TRN_ERR_NULL_POINTER;
    const trn_status st = trn_tri_check(cameras, n, triplets, stride);
    if (st != TRN_OK)
        return st;
    double S[3][9], Si[3][9], s, Pn[36];
    if (trn_normalise_triplets(n, triplets, stride, NULL, S, Si, &s) != 0)
        return TRN_ERR_DEGENERATE;
    for (int j = 0; j < 3; ++j)
        trn_la_matmul(3, 3, 4, S[j], cameras + 12 * j, Pn + 12 * j);
    for (size_t k = 0; k < n; ++k) {
        const double *u = triplets + k * stride;
        double un[6];
        for (int j = 0; j < 3; ++j) {
            un[2 * j] = S[j][0] * u[2 * j] + S[j][2];
            un[2 * j + 1] = S[j][4] * u[2 * j + 1] + S[j][5];
        }
        trn_tri_dlt_fast(Pn, un, points + 4 * k);
    }
    return TRN_OK;
}

trn_status trn_geometric_error(const double cameras[36], size_t n, const double *triplets, size_t stride, double *rms,
                               double per_view[3])
{
    if (!rms)
        return TRN_ERR_NULL_POINTER;
    const trn_status st = trn_tri_check(cameras, n, triplets, stride);
    if (st != TRN_OK)
        return st;
    double sum[3] = {0.0, 0.0, 0.0};
    for (size_t k0 = 0; k0 < n; k0 += TRI_CHUNK) {
        const size_t c = n - k0 < TRI_CHUNK ? n - k0 : TRI_CHUNK;
        double X[4 * TRI_CHUNK], d[TRI_CHUNK];
        trn_tri_all(cameras, c, triplets + k0 * stride, stride, X, d);
        for (size_t l = 0; l < c; ++l) {
            double r[6];
            if (!isfinite(d[l]) || !trn_tri_reproject(cameras, triplets + (k0 + l) * stride, X + 4 * l, r, NULL))
                return TRN_ERR_DEGENERATE;
            for (int j = 0; j < 3; ++j)
                sum[j] += r[2 * j] * r[2 * j] + r[2 * j + 1] * r[2 * j + 1];
        }
    }
    *rms = sqrt((sum[0] + sum[1] + sum[2]) / (3.0 * (double)n));
    if (per_view)
        for (int j = 0; j < 3; ++j)
            per_view[j] = sqrt(sum[j] / (double)n);
    return TRN_OK;
}
