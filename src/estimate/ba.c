/* Projective bundle adjustment of three cameras (trinocular/ba.h).
 *
 * LM (trn_lm_solve, fused path with a plus step) on the 36 entries of the three cameras in
 * the estimator's normalised image frame (normalise.h: per-image centring, one common
 * scale s), residuals weighed by s so that the cost is 1/2 sum of squared px distances.
 * The points are the other unknowns of the joint problem and are eliminated in closed
 * form, point by point, at every linearisation:
 *
 *   per camera j and point X: p = P_j X, (x, y) = (p0, p1) / p2, k = s / p2,
 *   B = [1 0 -x; 0 1 -y], A = B^T B (3x3), the point rows d = k B P_j (2x4),
 *   the camera rows k B (x) X^T (2x12, Kronecker), so that
 *   U_j = k^2 A (x) X X^T,  W_j = E_j (x) X  with  E_j = k B^T d  (3x4),
 *   V = sum_j d^T d + tau X X^T (4x4; d X = 0, so tau X X^T only fixes the scale of X
 *   without changing any step or the Schur complement: the sphere's tangent for free).
 *
 * The reduced camera system of one point is therefore M (x) X X^T with the 9x9
 * M = blkdiag(k_j^2 A_j) - E V^-1 E^T, and its reduced gradient h (x) X with
 * h = k B^T r - E V^-1 g_p. The 36x36 system is accumulated as sum over points of the 45
 * distinct entries of M times the 10 distinct entries of X X^T (450 multiply-adds per
 * point, a rank-1 update of a 45 x 10 matrix, instead of the 2000 of a dense 36x3 W V^-1
 * W^T), and unpacked once. The point steps of a camera step delta are back-substituted
 * from what each point stored at the linearisation, V^-1 g_p and V^-1 E^T (40 doubles):
 * dX = -(V^-1 g_p + V^-1 E^T (Delta_j X)_j). The points are not damped (Gauss-Newton in the
 * points, LM in the cameras: the reduced problem's model decrease is the joint one's with
 * the points at their optimum for the step), and nothing is allocated per iteration. */
#include "trinocular/ba.h"
#include "trinocular/triangulate.h"
#include "common/linalg.h"
#include "common/vec.h"
#include "normalise.h"
#include "triangulate_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* What one point keeps between its linearisation and the trial step: V^-1 g_p (4) and
 * V^-1 E^T (4 x 9, row-major). */
enum { BA_KEEP = 40 };

typedef struct ba_problem {
    size_t n;
    const double *u; /* pixel triplets */
    size_t stride;
    double centre[3][2]; /* image centres, px */
    double inv_s, s;     /* px -> normalised, and the residual weight (px per unit) */
    double *X, *Xt;      /* 4n: the points of the linearisation, of the last trial */
    double *keep;        /* BA_KEEP n */
    double xtrial[36];   /* the cameras of the last trial step */
    int have_trial;
} ba_problem;

/* X through the normalised camera Pj of image j: the projection (x, y), 1 / p2 and the
 * px residuals r against the pixel point of u; 0 when X projects at infinity. */
static inline int project(const ba_problem *bp, const double *Pj, const double X[4], const double *u, int j,
                          double *x, double *y, double *iz, double r[2])
{
    const double p0 = Pj[0] * X[0] + Pj[1] * X[1] + Pj[2] * X[2] + Pj[3] * X[3];
    const double p1 = Pj[4] * X[0] + Pj[5] * X[1] + Pj[6] * X[2] + Pj[7] * X[3];
    const double p2 = Pj[8] * X[0] + Pj[9] * X[1] + Pj[10] * X[2] + Pj[11] * X[3];
    if (!(fabs(p2) > 1e-300))
        return 0;
    *iz = 1.0 / p2, *x = p0 * *iz, *y = p1 * *iz;
    r[0] = bp->s * (*x - (u[2 * j] - bp->centre[j][0]) * bp->inv_s);
    r[1] = bp->s * (*y - (u[2 * j + 1] - bp->centre[j][1]) * bp->inv_s);
    return 1;
}

/* 1/2 sum of squared px residuals of X in the normalised cameras P; -1 at infinity. */
static double point_cost(const ba_problem *bp, const double *P, const double *u, const double X[4])
{
    double c = 0.0;
    for (int j = 0; j < 3; ++j) {
        double x, y, iz, r[2];
        if (!project(bp, P + 12 * j, X, u, j, &x, &y, &iz, r))
            return -1.0;
        c += r[0] * r[0] + r[1] * r[1];
    }
    return isfinite(c) ? 0.5 * c : -1.0;
}

/* One point's reduced block at the normalised cameras P: m (the 45 entries M[p][q],
 * p <= q, row by row), h (9), keep (BA_KEEP) and its cost. 0 when it projects at
 * infinity or its point block is singular. */
static int linearise(const ba_problem *bp, const double *P, const double *u, const double X[4], double m[45],
                     double h[9], double keep[BA_KEEP], double *cost)
{
    double E[9][4], V[4][4] = {{0}}, gp[4] = {0}, kk[3], xs[3], ys[3], c = 0.0;
    for (int j = 0; j < 3; ++j) {
        const double *Pj = P + 12 * j;
        double x, y, iz, rr[2];
        if (!project(bp, Pj, X, u, j, &x, &y, &iz, rr))
            return 0;
        const double k = bp->s * iz, r0 = rr[0], r1 = rr[1];
        c += r0 * r0 + r1 * r1;
        double d0[4], d1[4];
        for (int a = 0; a < 4; ++a) {
            d0[a] = k * (Pj[a] - x * Pj[8 + a]);
            d1[a] = k * (Pj[4 + a] - y * Pj[8 + a]);
        }
        for (int a = 0; a < 4; ++a) {
            for (int b = a; b < 4; ++b)
                V[a][b] += d0[a] * d0[b] + d1[a] * d1[b];
            gp[a] += d0[a] * r0 + d1[a] * r1;
            E[3 * j][a] = k * d0[a];
            E[3 * j + 1][a] = k * d1[a];
            E[3 * j + 2][a] = -k * (x * d0[a] + y * d1[a]);
        }
        h[3 * j] = k * r0;
        h[3 * j + 1] = k * r1;
        h[3 * j + 2] = -k * (x * r0 + y * r1);
        kk[j] = k * k, xs[j] = x, ys[j] = y;
    }
    *cost = 0.5 * c;
    /* V + tau X X^T, tau the mean eigenvalue of V, and its Cholesky factor L (lower) */
    const double tau = 0.25 * (V[0][0] + V[1][1] + V[2][2] + V[3][3]);
    double L[4][4] = {{0}};
    for (int a = 0; a < 4; ++a) {
        for (int b = a; b < 4; ++b)
            V[a][b] += tau * X[a] * X[b];
        double d = V[a][a];
        for (int e = 0; e < a; ++e)
            d -= L[a][e] * L[a][e];
        if (!(d > 1e-14 * tau)) /* rank < 3: the point is not fixed by its rays */
            return 0;
        L[a][a] = sqrt(d);
        const double il = 1.0 / L[a][a];
        for (int i = a + 1; i < 4; ++i) {
            double v = V[a][i];
            for (int e = 0; e < a; ++e)
                v -= L[i][e] * L[a][e];
            L[i][a] = v * il;
        }
    }
    /* G = L^-1 [E^T g_p] (4 x 10): columns 0..8 from E, 9 from g_p */
    double G[4][10];
    for (int col = 0; col < 10; ++col)
        for (int i = 0; i < 4; ++i) {
            double v = col < 9 ? E[col][i] : gp[i];
            for (int e = 0; e < i; ++e)
                v -= L[i][e] * G[e][col];
            G[i][col] = v / L[i][i];
        }
    /* M = blkdiag(k^2 A) - G^T G (upper triangle), h -= G^T z (z = G's last column) */
    int idx = 0;
    for (int p = 0; p < 9; ++p) {
        h[p] -= G[0][p] * G[0][9] + G[1][p] * G[1][9] + G[2][p] * G[2][9] + G[3][p] * G[3][9];
        for (int q = p; q < 9; ++q, ++idx) {
            double v = -(G[0][p] * G[0][q] + G[1][p] * G[1][q] + G[2][p] * G[2][q] + G[3][p] * G[3][q]);
            if (p / 3 == q / 3) { /* camera j's k^2 A */
                const int j = p / 3, a = p % 3, b = q % 3;
                const double x = xs[j], y = ys[j];
                const double Aab = a == 2 ? (b == 2 ? x * x + y * y : 0.0)
                                          : (b == a ? 1.0 : (b == 2 ? (a == 0 ? -x : -y) : 0.0));
                v += kk[j] * Aab;
            }
            m[idx] = v;
        }
    }
    /* keep = L^-T G: V^-1 g_p (4) then V^-1 E^T (4 x 9) */
    double K[4][10];
    for (int col = 0; col < 10; ++col)
        for (int i = 3; i >= 0; --i) {
            double v = G[i][col];
            for (int e = i + 1; e < 4; ++e)
                v -= L[e][i] * K[e][col];
            K[i][col] = v / L[i][i];
        }
    for (int i = 0; i < 4; ++i) {
        keep[i] = K[i][9];
        for (int col = 0; col < 9; ++col)
            keep[4 + 9 * i + col] = K[i][col];
    }
    return isfinite(c);
}

static trn_status ba_fused(void *user, const double *x, double *cost, double *JtJ, double *Jtr)
{
    ba_problem *bp = (ba_problem *)user;
    const int trial = bp->have_trial && memcmp(x, bp->xtrial, sizeof bp->xtrial) == 0;
    if (!JtJ) { /* a trial: its cameras with the points its step back-substituted */
        const double *X = trial ? bp->Xt : bp->X;
        double c = 0.0;
        for (size_t k = 0; k < bp->n; ++k) {
            const double ck = point_cost(bp, x, bp->u + k * bp->stride, X + 4 * k);
            if (ck < 0.0)
                return TRN_ERR_RANGE; /* a point at infinity: the step is rejected */
            c += ck;
        }
        *cost = c;
        return TRN_OK;
    }
    if (trial) { /* the trial was accepted: its points become the linearisation's */
        double *t = bp->X;
        bp->X = bp->Xt, bp->Xt = t;
        bp->have_trial = 0;
    }
    /* R[45][12]: sum of M's entries times X X^T's 10 (padded to 12 for the vector unit) */
    double R[45][12], Gc[9][4], c = 0.0;
    memset(R, 0, sizeof R);
    memset(Gc, 0, sizeof Gc);
    for (size_t k = 0; k < bp->n; ++k) {
        const double *X = bp->X + 4 * k;
        double m[45], h[9], ck;
        if (!linearise(bp, x, bp->u + k * bp->stride, X, m, h, bp->keep + BA_KEEP * k, &ck))
            return TRN_ERR_RANGE;
        c += ck;
        const double q[12] = {X[0] * X[0], X[0] * X[1], X[0] * X[2], X[0] * X[3], X[1] * X[1], X[1] * X[2],
                              X[1] * X[3], X[2] * X[2], X[2] * X[3], X[3] * X[3], 0.0, 0.0};
        for (int p = 0; p < 45; ++p)
            for (int i = 0; i < 12; ++i)
                R[p][i] += m[p] * q[i];
        for (int p = 0; p < 9; ++p)
            for (int i = 0; i < 4; ++i)
                Gc[p][i] += h[p] * X[i];
    }
    /* unpack: S[(p, c), (q, d)] = R[pq][cd], camera entry (p = 3 j + a, c) at 12 j + 4 a + c */
    static const int cd[4][4] = {{0, 1, 2, 3}, {1, 4, 5, 6}, {2, 5, 7, 8}, {3, 6, 8, 9}};
    int idx = 0;
    for (int p = 0; p < 9; ++p)
        for (int q = p; q < 9; ++q, ++idx)
            for (int a = 0; a < 4; ++a)
                for (int b = 0; b < 4; ++b) {
                    const double v = R[idx][cd[a][b]];
                    JtJ[36 * (4 * p + a) + 4 * q + b] = v;
                    JtJ[36 * (4 * q + b) + 4 * p + a] = v;
                }
    for (int p = 0; p < 9; ++p)
        for (int i = 0; i < 4; ++i)
            Jtr[4 * p + i] = Gc[p][i];
    *cost = c;
    return isfinite(c) ? TRN_OK : TRN_ERR_RANGE;
}

/* x [+] delta: each camera to the unit sphere; each point moved by its back-substituted
 * step (x is always the linearisation's cameras here). */
static trn_status ba_plus(void *user, const double *x, const double *delta, double *xn)
{
    ba_problem *bp = (ba_problem *)user;
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 12; ++i)
            xn[12 * j + i] = x[12 * j + i] + delta[12 * j + i];
        const double nrm = trn_norm(xn + 12 * j, 12);
        if (!(nrm > 0.0))
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 12; ++i)
            xn[12 * j + i] /= nrm;
    }
    for (size_t k = 0; k < bp->n; ++k) {
        const double *X = bp->X + 4 * k, *kp = bp->keep + BA_KEEP * k;
        double dX[9], *Xt = bp->Xt + 4 * k;
        for (int p = 0; p < 9; ++p) /* (Delta_j X)_a, p = 3 j + a */
            dX[p] = delta[4 * p] * X[0] + delta[4 * p + 1] * X[1] + delta[4 * p + 2] * X[2] + delta[4 * p + 3] * X[3];
        for (int i = 0; i < 4; ++i) {
            double v = kp[i];
            for (int p = 0; p < 9; ++p)
                v += kp[4 + 9 * i + p] * dX[p];
            Xt[i] = X[i] - v;
        }
        const double nrm = trn_norm(Xt, 4);
        if (!(nrm > 0.0) || !isfinite(nrm))
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 4; ++i)
            Xt[i] /= nrm;
    }
    memcpy(bp->xtrial, xn, sizeof bp->xtrial);
    bp->have_trial = 1;
    return TRN_OK;
}

void trn_bundle_adjust_options_init(trn_lm_options *o)
{
    if (!o)
        return;
    trn_lm_options_init(o);
    o->max_iterations = 100;
    o->function_tolerance = 1e-10;
}

trn_status trn_bundle_adjust_points(const double cameras_in[36], const double *points_in, size_t n,
                                    const double *triplets, size_t stride, const trn_lm_options *lm,
                                    double cameras_out[36], double *points, double *rms, trn_lm_report *report)
{
    if (!cameras_out)
        return TRN_ERR_NULL_POINTER;
    trn_status st = trn_tri_check(cameras_in, n, triplets, stride);
    if (st != TRN_OK)
        return st;
    if (n < 7)
        return TRN_ERR_TOO_FEW_POINTS;
    for (size_t i = 0; points_in && i < 4 * n; ++i)
        if (!isfinite(points_in[i]))
            return TRN_ERR_NONFINITE;
    trn_lm_options o;
    if (lm)
        o = *lm;
    else
        trn_bundle_adjust_options_init(&o);
    ba_problem bp;
    memset(&bp, 0, sizeof bp);
    bp.n = n, bp.u = triplets, bp.stride = stride;
    double S[3][9], Si[3][9], s;
    if (trn_normalise_triplets(n, triplets, stride, NULL, S, Si, &s) != 0)
        return TRN_ERR_DEGENERATE; /* every point of each image the same */
    for (int j = 0; j < 3; ++j)
        bp.centre[j][0] = Si[j][2], bp.centre[j][1] = Si[j][5];
    bp.s = s, bp.inv_s = 1.0 / s;
    double x[36];
    for (int j = 0; j < 3; ++j) {
        trn_la_matmul(3, 3, 4, S[j], cameras_in + 12 * j, x + 12 * j);
        trn_la_canonical_sign_unit(x + 12 * j, 12);
    }
    double *mem = malloc((8 + BA_KEEP) * n * sizeof *mem);
    if (!mem)
        return TRN_ERR_NO_MEMORY;
    bp.X = mem, bp.Xt = mem + 4 * n, bp.keep = mem + 8 * n;
    if (points_in) {
        memcpy(bp.X, points_in, 4 * n * sizeof(double));
    } else if ((st = trn_triangulate_linear(cameras_in, n, triplets, stride, bp.X)) != TRN_OK) {
        free(mem);
        return st;
    }
    for (size_t k = 0; k < n; ++k) { /* each start point to the unit sphere, either way */
        const double nrm = trn_norm(bp.X + 4 * k, 4);
        if (!(nrm > 0.0)) {
            free(mem);
            return TRN_ERR_DEGENERATE;
        }
        for (int i = 0; i < 4; ++i)
            bp.X[4 * k + i] /= nrm;
    }
    trn_lm_problem pr = {36, 0, NULL, ba_fused, NULL, &bp, ba_plus, 36, NULL};
    double ws[2 * 36 * 36 + 12 * 36];
    if (trn_lm_workspace_size(&pr) > sizeof ws / sizeof ws[0]) {
        free(mem);
        return TRN_ERR_INVALID_ARGUMENT;
    }
    trn_lm_report rep;
    st = trn_lm_solve(&pr, &o, x, ws, sizeof ws / sizeof ws[0], &rep);
    if (st == TRN_OK && !isfinite(rep.initial_cost))
        st = TRN_ERR_DEGENERATE; /* a point at infinity, or not fixed by its rays, at the start */
    /* the points that go with x: an accepted trial's points became bp.X in ba_fused */
    const double *Xf = bp.X;
    double sum = 0.0;
    for (size_t k = 0; k < n && st == TRN_OK; ++k) {
        const double ck = point_cost(&bp, x, triplets + k * stride, Xf + 4 * k);
        if (ck < 0.0)
            st = TRN_ERR_DEGENERATE; /* a point at infinity at the end */
        sum += 2.0 * ck;
    }
    double P[36];
    for (int j = 0; j < 3 && st == TRN_OK; ++j) {
        trn_la_matmul(3, 3, 4, Si[j], x + 12 * j, P + 12 * j);
        trn_la_canonical_sign_unit(P + 12 * j, 12);
    }
    /* the adjusted cameras must still be of rank 3 */
    if (st == TRN_OK)
        st = trn_tri_check(P, n, triplets, stride);
    if (st == TRN_OK && points)
        for (size_t k = 0; k < n; ++k) {
            memcpy(points + 4 * k, Xf + 4 * k, 4 * sizeof(double));
            trn_la_canonical_sign_unit(points + 4 * k, 4);
        }
    free(mem);
    if (st != TRN_OK)
        return st;
    memcpy(cameras_out, P, sizeof P);
    if (rms)
        *rms = sqrt(sum / (3.0 * (double)n));
    if (report)
        *report = rep;
    return TRN_OK;
}

trn_status trn_bundle_adjust(const double cameras_in[36], size_t n, const double *triplets, size_t stride,
                             const trn_lm_options *lm, double cameras_out[36], double *points, double *rms,
                             trn_lm_report *report)
{
    return trn_bundle_adjust_points(cameras_in, NULL, n, triplets, stride, lm, cameras_out, points, rms, report);
}
