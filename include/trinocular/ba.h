/**
 * @file trinocular/ba.h
 * @brief Projective bundle adjustment of three cameras (PHT Eq. 15 minimised over the
 *        cameras and the points), the comparator of the paper's §4.
 *
 * Variable projection: the cost is a function of the 36 camera entries alone, each point
 * being optimally triangulated (trinocular/triangulate.h) at every evaluation, starting
 * from where it was at the previous one; LM
 * (::trn_lm_solve, fused path) runs on the reduced normal equations, the Schur complement
 * S = sum_k (U_k - W_k V_k^-1 W_k^T) of the 3x3 point blocks V_k (tangent of the sphere)
 * and the reduced gradient. Time and memory are linear in n; nothing of size n x n or
 * 3n x 3n is formed. The gauge (15 projective + 3 camera scales) is left to LM's damping.
 */
#ifndef TRINOCULAR_BA_H
#define TRINOCULAR_BA_H

#include "trinocular/common.h"
#include "trinocular/lm.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Refine cameras by bundle adjustment on n pixel triplets.
 * @param cameras_in  36 doubles, the start (three row-major 3x4, rank 3).
 * @param lm          LM options (NULL: ::trn_lm_options_init with max_iterations 100 and
 *                    function_tolerance 1e-10).
 * @param cameras_out out: 36 doubles, each camera unit Frobenius norm (may be cameras_in).
 * @param points      out (may be NULL): 4n doubles, the optimal points of cameras_out.
 * @param rms         out (may be NULL): the geometric error (::trn_geometric_error) at the end, px.
 * @param report      out (may be NULL): the LM report (cost = 1/2 sum of squared px distances).
 * @return ::TRN_OK; the errors of ::trn_triangulate (NULL, stride, non-finite, degenerate
 *         camera, n = 0); ::TRN_ERR_TOO_FEW_POINTS for n < 7 (fewer residuals than the 18
 *         dof); ::TRN_ERR_DEGENERATE if a point projects at infinity at the start or end;
 *         ::TRN_ERR_INVALID_ARGUMENT for bad LM options; ::TRN_ERR_NO_MEMORY (4n doubles).
 */
TRN_API trn_status trn_bundle_adjust(const double cameras_in[36], size_t n, const double *triplets, size_t stride,
                                     const trn_lm_options *lm, double cameras_out[36], double *points, double *rms,
                                     trn_lm_report *report);

/**
 * @brief ::trn_bundle_adjust's problem through Ceres (the second backend): the same cost
 *        (1/2 sum of squared px distances over the 3n image points) over the three cameras
 *        and the n points, each on its unit sphere (SphereManifold<12> / <4>), Ceres'
 *        Levenberg-Marquardt with DENSE_SCHUR on one thread, the points started by
 *        ::trn_triangulate. Same arguments, conventions and outputs as ::trn_bundle_adjust
 *        (cameras unit norm, largest entry positive; points and rms from one final
 *        triangulation); report from Ceres' summary (iterations, successful steps,
 *        evaluations, costs; termination mapped onto ::trn_lm_termination; final_damping
 *        is 1 / Ceres' trust-region radius).
 *
 * Defined in **libtrinocular_ceres**, a separate shared library built only when Ceres is
 * found (link it beside libtrinocular; libtrinocular itself has no C++ dependency). From
 * the same start the final costs agree with ::trn_bundle_adjust's to 1e-8 relative
 * (tests/test_ba_ceres.c). Python: `bundle_adjust(..., backend='ceres')`.
 * @return as ::trn_bundle_adjust; ::TRN_ERR_DEGENERATE also when Ceres returns no usable
 *         solution; ::TRN_ERR_NO_MEMORY when Ceres cannot allocate.
 */
TRN_API trn_status trn_bundle_adjust_ceres(const double cameras_in[36], size_t n, const double *triplets,
                                           size_t stride, const trn_lm_options *lm, double cameras_out[36],
                                           double *points, double *rms, trn_lm_report *report);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_BA_H */
