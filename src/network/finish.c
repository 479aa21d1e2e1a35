/* The pipelines' last stages: the wrong-match removal (tracks whose reprojection leaves the
 * threshold), the consensus check and the final bundle adjustment (trn_net_finish). */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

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
    double *sub = malloc(2 * m * sizeof(double));
    double *cu = malloc(2 * m * sizeof(double)), *ct = malloc(2 * m * sizeof(double));
    double *cP = malloc(12 * m * sizeof(double)), *cPn = malloc(12 * m * sizeof(double));
    unsigned char *in = malloc(m), *best = malloc(m);
    size_t *seen = malloc(m * sizeof(size_t));
    unsigned char *has = malloc(m);
    trn_status st = sub && cu && ct && cP && cPn && in && best && seen && has ? TRN_OK : TRN_ERR_NO_MEMORY;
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
                if (trn_net_triangulate(k, sub, cPn, X) < 2)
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
            if (trn_net_triangulate(k, sub, cPn, X) >= 2 && track_inliers(k, ct, cP, X, threshold, in) >= nbest)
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
    free(sub), free(cu), free(ct), free(cP), free(cPn), free(in), free(best), free(seen), free(has);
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
