/* Projective bundle adjustment of a network: Levenberg with the Schur complement on the
 * points (a dense reduced camera system), in per-view normalised coordinates. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct obs {
    size_t view, track;
    double u[2];  /* normalised image point */
    double scale; /* px per normalised unit of the view (1 / s_v) */
} obs;

typedef struct ba {
    size_t m, n, nobs, npts;
    obs *o;
    size_t *first;  /* npts + 1: observations of point p are o[first[p] .. first[p+1]) */
    size_t *track;  /* npts: the track of point p */
    double *P, *X;  /* m x 12 normalised cameras, npts x 4 points */
} ba;

int trn_net_reprojection(const double Pv[12], const double Xp[4], const double u[2], double scale, double r[2],
                         double *JP, double *JX)
{
    const double y[3] = {trn_dot4(Pv, Xp), trn_dot4(Pv + 4, Xp), trn_dot4(Pv + 8, Xp)};
    if (!(fabs(y[2]) > 0.0))
        return -1;
    const double iz = 1.0 / y[2];
    r[0] = scale * (y[0] * iz - u[0]);
    r[1] = scale * (y[1] * iz - u[1]);
    if (!JP)
        return 0;
    const double A[2][3] = {{scale * iz, 0.0, -scale * y[0] * iz * iz},
                            {0.0, scale * iz, -scale * y[1] * iz * iz}};
    for (int a = 0; a < 2; ++a) {
        for (int rr = 0; rr < 3; ++rr)
            for (int c = 0; c < 4; ++c)
                JP[12 * a + 4 * rr + c] = A[a][rr] * Xp[c];
        for (int c = 0; c < 4; ++c)
            JX[4 * a + c] = A[a][0] * Pv[c] + A[a][1] * Pv[4 + c] + A[a][2] * Pv[8 + c];
    }
    return 0;
}

/* Residual (px) of one observation and, when J is given, its Jacobians (2x12, 2x4). */
static int residual(const ba *b, const double *P, const double *X, const obs *q, double r[2], double *JP,
                    double *JX)
{
    (void)b;
    return trn_net_reprojection(P + 12 * q->view, X, q->u, q->scale, r, JP, JX);
}

static double total_cost(const ba *b, const double *P, const double *X)
{
    double c = 0.0;
    for (size_t p = 0; p < b->npts; ++p)
        for (size_t k = b->first[p]; k < b->first[p + 1]; ++k) {
            double r[2];
            if (residual(b, P, X + 4 * p, &b->o[k], r, NULL, NULL) != 0)
                return INFINITY;
            c += r[0] * r[0] + r[1] * r[1];
        }
    return c;
}

/* One damped step: (J^T J + mu I) d = -J^T r through the Schur complement. */
static trn_status ba_step(const ba *b, double mu, double *dP, double *dX, double *S, double *g, double *W)
{
    const size_t m = b->m, NP = 12 * m;
    memset(S, 0, NP * NP * sizeof(double));
    memset(g, 0, NP * sizeof(double));
    for (size_t v = 0; v < NP; ++v)
        S[v * NP + v] = mu;
    for (size_t p = 0; p < b->npts; ++p) {
        const size_t k0 = b->first[p], k1 = b->first[p + 1];
        double V[16] = {0}, gx[4] = {0};
        for (int i = 0; i < 4; ++i)
            V[5 * i] = mu;
        for (size_t k = k0; k < k1; ++k) {
            const obs *q = &b->o[k];
            double r[2], JP[24], JX[8];
            if (residual(b, b->P, b->X + 4 * p, q, r, JP, JX) != 0)
                return TRN_ERR_DEGENERATE;
            double *Wk = W + 48 * k;
            const size_t base = 12 * q->view;
            for (int i = 0; i < 12; ++i) {
                for (int j = 0; j < 12; ++j)
                    S[(base + (size_t)i) * NP + base + (size_t)j] += JP[i] * JP[j] + JP[12 + i] * JP[12 + j];
                g[base + (size_t)i] -= JP[i] * r[0] + JP[12 + i] * r[1];
                for (int j = 0; j < 4; ++j)
                    Wk[4 * i + j] = JP[i] * JX[j] + JP[12 + i] * JX[4 + j];
            }
            for (int i = 0; i < 4; ++i) {
                for (int j = 0; j < 4; ++j)
                    V[4 * i + j] += JX[i] * JX[j] + JX[4 + i] * JX[4 + j];
                gx[i] -= JX[i] * r[0] + JX[4 + i] * r[1];
            }
        }
        double Vi[16];
        if (trn_la_inverse(4, V, Vi) != 0)
            return TRN_ERR_DEGENERATE;
        /* store V^{-1} and V^{-1} gx in dX's slot for the back-substitution */
        double Vg[4];
        for (int i = 0; i < 4; ++i)
            Vg[i] = trn_dot4(Vi + 4 * i, gx);
        for (size_t k = k0; k < k1; ++k) {
            const double *Wk = W + 48 * k;
            double WVi[48]; /* W_k V^{-1} (12x4) */
            trn_la_matmul(12, 4, 4, Wk, Vi, WVi);
            const size_t bk = 12 * b->o[k].view;
            for (int i = 0; i < 12; ++i)
                g[bk + (size_t)i] -= trn_dot4(Wk + 4 * i, Vg);
            for (size_t l = k0; l < k1; ++l) {
                const double *Wl = W + 48 * l;
                const size_t bl = 12 * b->o[l].view;
                for (int i = 0; i < 12; ++i)
                    for (int j = 0; j < 12; ++j)
                        S[(bk + (size_t)i) * NP + bl + (size_t)j] -= trn_dot4(WVi + 4 * i, Wl + 4 * j);
            }
        }
        memcpy(dX + 4 * p, gx, sizeof gx); /* temporarily: the point gradient */
    }
    memcpy(dP, g, NP * sizeof(double));
    const lapack_int info = LAPACKE_dposv(LAPACK_ROW_MAJOR, 'U', (lapack_int)NP, 1, S, (lapack_int)NP, dP, 1);
    if (info > 0)
        return TRN_ERR_DEGENERATE; /* not positive definite: the caller raises mu */
    if (info < 0)
        return TRN_ERR_LAPACK;
    /* back-substitution: dX_p = V_p^{-1} (gx_p - sum_k W_k^T dP_view) */
    for (size_t p = 0; p < b->npts; ++p) {
        const size_t k0 = b->first[p], k1 = b->first[p + 1];
        double V[16] = {0}, rhs[4];
        memcpy(rhs, dX + 4 * p, sizeof rhs);
        for (int i = 0; i < 4; ++i)
            V[5 * i] = mu;
        for (size_t k = k0; k < k1; ++k) {
            const obs *q = &b->o[k];
            double r[2], JP[24], JX[8];
            residual(b, b->P, b->X + 4 * p, q, r, JP, JX);
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j)
                    V[4 * i + j] += JX[i] * JX[j] + JX[4 + i] * JX[4 + j];
            const double *Wk = W + 48 * k, *d = dP + 12 * q->view;
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 12; ++i)
                    rhs[j] -= Wk[4 * i + j] * d[i];
        }
        double Vi[16];
        if (trn_la_inverse(4, V, Vi) != 0)
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 4; ++i)
            dX[4 * p + (size_t)i] = trn_dot4(Vi + 4 * i, rhs);
    }
    return TRN_OK;
}

static void unit_blocks(double *v, size_t blocks, int size)
{
    for (size_t b = 0; b < blocks; ++b)
        trn_normalize(v + (size_t)size * b, size, v + (size_t)size * b);
}

trn_status trn_network_bundle_adjust(size_t m, size_t n, const double *tracks, double *P_io, double *Xout,
                                     int max_iterations, trn_network_ba_report *report)
{
    if (!tracks || !P_io)
        return TRN_ERR_NULL_POINTER;
    if (m < 2 || m > 4096 || max_iterations < 0)
        return TRN_ERR_INVALID_ARGUMENT;
    if (n > SIZE_MAX / (2 * m * sizeof(double)))
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(P_io, 12 * (int)m))
        return TRN_ERR_NONFINITE;
    trn_status st = trn_net_check_tracks(m, n, tracks);
    if (st != TRN_OK)
        return st;
    for (size_t v = 0; v < m; ++v)
        if (trn_max_abs(P_io + 12 * v, 12) == 0.0)
            return TRN_ERR_DEGENERATE;
    ba b;
    memset(&b, 0, sizeof b);
    b.m = m, b.n = n;
    double *S = malloc(9 * m * sizeof(double)), *u = malloc((2 * n * m + 1) * sizeof(double));
    double *Pn = malloc(12 * m * sizeof(double)), *Xall = malloc((4 * n + 1) * sizeof(double));
    b.o = malloc((n * m + 1) * sizeof(obs));
    b.first = malloc((n + 2) * sizeof(size_t));
    b.track = malloc((n + 1) * sizeof(size_t));
    double *NS = NULL, *g = NULL, *W = NULL, *dP = NULL, *dX = NULL, *Pt = NULL, *Xt = NULL;
    if (!S || !u || !Pn || !Xall || !b.o || !b.first || !b.track) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    st = trn_net_normalise_views(m, n, tracks, S, u, 0);
    if (st == TRN_ERR_TOO_FEW_POINTS)
        st = TRN_ERR_DEGENERATE;
    if (st != TRN_OK)
        goto done;
    for (size_t v = 0; v < m; ++v) {
        trn_la_matmul(3, 3, 4, S + 9 * v, P_io + 12 * v, Pn + 12 * v);
        trn_normalize(Pn + 12 * v, 12, Pn + 12 * v);
    }
    double ss0 = 0.0;
    {
        double *A = malloc(8 * m * sizeof(double));
        if (!A) {
            st = TRN_ERR_NO_MEMORY;
            goto done;
        }
        size_t np = 0, k = 0;
        for (size_t t = 0; t < n; ++t) {
            double X[4];
            if (trn_net_triangulate(m, u + 2 * t * m, Pn, A, X) < 2)
                continue;
            b.first[np] = k;
            b.track[np] = t;
            memcpy(Xall + 4 * np, X, sizeof X);
            for (size_t v = 0; v < m; ++v) {
                const double *q = u + 2 * (t * m + v);
                if (!trn_net_seen(q))
                    continue;
                obs *o = &b.o[k++];
                o->view = v, o->track = t;
                o->u[0] = q[0], o->u[1] = q[1];
                o->scale = 1.0 / S[9 * v];
            }
            ++np;
        }
        free(A);
        b.npts = np, b.nobs = k;
        b.first[np] = k;
    }
    if (b.npts == 0) {
        st = TRN_ERR_TOO_FEW_POINTS;
        goto done;
    }
    b.P = Pn, b.X = Xall;
    const size_t NP = 12 * m;
    NS = malloc(NP * NP * sizeof(double));
    g = malloc(NP * sizeof(double));
    W = malloc(48 * b.nobs * sizeof(double));
    dP = malloc(NP * sizeof(double));
    dX = malloc(4 * b.npts * sizeof(double));
    Pt = malloc(NP * sizeof(double));
    Xt = malloc(4 * b.npts * sizeof(double));
    if (!NS || !g || !W || !dP || !dX || !Pt || !Xt) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    double cost = total_cost(&b, Pn, Xall);
    if (!isfinite(cost)) {
        st = TRN_ERR_DEGENERATE;
        goto done;
    }
    ss0 = cost;
    double mu = 1e-3;
    int it = 0;
    /* exact data: an RMS below 1e-9 px is as good as it gets (the relative decrease of a
     * cost at rounding level never settles below 1e-10: noiseless fits ran every iteration) */
    const double exact = 1e-18 * (double)b.nobs;
    for (; it < max_iterations && cost > exact; ++it) {
        st = ba_step(&b, mu, dP, dX, NS, g, W);
        if (st == TRN_ERR_DEGENERATE) {
            mu *= 10.0;
            st = TRN_OK;
            if (mu > 1e12)
                break;
            continue;
        }
        if (st != TRN_OK)
            break;
        for (size_t i = 0; i < NP; ++i)
            Pt[i] = Pn[i] + dP[i];
        for (size_t i = 0; i < 4 * b.npts; ++i)
            Xt[i] = Xall[i] + dX[i];
        unit_blocks(Pt, m, 12);
        unit_blocks(Xt, b.npts, 4);
        const double trial = total_cost(&b, Pt, Xt);
        if (isfinite(trial) && trial < cost) {
            const double drop = (cost - trial) / cost;
            memcpy(Pn, Pt, NP * sizeof(double));
            memcpy(Xall, Xt, 4 * b.npts * sizeof(double));
            cost = trial;
            mu = fmax(mu / 3.0, 1e-12);
            if (drop < 1e-10) {
                ++it;
                break;
            }
        } else {
            mu *= 4.0;
            if (mu > 1e12) {
                ++it;
                break;
            }
        }
    }
    /* back to pixels */
    for (size_t v = 0; v < m; ++v)
        trn_net_camera_to_pixels(S + 9 * v, Pn + 12 * v, P_io + 12 * v);
    if (Xout) {
        memset(Xout, 0, 4 * n * sizeof(double));
        for (size_t p = 0; p < b.npts; ++p)
            memcpy(Xout + 4 * b.track[p], Xall + 4 * p, 4 * sizeof(double));
    }
    if (report) {
        report->rmse_initial = sqrt(ss0 / (double)b.nobs);
        report->rmse_final = sqrt(cost / (double)b.nobs);
        report->iterations = it;
        report->observations = (int)b.nobs;
    }
done:
    free(S), free(u), free(Pn), free(Xall), free(b.o), free(b.first), free(b.track);
    free(NS), free(g), free(W), free(dP), free(dX), free(Pt), free(Xt);
    return st;
}
