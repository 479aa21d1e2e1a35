/**
 * @file trinocular/ba.h
 * @brief Projective bundle adjustment of three cameras (PHT Eq. 15 minimised over the
 *        cameras and the points), the comparator of the paper's §4.
 *
 * The joint problem over the cameras and the points, solved as Ceres' DENSE_SCHUR solves
 * it but with the points eliminated in closed form: LM (::trn_lm_solve, fused path) runs
 * on the reduced camera system (36 x 36; the 3 camera scales are fixed by a step onto each
 * camera's unit sphere, the 15 projective gauge freedoms are left to LM's damping), in the
 * estimator's normalised image frame with the residuals weighed back to pixels. Each
 * point's 4x4 block (its sphere's tangent) is inverted in closed form and its contribution
 * to the reduced system has the Kronecker form M (x) X X^T (a 9x9 M per point), so that one
 * pass over the points accumulates the whole system with 450 multiply-adds per point; the
 * points follow every camera step by back-substitution (Gauss-Newton in the points). Time
 * and memory are linear in n (48 doubles per point); nothing of size n x n or 3n x 3n is
 * formed and nothing is allocated per iteration.
 */
#ifndef TRINOCULAR_BA_H
#define TRINOCULAR_BA_H

#include "trinocular/common.h"
#include "trinocular/lm.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief The LM options ::trn_bundle_adjust, ::trn_bundle_adjust_points and
 *        ::trn_bundle_adjust_ceres use when given NULL: ::trn_lm_options_init with
 *        max_iterations 100 and function_tolerance 1e-10.
 */
TRN_API void trn_bundle_adjust_options_init(trn_lm_options *o);

/**
 * @brief Refine cameras by bundle adjustment on n pixel triplets (PHT Eq. 15 minimised over
 *        the three cameras and the n points), the points started at their linear (DLT)
 *        triangulation in the normalised frame.
 * @param cameras_in  36 doubles, the start (three row-major 3x4, rank 3).
 * @param lm          LM options (NULL: ::trn_bundle_adjust_options_init's).
 * @param cameras_out out: 36 doubles, each camera unit Frobenius norm, largest entry
 *                    positive (may be cameras_in).
 * @param points      out (may be NULL): 4n doubles, the adjusted points (unit, largest entry
 *                    positive); at convergence the optimal points of cameras_out
 *                    (::trn_triangulate's, to the tolerance).
 * @param rms         out (may be NULL): sqrt(sum of squared px distances / 3n) of those
 *                    points, the geometric error (::trn_geometric_error) at convergence.
 * @param report      out (may be NULL): the LM report (cost = 1/2 sum of squared px distances).
 * @return ::TRN_OK; the errors of ::trn_triangulate (NULL, stride, non-finite, degenerate
 *         camera, n = 0); ::TRN_ERR_TOO_FEW_POINTS for n < 7 (fewer residuals than the 18
 *         dof); ::TRN_ERR_DEGENERATE if a point projects at infinity (or is not fixed by its
 *         three rays) at the start or end, or all points of an image coincide;
 *         ::TRN_ERR_INVALID_ARGUMENT for bad LM options; ::TRN_ERR_NO_MEMORY (48n doubles).
 */
TRN_API trn_status trn_bundle_adjust(const double cameras_in[36], size_t n, const double *triplets, size_t stride,
                                     const trn_lm_options *lm, double cameras_out[36], double *points, double *rms,
                                     trn_lm_report *report);

/**
 * @brief ::trn_bundle_adjust from given start points: points_in (4n doubles, homogeneous,
 *        each non-zero; NULL: the DLT points) instead of the DLT's, so that another solver
 *        (a Ceres program, bench/ceres_ba.cc) can start from exactly the same cameras and
 *        points. Same outputs and errors, and ::TRN_ERR_NONFINITE for a non-finite start
 *        point, ::TRN_ERR_DEGENERATE for a zero one.
 */
TRN_API trn_status trn_bundle_adjust_points(const double cameras_in[36], const double *points_in, size_t n,
                                            const double *triplets, size_t stride, const trn_lm_options *lm,
                                            double cameras_out[36], double *points, double *rms,
                                            trn_lm_report *report);

/**
 * @brief ::trn_bundle_adjust's problem through Ceres (the second backend): the same cost
 *        (1/2 sum of squared px distances over the 3n image points) over the three cameras
 *        and the n points, each on its unit sphere (SphereManifold<12> / <4>), autodiff, in
 *        pixels, Ceres' Levenberg-Marquardt with DENSE_SCHUR and the points in the first
 *        elimination group, on one thread, from the same start as ::trn_bundle_adjust (the
 *        linear points of ::trn_triangulate_linear), as Ceres users configure it (within
 *        0.91-1.07x of a plain Ceres program, docs/speed.md). Same arguments, conventions
 *        and outputs as ::trn_bundle_adjust (cameras unit norm, largest entry positive;
 *        points Ceres' own, rms from them); report from Ceres' summary (iterations, successful steps,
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
