/* The robust default's score (robust.h): the squared first-order geometric distance of
 * each triplet (the TRN_ERROR_SAMPSON residuals' squared norm, px^2), the MSAC cost on it,
 * the noise it shows and the threshold that follows. */
#include "robust.h"
#include "trinocular/model.h"
#include "trinocular/residual.h"
#include "common/linalg.h"
#include "common/rng.h"

#include <math.h>
#include <string.h>

#define SCORE_BLOCK 256

static void squares(const double *r, size_t m, double *s)
{
    for (size_t k = 0; k < m; ++k) {
        const double v = r[3 * k] * r[3 * k] + r[3 * k + 1] * r[3 * k + 1] + r[3 * k + 2] * r[3 * k + 2];
        s[k] = isfinite(v) ? v : INFINITY;
    }
}

trn_status trn_est_sampson_sq(const double C[36], size_t n, const double *triplets, size_t stride, double *s)
{
    trn_model m;
    const trn_status st = trn_model_from_cameras(C, NULL, &m);
    if (st != TRN_OK)
        return st;
    double r[3 * SCORE_BLOCK];
    for (size_t b = 0; b < n; b += SCORE_BLOCK) {
        const size_t m_b = n - b < SCORE_BLOCK ? n - b : SCORE_BLOCK;
        if (trn_residuals(&m, TRN_ERROR_SAMPSON, m_b, triplets + b * stride, stride, r, 3) == TRN_OK) {
            squares(r, m_b, s + b);
            continue;
        }
        /* a triplet whose constraints' gradients are singular spoils its block: one at a
         * time there, the bad ones scored as outliers */
        for (size_t k = 0; k < m_b; ++k) {
            if (trn_residuals(&m, TRN_ERROR_SAMPSON, 1, triplets + (b + k) * stride, stride, r, 3) == TRN_OK)
                squares(r, 1, s + b + k);
            else
                s[b + k] = INFINITY;
        }
    }
    return TRN_OK;
}

size_t trn_est_msac(size_t n, const double *s, double thr2, unsigned char *mask, double *cost)
{
    size_t good = 0;
    double c = 0.0;
    for (size_t k = 0; k < n; ++k) {
        const int in = s[k] <= thr2;
        c += in ? s[k] : thr2;
        good += (size_t)in;
        if (mask)
            mask[k] = (unsigned char)in;
    }
    if (cost)
        *cost = c;
    return good;
}

double trn_est_extent(size_t n, const double *triplets, size_t stride, double *work)
{
    double e = 0.0;
    for (int j = 0; j < 3; ++j) {
        double c[2];
        for (int d = 0; d < 2; ++d) {
            for (size_t k = 0; k < n; ++k)
                work[k] = triplets[k * stride + 2 * j + d];
            c[d] = trn_median(work, n);
        }
        for (size_t k = 0; k < n; ++k)
            work[k] = hypot(triplets[k * stride + 2 * j] - c[0], triplets[k * stride + 2 * j + 1] - c[1]);
        e += trn_median(work, n) / 3.0;
    }
    return e;
}

double trn_est_noise(size_t n, const double *s, const unsigned char *mask, int dof_removed)
{
    size_t m = 0;
    double sum = 0.0;
    for (size_t k = 0; k < n; ++k)
        if (mask[k] && isfinite(s[k]))
            sum += s[k], ++m;
    const double dof = 3.0 * (double)m - (double)dof_removed;
    if (!(dof > 0.0))
        return -1.0;
    return sqrt(sum / dof / TRN_CHI2_3_TRUNCATED);
}

double trn_est_threshold(double sigma, double max_threshold)
{
    const double t = sqrt(TRN_CHI2_3_Q995) * sigma;
    if (!(t >= TRN_ROBUST_MIN_THRESHOLD))
        return sigma < 0.0 ? max_threshold : TRN_ROBUST_MIN_THRESHOLD;
    return t < max_threshold ? t : max_threshold;
}

void trn_est_subset(size_t n, size_t m, uint64_t seed, size_t *idx)
{
    trn_rng rng;
    trn_rng_seed(&rng, seed ^ 0xd1b54a32d192ed03ull);
    size_t taken = 0;
    for (size_t k = 0; k < n && taken < m; ++k) /* Knuth's selection sampling (Algorithm S) */
        if ((double)(n - k) * trn_rng_uniform(&rng) < (double)(m - taken))
            idx[taken++] = k;
}
