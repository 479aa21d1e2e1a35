/* Projective bundle adjustment of three cameras by variable projection
 * (trinocular/ba.h): LM on the 36 camera entries, points optimally triangulated at every
 * evaluation (from its place at the previous evaluation), reduced normal equations by the
 * Schur complement of the point blocks. */
#include "trinocular/ba.h"
#include "common/linalg.h"
#include "common/vec.h"
#include "triangulate_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct ba_problem {
    size_t n;
    const double *t;
    size_t stride;
    double *X;  /* 4n: the points of the last evaluation, the next one's start */
    int have_X; /* 0 before the first evaluation: start from the DLT */
} ba_problem;

/* One point's contribution to S (36x36) and g (36) at cameras P and point X. */
static int accumulate(const double *P, const double *u, const double X[4], double *S, double *g)
{
    double r[6], D[6][4], T[16];
    if (!trn_tri_reproject(P, u, X, r, D))
        return 0;
    trn_tri_tangent(X, T);
    double Jp[6][3], Jc[6][12]; /* Jc: each row's 12 entries of its own camera */
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 3; ++k)
            Jp[i][k] = D[i][0] * T[k] + D[i][1] * T[4 + k] + D[i][2] * T[8 + k] + D[i][3] * T[12 + k];
    for (int j = 0; j < 3; ++j) {
        const double *Pj = P + 12 * j;
        const double p2 = Pj[8] * X[0] + Pj[9] * X[1] + Pj[10] * X[2] + Pj[11] * X[3];
        const double x = r[2 * j] + u[2 * j], y = r[2 * j + 1] + u[2 * j + 1];
        for (int c = 0; c < 4; ++c) {
            const double w = X[c] / p2; /* d(x)/d(P_j[a][c]) = (delta_a0 - x delta_a2) X_c / p2 */
            Jc[2 * j][c] = w, Jc[2 * j][4 + c] = 0.0, Jc[2 * j][8 + c] = -x * w;
            Jc[2 * j + 1][c] = 0.0, Jc[2 * j + 1][4 + c] = w, Jc[2 * j + 1][8 + c] = -y * w;
        }
    }
    /* V = Jp^T Jp, its inverse; W = Jc^T Jp (36 x 3); gp = Jp^T r */
    double V[9] = {0}, Vi[9], gp[3] = {0}, W[36][3];
    for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b)
            for (int i = 0; i < 6; ++i)
                V[3 * a + b] += Jp[i][a] * Jp[i][b];
        for (int i = 0; i < 6; ++i)
            gp[a] += Jp[i][a] * r[i];
    }
    if (trn_la_inverse(3, V, Vi) != 0)
        return 0;
    for (int j = 0; j < 3; ++j)
        for (int e = 0; e < 12; ++e)
            for (int k = 0; k < 3; ++k)
                W[12 * j + e][k] = Jc[2 * j][e] * Jp[2 * j][k] + Jc[2 * j + 1][e] * Jp[2 * j + 1][k];
    /* WVi = W Vi (36 x 3) */
    double WVi[36][3];
    for (int e = 0; e < 36; ++e)
        for (int k = 0; k < 3; ++k)
            WVi[e][k] = W[e][0] * Vi[k] + W[e][1] * Vi[3 + k] + W[e][2] * Vi[6 + k];
    /* S += U - WVi W^T; g += Jc^T r - WVi gp */
    for (int j = 0; j < 3; ++j)
        for (int e = 0; e < 12; ++e) {
            const int a = 12 * j + e;
            g[a] += Jc[2 * j][e] * r[2 * j] + Jc[2 * j + 1][e] * r[2 * j + 1];
            for (int f = 0; f < 12; ++f)
                S[36 * a + 12 * j + f] += Jc[2 * j][e] * Jc[2 * j][f] + Jc[2 * j + 1][e] * Jc[2 * j + 1][f];
        }
    for (int a = 0; a < 36; ++a) {
        g[a] -= WVi[a][0] * gp[0] + WVi[a][1] * gp[1] + WVi[a][2] * gp[2];
        for (int b = 0; b < 36; ++b)
            S[36 * a + b] -= WVi[a][0] * W[b][0] + WVi[a][1] * W[b][1] + WVi[a][2] * W[b][2];
    }
    return 1;
}

static trn_status ba_fused(void *user, const double *x, double *cost, double *JtJ, double *Jtr)
{
    ba_problem *bp = (ba_problem *)user;
    double c = 0.0;
    if (JtJ) {
        memset(JtJ, 0, 36 * 36 * sizeof(double));
        memset(Jtr, 0, 36 * sizeof(double));
    }
    for (size_t k = 0; k < bp->n; ++k) {
        const double *u = bp->t + k * bp->stride;
        double X[4], d;
        trn_tri_refine(x, u, bp->have_X ? bp->X + 4 * k : NULL, X, &d);
        memcpy(bp->X + 4 * k, X, sizeof X);
        if (!isfinite(d))
            return TRN_ERR_RANGE; /* a point at infinity: the step is rejected */
        c += 0.5 * d;
        if (JtJ && !accumulate(x, u, X, JtJ, Jtr))
            return TRN_ERR_RANGE;
    }
    *cost = c;
    bp->have_X = 1;
    return TRN_OK;
}

trn_status trn_bundle_adjust(const double cameras_in[36], size_t n, const double *triplets, size_t stride,
                             const trn_lm_options *lm, double cameras_out[36], double *points, double *rms,
                             trn_lm_report *report)
{
    if (!cameras_out)
        return TRN_ERR_NULL_POINTER;
    trn_status st = trn_tri_check(cameras_in, n, triplets, stride);
    if (st != TRN_OK)
        return st;
    if (n < 7)
        return TRN_ERR_TOO_FEW_POINTS;
    trn_lm_options o;
    if (lm) {
        o = *lm;
    } else {
        trn_lm_options_init(&o);
        o.max_iterations = 100;
        o.function_tolerance = 1e-10;
    }
    double x[36];
    memcpy(x, cameras_in, sizeof x);
    for (int j = 0; j < 3; ++j)
        trn_la_canonical_sign_unit(x + 12 * j, 12);
    ba_problem bp = {n, triplets, stride, malloc(4 * n * sizeof(double)), 0};
    if (!bp.X)
        return TRN_ERR_NO_MEMORY;
    double *d0 = malloc(n * sizeof *d0);
    if (!d0) {
        free(bp.X);
        return TRN_ERR_NO_MEMORY;
    }
    trn_tri_all(x, n, triplets, stride, bp.X, d0); /* the first evaluation's starts */
    free(d0);
    bp.have_X = 1;
    trn_lm_problem pr = {36, 0, NULL, ba_fused, NULL, &bp, NULL, 0};
    double ws[2 * 36 * 36 + 8 * 36];
    trn_lm_report rep;
    st = trn_lm_solve(&pr, &o, x, ws, sizeof ws / sizeof ws[0], &rep);
    if (st == TRN_OK && !isfinite(rep.initial_cost))
        st = TRN_ERR_DEGENERATE;
    for (int j = 0; j < 3; ++j)
        trn_la_canonical_sign_unit(x + 12 * j, 12);
    /* one final triangulation (as trn_triangulate) gives the points and the geometric error
     * of the adjusted cameras, which must still be of rank 3 */
    if (st == TRN_OK)
        st = trn_tri_check(x, n, triplets, stride);
    double sum = 0.0, *dk = st == TRN_OK ? malloc(n * sizeof *dk) : NULL;
    if (st == TRN_OK && !dk)
        st = TRN_ERR_NO_MEMORY;
    if (st == TRN_OK)
        trn_tri_all(x, n, triplets, stride, bp.X, dk);
    for (size_t k = 0; k < n && st == TRN_OK; ++k) {
        if (!isfinite(dk[k]))
            st = TRN_ERR_DEGENERATE; /* a point at infinity */
        sum += dk[k];
    }
    free(dk);
    if (st == TRN_OK && points)
        memcpy(points, bp.X, 4 * n * sizeof(double));
    free(bp.X);
    if (st != TRN_OK)
        return st;
    const double g = sqrt(sum / (3.0 * (double)n));
    memcpy(cameras_out, x, sizeof x);
    if (rms)
        *rms = g;
    if (report)
        *report = rep;
    return TRN_OK;
}
