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

/* The stacked unit third rows of the cameras: their SVD places x0 (and x3). */
static int third_rows_svd(const double P[3][12], double s[4], double vt[16])
{
    double R[12];
    for (int j = 0; j < 3; ++j)
        if (trn_normalize(P[j] + 8, 4, R + 4 * j) == 0.0)
            memcpy(R + 4 * j, P[j] + 8, 4 * sizeof(double)); /* a zero row: affine camera */
    return trn_la_svd(3, 4, R, s, vt);
}

static trn_status place_x0_noncollinear(const double P[3][12], const double c[3][4], const double *given,
                                        double x0[4])
{
    double C[12], tau[4], ratio;
    for (int j = 0; j < 3; ++j)
        memcpy(C + 4 * j, c[j], 4 * sizeof(double));
    if (trn_la_null_vector(3, 4, C, tau, &ratio) != 0)
        return TRN_ERR_LAPACK;
    if (given) {
        memcpy(x0, given, 4 * sizeof(double));
        return abs_cos4(tau, x0) > PLANE_RTOL ? TRN_OK : TRN_ERR_DEGENERATE;
    }
    double s[4], vt[16];
    if (third_rows_svd(P, s, vt) != 0)
        return TRN_ERR_LAPACK;
    if (s[0] > 0.0 && s[2] / s[0] > NULLSPACE_RTOL) {
        memcpy(x0, vt + 12, 4 * sizeof(double));
    } else {
        /* Parallel principal planes: every point of a line projects at infinity; take the
         * one farthest from the trifocal plane. */
        const double *v3 = vt + 8, *v4 = vt + 12;
        const double a = trn_dot4(tau, v3), b = trn_dot4(tau, v4);
        for (int i = 0; i < 4; ++i)
            x0[i] = a * v3[i] + b * v4[i];
    }
    if (!point_ok(x0) || abs_cos4(tau, x0) <= PLANE_RTOL)
        memcpy(x0, tau, 4 * sizeof(double)); /* the point "orthogonal" to the trifocal plane */
    return TRN_OK;
}

/* Orthonormal basis (n1, n2) of the complement of span(c1, c2). */
static int complement2(const double *c1, const double *c2, double n1[4], double n2[4])
{
    double A[8] = {0.0}, s[4], vt[16];
    trn_normalize(c1, 4, A);
    trn_normalize(c2, 4, A + 4);
    if (trn_la_svd(2, 4, A, s, vt) != 0)
        return -1;
    memcpy(n1, vt + 8, 4 * sizeof(double));
    memcpy(n2, vt + 12, 4 * sizeof(double));
    return 0;
}

static trn_status place_x0_x3_collinear(const double P[3][12], const double *b1, const double *b2,
                                        const trn_model_options *opt, double x3[4], double x0[4])
{
    double s[4], vt[16], ratio;
    if (third_rows_svd(P, s, vt) != 0)
        return TRN_ERR_LAPACK;
    memcpy(x0, opt->x0 ? opt->x0 : vt + 12, 4 * sizeof(double));
    memcpy(x3, opt->x3 ? opt->x3 : vt + 8, 4 * sizeof(double));
    if (frame_conditioning(b1, b2, x3, x0, &ratio) != 0)
        return TRN_ERR_LAPACK;
    if (ratio > PLANE_RTOL)
        return TRN_OK;
    if (opt->x0 && opt->x3)
        return TRN_ERR_DEGENERATE;
    /* Complete the frame inside the complement of the baseline, keeping the given point. */
    double n1[4], n2[4];
    if (complement2(b1, b2, n1, n2) != 0)
        return TRN_ERR_LAPACK;
    double *keep = opt->x3 ? x3 : x0, *free_pt = opt->x3 ? x0 : x3;
    const double a1 = trn_dot4(keep, n1), a2 = trn_dot4(keep, n2);
    if (opt->x0 || opt->x3) {
        if (hypot(a1, a2) <= PLANE_RTOL * trn_norm(keep, 4))
            return TRN_ERR_DEGENERATE; /* the given point is on the baseline */
        for (int i = 0; i < 4; ++i)
            free_pt[i] = -a2 * n1[i] + a1 * n2[i];
    } else {
        memcpy(x0, n2, 4 * sizeof(double));
        memcpy(x3, n1, 4 * sizeof(double));
    }
    if (frame_conditioning(b1, b2, x3, x0, &ratio) != 0)
        return TRN_ERR_LAPACK;
    return ratio > PLANE_RTOL ? TRN_OK : TRN_ERR_DEGENERATE;
}

/* Pi_j in the model frame from Pm = P_j H^-1 (see model.h). */
static trn_status retinal_basis(const double Pm[12], int j, int collinear, double Pi[12])
{
    double S[9], Sinv[9];
    memset(Pi, 0, 12 * sizeof(double));
    if (collinear && j == 3) {
        for (int r = 0; r < 3; ++r) {
            S[3 * r] = -0.5 * (Pm[4 * r] - Pm[4 * r + 1]); /* -q, q = (col1 - col2) / 2 */
            S[3 * r + 1] = Pm[4 * r + 2];
            S[3 * r + 2] = Pm[4 * r + 3];
        }
        if (trn_la_inverse(3, S, Sinv) != 0)
            return TRN_ERR_DEGENERATE;
        memcpy(Pi + 3, Sinv, 9 * sizeof(double)); /* rows 2..4: omega3, pi33, pi43; pi13 = 0 */
        return TRN_OK;
    }
    for (int r = 0; r < 3; ++r)
        for (int k = 0, col = 0; k < 4; ++k)
            if (k != j - 1)
                S[3 * r + col++] = Pm[4 * r + k];
    if (trn_la_inverse(3, S, Sinv) != 0)
        return TRN_ERR_DEGENERATE;
    for (int k = 0, row = 0; k < 4; ++k)
        if (k != j - 1)
            memcpy(Pi + 3 * k, Sinv + 3 * row++, 3 * sizeof(double));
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

    double P[3][12], c[3][4];
    for (int j = 0; j < 3; ++j) {
        double s[4], vt[16];
        if (trn_normalize(P_in + 12 * j, 12, P[j]) == 0.0)
            return TRN_ERR_DEGENERATE;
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
    for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k)
            Hinv[4 * r + k] = cols[k][r];
    if (trn_la_inverse(4, Hinv, m.H) != 0)
        return TRN_ERR_DEGENERATE;
    for (int j = 1; j <= 3; ++j) {
        double Pm[12];
        trn_la_matmul(3, 4, 4, P[j - 1], Hinv, Pm);
        st = retinal_basis(Pm, j, collinear, m.pi[j - 1]);
        if (st != TRN_OK)
            return st;
    }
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
