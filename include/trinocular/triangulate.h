/**
 * @file trinocular/triangulate.h
 * @brief Optimal three-view triangulation and the geometric distance error of PHT Eq. 15.
 *
 * For given cameras, each triplet's point is the minimiser of its reprojection error
 * (the sum of the three squared image distances): a linear (DLT) start, then
 * Levenberg–Marquardt (::trn_lm_solve) on the unit sphere of homogeneous points, three
 * tangent variables. Its minimum is the triplet's term delta(u1, u2, u3 | cameras) of
 * Eq. 15: the squared distance to the nearest exactly corresponding triplet.
 */
#ifndef TRINOCULAR_TRIANGULATE_H
#define TRINOCULAR_TRIANGULATE_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Triangulate n triplets (x1 y1 x2 y2 x3 y3 px, rows `stride` doubles apart).
 * @param cameras three row-major 3x4 matrices (36 doubles), each of rank 3.
 * @param points  out: 4n doubles, homogeneous, unit norm, largest-magnitude entry positive.
 * @param delta   out (may be NULL): n doubles, the triplet's Eq. 15 term in px^2 (the sum of
 *                its three squared reprojection distances at the point); +INFINITY when the
 *                point found lies on a camera's focal plane (it projects at infinity).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE (stride < 6);
 *         ::TRN_ERR_NONFINITE (cameras or triplets); ::TRN_ERR_DEGENERATE (a camera of rank
 *         < 3: s3 / s1 < 1e-12); ::TRN_ERR_TOO_FEW_POINTS for n = 0. Outputs untouched on error.
 */
TRN_API trn_status trn_triangulate(const double cameras[36], size_t n, const double *triplets, size_t stride,
                                   double *points, double *delta);

/**
 * @brief The linear (DLT) point of each triplet, in the estimator's normalised image frame
 *        (each image centred on its points, one common scale; the rows of each point's 6x4
 *        system scaled to unit norm): the start of ::trn_bundle_adjust and of its Ceres
 *        backend. Exact on noiseless data; not the optimum of Eq. 15 (::trn_triangulate).
 * @param points out: 4n doubles, unit norm, largest-magnitude entry positive.
 * @return as ::trn_triangulate, and ::TRN_ERR_DEGENERATE when all points of an image coincide.
 */
TRN_API trn_status trn_triangulate_linear(const double cameras[36], size_t n, const double *triplets, size_t stride,
                                          double *points);

/**
 * @brief The geometric distance error of Eq. 15 as an RMS in px: sqrt(sum_k delta_k / 3n),
 *        the root mean square distance of each image point to its optimally corresponding
 *        one, and per view j sqrt(sum_k d_jk^2 / n).
 * @param rms      out: over all 3n image points.
 * @param per_view out (may be NULL): 3 doubles.
 * @return as ::trn_triangulate, and ::TRN_ERR_DEGENERATE if a point projects at infinity.
 */
TRN_API trn_status trn_geometric_error(const double cameras[36], size_t n, const double *triplets, size_t stride,
                                       double *rms, double per_view[3]);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_TRIANGULATE_H */
