/* The model of three cameras in the paper's frame (PHT §3.3, §4.1, §4.2). */
#include "model/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <math.h>
#include <string.h>

/* Relative thresholds below which an input is degenerate (see model.h). */
#define RANK_RTOL 1e-12     /* a camera of rank < 3; coincident pinholes */
#define PLANE_RTOL 1e-9     /* x0 (x3) on the trifocal plane / the plane through the baseline */
#define NULLSPACE_RTOL 1e-8 /* the stacked third rows have a 2-dimensional null space */

void trn_model_options_init(trn_model_options *options)
{
    if (!options)
        return;
    options->collinear_tol = 1e-8;
    options->collinear = -1;
    options->x0 = NULL;
    options->x3 = NULL;
}

void trn_model_pinhole(const trn_model *m, int j, double c[4])
{
    memset(c, 0, 4 * sizeof(double));
    if (m->collinear && j == 3) {
        c[0] = c[1] = 1.0;
        return;
    }
    c[j - 1] = 1.0;
}

void trn_model_omega3(const trn_model *m, double w[3])
{
    for (int k = 0; k < 3; ++k)
        w[k] = m->pi[2][3 + k] - m->pi[2][k];
}

void trn_model_canonicalize(trn_model *m)
{
    if (m->collinear) {
        double w[3];
        trn_model_omega3(m, w);
        for (int k = 0; k < 3; ++k) {
            m->pi[2][k] = 0.0;
            m->pi[2][3 + k] = w[k];
        }
        for (int j = 1; j <= 2; ++j)
            memset(&m->pi[j - 1][3 * (j - 1)], 0, 3 * sizeof(double));
        return;
    }
    for (int j = 1; j <= 3; ++j)
        memset(&m->pi[j - 1][3 * (j - 1)], 0, 3 * sizeof(double));
}

int trn_model_finite(const trn_model *m)
{
    return trn_all_finite(&m->pi[0][0], 36) && trn_all_finite(m->H, 16);
}

/* |a ∧ b| / (|a| |b|) for 4-vectors: the sine of their angle. */
static double sine4(const double *a, const double *b)
{
    double au[4] = {0.0, 0.0, 0.0, 0.0}, bu[4] = {0.0, 0.0, 0.0, 0.0}, s = 0.0;
    trn_normalize(a, 4, au);
    trn_normalize(b, 4, bu);
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const double w = au[i] * bu[j] - au[j] * bu[i];
            s += w * w;
        }
    return sqrt(s);
}

static double abs_cos4(const double *a, const double *b)
{
    double au[4] = {0.0, 0.0, 0.0, 0.0}, bu[4] = {0.0, 0.0, 0.0, 0.0};
    trn_normalize(a, 4, au);
    trn_normalize(b, 4, bu);
    return fabs(trn_dot4(au, bu));
}

/* Smallest over largest singular value of the 4x4 matrix with unit columns a, b, c, d. */
static int frame_conditioning(const double *a, const double *b, const double *c, const double *d,
                              double *ratio)
{
    const double *cols[4] = {a, b, c, d};
    double M[16], s[4], vt[16];
    for (int k = 0; k < 4; ++k) {
        double u[4] = {0.0, 0.0, 0.0, 0.0};
        trn_normalize(cols[k], 4, u);
        for (int r = 0; r < 4; ++r)
            M[4 * r + k] = u[r];
    }
    if (trn_la_svd(4, 4, M, s, vt) != 0)
        return -1;
    *ratio = s[0] > 0.0 ? s[3] / s[0] : 0.0;
    return 0;
}

static int point_ok(const double *x)
{
    return x && trn_all_finite(x, 4) && trn_max_abs(x, 4) > 0.0;
}

/* Right singular vectors of the stacked unit third rows of the cameras: the points that
 * project (nearest to) at infinity in all three images come last. Returns the number d
 * of them that do so exactly (s_k <= NULLSPACE_RTOL s_1; at least 1): rows 4-d..3 of vt. */
static int third_rows_nullspace(const double P[3][12], double vt[16])
{
    double R[12], s[4];
    for (int j = 0; j < 3; ++j)
        if (trn_normalize(P[j] + 8, 4, R + 4 * j) == 0.0)
            memset(R + 4 * j, 0, 4 * sizeof(double)); /* an affine camera */
    if (trn_la_svd(3, 4, R, s, vt) != 0)
        return -1;
    int d = 1;
    while (d < 4 && !(s[3 - d] > NULLSPACE_RTOL * s[0]))
        ++d;
    return d;
}

/* Orthonormal basis (rows of q, count returned) of the complement of span(rows of b). */
static int complement(int nb, const double *b, double *q)
{
    double s[4], vt[16];
    if (trn_la_svd(nb, 4, b, s, vt) != 0)
        return -1;
    memcpy(q, vt + 4 * nb, (size_t)(4 - nb) * 4 * sizeof(double));
    return 4 - nb;
}

/* Among the unit vectors of span(rows 4-d..3 of vt), the one farthest from the subspace
 * spanned by the nb rows of b: out, and the sine of its distance. */
static int farthest_in_span(const double *vt, int d, int nb, const double *b, double out[4], double *sine)
{
    double q[16], M[16], s[4], yt[16];
    const int nq = complement(nb, b, q);
    if (nq < 0)
        return -1;
    /* M (nq x d): coordinates in the complement of the candidate basis vectors */
    for (int r = 0; r < nq; ++r)
        for (int k = 0; k < d; ++k)
            M[d * r + k] = trn_dot4(q + 4 * r, vt + 4 * (4 - d + k));
    if (trn_la_svd(nq, d, M, s, yt) != 0)
        return -1;
    for (int i = 0; i < 4; ++i) {
        out[i] = 0.0;
        for (int k = 0; k < d; ++k)
            out[i] += yt[k] * vt[4 * (4 - d + k) + i];
    }
    *sine = s[0];
    return 0;
}

/* Tilt the unit point v towards the unit direction n (orthogonal to the subspace to avoid)
 * until its sine with that subspace is at least X0_MIN_SINE (see model.h). */
#define X0_MIN_SINE 0.05
static void tilt(double v[4], const double n[4], double sine)
{
    if (sine >= X0_MIN_SINE)
        return;
    const double a = trn_dot4(n, v);
    double w[4];
    for (int i = 0; i < 4; ++i)
        w[i] = v[i] - a * n[i];
    if (trn_normalize(w, 4, w) == 0.0)
        return;
    const double sg = a < 0.0 ? -1.0 : 1.0, c = sqrt(1.0 - X0_MIN_SINE * X0_MIN_SINE);
    for (int i = 0; i < 4; ++i)
        v[i] = c * w[i] + sg * X0_MIN_SINE * n[i];
}

/* Unit normal of the hyperplane of R^4 spanned by three vectors (rows of b). */
static int hyperplane_normal(const double *b, double n[4])
{
    double ratio;
    return trn_la_null_vector(3, 4, b, n, &ratio);
}

static trn_status place_x0_noncollinear(const double P[3][12], const double c[3][4], const double *given,
                                        double x0[4])
{
    double C[12], tau[4], vt[16], sine;
    for (int j = 0; j < 3; ++j)
        trn_normalize(c[j], 4, C + 4 * j);
    if (hyperplane_normal(C, tau) != 0)
        return TRN_ERR_LAPACK;
    if (given) {
        memcpy(x0, given, 4 * sizeof(double));
        return abs_cos4(tau, x0) > PLANE_RTOL ? TRN_OK : TRN_ERR_DEGENERATE;
    }
    const int d = third_rows_nullspace(P, vt);
    if (d < 0 || farthest_in_span(vt, d, 3, C, x0, &sine) != 0)
        return TRN_ERR_LAPACK;
    tilt(x0, tau, sine);
    return TRN_OK;
}

static trn_status place_x0_x3_collinear(const double P[3][12], const double *b1, const double *b2,
                                        const trn_model_options *opt, double x3[4], double x0[4])
{
    double B[12], vt[16], sine, ratio;
    trn_normalize(b1, 4, B);
    trn_normalize(b2, 4, B + 4);
    const int d = third_rows_nullspace(P, vt);
    if (d < 0)
        return TRN_ERR_LAPACK;
    if (opt->x0) {
        memcpy(x0, opt->x0, 4 * sizeof(double));
    } else {
        /* x0: projects at infinity everywhere, as far from the baseline as that allows */
        double q[8];
        if (farthest_in_span(vt, d, 2, B, x0, &sine) != 0 || complement(2, B, q) != 2)
            return TRN_ERR_LAPACK;
        double n[4]; /* the complement direction nearest x0 */
        const double a = trn_dot4(q, x0), b = trn_dot4(q + 4, x0);
        const double h = hypot(a, b) > 0.0 ? hypot(a, b) : 1.0;
        for (int i = 0; i < 4; ++i)
            n[i] = (hypot(a, b) > 0.0 ? (a * q[i] + b * q[4 + i]) / h : q[i]);
        tilt(x0, n, sine);
    }
    trn_normalize(x0, 4, B + 8);
    if (opt->x3) {
        memcpy(x3, opt->x3, 4 * sizeof(double));
    } else {
        /* x3: the next point nearest infinity (two-dimensional null space: the other one),
         * tilted off the hyperplane spanned by the baseline and x0 */
        const int dd = d >= 2 ? d : 2;
        double n[4];
        if (farthest_in_span(vt, dd, 3, B, x3, &sine) != 0 || hyperplane_normal(B, n) != 0)
            return TRN_ERR_LAPACK;
        tilt(x3, n, sine);
    }
    if (frame_conditioning(b1, b2, x3, x0, &ratio) != 0)
        return TRN_ERR_LAPACK;
    return ratio > PLANE_RTOL ? TRN_OK : TRN_ERR_DEGENERATE;
}

/* The frame and the retinal bases are computed in long double with cofactor formulas:
 * the trinocular distances amplify the rounding of the Pi_j by the conditioning of the
 * frame (up to ~1e4 for cameras far from the origin of the caller frame), and the
 * extra bits of long double (x86: 64-bit mantissa) keep noiseless residuals near the
 * limit set by the rounding of the inputs themselves. Where long double is double the
 * code is the same and the residuals are some 100x larger (~1e-9 px). */
typedef long double ld;

static ld det3l(const ld *m)
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

/* Inverse by the adjugate; 0 on success, -1 for a (relatively) singular matrix. */
static int inv3l(const ld *m, ld *inv)
{
    const ld det = det3l(m);
    ld scale = 0.0L;
    for (int i = 0; i < 9; ++i)
        scale = fmaxl(scale, fabsl(m[i]));
    if (!(fabsl(det) > 1e-13L * scale * scale * scale))
        return -1;
    inv[0] = (m[4] * m[8] - m[5] * m[7]) / det;
    inv[1] = (m[2] * m[7] - m[1] * m[8]) / det;
    inv[2] = (m[1] * m[5] - m[2] * m[4]) / det;
    inv[3] = (m[5] * m[6] - m[3] * m[8]) / det;
    inv[4] = (m[0] * m[8] - m[2] * m[6]) / det;
    inv[5] = (m[2] * m[3] - m[0] * m[5]) / det;
    inv[6] = (m[3] * m[7] - m[4] * m[6]) / det;
    inv[7] = (m[1] * m[6] - m[0] * m[7]) / det;
    inv[8] = (m[0] * m[4] - m[1] * m[3]) / det;
    return 0;
}

/* Unit null vector of a 3x4 matrix of rank 3 by cofactors. */
static void null_cofactor_l(const ld *P, ld *c)
{
    ld n = 0.0L;
    for (int k = 0; k < 4; ++k) {
        ld sub[9];
        for (int r = 0; r < 3; ++r)
            for (int q = 0, col = 0; q < 4; ++q)
                if (q != k)
                    sub[3 * r + col++] = P[4 * r + q];
        c[k] = ((k % 2) ? -1.0L : 1.0L) * det3l(sub);
        n += c[k] * c[k];
    }
    n = sqrtl(n);
    for (int k = 0; k < 4; ++k)
        c[k] /= n;
}

static ld dot4l(const ld *a, const ld *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

/* Pi_j in the model frame from Pm = P_j H^-1 (see model.h). */
static trn_status retinal_basis(const ld Pm[12], int j, int collinear, double Pi[12])
{
    ld S[9], Sinv[9];
    memset(Pi, 0, 12 * sizeof(double));
    if (collinear && j == 3) {
        for (int r = 0; r < 3; ++r) {
            S[3 * r] = -0.5L * (Pm[4 * r] - Pm[4 * r + 1]); /* -q, q = (col1 - col2) / 2 */
            S[3 * r + 1] = Pm[4 * r + 2];
            S[3 * r + 2] = Pm[4 * r + 3];
        }
        if (inv3l(S, Sinv) != 0)
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 9; ++i) /* rows 2..4: omega3, pi33, pi43; pi13 = 0 */
            Pi[3 + i] = (double)Sinv[i];
        return TRN_OK;
    }
    for (int r = 0; r < 3; ++r)
        for (int k = 0, col = 0; k < 4; ++k)
            if (k != j - 1)
                S[3 * r + col++] = Pm[4 * r + k];
    if (inv3l(S, Sinv) != 0)
        return TRN_ERR_DEGENERATE;
    for (int k = 0, row = 0; k < 4; ++k) {
        if (k == j - 1)
            continue;
        for (int q = 0; q < 3; ++q)
            Pi[3 * k + q] = (double)Sinv[3 * row + q];
        ++row;
    }
    return TRN_OK;
}

/* The model frame H^-1 = [c1 c2 c3 x0] (collinear: [a c1, b c2, x3, x0], P3 moved onto
 * the cameras centred at a c1 + b c2) and the retinal bases, in long double. */
static trn_status build_frame(const double P[3][12], int collinear, const double x3[4], const double x0[4],
                              trn_model *m, double Hinv_out[16])
{
    ld Pl[3][12], c[3][4], Hinv[16];
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 12; ++i)
            Pl[j][i] = P[j][i];
        null_cofactor_l(Pl[j], c[j]);
    }
    ld cols[4][4];
    for (int i = 0; i < 4; ++i) {
        cols[3][i] = x0[i];
        cols[2][i] = collinear ? (ld)x3[i] : c[2][i];
        cols[0][i] = c[0][i];
        cols[1][i] = c[1][i];
    }
    if (collinear) {
        const ld g11 = dot4l(c[0], c[0]), g12 = dot4l(c[0], c[1]), g22 = dot4l(c[1], c[1]);
        const ld r1 = dot4l(c[0], c[2]), r2 = dot4l(c[1], c[2]);
        const ld det = g11 * g22 - g12 * g12;
        if (!(fabsl(det) > 0.0L))
            return TRN_ERR_DEGENERATE;
        const ld a = (g22 * r1 - g12 * r2) / det, b = (g11 * r2 - g12 * r1) / det;
        if (a == 0.0L || b == 0.0L)
            return TRN_ERR_DEGENERATE;
        ld c3[4], Pc[3];
        for (int i = 0; i < 4; ++i) {
            cols[0][i] = a * c[0][i];
            cols[1][i] = b * c[1][i];
            c3[i] = cols[0][i] + cols[1][i];
        }
        const ld n2 = dot4l(c3, c3);
        for (int r = 0; r < 3; ++r)
            Pc[r] = dot4l(Pl[2] + 4 * r, c3);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k)
                Pl[2][4 * r + k] -= Pc[r] * c3[k] / n2;
    }
    for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k) {
            Hinv[4 * r + k] = cols[k][r];
            Hinv_out[4 * r + k] = (double)cols[k][r];
        }
    for (int j = 1; j <= 3; ++j) {
        ld Pm[12];
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) {
                ld acc = 0.0L;
                for (int t = 0; t < 4; ++t)
                    acc += Pl[j - 1][4 * r + t] * Hinv[4 * t + k];
                Pm[4 * r + k] = acc;
            }
        const trn_status st = retinal_basis(Pm, j, collinear, m->pi[j - 1]);
        if (st != TRN_OK)
            return st;
    }
    return TRN_OK;
}

static int options_ok(const trn_model_options *o)
{
    if (!isfinite(o->collinear_tol) || o->collinear_tol < 0.0)
        return 0;
    if (o->collinear < -1 || o->collinear > 1)
        return 0;
    if (o->x0 && !point_ok(o->x0))
        return 0;
    if (o->x3 && !point_ok(o->x3))
        return 0;
    return 1;
}

trn_status trn_model_from_cameras(const double P_in[36], const trn_model_options *options, trn_model *model)
{
    if (!P_in || !model)
        return TRN_ERR_NULL_POINTER;
    trn_model_options defaults;
    trn_model_options_init(&defaults);
    const trn_model_options *opt = options ? options : &defaults;
    if ((opt->x0 && !trn_all_finite(opt->x0, 4)) || (opt->x3 && !trn_all_finite(opt->x3, 4)))
        return TRN_ERR_NONFINITE;
    if (!options_ok(opt))
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(P_in, 36))
        return TRN_ERR_NONFINITE;

    double P[3][12], P_orig[3][12], c[3][4];
    for (int j = 0; j < 3; ++j) {
        double s[4], vt[16];
        if (trn_normalize(P_in + 12 * j, 12, P[j]) == 0.0)
            return TRN_ERR_DEGENERATE;
        memcpy(P_orig[j], P[j], sizeof P[j]);
        if (trn_la_svd(3, 4, P[j], s, vt) != 0)
            return TRN_ERR_LAPACK;
        if (s[2] <= RANK_RTOL * s[0])
            return TRN_ERR_DEGENERATE; /* rank < 3: no single pinhole */
        memcpy(c[j], vt + 12, 4 * sizeof(double));
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            if (sine4(c[a], c[b]) <= RANK_RTOL)
                return TRN_ERR_DEGENERATE; /* coincident pinholes */


    double C[12], s[4], vt[16];
    for (int r = 0; r < 4; ++r)
        for (int j = 0; j < 3; ++j)
            C[3 * r + j] = c[j][r];
    if (trn_la_svd(4, 3, C, s, vt) != 0)
        return TRN_ERR_LAPACK;
    const int looks_collinear = s[2] <= opt->collinear_tol * s[0];
    const int collinear = opt->collinear == -1 ? looks_collinear : opt->collinear;
    if (!collinear && s[2] <= RANK_RTOL * s[0])
        return TRN_ERR_DEGENERATE; /* asked for non-collinear, but they are */

    trn_model m;
    memset(&m, 0, sizeof m);
    m.collinear = collinear;
    double Hinv[16], cols[4][4];
    trn_status st;
    if (!collinear) {
        st = place_x0_noncollinear((const double(*)[12])P, (const double(*)[4])c, opt->x0, cols[3]);
        if (st != TRN_OK)
            return st;
        for (int j = 0; j < 3; ++j)
            memcpy(cols[j], c[j], 4 * sizeof(double));
    } else {
        /* c3 ~ a c1 + b c2 by least squares; P3 is moved to the cameras centred there. */
        const double g11 = trn_dot4(c[0], c[0]);
        const double g12 = trn_dot4(c[0], c[1]);
        const double g22 = trn_dot4(c[1], c[1]);
        const double r1 = trn_dot4(c[0], c[2]);
        const double r2 = trn_dot4(c[1], c[2]);
        double ab[2] = {0.0, 0.0};
        const double rhs[2] = {r1, r2};
        if (trn_la_solve2(g11, g12, g12, g22, rhs, ab) <= RANK_RTOL || ab[0] == 0.0 || ab[1] == 0.0)
            return TRN_ERR_DEGENERATE;
        double c3[4], Pc[3];
        for (int i = 0; i < 4; ++i) {
            cols[0][i] = ab[0] * c[0][i];
            cols[1][i] = ab[1] * c[1][i];
            c3[i] = cols[0][i] + cols[1][i];
        }
        const double n2 = trn_dot4(c3, c3);
        for (int r = 0; r < 3; ++r)
            Pc[r] = P[2][4 * r] * c3[0] + P[2][4 * r + 1] * c3[1] + P[2][4 * r + 2] * c3[2] +
                    P[2][4 * r + 3] * c3[3];
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k)
                P[2][4 * r + k] -= Pc[r] * c3[k] / n2;
        st = place_x0_x3_collinear((const double(*)[12])P, cols[0], cols[1], opt, cols[2], cols[3]);
        if (st != TRN_OK)
            return st;
    }
    st = build_frame((const double(*)[12])P_orig, collinear, cols[2], cols[3], &m, Hinv);
    if (st != TRN_OK)
        return st;
    if (trn_la_inverse(4, Hinv, m.H) != 0)
        return TRN_ERR_DEGENERATE;
    if (!trn_model_finite(&m))
        return TRN_ERR_RANGE;
    *model = m;
    return TRN_OK;
}

trn_status trn_model_cameras(const trn_model *model, double P[36])
{
    if (!model || !P)
        return TRN_ERR_NULL_POINTER;
    if (!trn_model_finite(model))
        return TRN_ERR_NONFINITE;
    double out[36];
    for (int j = 1; j <= 3; ++j) {
        double M[16], Minv[16], c[4];
        trn_model_pinhole(model, j, c);
        for (int r = 0; r < 4; ++r) {
            memcpy(M + 4 * r, model->pi[j - 1] + 3 * r, 3 * sizeof(double));
            M[4 * r + 3] = c[r];
        }
        if (trn_la_inverse(4, M, Minv) != 0)
            return TRN_ERR_DEGENERATE;
        trn_la_matmul(3, 4, 4, Minv, model->H, out + 12 * (j - 1));
        if (!trn_all_finite(out + 12 * (j - 1), 12) || trn_max_abs(out + 12 * (j - 1), 12) == 0.0)
            return TRN_ERR_DEGENERATE;
        trn_la_canonical_sign_unit(out + 12 * (j - 1), 12);
    }
    memcpy(P, out, sizeof out);
    return TRN_OK;
}

trn_status trn_model_x0(const trn_model *model, double x0[4], double x3[4])
{
    if (!model || !x0)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(model->H, 16))
        return TRN_ERR_NONFINITE;
    double Hinv[16], a[4], b[4];
    if (trn_la_inverse(4, model->H, Hinv) != 0)
        return TRN_ERR_DEGENERATE;
    for (int r = 0; r < 4; ++r) {
        a[r] = Hinv[4 * r + 3];
        b[r] = Hinv[4 * r + 2];
    }
    trn_la_canonical_sign_unit(a, 4);
    trn_la_canonical_sign_unit(b, 4);
    memcpy(x0, a, sizeof a);
    if (x3)
        memcpy(x3, b, sizeof b);
    return TRN_OK;
}
