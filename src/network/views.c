/* Tracks shared by the network pipeline and its bundle adjustment: checks, per-view
 * normalisation, DLT triangulation and the reprojection RMSE. */
#define _POSIX_C_SOURCE 199309L
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <limits.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

double trn_net_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

trn_status trn_net_check_tracks(size_t m, size_t n, const double *tracks)
{
    for (size_t i = 0; i < 2 * m * n; i += 2) {
        const double x = tracks[i], y = tracks[i + 1];
        if (isnan(x) != isnan(y) || isinf(x) || isinf(y))
            return TRN_ERR_NONFINITE;
    }
    return TRN_OK;
}

trn_status trn_net_normalise_views(size_t m, size_t n, const double *tracks, double *S, double *u, int allow_empty)
{
    static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    /* three passes in memory order (track-major): the views' centroids, their mean distances,
     * the normalised points; S holds (cx, cy, k) and then (d) while they are summed */
    double *acc = calloc(4 * m + 1, sizeof(double));
    if (!acc)
        return TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < n; ++t)
        for (size_t v = 0; v < m; ++v) {
            const double *p = tracks + 2 * (t * m + v);
            if (trn_net_seen(p))
                acc[4 * v] += p[0], acc[4 * v + 1] += p[1], acc[4 * v + 2] += 1.0;
        }
    trn_status st = TRN_OK;
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        const double k = acc[4 * v + 2];
        if (k == 0.0 && !allow_empty)
            st = TRN_ERR_TOO_FEW_POINTS;
        acc[4 * v] /= k > 0.0 ? k : 1.0, acc[4 * v + 1] /= k > 0.0 ? k : 1.0;
    }
    for (size_t t = 0; t < n && st == TRN_OK; ++t)
        for (size_t v = 0; v < m; ++v) {
            const double *p = tracks + 2 * (t * m + v);
            if (trn_net_seen(p))
                acc[4 * v + 3] += hypot(p[0] - acc[4 * v], p[1] - acc[4 * v + 1]);
        }
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        const double k = acc[4 * v + 2], d = acc[4 * v + 3] / (k > 0.0 ? k : 1.0);
        if (!(d > 0.0) && allow_empty) { /* nothing to normalise: the view takes no part */
            memcpy(S + 9 * v, eye, sizeof eye);
            acc[4 * v + 3] = 0.0; /* its points become NaN below */
            continue;
        }
        if (!(d > 0.0)) {
            st = TRN_ERR_DEGENERATE;
            break;
        }
        const double sc = sqrt(2.0) / d, cx = acc[4 * v], cy = acc[4 * v + 1];
        const double Sv[9] = {sc, 0, -sc * cx, 0, sc, -sc * cy, 0, 0, 1};
        memcpy(S + 9 * v, Sv, sizeof Sv);
        acc[4 * v + 3] = sc;
    }
    for (size_t t = 0; t < n && st == TRN_OK; ++t)
        for (size_t v = 0; v < m; ++v) {
            const double *p = tracks + 2 * (t * m + v);
            double *q = u + 2 * (t * m + v);
            const double sc = acc[4 * v + 3];
            const int use = trn_net_seen(p) && sc > 0.0;
            q[0] = use ? sc * (p[0] - acc[4 * v]) : NAN;
            q[1] = use ? sc * (p[1] - acc[4 * v + 1]) : NAN;
        }
    free(acc);
    return st;
}

int trn_net_triangulate(size_t m, const double *u_track, const double *Pn, double X[4])
{
    /* the DLT rows folded into a 4 x 4 triangle as they come (Givens), then its SVD: the same
       right singular vectors as the 2k x 4 system's, without LAPACK's overhead on it */
    double R[16] = {0};
    int rows = 0;
    for (size_t v = 0; v < m; ++v) {
        const double *u = u_track + 2 * v;
        if (!trn_net_seen(u))
            continue;
        const double *Pv = Pn + 12 * v;
        const double nv = trn_norm(Pv, 12);
        if (!(nv > 0.0)) /* a view without a camera */
            continue;
        const double sc = 1.0 / nv;
        double r0[4], r1[4];
        for (int k = 0; k < 4; ++k) {
            r0[k] = sc * (u[0] * Pv[8 + k] - Pv[k]);
            r1[k] = sc * (u[1] * Pv[8 + k] - Pv[4 + k]);
        }
        trn_la_qr_add_row(4, R, r0);
        trn_la_qr_add_row(4, R, r1);
        rows += 2;
    }
    if (rows < 4)
        return rows / 2;
    double sv[4], vt[16];
    if (trn_la_svd(4, 4, R, sv, vt) != 0)
        return 0;
    memcpy(X, vt + 12, 4 * sizeof(double));
    return rows / 2;
}

double trn_net_rmse(size_t m, size_t n, const double *tracks, const double *u, const double *Pn,
                    const double *P, double *Xout)
{
    double ss = 0.0;
    size_t count = 0;
    for (size_t t = 0; t < n; ++t) {
        double X[4] = {0, 0, 0, 0};
        const int views = trn_net_triangulate(m, u + 2 * t * m, Pn, X);
        if (Xout)
            memcpy(Xout + 4 * t, X, sizeof X);
        if (views < 2)
            continue;
        for (size_t v = 0; v < m; ++v) {
            const double *p = tracks + 2 * (t * m + v);
            if (!trn_net_seen(p))
                continue;
            const double *Pv = P + 12 * v;
            if (trn_max_abs(Pv, 12) == 0.0)
                continue;
            const double z = trn_dot4(Pv + 8, X);
            const double dx = trn_dot4(Pv, X) / z - p[0], dy = trn_dot4(Pv + 4, X) / z - p[1];
            ss += dx * dx + dy * dy;
            ++count;
        }
    }
    return count ? sqrt(ss / (double)count) : NAN;
}

static void similarity_inverse(const double S[9], double Si[9])
{
    const double sc = S[0], cx = -S[2] / sc, cy = -S[5] / sc;
    const double m[9] = {1.0 / sc, 0, cx, 0, 1.0 / sc, cy, 0, 0, 1};
    memcpy(Si, m, sizeof m);
}

void trn_net_camera_to_pixels(const double S[9], const double Pn[12], double P[12])
{
    double Si[9];
    similarity_inverse(S, Si);
    trn_la_matmul(3, 3, 4, Si, Pn, P);
    trn_la_canonical_sign_unit(P, 12);
}

void trn_net_fundamental_to_normalised(const double Sa[9], const double Sb[9], const double F[9], double Fn[9])
{
    double Sai[9], Sbi[9], SaiT[9], t1[9];
    similarity_inverse(Sa, Sai);
    similarity_inverse(Sb, Sbi);
    trn_net_transpose3(Sai, SaiT);
    trn_net_mul3(SaiT, F, t1);
    trn_net_mul3(t1, Sbi, Fn);
    trn_la_canonical_sign_unit(Fn, 9);
}

trn_status trn_network_rmse(size_t m, size_t n, const double *tracks, const double *P, size_t k, const int *views,
                            double *rmse, size_t *observations)
{
    if (!tracks || !P || !rmse || (k > 0 && !views))
        return TRN_ERR_NULL_POINTER;
    if (m < 2 || m > 100000 || k == 1 || k > m || (n > 0 && n > SIZE_MAX / (2 * m * sizeof(double))))
        return TRN_ERR_INVALID_ARGUMENT;
    const size_t K = k ? k : m;
    for (size_t a = 0; a < k; ++a) {
        if (views[a] < 0 || (size_t)views[a] >= m)
            return TRN_ERR_INVALID_ARGUMENT;
        for (size_t b = 0; b < a; ++b)
            if (views[a] == views[b])
                return TRN_ERR_INVALID_ARGUMENT;
    }
    if (!trn_all_finite(P, 12 * (int)m))
        return TRN_ERR_NONFINITE;
    trn_status st = trn_net_check_tracks(m, n, tracks);
    if (st != TRN_OK)
        return st;
    double *buf = malloc((4 * n * K + 33 * K + 1) * sizeof(double));
    if (!buf)
        return TRN_ERR_NO_MEMORY;
    double *sub = buf, *u = sub + 2 * n * K, *S = u + 2 * n * K, *Pk = S + 9 * K, *Pn = Pk + 12 * K;
    size_t count = 0;
    for (size_t q = 0; q < K; ++q)
        memcpy(Pk + 12 * q, P + 12 * (size_t)(k ? (size_t)views[q] : q), 12 * sizeof(double));
    for (size_t t = 0; t < n; ++t) {
        size_t seen = 0;
        for (size_t q = 0; q < K; ++q) {
            const size_t v = k ? (size_t)views[q] : q;
            const double *p = tracks + 2 * (t * m + v);
            const int ok = trn_net_seen(p) && trn_max_abs(P + 12 * v, 12) != 0.0;
            sub[2 * (t * K + q)] = ok ? p[0] : NAN;
            sub[2 * (t * K + q) + 1] = ok ? p[1] : NAN;
            seen += (size_t)ok;
        }
        count += seen >= 2 ? seen : 0;
    }
    st = count ? trn_net_normalise_views(K, n, sub, S, u, 1) : TRN_ERR_TOO_FEW_POINTS;
    if (st == TRN_OK) {
        for (size_t q = 0; q < K; ++q) /* the cameras in the views' normalised coordinates */
            trn_la_matmul(3, 3, 4, S + 9 * q, Pk + 12 * q, Pn + 12 * q);
        const double r = trn_net_rmse(K, n, sub, u, Pn, Pk, NULL);
        if (!isfinite(r))
            st = TRN_ERR_DEGENERATE;
        else {
            *rmse = r;
            if (observations)
                *observations = count;
        }
    }
    free(buf);
    return st;
}
