/* Projective bundle adjustment of a network (trinocular/network.h), on the design of the
 * three-view one (src/estimate/ba.c): LM (trn_lm_solve, fused path, a plus step and the
 * problem's own linear solver) on the 12 m camera entries in per-view normalised
 * coordinates, residuals weighed back to pixels, every point eliminated in closed form at
 * each linearisation and moved by back-substitution with each camera step.
 *
 * For a point X seen by views v_1 < ... < v_k, with per observation i (view v, weight s_v
 * px per unit): p = P_v X, (x, y) = (p0, p1) / p2, k_i = s_v / p2, B_i = [1 0 -x; 0 1 -y],
 * the point rows d_i = k_i B_i P_v (2x4), E_i = k_i B_i^T d_i (3x4), V = sum d_i^T d_i +
 * tau X X^T (+ a 1e-12 tau I guard), the reduced camera system gains, for every pair i <= j,
 *   S[v_i, v_j] += M_ij (x) X X^T,  M_ij = delta_ij k_i^2 B_i^T B_i - E_i V^-1 E_j^T (3x3),
 * and the reduced gradient of view v_i gains (k_i B_i^T r_i - E_i V^-1 g_p) (x) X. So each
 * co-visible pair of views accumulates 9 x 10 numbers (M's entries times X X^T's distinct
 * ones), and S is block-sparse on the pairs of views that share a point.
 *
 * The linear solver: the dense Cholesky of S + mu D (LAPACK) up to
 * TRN_NETWORK_BA_DENSE_MAX_VIEWS views or without CHOLMOD; CHOLMOD's supernodal sparse
 * Cholesky of the block pattern above (analysed once, factored at each damping). */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"
#include "trinocular/lm.h"
#include "trn_config.h"

#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if TRN_HAVE_CHOLMOD
#include <cholmod.h>
#endif

typedef struct nba_obs {
    size_t view;
    double u[2];  /* normalised image point */
    double scale; /* px per normalised unit of the view */
} nba_obs;

typedef struct nba {
    size_t m, npts, nobs, maxk;
    nba_obs *o;
    size_t *first;    /* npts + 1: the observations of point p are o[first[p] .. first[p + 1]) */
    size_t *track;    /* npts: the track of point p */
    double *X, *Xt;   /* 4 npts: the points of the linearisation, of the last trial */
    double *keep;     /* per point 4 (V^-1 g_p) + per observation 12 (V^-1 E_i^T, 4x3) */
    size_t *kofs;     /* npts: where point p's keep starts */
    size_t npairs;    /* co-visible pairs of views (v <= w), sorted */
    size_t *pv, *pw;  /* their views */
    size_t *ppair;    /* per point, per pair i <= j of its observations: the pair's index */
    size_t *pofs;     /* npts: where point p's pair list starts */
    double *R;        /* npairs x 90: sum M[a][b] X_c X_d, 10 (c <= d) per (a, b) */
    double *scratch;  /* per-point work, sized by maxk */
    double *xtrial;   /* 12 m: the cameras of the last trial */
    int have_trial;
    int sparse;       /* 1: CHOLMOD */
    double *S, *F;    /* dense: 12m x 12m, the system and its factor (column-major) */
#if TRN_HAVE_CHOLMOD
    cholmod_common cc;
    cholmod_sparse *A;
    cholmod_factor *L;
    int cc_started;
#endif
} nba;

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

/* X X^T's 10 distinct entries, (c, d) with c <= d, and the index of (c, d) in them. */
static const int cd_index[4][4] = {{0, 1, 2, 3}, {1, 4, 5, 6}, {2, 5, 7, 8}, {3, 6, 8, 9}};

static double obs_cost(const nba_obs *q, const double *P, const double *X, int *bad)
{
    const double *Pv = P + 12 * q->view;
    const double p2 = trn_dot4(Pv + 8, X);
    if (!(fabs(p2) > 1e-300)) {
        *bad = 1;
        return 0.0;
    }
    const double iz = 1.0 / p2;
    const double r0 = q->scale * (trn_dot4(Pv, X) * iz - q->u[0]), r1 = q->scale * (trn_dot4(Pv + 4, X) * iz - q->u[1]);
    return r0 * r0 + r1 * r1;
}

static double total_cost(const nba *b, const double *P, const double *X)
{
    double c = 0.0;
    int bad = 0;
    for (size_t p = 0; p < b->npts; ++p)
        for (size_t k = b->first[p]; k < b->first[p + 1]; ++k)
            c += obs_cost(&b->o[k], P, X + 4 * p, &bad);
    return bad || !isfinite(c) ? INFINITY : 0.5 * c;
}

/* The Cholesky factor L (lower) of a point's 4x4 normal matrix V (upper triangle given; made
 * V + tau X X^T + 1e-12 tau I, tau = tr V / 4: the point's scale along X fixed, as on its
 * sphere). 0 when the point is not fixed by its rays. */
static int point_cholesky(double V[4][4], const double X[4], double L[4][4])
{
    const double tau = 0.25 * (V[0][0] + V[1][1] + V[2][2] + V[3][3]);
    for (int a = 0; a < 4; ++a) {
        for (int e = a; e < 4; ++e)
            V[a][e] += tau * X[a] * X[e];
        V[a][a] += 1e-12 * tau;
        double d = V[a][a];
        for (int e = 0; e < a; ++e)
            d -= L[a][e] * L[a][e];
        if (!(d > 1e-13 * tau))
            return 0;
        L[a][a] = sqrt(d);
        for (int i = a + 1; i < 4; ++i) {
            double v = V[a][i];
            for (int e = 0; e < a; ++e)
                v -= L[i][e] * L[a][e];
            L[i][a] = v / L[a][a];
        }
    }
    return 1;
}

/* One observation's residual r (px) and its rows d0, d1 with respect to the point X (2 x 4),
 * its projection (x, y) and kq = scale / z. 0 at the camera's focal plane. */
static int obs_point_rows(const nba_obs *q, const double *P, const double *X, double r[2], double d0[4],
                          double d1[4], double xy[2], double *kq)
{
    const double *Pv = P + 12 * q->view;
    const double p0 = trn_dot4(Pv, X), p1 = trn_dot4(Pv + 4, X), p2 = trn_dot4(Pv + 8, X);
    if (!(fabs(p2) > 1e-300))
        return 0;
    const double iz = 1.0 / p2, x = p0 * iz, y = p1 * iz, k = q->scale * iz;
    r[0] = q->scale * (x - q->u[0]), r[1] = q->scale * (y - q->u[1]);
    for (int a = 0; a < 4; ++a) {
        d0[a] = k * (Pv[a] - x * Pv[8 + a]);
        d1[a] = k * (Pv[4 + a] - y * Pv[8 + a]);
    }
    xy[0] = x, xy[1] = y, *kq = k;
    return 1;
}

/* One Gauss-Newton step of point p alone for the cameras P (its normal equations as in
 * linearise_point), kept when it lowers the point's cost: the trial points follow a camera
 * step to their own minimum, not only to first order (Ceres' inner iterations). */
static void refine_point(const nba *b, size_t p, const double *P, double *X)
{
    double V[4][4] = {{0}}, gp[4] = {0}, c0 = 0.0;
    for (size_t i = b->first[p]; i < b->first[p + 1]; ++i) {
        double r[2], d0[4], d1[4], xy[2], kq;
        if (!obs_point_rows(&b->o[i], P, X, r, d0, d1, xy, &kq))
            return;
        c0 += r[0] * r[0] + r[1] * r[1];
        for (int a = 0; a < 4; ++a) {
            for (int e = a; e < 4; ++e)
                V[a][e] += d0[a] * d0[e] + d1[a] * d1[e];
            gp[a] += d0[a] * r[0] + d1[a] * r[1];
        }
    }
    double L[4][4] = {{0}}, w[4], Xn[4];
    if (!point_cholesky(V, X, L))
        return;
    for (int i = 0; i < 4; ++i) { /* L L^T dX = gp */
        double v = gp[i];
        for (int e = 0; e < i; ++e)
            v -= L[i][e] * w[e];
        w[i] = v / L[i][i];
    }
    for (int i = 3; i >= 0; --i) {
        double v = w[i];
        for (int e = i + 1; e < 4; ++e)
            v -= L[e][i] * Xn[e];
        Xn[i] = v / L[i][i];
    }
    for (int e = 0; e < 4; ++e)
        Xn[e] = X[e] - Xn[e];
    if (!(trn_normalize(Xn, 4, Xn) > 0.0))
        return;
    double c1 = 0.0;
    int bad = 0;
    for (size_t i = b->first[p]; i < b->first[p + 1]; ++i)
        c1 += obs_cost(&b->o[i], P, Xn, &bad);
    if (!bad && c1 < c0)
        memcpy(X, Xn, sizeof Xn);
}

/* One point's linearisation: accumulates into R and g, writes its keep; its cost in *cost.
 * 0 when it projects at infinity or is not fixed by its rays. */
static int linearise_point(nba *b, size_t p, const double *P, double *g, double *cost)
{
    const size_t k0 = b->first[p], k = b->first[p + 1] - k0;
    const double *X = b->X + 4 * p;
    /* scratch: E (3k x 4), h (3k), kk/x/y (3k), G (4 x (3k + 1)) */
    double *E = b->scratch, *h = E + 12 * k, *kxy = h + 3 * k, *G = kxy + 3 * k;
    const size_t cols = 3 * k + 1;
    double V[4][4] = {{0}}, gp[4] = {0}, c = 0.0;
    for (size_t i = 0; i < k; ++i) {
        double rr[2], d0[4], d1[4], xy[2], kq;
        if (!obs_point_rows(&b->o[k0 + i], P, X, rr, d0, d1, xy, &kq))
            return 0;
        const double r0 = rr[0], r1 = rr[1], x = xy[0], y = xy[1];
        c += r0 * r0 + r1 * r1;
        double *Ei = E + 12 * i;
        for (int a = 0; a < 4; ++a) {
            for (int e = a; e < 4; ++e)
                V[a][e] += d0[a] * d0[e] + d1[a] * d1[e];
            gp[a] += d0[a] * r0 + d1[a] * r1;
            Ei[a] = kq * d0[a];
            Ei[4 + a] = kq * d1[a];
            Ei[8 + a] = -kq * (x * d0[a] + y * d1[a]);
        }
        h[3 * i] = kq * r0, h[3 * i + 1] = kq * r1, h[3 * i + 2] = -kq * (x * r0 + y * r1);
        kxy[3 * i] = kq * kq, kxy[3 * i + 1] = x, kxy[3 * i + 2] = y;
    }
    *cost = 0.5 * c;
    double L[4][4] = {{0}};
    if (!point_cholesky(V, X, L))
        return 0;
    /* G = L^-1 [E^T g_p]: column 3i + a is row a of E_i, the last g_p */
    for (size_t col = 0; col < cols; ++col)
        for (int i = 0; i < 4; ++i) {
            double v = col + 1 < cols ? E[4 * col + (size_t)i] : gp[i];
            for (int e = 0; e < i; ++e)
                v -= L[i][e] * G[(size_t)e * cols + col];
            G[(size_t)i * cols + col] = v / L[i][i];
        }
    const size_t z = cols - 1;
    const double q10[10] = {X[0] * X[0], X[0] * X[1], X[0] * X[2], X[0] * X[3], X[1] * X[1],
                            X[1] * X[2], X[1] * X[3], X[2] * X[2], X[2] * X[3], X[3] * X[3]};
    const size_t *pair = b->ppair + b->pofs[p];
    for (size_t i = 0; i < k; ++i) {
        /* reduced gradient of view v_i: (h_i - G_i^T z) (x) X */
        double *gv = g + 12 * b->o[k0 + i].view;
        for (int a = 0; a < 3; ++a) {
            const size_t ca = 3 * i + (size_t)a;
            const double hr = h[ca] - (G[ca] * G[z] + G[cols + ca] * G[cols + z] + G[2 * cols + ca] * G[2 * cols + z] +
                                       G[3 * cols + ca] * G[3 * cols + z]);
            for (int e = 0; e < 4; ++e)
                gv[4 * a + e] += hr * X[e];
        }
        for (size_t j = i; j < k; ++j) {
            double *Rp = b->R + 90 * *pair++;
            for (int a = 0; a < 3; ++a)
                for (int e = 0; e < 3; ++e) {
                    const size_t ca = 3 * i + (size_t)a, ce = 3 * j + (size_t)e;
                    double v = -(G[ca] * G[ce] + G[cols + ca] * G[cols + ce] + G[2 * cols + ca] * G[2 * cols + ce] +
                                 G[3 * cols + ca] * G[3 * cols + ce]);
                    if (i == j) { /* k_i^2 B_i^T B_i */
                        const double x = kxy[3 * i + 1], y = kxy[3 * i + 2];
                        const double A = a == 2 ? (e == 2 ? x * x + y * y : (e == 0 ? -x : -y))
                                                : (e == 2 ? (a == 0 ? -x : -y) : (a == e ? 1.0 : 0.0));
                        v += kxy[3 * i] * A;
                    }
                    double *r = Rp + 10 * (3 * a + e);
                    for (int t = 0; t < 10; ++t)
                        r[t] += v * q10[t];
                }
        }
    }
    /* keep = L^-T G: V^-1 g_p, then per observation V^-1 E_i^T (4 x 3) */
    double *kp = b->keep + b->kofs[p];
    for (size_t col = 0; col < cols; ++col) {
        double w[4];
        for (int i = 3; i >= 0; --i) {
            double v = G[(size_t)i * cols + col];
            for (int e = i + 1; e < 4; ++e)
                v -= L[e][i] * w[e];
            w[i] = v / L[i][i];
        }
        for (int i = 0; i < 4; ++i) {
            if (col == z)
                kp[i] = w[i];
            else
                kp[4 + 12 * (col / 3) + 3 * (size_t)i + col % 3] = w[i];
        }
    }
    return isfinite(c);
}

/* Block (pair q) of S, 12 x 12 row-major: entry ((a, c), (e, d)) = R[q][(a, e)][cd]. */
static void unpack_pair(const double *Rq, double B[144])
{
    for (int a = 0; a < 3; ++a)
        for (int e = 0; e < 3; ++e) {
            const double *r = Rq + 10 * (3 * a + e);
            for (int c = 0; c < 4; ++c)
                for (int d = 0; d < 4; ++d)
                    B[12 * (4 * a + c) + 4 * e + d] = r[cd_index[c][d]];
        }
}

static trn_status nba_fused(void *user, const double *x, double *cost, double *diag, double *g)
{
    nba *b = (nba *)user;
    const size_t NP = 12 * b->m;
    const int trial = b->have_trial && memcmp(x, b->xtrial, NP * sizeof(double)) == 0;
    if (!diag) {
        const double c = total_cost(b, x, trial ? b->Xt : b->X);
        if (!isfinite(c))
            return TRN_ERR_RANGE;
        *cost = c;
        return TRN_OK;
    }
    if (trial) {
        double *t = b->X;
        b->X = b->Xt, b->Xt = t;
        b->have_trial = 0;
    }
    memset(b->R, 0, 90 * b->npairs * sizeof(double));
    memset(g, 0, NP * sizeof(double));
    double c = 0.0;
    for (size_t p = 0; p < b->npts; ++p) {
        double cp;
        if (!linearise_point(b, p, x, g, &cp))
            return TRN_ERR_RANGE;
        c += cp;
    }
    /* the diagonal of S; the dense system unpacked once per linearisation */
    memset(diag, 0, NP * sizeof(double));
    if (!b->sparse)
        memset(b->S, 0, NP * NP * sizeof(double));
    for (size_t q = 0; q < b->npairs; ++q) {
        double B[144];
        unpack_pair(b->R + 90 * q, B);
        const size_t v = b->pv[q], w = b->pw[q];
        if (v == w)
            for (int i = 0; i < 12; ++i)
                diag[12 * v + (size_t)i] = B[13 * i];
        if (b->sparse)
            continue;
        for (int i = 0; i < 12; ++i) /* column-major upper triangle: rows 12v+i <= columns 12w+j */
            for (int j = 0; j < 12; ++j) {
                const size_t r = 12 * v + (size_t)i, col = 12 * w + (size_t)j;
                if (r <= col)
                    b->S[col * NP + r] = B[12 * i + j];
                else /* the diagonal block's lower half: its transpose above */
                    b->S[r * NP + col] = B[12 * i + j];
            }
    }
    *cost = c;
    return isfinite(c) ? TRN_OK : TRN_ERR_RANGE;
}

/* delta^T S delta over the pairs */
static double quad_form(const nba *b, const double *delta)
{
    double s = 0.0;
    for (size_t q = 0; q < b->npairs; ++q) {
        double B[144], t = 0.0;
        unpack_pair(b->R + 90 * q, B);
        const double *dv = delta + 12 * b->pv[q], *dw = delta + 12 * b->pw[q];
        for (int i = 0; i < 12; ++i) {
            double r = 0.0;
            for (int j = 0; j < 12; ++j)
                r += B[12 * i + j] * dw[j];
            t += dv[i] * r;
        }
        s += b->pv[q] == b->pw[q] ? t : 2.0 * t;
    }
    return s;
}

static int nba_solve(void *user, double mu, const double *D, const double *g, double *delta, double *dAd)
{
    nba *b = (nba *)user;
    const size_t NP = 12 * b->m;
#if TRN_HAVE_CHOLMOD
    if (b->sparse) {
        /* values of S + mu D into A's pattern (upper, column by column: block rows of the
         * pairs (v, w) with v <= w, in the column's order) */
        double *Ax = (double *)b->A->x;
        const int64_t *Ap = (const int64_t *)b->A->p;
        const int64_t *Ai = (const int64_t *)b->A->i;
        for (size_t q = 0; q < b->npairs; ++q) {
            double B[144];
            unpack_pair(b->R + 90 * q, B);
            const size_t v = b->pv[q], w = b->pw[q];
            for (int j = 0; j < 12; ++j) {
                const size_t col = 12 * w + (size_t)j;
                /* the entries of column col are sorted by row; find row 12 v */
                int64_t lo = Ap[col], hi = Ap[col + 1];
                while (lo < hi) {
                    const int64_t mid = lo + (hi - lo) / 2;
                    if ((size_t)Ai[mid] < 12 * v)
                        lo = mid + 1;
                    else
                        hi = mid;
                }
                for (int i = 0; i < 12; ++i) {
                    const size_t r = 12 * v + (size_t)i;
                    if (r > col)
                        break;
                    Ax[lo + i] = B[12 * i + j] + (r == col ? mu * D[r] : 0.0);
                }
            }
        }
        if (!cholmod_l_factorize(b->A, b->L, &b->cc))
            return -1;
        if (b->cc.status == CHOLMOD_NOT_POSDEF)
            return 1;
        cholmod_dense *rhs = cholmod_l_allocate_dense(NP, 1, NP, CHOLMOD_REAL, &b->cc);
        if (!rhs)
            return -1;
        for (size_t i = 0; i < NP; ++i)
            ((double *)rhs->x)[i] = -g[i];
        cholmod_dense *sol = cholmod_l_solve(CHOLMOD_A, b->L, rhs, &b->cc);
        cholmod_l_free_dense(&rhs, &b->cc);
        if (!sol)
            return -1;
        memcpy(delta, sol->x, NP * sizeof(double));
        cholmod_l_free_dense(&sol, &b->cc);
        *dAd = quad_form(b, delta);
        return 0;
    }
#endif
    memcpy(b->F, b->S, NP * NP * sizeof(double));
    for (size_t i = 0; i < NP; ++i)
        b->F[i * NP + i] += mu * D[i];
    for (size_t i = 0; i < NP; ++i)
        delta[i] = -g[i];
    const lapack_int N = (lapack_int)NP;
    const lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', N, b->F, N);
    if (info > 0)
        return 1;
    if (info < 0 || LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', N, 1, b->F, N, delta, N) != 0)
        return -1;
    *dAd = quad_form(b, delta);
    return 0;
}

static trn_status nba_plus(void *user, const double *x, const double *delta, double *xn)
{
    nba *b = (nba *)user;
    for (size_t v = 0; v < b->m; ++v) {
        for (int i = 0; i < 12; ++i)
            xn[12 * v + (size_t)i] = x[12 * v + (size_t)i] + delta[12 * v + (size_t)i];
        const double nrm = trn_norm(xn + 12 * v, 12);
        if (!(nrm > 0.0))
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 12; ++i)
            xn[12 * v + (size_t)i] /= nrm;
    }
    for (size_t p = 0; p < b->npts; ++p) {
        const size_t k0 = b->first[p], k = b->first[p + 1] - k0;
        const double *X = b->X + 4 * p, *kp = b->keep + b->kofs[p];
        double *Xt = b->Xt + 4 * p, dX[4] = {kp[0], kp[1], kp[2], kp[3]};
        for (size_t i = 0; i < k; ++i) {
            const double *dv = delta + 12 * b->o[k0 + i].view, *F = kp + 4 + 12 * i;
            const double s0 = trn_dot4(dv, X), s1 = trn_dot4(dv + 4, X), s2 = trn_dot4(dv + 8, X);
            for (int e = 0; e < 4; ++e)
                dX[e] += F[3 * e] * s0 + F[3 * e + 1] * s1 + F[3 * e + 2] * s2;
        }
        for (int e = 0; e < 4; ++e)
            Xt[e] = X[e] - dX[e];
        const double nrm = trn_norm(Xt, 4);
        if (!(nrm > 0.0) || !isfinite(nrm))
            return TRN_ERR_DEGENERATE;
        for (int e = 0; e < 4; ++e)
            Xt[e] /= nrm;
        refine_point(b, p, xn, Xt);
    }
    memcpy(b->xtrial, xn, 12 * b->m * sizeof(double));
    b->have_trial = 1;
    return TRN_OK;
}

/* Exact data: below an RMS of 1e-9 px nothing is left to gain (the relative decrease of a
 * cost at rounding level never settles). */
static int stop_exact(void *user, int iteration, const double *x, double cost)
{
    const nba *b = (const nba *)user;
    (void)iteration, (void)x;
    return cost <= 0.5e-18 * (double)b->nobs;
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* The co-visible pairs (sorted, unique) and every point's pair indices. */
static trn_status build_pairs(nba *b)
{
    size_t total = 0;
    for (size_t p = 0; p < b->npts; ++p) {
        const size_t k = b->first[p + 1] - b->first[p];
        b->pofs[p] = total;
        total += k * (k + 1) / 2;
    }
    uint64_t *keys = malloc((total + 1) * sizeof *keys);
    b->ppair = malloc((total + 1) * sizeof *b->ppair);
    if (!keys || !b->ppair) {
        free(keys);
        return TRN_ERR_NO_MEMORY;
    }
    size_t t = 0;
    for (size_t p = 0; p < b->npts; ++p)
        for (size_t i = b->first[p]; i < b->first[p + 1]; ++i)
            for (size_t j = i; j < b->first[p + 1]; ++j)
                keys[t++] = (uint64_t)b->o[i].view * (uint64_t)b->m + (uint64_t)b->o[j].view;
    uint64_t *sorted = malloc((total + 1) * sizeof *sorted);
    if (!sorted) {
        free(keys);
        return TRN_ERR_NO_MEMORY;
    }
    memcpy(sorted, keys, total * sizeof *keys);
    qsort(sorted, total, sizeof *sorted, cmp_u64);
    size_t u = 0;
    for (size_t i = 0; i < total; ++i)
        if (u == 0 || sorted[i] != sorted[u - 1])
            sorted[u++] = sorted[i];
    /* every camera's diagonal block is a pair (a point seen there) */
    b->npairs = u;
    b->pv = malloc((u + 1) * sizeof *b->pv);
    b->pw = malloc((u + 1) * sizeof *b->pw);
    b->R = malloc((90 * u + 1) * sizeof *b->R);
    if (!b->pv || !b->pw || !b->R) {
        free(keys), free(sorted);
        return TRN_ERR_NO_MEMORY;
    }
    for (size_t q = 0; q < u; ++q)
        b->pv[q] = (size_t)(sorted[q] / b->m), b->pw[q] = (size_t)(sorted[q] % b->m);
    for (size_t i = 0; i < total; ++i) { /* binary search of each key */
        size_t lo = 0, hi = u;
        while (lo < hi) {
            const size_t mid = lo + (hi - lo) / 2;
            if (sorted[mid] < keys[i])
                lo = mid + 1;
            else
                hi = mid;
        }
        b->ppair[i] = lo;
    }
    free(keys), free(sorted);
    return TRN_OK;
}

#if TRN_HAVE_CHOLMOD
/* The upper-triangular pattern of S (12 x 12 blocks of the pairs), analysed once. */
static trn_status build_sparse(nba *b)
{
    const size_t NP = 12 * b->m;
    cholmod_l_start(&b->cc);
    b->cc_started = 1;
    b->cc.print = 0;
    b->cc.supernodal = CHOLMOD_SUPERNODAL;
    size_t nnz = 0;
    for (size_t q = 0; q < b->npairs; ++q)
        nnz += b->pv[q] == b->pw[q] ? 78 : 144;
    b->A = cholmod_l_allocate_sparse(NP, NP, nnz, 1, 1, 1, CHOLMOD_REAL, &b->cc);
    if (!b->A)
        return TRN_ERR_NO_MEMORY;
    int64_t *Ap = (int64_t *)b->A->p, *Ai = (int64_t *)b->A->i;
    /* columns of block column w: the pairs (v, w), v <= w, by v */
    size_t *count = calloc(b->m + 1, sizeof *count), *start = NULL, *order = NULL;
    if (!count)
        return TRN_ERR_NO_MEMORY;
    for (size_t q = 0; q < b->npairs; ++q)
        ++count[b->pw[q]];
    start = malloc((b->m + 1) * sizeof *start);
    order = malloc((b->npairs + 1) * sizeof *order);
    if (!start || !order) {
        free(count), free(start), free(order);
        return TRN_ERR_NO_MEMORY;
    }
    start[0] = 0;
    for (size_t w = 0; w < b->m; ++w)
        start[w + 1] = start[w] + count[w];
    memset(count, 0, (b->m + 1) * sizeof *count);
    for (size_t q = 0; q < b->npairs; ++q) /* pairs are sorted by v then w: order by w, then v */
        order[start[b->pw[q]] + count[b->pw[q]]++] = q;
    int64_t at = 0;
    for (size_t w = 0; w < b->m; ++w) {
        /* sort this block column's pairs by v (insertion: few) */
        for (size_t i = start[w] + 1; i < start[w + 1]; ++i)
            for (size_t j = i; j > start[w] && b->pv[order[j]] < b->pv[order[j - 1]]; --j) {
                const size_t t = order[j];
                order[j] = order[j - 1], order[j - 1] = t;
            }
        for (int jc = 0; jc < 12; ++jc) {
            const size_t col = 12 * w + (size_t)jc;
            Ap[col] = at;
            for (size_t i = start[w]; i < start[w + 1]; ++i) {
                const size_t v = b->pv[order[i]];
                for (int ir = 0; ir < 12; ++ir) {
                    const size_t r = 12 * v + (size_t)ir;
                    if (r > col)
                        break;
                    Ai[at] = (int64_t)r;
                    ((double *)b->A->x)[at] = 0.0;
                    ++at;
                }
            }
        }
    }
    Ap[NP] = at;
    free(count), free(start), free(order);
    b->L = cholmod_l_analyze(b->A, &b->cc);
    return b->L ? TRN_OK : TRN_ERR_NO_MEMORY;
}
#endif

int trn_net_ba_uses_sparse(size_t m)
{
#if TRN_HAVE_CHOLMOD
    const char *e = getenv("TRINOCULAR_NETWORK_BA_SOLVER");
    if (e && !strcmp(e, "sparse"))
        return 1;
    if (e && !strcmp(e, "dense"))
        return 0;
    return m > TRN_NETWORK_BA_DENSE_MAX_VIEWS;
#else
    (void)m;
    return 0;
#endif
}

static void nba_free(nba *b)
{
    free(b->o), free(b->first), free(b->track), free(b->X), free(b->Xt), free(b->keep), free(b->kofs);
    free(b->pv), free(b->pw), free(b->ppair), free(b->pofs), free(b->R), free(b->scratch), free(b->xtrial);
    free(b->S), free(b->F);
#if TRN_HAVE_CHOLMOD
    if (b->cc_started) {
        cholmod_l_free_factor(&b->L, &b->cc);
        cholmod_l_free_sparse(&b->A, &b->cc);
        cholmod_l_finish(&b->cc);
    }
#endif
}

/* The points and their observations: every track seen twice or more, from its DLT point in
 * the normalised coordinates u (cameras Pn). */
static trn_status nba_points(nba *b, size_t n, const double *u, const double *S, const double *Pn)
{
    const size_t m = b->m;
    b->o = malloc((n * m + 1) * sizeof *b->o);
    b->first = malloc((n + 2) * sizeof *b->first);
    b->track = malloc((n + 1) * sizeof *b->track);
    b->X = malloc((4 * n + 1) * sizeof *b->X);
    if (!b->o || !b->first || !b->track || !b->X)
        return TRN_ERR_NO_MEMORY;
    size_t np = 0, k = 0;
    for (size_t t = 0; t < n; ++t) {
        double X[4];
        if (trn_net_triangulate(m, u + 2 * t * m, Pn, X) < 2)
            continue;
        b->first[np] = k;
        b->track[np] = t;
        memcpy(b->X + 4 * np, X, sizeof X);
        for (size_t v = 0; v < m; ++v) {
            const double *q = u + 2 * (t * m + v);
            if (!trn_net_seen(q))
                continue;
            nba_obs *o = &b->o[k++];
            o->view = v;
            o->u[0] = q[0], o->u[1] = q[1];
            o->scale = 1.0 / S[9 * v];
        }
        if (k - b->first[np] > b->maxk)
            b->maxk = k - b->first[np];
        ++np;
    }
    b->npts = np, b->nobs = k;
    b->first[np] = k;
    return np ? TRN_OK : TRN_ERR_TOO_FEW_POINTS;
}

/* The solver's working set: per point its trial and offsets, the pairs of views, and the
 * reduced camera system (CHOLMOD's pattern, or two dense NP x NP matrices). */
static trn_status nba_system(nba *b)
{
    const size_t np = b->npts, k = b->nobs, NP = 12 * b->m;
    b->xtrial = malloc(NP * sizeof *b->xtrial);
    b->Xt = malloc(4 * np * sizeof *b->Xt);
    b->kofs = malloc(np * sizeof *b->kofs);
    b->pofs = malloc(np * sizeof *b->pofs);
    b->keep = malloc((4 * np + 12 * k) * sizeof *b->keep);
    b->scratch = malloc((12 * b->maxk + 6 * b->maxk + 4 * (3 * b->maxk + 1)) * sizeof *b->scratch);
    if (!b->xtrial || !b->Xt || !b->kofs || !b->pofs || !b->keep || !b->scratch)
        return TRN_ERR_NO_MEMORY;
    for (size_t p = 0; p < np; ++p)
        b->kofs[p] = 4 * p + 12 * b->first[p];
    trn_status st = build_pairs(b);
    if (st != TRN_OK)
        return st;
    b->sparse = trn_net_ba_uses_sparse(b->m);
#if TRN_HAVE_CHOLMOD
    if (b->sparse)
        return build_sparse(b);
#endif
    b->S = malloc(NP * NP * sizeof *b->S);
    b->F = malloc(NP * NP * sizeof *b->F);
    return b->S && b->F ? TRN_OK : TRN_ERR_NO_MEMORY;
}

/* Levenberg-Marquardt on the cameras Pn (the shared driver, with the points eliminated per
 * point in nba_fused and the reduced system solved by nba_solve). */
static trn_status nba_run(nba *b, double cost0, int max_iterations, double *Pn, trn_lm_report *rep)
{
    memset(rep, 0, sizeof *rep);
    rep->initial_cost = rep->final_cost = cost0;
    rep->termination = TRN_LM_MAX_ITERATIONS;
    if (max_iterations == 0 || stop_exact(b, 0, Pn, cost0))
        return TRN_OK;
    const int NP = (int)(12 * b->m);
    trn_lm_problem pr = {NP, 0, NULL, nba_fused, stop_exact, b, nba_plus, NP, nba_solve};
    trn_lm_options o;
    trn_lm_options_init(&o);
    o.max_iterations = max_iterations;
    o.function_tolerance = 1e-10;
    o.gradient_tolerance = 0.0;
    o.parameter_tolerance = 1e-12;
    const size_t wsn = trn_lm_workspace_size(&pr);
    double *ws = malloc((wsn ? wsn : 1) * sizeof *ws);
    if (!ws)
        return TRN_ERR_NO_MEMORY;
    trn_status st = trn_lm_solve(&pr, &o, Pn, ws, wsn, rep);
    free(ws);
    if (st == TRN_OK && !isfinite(rep->initial_cost))
        st = TRN_ERR_DEGENERATE; /* a point at infinity or not fixed by its rays at the start */
    return st;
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
    nba b;
    memset(&b, 0, sizeof b);
    b.m = m;
    double *S = malloc(9 * m * sizeof(double)), *u = malloc((2 * n * m + 1) * sizeof(double));
    double *Pn = malloc(12 * m * sizeof(double));
    st = S && u && Pn ? trn_net_normalise_views(m, n, tracks, S, u, 0) : TRN_ERR_NO_MEMORY;
    if (st == TRN_ERR_TOO_FEW_POINTS)
        st = TRN_ERR_DEGENERATE;
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        trn_la_matmul(3, 3, 4, S + 9 * v, P_io + 12 * v, Pn + 12 * v);
        trn_normalize(Pn + 12 * v, 12, Pn + 12 * v);
    }
    if (st == TRN_OK)
        st = nba_points(&b, n, u, S, Pn);
    if (st == TRN_OK)
        st = nba_system(&b);
    const double cost0 = st == TRN_OK ? total_cost(&b, Pn, b.X) : NAN;
    if (st == TRN_OK && !isfinite(cost0))
        st = TRN_ERR_DEGENERATE;
    trn_lm_report rep;
    if (st == TRN_OK)
        st = nba_run(&b, cost0, max_iterations, Pn, &rep);
    if (st == TRN_OK) {
        /* the points that go with the returned cameras: an accepted trial's became b.X in nba_fused */
        const double cost = total_cost(&b, Pn, b.X);
        for (size_t v = 0; v < m; ++v)
            trn_net_camera_to_pixels(S + 9 * v, Pn + 12 * v, P_io + 12 * v);
        if (Xout) {
            memset(Xout, 0, 4 * n * sizeof(double));
            for (size_t p = 0; p < b.npts; ++p)
                memcpy(Xout + 4 * b.track[p], b.X + 4 * p, 4 * sizeof(double));
        }
        if (report) {
            report->rmse_initial = sqrt(2.0 * cost0 / (double)b.nobs);
            report->rmse_final = sqrt(2.0 * cost / (double)b.nobs);
            report->iterations = rep.iterations;
            report->observations = (int)b.nobs;
            report->termination = max_iterations > 0 ? rep.termination : TRN_LM_MAX_ITERATIONS;
            report->sparse = b.sparse;
            report->points = (int)b.npts;
        }
    }
    nba_free(&b);
    free(S), free(u), free(Pn);
    return st;
}
