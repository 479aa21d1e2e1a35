/* One triplet's gamma (CDKS Prop. 1, Eq. 9) from its tracks: the correspondences most compatible
 * with its two F's, RANSAC on four of them, least squares on the inliers. */
#include "network/internal.h"
#include "common/vec.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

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
