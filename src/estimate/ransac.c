/* RANSAC over the six-point solver, scored by the float32 residual kernel. */
#include "trinocular/estimate.h"
#include "trinocular/model.h"
#include "trinocular/residual.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void trn_ransac_options_init(trn_ransac_options *o)
{
    if (!o)
        return;
    o->threshold = 2.0;
    o->confidence = 0.999;
    o->max_iterations = 2000;
    o->seed = 0;
}

/* Inliers of cameras C (epipolar distances of the float32 kernel below thr); -1 if no model. */
static long score(const double *C, size_t n, const float *tf, float *rf, float thr, unsigned char *mask)
{
    trn_model m;
    if (trn_model_from_cameras(C, NULL, &m) != TRN_OK || trn_residuals_f32(&m, TRN_ERROR_EPI, n, tf, 6, rf, 6) != TRN_OK)
        return -1;
    long good = 0;
    for (size_t k = 0; k < n; ++k) {
        int in = 1;
        for (int q = 0; q < 6; ++q)
            in &= fabsf(rf[6 * k + q]) <= thr;
        mask[k] = (unsigned char)in;
        good += in;
    }
    return good;
}

trn_status trn_ransac_six_point(size_t n, const double *triplets, size_t stride, const trn_ransac_options *options,
                                double cameras[36], unsigned char *inliers, trn_ransac_report *report)
{
    if (!triplets || !cameras)
        return TRN_ERR_NULL_POINTER;
    trn_ransac_options defaults;
    trn_ransac_options_init(&defaults);
    const trn_ransac_options *o = options ? options : &defaults;
    if (!(o->threshold > 0.0 && isfinite(o->threshold)) || !(o->confidence > 0.0 && o->confidence < 1.0) ||
        o->max_iterations < 1)
        return TRN_ERR_INVALID_ARGUMENT;
    const trn_status checked = trn_check_triplets(triplets, n, stride);
    if (checked != TRN_OK)
        return checked;
    if (n < 6)
        return TRN_ERR_TOO_FEW_POINTS;
    float *tf = malloc(6 * n * sizeof *tf), *rf = malloc(6 * n * sizeof *rf);
    unsigned char *mask = malloc(n), *best_mask = malloc(n);
    double *inl = malloc(6 * n * sizeof *inl);
    if (!tf || !rf || !mask || !best_mask || !inl) {
        free(tf), free(rf), free(mask), free(best_mask), free(inl);
        return TRN_ERR_NO_MEMORY;
    }
    double best_cameras[36];
    for (size_t k = 0; k < n; ++k)
        for (int c = 0; c < 6; ++c)
            tf[6 * k + c] = (float)triplets[k * stride + c];
    trn_rng rng;
    trn_rng_seed(&rng, o->seed);
    trn_ransac_report rep;
    memset(&rep, 0, sizeof rep);
    const float thr = (float)o->threshold;
    size_t best = 0;
    double needed = (double)o->max_iterations;
    trn_status st = TRN_OK;
    for (int it = 0; it < o->max_iterations && (double)it < needed; ++it) {
        ++rep.iterations;
        size_t pick[6];
        double sample[36];
        trn_rng_distinct(&rng, n, 6, pick);
        for (int a = 0; a < 6; ++a)
            memcpy(sample + 6 * a, triplets + pick[a] * stride, 6 * sizeof(double));
        double C[108];
        int count = 0;
        if (trn_six_point(sample, 6, C, NULL, &count) != TRN_OK) {
            ++rep.degenerate;
            continue;
        }
        for (int s = 0; s < count; ++s) {
            const long good = score(C + 36 * s, n, tf, rf, thr, mask);
            if (good < 0)
                continue;
            ++rep.models;
            if ((size_t)good <= best)
                continue;
            best = (size_t)good;
            memcpy(best_cameras, C + 36 * s, sizeof best_cameras);
            memcpy(best_mask, mask, n);
            /* local optimisation: the linear cameras of the inliers, rescored, while they gain */
            for (int lo = 0; lo < 3 && best >= 7; ++lo) {
                size_t m = 0;
                for (size_t k = 0; k < n; ++k)
                    if (best_mask[k])
                        memcpy(inl + 6 * m++, triplets + k * stride, 6 * sizeof(double));
                double L[36];
                if (trn_linear_cameras(m, inl, 6, L) != TRN_OK)
                    break;
                const long g2 = score(L, n, tf, rf, thr, mask);
                if (g2 <= (long)best)
                    break;
                best = (size_t)g2;
                memcpy(best_cameras, L, sizeof best_cameras);
                memcpy(best_mask, mask, n);
                ++rep.local_optimisations;
            }
            needed = fmin((double)o->max_iterations, trn_ransac_samples_needed((double)best / (double)n, 6, o->confidence));
        }
    }
    rep.inliers = best;
    if (best < 6) {
        st = TRN_ERR_DEGENERATE;
    } else {
        memcpy(cameras, best_cameras, sizeof best_cameras);
        if (inliers)
            memcpy(inliers, best_mask, n);
    }
    if (report)
        *report = rep;
    free(tf), free(rf), free(mask), free(best_mask), free(inl);
    return st;
}
