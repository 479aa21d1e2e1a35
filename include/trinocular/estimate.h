/**
 * @file trinocular/estimate.h
 * @brief Estimating three cameras from point triplets (PHT §4). So far: the linear
 *        initialisation. The estimator proper (six-point solver, RANSAC, refinement by
 *        Levenberg–Marquardt on the epipolar and trinocular-epipolar errors) is the
 *        subject of the estimator issue and not built yet.
 */
#ifndef TRINOCULAR_ESTIMATE_H
#define TRINOCULAR_ESTIMATE_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * @brief Cameras from the normalised linear trifocal tensor: Hartley & Zisserman Alg. 16.1
 *        (each image moved to centroid 0 and mean distance sqrt(2); the 9 incidence
 *        equations [x']x (sum_i x^i T_i) [x'']x = 0 per triplet; the tensor as the
 *        eigenvector of A^T A of the smallest eigenvalue) and Alg. 15.1 (epipoles from the
 *        null vectors of the T_i; P1 = [I | 0], P2 = [T1 e3, T2 e3, T3 e3 | e2],
 *        P3 = [(e3 e3^T - I) T_i^T e2 | e3]), then back to pixels. Algebraic, no
 *        constraint enforced: a start for refinement.
 * @param triplets n pixel rows x1 y1 x2 y2 x3 y3, row k at triplets + k * stride.
 * @param P out: the three 3x4 cameras (36 doubles), pixel frame, unit Frobenius norm,
 *        largest-magnitude entry positive.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_TOO_FEW_POINTS (n < 7); ::TRN_ERR_DEGENERATE when the data do not fix
 *         the tensor (the two smallest eigenvalues of A^T A within 1e-20 of the largest, i.e.
 *         singular values within 1e-10: duplicated triplets, too few distinct points) or a
 *         camera comes out zero; ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_linear_cameras(size_t n, const double *triplets, size_t stride, double P[36]);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_ESTIMATE_H */
