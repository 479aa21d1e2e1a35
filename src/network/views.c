/* Tracks shared by the network pipeline and its bundle adjustment: checks, per-view
 * normalisation, DLT triangulation and the reprojection RMSE. */
#include "network/internal.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

trn_status trn_net_check_tracks(size_t m, size_t n, const double *tracks)
{
    for (size_t i = 0; i < 2 * m * n; i += 2) {
        const double x = tracks[i], y = tracks[i + 1];
        if (isnan(x) != isnan(y) || isinf(x) || isinf(y))
            return TRN_ERR_NONFINITE;
    }
    return TRN_OK;
}

trn_status trn_net_normalise_views(size_t m, size_t n, const double *tracks, double *S, double *u)
{
    for (size_t v = 0; v < m; ++v) {
        double cx = 0.0, cy = 0.0, d = 0.0;
        size_t k = 0;
        for (size_t t = 0; t < n; ++t) {
            const double *p = tracks + 2 * (t * m + v);
            if (trn_net_seen(p))
                cx += p[0], cy += p[1], ++k;
        }
        if (k == 0)
            return TRN_ERR_TOO_FEW_POINTS;
        cx /= (double)k, cy /= (double)k;
        for (size_t t = 0; t < n; ++t) {
            const double *p = tracks + 2 * (t * m + v);
            if (trn_net_seen(p))
                d += hypot(p[0] - cx, p[1] - cy);
        }
        d /= (double)k;
        if (!(d > 0.0))
            return TRN_ERR_DEGENERATE;
        const double sc = sqrt(2.0) / d;
        const double Sv[9] = {sc, 0, -sc * cx, 0, sc, -sc * cy, 0, 0, 1};
        memcpy(S + 9 * v, Sv, sizeof Sv);
        for (size_t t = 0; t < n; ++t) {
            const double *p = tracks + 2 * (t * m + v);
            double *q = u + 2 * (t * m + v);
            q[0] = trn_net_seen(p) ? sc * (p[0] - cx) : NAN;
            q[1] = trn_net_seen(p) ? sc * (p[1] - cy) : NAN;
        }
    }
    return TRN_OK;
}

int trn_net_triangulate(size_t m, const double *u_track, const double *Pn, double *A, double X[4])
{
    int rows = 0;
    for (size_t v = 0; v < m; ++v) {
        const double *u = u_track + 2 * v;
        if (!trn_net_seen(u))
            continue;
        const double *Pv = Pn + 12 * v;
        const double sc = 1.0 / trn_norm(Pv, 12);
        for (int k = 0; k < 4; ++k) {
            A[4 * rows + k] = sc * (u[0] * Pv[8 + k] - Pv[k]);
            A[4 * (rows + 1) + k] = sc * (u[1] * Pv[8 + k] - Pv[4 + k]);
        }
        rows += 2;
    }
    if (rows < 4)
        return rows / 2;
    double sv[4], vt[16], superb[3];
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', rows, 4, A, 4, sv, NULL, 1, vt, 4, superb) != 0)
        return 0;
    memcpy(X, vt + 12, 4 * sizeof(double));
    return rows / 2;
}

double trn_net_rmse(size_t m, size_t n, const double *tracks, const double *u, const double *Pn,
                    const double *P, double *Xout)
{
    double ss = 0.0;
    size_t count = 0;
    double *A = malloc(8 * m * sizeof(double));
    if (!A)
        return NAN;
    for (size_t t = 0; t < n; ++t) {
        double X[4] = {0, 0, 0, 0};
        const int views = trn_net_triangulate(m, u + 2 * t * m, Pn, A, X);
        if (Xout)
            memcpy(Xout + 4 * t, X, sizeof X);
        if (views < 2)
            continue;
        for (size_t v = 0; v < m; ++v) {
            const double *p = tracks + 2 * (t * m + v);
            if (!trn_net_seen(p))
                continue;
            const double *Pv = P + 12 * v;
            const double z = trn_dot4(Pv + 8, X);
            const double dx = trn_dot4(Pv, X) / z - p[0], dy = trn_dot4(Pv + 4, X) / z - p[1];
            ss += dx * dx + dy * dy;
            ++count;
        }
    }
    free(A);
    return count ? sqrt(ss / (double)count) : NAN;
}
