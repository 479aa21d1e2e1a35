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

int trn_net_triangulate(size_t m, const double *u_track, const double *Pn, double *A, double X[4])
{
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
            if (trn_max_abs(Pv, 12) == 0.0)
                continue;
            const double z = trn_dot4(Pv + 8, X);
            const double dx = trn_dot4(Pv, X) / z - p[0], dy = trn_dot4(Pv + 4, X) / z - p[1];
            ss += dx * dx + dy * dy;
            ++count;
        }
    }
    free(A);
    return count ? sqrt(ss / (double)count) : NAN;
}

trn_status trn_net_camera_from_estimates(int S, const double *Q, const double *w, double P[12])
{
    /* rows (alpha_s Q_s - P) w_s: unknowns (P (12), alpha (S)) */
    const size_t rows = 12 * (size_t)S, cols = 12 + (size_t)S;
    double *B = calloc(rows * cols + cols + cols * cols + cols, sizeof(double));
    if (!B)
        return TRN_ERR_NO_MEMORY;
    double *sv = B + rows * cols, *vt = sv + cols, *superb = vt + cols * cols;
    for (size_t q = 0; q < (size_t)S; ++q)
        for (size_t i = 0; i < 12; ++i) {
            B[(12 * q + i) * cols + i] = -w[q];
            B[(12 * q + i) * cols + 12 + q] = w[q] * Q[12 * q + i];
        }
    trn_status st = TRN_OK;
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', (lapack_int)rows, (lapack_int)cols, B, (lapack_int)cols, sv, NULL,
                       1, vt, (lapack_int)cols, superb) != 0)
        st = TRN_ERR_LAPACK;
    else
        for (int i = 0; i < 12; ++i)
            P[i] = vt[(cols - 1) * cols + (size_t)i];
    free(B);
    return st;
}

trn_status trn_net_frame_change(const double *PBa, const double *PBb, const double *PAa, const double *PAb,
                                double G[16])
{
    /* P_B^a G - s_a P_A^a = 0, P_B^b G - s_b P_A^b = 0: unknowns vec G (16, row-major), s_a, s_b */
    double A[24 * 18] = {0}, sv[18], vt[18 * 18], superb[17];
    const double *PB[2] = {PBa, PBb}, *PA[2] = {PAa, PAb};
    for (int c = 0; c < 2; ++c) {
        const double nb = trn_norm(PB[c], 12), na = trn_norm(PA[c], 12);
        if (!(nb > 0.0) || !(na > 0.0))
            return TRN_ERR_DEGENERATE;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) {
                double *row = A + (12 * c + 4 * r + k) * 18;
                for (int q = 0; q < 4; ++q)
                    row[4 * q + k] = PB[c][4 * r + q] / nb;
                row[16 + c] = -PA[c][4 * r + k] / na;
            }
    }
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', 24, 18, A, 18, sv, NULL, 1, vt, 18, superb) != 0)
        return TRN_ERR_LAPACK;
    if (!(sv[16] > 1e-9 * sv[0])) /* not unique: the two centres coincide */
        return TRN_ERR_DEGENERATE;
    memcpy(G, vt + 17 * 18, 16 * sizeof(double));
    return trn_normalize(G, 16, G) > 0.0 ? TRN_OK : TRN_ERR_DEGENERATE;
}

/* The inverse of S = [s 0 -s cx; 0 s -s cy; 0 0 1]: [1/s 0 cx; 0 1/s cy; 0 0 1]. */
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

typedef struct scored {
    double score;
    size_t track;
} scored;

static int by_score(const void *x, const void *y)
{
    const scored *a = x, *b = y;
    return (a->score > b->score) - (a->score < b->score);
}

static double sampson_abs(const double F[9], const double *xa, const double *xb)
{
    double d = 0.0;
    return trn_sampson_distances(F, 1, xa, 2, xb, 2, &d) == TRN_OK ? fabs(d) : INFINITY;
}

trn_status trn_net_triplet_correspondences(size_t m, size_t n, const double *u, const size_t views[3],
                                           const double *Fij, const double *Fik, int max_corr, double **out,
                                           size_t *count)
{
    scored *sc = malloc((n ? n : 1) * sizeof(scored));
    double *c = malloc((n ? n : 1) * 6 * sizeof(double));
    if (!sc || !c) {
        free(sc), free(c);
        return TRN_ERR_NO_MEMORY;
    }
    size_t K = 0;
    for (size_t t = 0; t < n; ++t) {
        const double *pi = u + 2 * (t * m + views[0]), *pj = u + 2 * (t * m + views[1]),
                     *pk = u + 2 * (t * m + views[2]);
        if (!trn_net_seen(pi) || !trn_net_seen(pj) || !trn_net_seen(pk))
            continue;
        sc[K].score = fmax(sampson_abs(Fij, pi, pj), sampson_abs(Fik, pi, pk));
        sc[K].track = t;
        ++K;
    }
    if (max_corr > 0) { /* the most compatible first */
        qsort(sc, K, sizeof(scored), by_score);
        if (K > (size_t)max_corr)
            K = (size_t)max_corr;
    }
    for (size_t q = 0; q < K; ++q)
        for (int r = 0; r < 3; ++r)
            memcpy(c + 6 * q + 2 * r, u + 2 * (sc[q].track * m + views[r]), 2 * sizeof(double));
    free(sc);
    *out = c, *count = K;
    return TRN_OK;
}

trn_status trn_net_triplet_fit(size_t m, size_t n, const double *u, const size_t views[3], const double *Fij,
                               const double *Fik, int max_corr, double threshold, uint64_t seed, double gamma[4],
                               double *sigma, double **out, size_t *count)
{
    double *c = NULL;
    size_t K = 0;
    /* RANSAC draws from four times the correspondences it may keep */
    const int pool = threshold > 0.0 && max_corr > 0 ? (max_corr > INT_MAX / 4 ? INT_MAX : 4 * max_corr) : max_corr;
    if (trn_net_triplet_correspondences(m, n, u, views, Fij, Fik, pool, &c, &K) != TRN_OK)
        return TRN_ERR_NO_MEMORY;
    trn_status st = K < 4 ? TRN_ERR_TOO_FEW_POINTS : TRN_OK;
    if (st == TRN_OK && threshold > 0.0) {
        unsigned char *in = malloc(K);
        if (!in) {
            free(c);
            return TRN_ERR_NO_MEMORY;
        }
        st = trn_triplet_gamma_ransac(Fij, Fik, K, c, 6, threshold, 0.999, 500, seed, gamma, in, NULL, NULL);
        size_t k = 0;
        if (st == TRN_OK)
            for (size_t q = 0; q < K; ++q)
                k += in[q];
        if (st == TRN_OK && k >= 8) { /* the inliers, in order of compatibility, at most max_corr */
            k = 0;
            for (size_t q = 0; q < K && (max_corr <= 0 || k < (size_t)max_corr); ++q)
                if (in[q])
                    memmove(c + 6 * k++, c + 6 * q, 6 * sizeof(double));
            K = k;
        } else if (st == TRN_OK || st == TRN_ERR_DEGENERATE) {
            st = TRN_ERR_TOO_FEW_POINTS; /* fewer than 8 inliers confirm a sample */
        }
        free(in);
    }
    double rms = 0.0;
    if (st == TRN_OK)
        st = trn_triplet_gamma_transfer(Fij, Fik, K, c, 6, gamma, &rms);
    if (st != TRN_OK) {
        free(c);
        return st;
    }
    /* the residuals' sigma with the four fitted parameters' degrees of freedom taken out (four
     * correspondences fit exactly: their triplet gets a weight near 0, not 1e6); a floor for
     * noiseless data keeps the weights within 1e6 */
    *sigma = K > 4 ? fmax(rms * sqrt((double)K / (double)(K - 4)), 1e-6) : 1e3;
    if (out) {
        *out = c;
        *count = K;
    } else {
        free(c);
    }
    return TRN_OK;
}

/* Reprojection distance (px) of X in pixel camera Pv from p; +inf at the focal plane. */
static double reprojection_px(const double *Pv, const double X[4], const double *p)
{
    const double z = trn_dot4(Pv + 8, X);
    if (!(fabs(z) > 0.0))
        return INFINITY;
    return hypot(trn_dot4(Pv, X) / z - p[0], trn_dot4(Pv + 4, X) / z - p[1]);
}

/* Inliers of track t for point X; returns their count, flags in in[v]. */
static int track_inliers(size_t m, const double *track, const double *P, const double X[4], double threshold,
                         unsigned char *in)
{
    int c = 0;
    for (size_t v = 0; v < m; ++v) {
        in[v] = 0;
        if (!trn_net_seen(track + 2 * v) || trn_max_abs(P + 12 * v, 12) == 0.0)
            continue;
        if (reprojection_px(P + 12 * v, X, track + 2 * v) <= threshold) {
            in[v] = 1;
            ++c;
        }
    }
    return c;
}

trn_status trn_net_reject_outliers(size_t m, size_t n, const double *tracks, const double *u, const double *Pn,
                                   const double *P, double threshold, double *tracks_out, double *u_out,
                                   size_t *rejected)
{
    /* each track in the compact space of its k observed views with a camera: their pixel and
     * normalised points and cameras gathered, so that a track costs O(k^2), not O(k m) */
    double *A = malloc(8 * m * sizeof(double)), *sub = malloc(2 * m * sizeof(double));
    double *cu = malloc(2 * m * sizeof(double)), *ct = malloc(2 * m * sizeof(double));
    double *cP = malloc(12 * m * sizeof(double)), *cPn = malloc(12 * m * sizeof(double));
    unsigned char *in = malloc(m), *best = malloc(m);
    size_t *seen = malloc(m * sizeof(size_t));
    unsigned char *has = malloc(m);
    trn_status st = A && sub && cu && ct && cP && cPn && in && best && seen && has ? TRN_OK : TRN_ERR_NO_MEMORY;
    if (st == TRN_OK) {
        for (size_t v = 0; v < m; ++v)
            has[v] = trn_max_abs(P + 12 * v, 12) != 0.0;
        memcpy(tracks_out, tracks, 2 * n * m * sizeof(double));
        memcpy(u_out, u, 2 * n * m * sizeof(double));
    }
    size_t count = 0;
    for (size_t t = 0; t < n && st == TRN_OK; ++t) {
        const double *tr = tracks + 2 * t * m, *ut = u + 2 * t * m;
        size_t k = 0;
        for (size_t v = 0; v < m; ++v)
            if (has[v] && trn_net_seen(tr + 2 * v)) {
                memcpy(ct + 2 * k, tr + 2 * v, 2 * sizeof(double));
                memcpy(cu + 2 * k, ut + 2 * v, 2 * sizeof(double));
                memcpy(cP + 12 * k, P + 12 * v, 12 * sizeof(double));
                memcpy(cPn + 12 * k, Pn + 12 * v, 12 * sizeof(double));
                seen[k++] = v;
            }
        if (k < 2)
            continue;
        /* every pair of its views at most two apart in the track triangulates a
         * candidate; the one with the most inliers is refitted on them */
        int nbest = 0;
        for (size_t a = 0; a < k; ++a)
            for (size_t b = a + 1; b < k && b <= a + 2; ++b) {
                for (size_t q = 0; q < 2 * k; ++q)
                    sub[q] = NAN;
                memcpy(sub + 2 * a, cu + 2 * a, 2 * sizeof(double));
                memcpy(sub + 2 * b, cu + 2 * b, 2 * sizeof(double));
                double X[4];
                if (trn_net_triangulate(k, sub, cPn, A, X) < 2)
                    continue;
                const int c = track_inliers(k, ct, cP, X, threshold, in);
                if (c > nbest) {
                    nbest = c;
                    memcpy(best, in, k);
                }
            }
        if (nbest >= 2) { /* refit on the inliers; keep the larger set */
            for (size_t q = 0; q < k; ++q) {
                sub[2 * q] = best[q] ? cu[2 * q] : NAN;
                sub[2 * q + 1] = best[q] ? cu[2 * q + 1] : NAN;
            }
            double X[4];
            if (trn_net_triangulate(k, sub, cPn, A, X) >= 2 && track_inliers(k, ct, cP, X, threshold, in) >= nbest)
                memcpy(best, in, k);
        } else {
            memset(best, 0, k);
        }
        for (size_t q = 0; q < k; ++q) {
            const size_t v = seen[q];
            if (best[q])
                continue;
            tracks_out[2 * (t * m + v)] = tracks_out[2 * (t * m + v) + 1] = NAN;
            u_out[2 * (t * m + v)] = u_out[2 * (t * m + v) + 1] = NAN;
            ++count;
        }
    }
    free(A), free(sub), free(cu), free(ct), free(cP), free(cPn), free(in), free(best), free(seen), free(has);
    *rejected = count;
    return st;
}

/* The consensus check after the wrong-match removal: kept (n x m x 2, NaN where removed or
 * unseen) against tracks. Views with a zero camera (outside the calibrated part) do not
 * count. More than half of all observations removed, or of one view's: the data do not
 * support the calibration (TRN_ERR_NO_CONSENSUS); the report says which view. */
static trn_status consensus_check(size_t m, size_t n, const double *tracks, const double *kept, const double *P,
                                  trn_network_report *rep)
{
    size_t *seen = calloc(2 * m + 1, sizeof(size_t)), *lost = seen + m;
    if (!seen)
        return TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < n; ++t) /* in memory order */
        for (size_t v = 0; v < m; ++v) {
            const size_t i = 2 * (t * m + v);
            if (trn_net_seen(tracks + i))
                ++seen[v], lost[v] += !trn_net_seen(kept + i);
        }
    size_t all = 0, gone = 0;
    rep->inconsistent_views = 0, rep->worst_view = -1, rep->worst_view_rejected = 0.0;
    for (size_t v = 0; v < m; ++v) {
        if (!(trn_norm(P + 12 * v, 12) > 0.0))
            continue;
        all += seen[v], gone += lost[v];
        const double f = seen[v] ? (double)lost[v] / (double)seen[v] : 0.0;
        if (f > rep->worst_view_rejected)
            rep->worst_view_rejected = f, rep->worst_view = (int)v;
        rep->inconsistent_views += f > TRN_NETWORK_MAX_REJECTED;
    }
    free(seen);
    rep->rejected_share = all ? (double)gone / (double)all : 0.0;
    return rep->rejected_share > TRN_NETWORK_MAX_REJECTED || rep->inconsistent_views ? TRN_ERR_NO_CONSENSUS : TRN_OK;
}

trn_status trn_net_finish(size_t m, size_t n, const double *tracks, const double *u, const double *S,
                          const double *Pn, double *P, int final_ba, double outlier_threshold,
                          trn_network_report *rep)
{
    const double *t = tracks, *uu = u;
    double *clean = NULL, *Pn2 = NULL;
    size_t rejected = 0;
    const size_t nm2 = 2 * n * m;
    trn_status st = TRN_OK;
    int checked = 0;
    if (outlier_threshold > 0.0) {
        clean = malloc((2 * nm2 + 1) * sizeof(double));
        Pn2 = malloc(12 * m * sizeof(double));
        if (!clean || !Pn2) {
            free(clean), free(Pn2);
            return TRN_ERR_NO_MEMORY;
        }
        st = trn_net_reject_outliers(m, n, tracks, u, Pn, P, outlier_threshold, clean, clean + nm2, &rejected);
        t = clean, uu = clean + nm2;
    }
    rep->outliers = rejected > (size_t)INT_MAX ? INT_MAX : (int)rejected;
    if (st == TRN_OK)
        rep->rmse = rep->rmse_ba = trn_net_rmse(m, n, t, uu, Pn, P, NULL);
    if (st == TRN_OK && final_ba > 0) {
        const double t0 = trn_net_seconds();
        trn_network_ba_report br;
        st = trn_network_bundle_adjust(m, n, t, P, NULL, final_ba, &br);
        if (st == TRN_OK) {
            rep->rmse_ba = br.rmse_final;
            rep->ba_iterations += br.iterations;
        }
        /* the removal again from the adjusted cameras, on every observation: those the first
         * pass (from the cameras before BA) dropped wrongly come back, and BA runs once more
         * when the kept set changed */
        if (st == TRN_OK && clean) {
            double *again = malloc((2 * nm2 + 1) * sizeof(double));
            if (!again)
                st = TRN_ERR_NO_MEMORY;
            for (size_t v = 0; v < m && st == TRN_OK; ++v) /* Pn = S P, the normalised cameras */
                trn_la_matmul(3, 3, 4, S + 9 * v, P + 12 * v, Pn2 + 12 * v);
            size_t r2 = 0;
            if (st == TRN_OK)
                st = trn_net_reject_outliers(m, n, tracks, u, Pn2, P, outlier_threshold, again, again + nm2, &r2);
            int changed = 0;
            for (size_t i = 0; st == TRN_OK && i < nm2 && !changed; i += 2)
                changed = trn_net_seen(again + i) != trn_net_seen(clean + i);
            if (st == TRN_OK && changed) {
                st = trn_network_bundle_adjust(m, n, again, P, NULL, final_ba, &br);
                if (st == TRN_OK) {
                    rep->rmse_ba = br.rmse_final;
                    rep->ba_iterations += br.iterations;
                    rep->outliers = r2 > (size_t)INT_MAX ? INT_MAX : (int)r2;
                }
            }
            if (st == TRN_OK)
                st = consensus_check(m, n, tracks, changed ? again : clean, P, rep);
            checked = 1;
            free(again);
        }
        rep->seconds_ba = trn_net_seconds() - t0;
    }
    if (st == TRN_OK && clean && !checked)
        st = consensus_check(m, n, tracks, clean, P, rep);
    free(clean), free(Pn2);
    return st;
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
