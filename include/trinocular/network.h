/**
 * @file trinocular/network.h
 * @brief Calibrating a network of uncalibrated cameras from its graph of triplets
 *        (Courchay, Dalalyan, Keriven, Sturm, "Camera calibration with linear
 *        programming and loop constraint linearization"; CDKS below).
 *
 * Conventions (../shared/MATH.md, "Network calibration"):
 * - F^{ab} is the fundamental matrix with x_a^T F^{ab} x_b = 0 for image points x_a of
 *   view a and x_b of view b (homogeneous 3-vectors); F^{ba} = (F^{ab})^T.
 * - e^{a,b} is the unit epipole in view b of the centre of camera a: F^{ab} e^{a,b} = 0.
 *   Its sign is canonical: the largest-magnitude entry is positive, so that every
 *   function below builds the same epipole from the same F.
 * - A triplet (i, j, k) has base view i and the two fundamental matrices F^{ij}, F^{ik};
 *   its cameras are affine in a 4-vector gamma = (g0; g1, g2, g3) (CDKS Eq. 3):
 *       P^i = [I | 0],  P^k = [[e^{ik}]x F^{ki} | e^{ik}],
 *       P^j = [e^{ij} g^T - g0 [e^{ij}]x F^{ji} | e^{ij}],   g = (g1, g2, g3).
 * Matrices are row-major (3x3 double[9], 3x4 double[12], 4x4 double[16]).
 */
#ifndef TRINOCULAR_NETWORK_H
#define TRINOCULAR_NETWORK_H

#include "trinocular/common.h"

#include <stddef.h>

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

/* ------------------------------------------------------------------------------------
 * The 4-vector parameterisation of a triplet (CDKS Prop. 1, Eq. 2-3, 5, 9)
 * ---------------------------------------------------------------------------------- */

/**
 * @brief The cameras of the triplet (i, j, k) for a 4-vector gamma (CDKS Eq. 3).
 *
 * Every entry is affine in gamma; for every gamma the pair (P^i, P^j) has the
 * fundamental matrix F^{ij} and (P^i, P^k) has F^{ik} (tested).
 * @param F_ij, F_ik  the triplet's two fundamental matrices (rank 2).
 * @param gamma       (g0, g1, g2, g3).
 * @param P           out: 36 doubles, P^i, P^j, P^k (3x4 each).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; the errors of
 *         ::trn_fundamental_epipoles.
 */
TRN_API trn_status trn_triplet_cameras(const double F_ij[9], const double F_ik[9], const double gamma[4],
                                       double P[36]);

/**
 * @brief The trifocal tensor of the triplet (CDKS Eq. 2, re-derived).
 *
 * T_t = a_t b_4^T - a_4 b_t^T (t = 1, 2, 3) for P^i = [I|0], P^j = [a_1 a_2 a_3 a_4],
 * P^k = [b_1 b_2 b_3 b_4] of ::trn_triplet_cameras, so that a point x_i and lines l_j,
 * l_k through its correspondents satisfy l_j^T (sum_t x_i[t] T_t) l_k = 0 (Eq. 1).
 * Eq. 2 as printed writes T_t = A_t^{ij} [[0,0,0],[0,0,g0],[0,1,g_t]] (A_t^{ik})^T with
 * A_t = [F_t^T, F_t^T x e] (a 3x2 matrix: a column is missing in the text); this
 * function uses the camera form, which Prop. 1's proof shows is equivalent.
 * @param T out: 27 doubles, T_1, T_2, T_3 (3x3 each, row-major).
 * @return as ::trn_triplet_cameras.
 */
TRN_API trn_status trn_triplet_trifocal(const double F_ij[9], const double F_ik[9], const double gamma[4],
                                        double T[27]);

/**
 * @brief The rows of M gamma = m (CDKS Eq. 9) given by n three-view correspondences.
 *
 * Each correspondence (x_i, x_j, x_k) (pixel or normalised coordinates, the same frame as
 * the F's) gives four equations l_j^T (sum_t x_i[t] T_t(gamma)) l_k = 0 with l_j, l_k
 * the vertical and horizontal lines through x_j and x_k (Eq. 1); each is affine in gamma.
 * Row r of M is M + 4r, and m[r] its right-hand side.
 * @param x  correspondence p at x + p*stride as (x_i, y_i, x_j, y_j, x_k, y_k); stride >= 6.
 * @param M  out: 4n x 4 row-major.   @param m out: 4n.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         the errors of ::trn_fundamental_epipoles.
 */
TRN_API trn_status trn_triplet_system(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                                      size_t stride, double *M, double *m);

/**
 * @brief Least-squares gamma of a triplet from n >= 4 correspondences (CDKS §2.2.1).
 *
 * Solves min ‖M gamma - m‖ (::trn_triplet_system) by a QR factorisation (LAPACKE dgels),
 * after scaling each row to unit norm.
 * @param gamma out.   @param rms out (may be NULL): RMS of the row-normalised residual.
 * @return ::TRN_OK; the errors of ::trn_triplet_system; ::TRN_ERR_TOO_FEW_POINTS (n < 4);
 *         ::TRN_ERR_DEGENERATE if M is rank deficient (reciprocal condition below 1e-12);
 *         ::TRN_ERR_NO_MEMORY; ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_triplet_gamma(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                                     size_t stride, double gamma[4], double *rms);

/**
 * @brief The homography between adjacent triplets A = (i, j, k) and B = (k, i, l) (CDKS Eq. 5).
 *
 * The two triplets share F^{ik}. With P_A the cameras of A and P_B those of B,
 * P_A^i H = P_B^i and P_A^k H ≅ P_B^k (= [I|0]): H maps B's frame to A's. Re-derived
 * from Eq. 31-33 of Appendix B:
 *     H = [ e^{ki} g^T - g0 [e^{ki}]x F^{ik}   e^{ki} ]
 *         [ g0 lambda (e^{ik})^T               0      ],
 *     lambda = -1/2 tr([e^{ik}]x F^{ki} [e^{ki}]x F^{ik}),
 * with (g0, g) = gamma_B. Eq. 5 as printed has lambda (e^{ik})^T in the last row: the
 * factor g0 is missing (without it the product around a noiseless loop is not a
 * multiple of I unless every g0 = 1; tested). H is affine in gamma_B and does not
 * depend on gamma_A.
 * @param F_ik     the shared fundamental matrix, F^{ik} of A (= F^{ik} of B's j-role).
 * @param gamma_B  the 4-vector of B.
 * @param H        out: 4x4 row-major.
 * @param dH       out (may be NULL): 64 doubles, dH/dgamma_a for a = 0..3 (H is affine:
 *                 H(gamma) = H(0) + sum_a gamma_a dH_a).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; the errors of
 *         ::trn_fundamental_epipoles.
 */
TRN_API trn_status trn_triplet_homography(const double F_ik[9], const double gamma_B[4], double H[16],
                                          double dH[64]);

/* ------------------------------------------------------------------------------------
 * Loops of triplets (CDKS Eq. 7-8, Prop. 2, Eq. 14, 18)
 * ---------------------------------------------------------------------------------- */

/**
 * @brief The 15 loop constraints of a loop of n >= 2 triplets and their gradients (CDKS Eq. 7-8).
 *
 * With H_v the homography (::trn_triplet_homography) from node v+1's frame to node v's
 * (indices mod n), the product P = H_0 H_1 ... H_{n-1} is a multiple of I on a consistent
 * loop. The constraints are f = P / tau - I with tau = tr(P) / 4, all entries but the
 * last diagonal one (which is minus the sum of the other three): 12 off-diagonal entries
 * row by row, then the diagonal entries 1, 2, 3. f is invariant to the scale of each H_v.
 * @param n   nodes in the loop.
 * @param F   n shared fundamental matrices: F + 9v is F^{ik} of node v (shared with node v+1).
 * @param gamma 4n: gamma + 4v is node v's 4-vector (node v+1's is used by H_v).
 * @param f   out: 15.
 * @param grad out (may be NULL): 15 x 4n row-major, df/dgamma.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (n < 2);
 *         ::TRN_ERR_NONFINITE; ::TRN_ERR_DEGENERATE if tr(P) vanishes (relative to ‖P‖,
 *         below 1e-12); the errors of ::trn_fundamental_epipoles; ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_loop_constraints(size_t n, const double *F, const double *gamma, double f[15],
                                        double *grad);

/**
 * @brief Loop-closure error (CDKS Fig. 6): ‖P / tau - I‖_F of the loop's normalised product.
 * @return as ::trn_loop_constraints (without grad).
 */
TRN_API trn_status trn_loop_closure_error(size_t n, const double *F, const double *gamma, double *error);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_NETWORK_H */
