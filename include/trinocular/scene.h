/**
 * @file trinocular/scene.h
 * @brief Synthetic three-view scenes with ground truth, from a seed (for tests,
 *        examples, benchmarks and the paper's experiments, PHT §4 and Fig. 6).
 *
 * Cameras P_j = K_j R_j [I | -C_j] look at the origin from about `distance` away;
 * K_j has focal length `focal` (±2% per camera), square pixels, zero skew and the
 * principal point at the image centre (±1%). Non-collinear centres are random points
 * of a sphere of radius `distance` within `baseline` of each other; collinear centres
 * are C_0 + t_j d for one random direction d and t = (-1, 0, 1.3) `baseline`/2.
 * Scene points are uniform in a ball of radius `radius` about the origin; a
 * non-negative `slab` keeps them within that distance of the trifocal plane instead
 * (non-collinear only). Gaussian noise of standard deviation `noise` px is added to
 * the image coordinates. The same seed gives the same scene with the same C library.
 */
#ifndef TRINOCULAR_SCENE_H
#define TRINOCULAR_SCENE_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Scene parameters; ::trn_scene_options_init sets the defaults written beside each field. */
typedef struct trn_scene_options {
    int collinear;   /**< 0: pinholes in general position (default); 1: collinear pinholes */
    double focal;    /**< focal length in px: 500 */
    double width;    /**< image width in px: 500 (the principal point is at the centre) */
    double height;   /**< image height in px: 500 */
    double distance; /**< distance of the cameras from the origin: 10 */
    double baseline; /**< spread of the camera centres: 3 */
    double radius;   /**< radius of the ball of scene points: 2 */
    double slab;     /**< < 0 (default -1): no slab; >= 0: |distance to the trifocal plane| <= slab */
    double noise;    /**< standard deviation of the image noise in px: 0 */
} trn_scene_options;

/** @brief The defaults documented in ::trn_scene_options. */
TRN_API void trn_scene_options_init(trn_scene_options *options);

/**
 * @brief Generate cameras, n scene points and their n image triplets.
 * @param options NULL for the defaults.
 * @param seed    the random seed.
 * @param n       number of points (>= 1).
 * @param P       out: 36 doubles, the three 3x4 cameras.
 * @param points  out (may be NULL): 4n doubles, homogeneous scene points (w = 1).
 * @param triplets out: 6n doubles, rows x1 y1 x2 y2 x3 y3 in px, noise included.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for n < 1 or options
 *         out of range (non-positive sizes, radius >= distance, a slab with collinear
 *         pinholes, negative noise).
 */
TRN_API trn_status trn_scene_generate(const trn_scene_options *options, uint64_t seed, size_t n, double P[36],
                                      double *points, double *triplets);

#ifdef __cplusplus
}
#endif

#endif
