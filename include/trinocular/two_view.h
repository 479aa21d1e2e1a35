/**
 * @file trinocular/two_view.h
 * @brief Two-view geometry: fundamental matrices (eight-point, robust with RANSAC and LM,
 *        GRIC), their epipoles, and Sampson distances. Below the network layer
 *        (trinocular/network.h includes it), which builds its graph of triplets on it.
 *
 * Conventions (../shared/MATH.md, "Network calibration"):
 * - F^{ab} is the fundamental matrix with x_a^T F^{ab} x_b = 0 for image points x_a of
 *   view a and x_b of view b (homogeneous 3-vectors); F^{ba} = (F^{ab})^T.
 * - e^{a,b} is the unit epipole in view b of the centre of camera a: F^{ab} e^{a,b} = 0.
 *   Its sign is canonical: the largest-magnitude entry is positive, so that every
 *   function builds the same epipole from the same F.
 * Matrices are row-major (3x3 double[9]).
 */
#ifndef TRINOCULAR_TWO_VIEW_H
#define TRINOCULAR_TWO_VIEW_H

#include "trinocular/common.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------
 * Two-view geometry
 * ---------------------------------------------------------------------------------- */

/**
 * @brief Fundamental matrix from n >= 8 point pairs by the normalised eight-point algorithm.
 *
 * Each image is centred on its points' mean and scaled to a mean distance of √2
 * (Hartley); the smallest right singular vector of the n x 9 system is made rank 2 by
 * zeroing its smallest singular value, then the normalisation is undone. F is scaled
 * to unit Frobenius norm with its largest-magnitude entry positive.
 * @param xa, xb  pixel points (x, y) of views a and b: point p at xa + p*stride_a.
 * @param stride_a, stride_b  doubles between points, >= 2.
 * @param F   out: F^{ab} (x_a^T F x_b = 0), row-major 3x3.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_TOO_FEW_POINTS
 *         (n < 8); ::TRN_ERR_NONFINITE; ::TRN_ERR_DEGENERATE (all points of an image equal,
 *         or the system has a null space of dimension > 1, e.g. points on a plane seen
 *         by two cameras with the same centre); ::TRN_ERR_LAPACK; ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_fundamental_8point(size_t n, const double *xa, size_t stride_a,
                                          const double *xb, size_t stride_b, double F[9]);

/**
 * @brief The epipoles of F^{ab}: e^{a,b} (F e_ab = 0, in view b) and e^{b,a} (e_ba^T F = 0).
 *
 * Unit vectors with canonical sign (see the file's conventions).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_DEGENERATE if F is not of rank 2 (second singular value below
 *         1e-9 of the first, or the third above 1e-6 of the first).
 */
TRN_API trn_status trn_fundamental_epipoles(const double F[9], double e_ab[3], double e_ba[3]);

/**
 * @brief Sampson distances (first-order geometric error, pixels) of point pairs to F^{ab}.
 *
 * d = (x_a^T F x_b) / sqrt((F x_b)_1² + (F x_b)_2² + (F^T x_a)_1² + (F^T x_a)_2²), signed.
 * @param d out: n distances.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_DEGENERATE for a pair whose gradient vanishes (both points at epipoles).
 */
TRN_API trn_status trn_sampson_distances(const double F[9], size_t n, const double *xa, size_t stride_a,
                                         const double *xb, size_t stride_b, double *d);

/** @brief Options of ::trn_fundamental_estimate; ::trn_fundamental_options_init sets the defaults. */
typedef struct trn_fundamental_options {
    double threshold;    /**< inlier threshold on the absolute Sampson distance, px; 1.5 */
    double confidence;   /**< RANSAC's adaptive stopping confidence, in (0, 1); 0.999 */
    int max_iterations;  /**< RANSAC samples at most; 2000 (0: no RANSAC, all pairs are inliers) */
    int refine;          /**< 1: LM on the inliers' Sampson distances (rank 2 kept); 1 */
    uint64_t seed;       /**< RANSAC's random generator; 0 */
} trn_fundamental_options;

/** @brief The defaults documented in ::trn_fundamental_options. */
TRN_API void trn_fundamental_options_init(trn_fundamental_options *options);

/**
 * @brief Robust F^{ab}: normalised eight-point inside RANSAC, refined by LM on the Sampson error.
 *
 * RANSAC draws eight pairs, fits ::trn_fundamental_8point and counts the pairs with
 * abs(Sampson distance) <= threshold, until the adaptive bound for `confidence` or
 * max_iterations; the best model is refitted on its inliers, then (refine) the sum of
 * squared Sampson distances of the inliers is minimised by ::trn_lm_solve over the nine
 * entries, each step projected back to rank 2 and unit norm (a retraction), and the
 * inliers are counted again.
 * @param F        out: F^{ab}, unit Frobenius norm, largest-magnitude entry positive.
 * @param inliers  out (may be NULL): n flags.
 * @param inlier_count out (may be NULL).
 * @param rms      out (may be NULL): RMS Sampson distance of the inliers, px.
 * @return as ::trn_fundamental_8point; ::TRN_ERR_INVALID_ARGUMENT for bad options;
 *         ::TRN_ERR_DEGENERATE when no sample gives a model with 8 inliers.
 */
TRN_API trn_status trn_fundamental_estimate(size_t n, const double *xa, size_t stride_a,
                                            const double *xb, size_t stride_b, const trn_fundamental_options *options,
                                            double F[9],
                                            unsigned char *inliers, size_t *inlier_count, double *rms);

/**
 * @brief Torr's GRIC score of F^{ab} on n pairs (CDKS §2.2: drop the least reliable F of a triplet).
 *
 * GRIC = sum_i min(e_i² / sigma², 2 (r - d)) + n d ln(r) + k ln(r n), with e_i the Sampson
 * distances, r = 4 (two image points), d = 3 (the dimension of the F variety), k = 7 (the
 * parameters of F). Lower is better.
 * @param sigma  the noise level, px (> 0).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_INVALID_ARGUMENT (sigma not positive, n = 0); the errors of ::trn_sampson_distances.
 */
TRN_API trn_status trn_fundamental_gric(const double F[9], size_t n, const double *xa, size_t stride_a,
                                        const double *xb, size_t stride_b, double sigma, double *gric);

/* ------------------------------------------------------------------------------------
 * The 4-vector parameterisation of a triplet (CDKS Prop. 1, Eq. 2-3, 5, 9)
 * ---------------------------------------------------------------------------------- */

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_TWO_VIEW_H */
