/**
 * @file trinocular/network.h
 * @brief Calibrating a network of uncalibrated cameras from its graph of triplets
 *        (Courchay, Dalalyan, Keriven, Sturm, "Camera calibration with linear
 *        programming and loop constraint linearization"; CDKS below).
 *
 * Conventions (../shared/MATH.md, "Network calibration"): F^{ab} and the epipoles e^{a,b}
 * as in trinocular/two_view.h (included here), and
 * - A triplet (i, j, k) has base view i and the two fundamental matrices F^{ij}, F^{ik};
 *   its cameras are affine in a 4-vector gamma = (g0; g1, g2, g3) (CDKS Eq. 3):
 *       P^i = [I | 0],  P^k = [[e^{ik}]x F^{ki} | e^{ik}],
 *       P^j = [e^{ij} g^T - g0 [e^{ij}]x F^{ji} | e^{ij}],   g = (g1, g2, g3).
 * Matrices are row-major (3x3 double[9], 3x4 double[12], 4x4 double[16]).
 */
#ifndef TRINOCULAR_NETWORK_H
#define TRINOCULAR_NETWORK_H

#include "trinocular/common.h"
#include "trinocular/two_view.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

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
 * @brief One well-conditioned row of Eq. 1 per correspondence: the transfer distance.
 *
 * Eq. 9 with the axis lines (::trn_triplet_system) mixes one informative equation with
 * three that, on a turntable where the epipoles lie near the horizon, are close to
 * epipolar constraints: their coefficients of g vanish while their noise does not, and
 * they bias gamma (docs/network.md). This function uses, for each correspondence, the lines
 * through x_j and x_k perpendicular to their epipolar lines (through e^{ij}, e^{ik}): the
 * only pair whose equation is not implied by F^{ij}, F^{ik}. With gamma_w given, each row
 * is divided by the third coordinate at gamma_w of the point transferred into view j,
 * y = (sum_t x_i[t] T_t) l_k, so that the residual at gamma = gamma_w is the signed
 * distance (in the F's coordinates) of the transferred point from x_j along its epipolar
 * line; without it rows are scaled to unit norm.
 * @param gamma_w  (may be NULL) the 4-vector for the weights.
 * @param M out: n x 4.  @param m out: n.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_DEGENERATE (a point at its epipole, or a transferred point at infinity);
 *         the errors of ::trn_fundamental_epipoles.
 */
TRN_API trn_status trn_triplet_transfer_system(const double F_ij[9], const double F_ik[9], size_t n,
                                               const double *x, size_t stride, const double *gamma_w,
                                               double *M, double *m);

/**
 * @brief gamma minimising the transfer distances of n >= 4 correspondences (iteratively reweighted).
 *
 * Least squares on ::trn_triplet_transfer_system, unweighted, then three passes
 * reweighted at the previous gamma (each pass the linearisation of the transfer
 * distance). The pipeline's per-triplet estimate.
 * @param rms out (may be NULL): RMS transfer distance at gamma (the F's coordinates).
 * @return as ::trn_triplet_gamma.
 */
TRN_API trn_status trn_triplet_gamma_transfer(const double F_ij[9], const double F_ik[9], size_t n,
                                              const double *x, size_t stride, double gamma[4], double *rms);

/**
 * @brief gamma by RANSAC on four correspondences, then ::trn_triplet_gamma_transfer on the inliers (CDKS §2.2.1).
 *
 * Each sample of four correspondences gives gamma by least squares on their transfer rows
 * (::trn_triplet_transfer_system, four equations, four unknowns); a correspondence is an
 * inlier when its transfer distance at that gamma is at most `threshold` (in the F's
 * coordinates). Samples stop at the adaptive bound for `confidence` or after
 * max_iterations; the best sample's inliers are refitted, and the inliers recounted at
 * the refit, until the set settles (at most 10 refits): gamma is the fit on the inliers
 * returned.
 * @param threshold   > 0, the F's units.   @param confidence in (0, 1).
 * @param max_iterations >= 1.   @param seed the sampler's seed.
 * @param inliers out (may be NULL): n flags.   @param inlier_count out (may be NULL).
 * @param rms out (may be NULL): RMS transfer distance of the inliers at gamma.
 * @return as ::trn_triplet_gamma_transfer; ::TRN_ERR_INVALID_ARGUMENT for bad options;
 *         ::TRN_ERR_DEGENERATE when no sample has four inliers.
 */
TRN_API trn_status trn_triplet_gamma_ransac(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                                            size_t stride, double threshold, double confidence, int max_iterations,
                                            uint64_t seed, double gamma[4], unsigned char *inliers,
                                            size_t *inlier_count, double *rms);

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

/**
 * @brief The loop constraints of a loop of n >= 4 triplets as a linear system in the 4-vectors of
 *        four of its nodes, the others held (CDKS Prop. 4-5, Appendix E-F).
 *
 * With every node but the four chosen ones s_0 < s_1 < s_2 < s_3 held at gamma, the loop
 * reduces to four *extended* triplets (Prop. 4): triplet q has base view s_q + 1 and the
 * views s_{q-1} + 1, s_{q+1} + 1 (the views are numbered as in ::trn_loop_constraints:
 * node v has base view v + 1 and views v, v + 2); their fundamental matrices depend only on
 * the held nodes, and each one's 4-vector is affine in gamma_{s_q}. On such a loop of four
 * triplets the 15 loop constraints are linear (Prop. 5). This function writes them as
 * C Gamma = d with Gamma = (gamma_{s_0}, ..., gamma_{s_3}) (the chosen nodes' own 4-vectors),
 * re-derived as follows (docs/network.md, "The second approach"):
 * - Prop. 3: F^{jk} / g0 of a triplet is affine in its gamma. Triplets q and q + 2 give the
 *   same F of views s_{q-1} + 1 and s_{q+1} + 1; both are scaled so that u^T F v = 1, v the
 *   epipole e^{ik} of q and u that of q + 2 (an entry neither gamma moves: Eq. 62): 2 x 9
 *   equations of rank 14.
 * - Appendix F, Eq. 63-74: the camera of extended triplet 3's base view in triplet 1's frame,
 *   through triplet 0 and through triplet 2, after [e^{ij}_0]x, is affine in gamma^ext_1 and
 *   in gamma^ext_2, up to one scale fixed by the last columns: 12 equations, raising the
 *   rank to 15.
 * The 30 rows are scaled to unit norm and reduced through their SVD to the 15 x 16 system
 * C = S_15 V_15^T, d = U_15^T d_30 (full rank). The solutions form the line
 * solution + t null_vector, on which every Gamma closes the loop exactly (tested:
 * ::trn_loop_closure_error below 1e-10 along the line).
 * @param n      nodes in the loop (>= 4).
 * @param F      n shared fundamental matrices, as ::trn_loop_constraints.
 * @param gamma  4n: every node's 4-vector (the chosen ones' are not used).
 * @param nodes  the four chosen nodes, distinct, in 0..n-1, any order (used sorted).
 * @param C      out: 15 x 16 row-major.   @param d out: 15.
 * @param solution     out (may be NULL): 16, the minimum-norm solution.
 * @param null_vector  out (may be NULL): 16, unit, the null vector of C.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (n < 4, a node out of
 *         range or repeated); ::TRN_ERR_NONFINITE; ::TRN_ERR_DEGENERATE (an extended triplet
 *         without a frame, or a system of rank below 15: 15th singular value under 1e-9 of
 *         the first); the errors of ::trn_fundamental_epipoles; ::TRN_ERR_NO_MEMORY;
 *         ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_loop_linear_system(size_t n, const double *F, const double *gamma, const int nodes[4],
                                          double C[240], double d[15], double solution[16], double null_vector[16]);

/** @brief Options of ::trn_loop_alternating; ::trn_loop_alternating_options_init sets the defaults. */
typedef struct trn_loop_alternating_options {
    double K;           /**< the step divisor of Algorithm 1, in (1, 20); 19 (the choice: docs/network.md) */
    int max_iterations; /**< at most; 20000 */
} trn_loop_alternating_options;

/** @brief The defaults documented in ::trn_loop_alternating_options. */
TRN_API void trn_loop_alternating_options_init(trn_loop_alternating_options *options);

/** @brief What ::trn_loop_alternating did. */
typedef struct trn_loop_alternating_report {
    int iterations;        /**< iterations run */
    int converged;         /**< 1: the last step was a full one (beta = 1): the loop closes */
    double error_initial;  /**< ‖W (M Gamma - m)‖_2 at the start */
    double error_final;    /**< at the end */
    double closure_initial; /**< ::trn_loop_closure_error at the start */
    double closure_final;   /**< at the end */
    double seconds;        /**< wall time */
} trn_loop_alternating_report;

/**
 * @brief Alternating linear minimisation of the triplets' fit under the loop constraints (CDKS §4, Algorithm 1).
 *
 * Each iteration takes the four nodes of smallest E_v = ‖W_v (M_v gamma_v - m_v)‖ /
 * ‖W_v (M_v gamma_v^init - m_v)‖, builds their linear system (::trn_loop_linear_system),
 * takes on its line of solutions Gamma_s the point minimising ‖W (M Gamma - m)‖_2 (the rows
 * of the four nodes), and moves Gamma towards it by beta = min(1, ‖Gamma‖ /
 * (‖Gamma - Gamma_s‖ K n)); it stops after the first full step (beta = 1), where the loop
 * constraints hold exactly. A choice whose system is degenerate is replaced by the next
 * node in order of E. The per-node normal equations are formed once; an iteration costs
 * O(n) 4 x 4 products (the extended triplets) and one 30 x 16 SVD.
 * @param n      nodes (>= 4).   @param F as ::trn_loop_constraints.
 * @param R      rows of the triplets' linear systems (e.g. ::trn_triplet_transfer_system).
 * @param node   R: the node of each row.   @param M R x 4.   @param m R.
 * @param w      R row weights (may be NULL: all 1).
 * @param gamma  in: 4n, the start (each node's own fit); out: the result.
 * @param report out (may be NULL).
 * @return ::TRN_OK (also when max_iterations ran out: report->converged = 0);
 *         ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (K outside (1, 20), n < 4,
 *         max_iterations < 0, a row's node out of range); ::TRN_ERR_NONFINITE (also a
 *         negative weight); the errors of ::trn_loop_linear_system when no choice of four
 *         nodes gives a system; ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_loop_alternating(size_t n, const double *F, size_t R,
                                        const int *node, const double *M, const double *m, const double *w,
                                        const trn_loop_alternating_options *options, double *gamma,
                                        trn_loop_alternating_report *report);

/* ------------------------------------------------------------------------------------
 * The pipeline on an ordered sequence of views (CDKS §3)
 * ---------------------------------------------------------------------------------- */

/** @brief How the loop constraints are handled. */
typedef enum trn_network_approach {
    TRN_NETWORK_NONE = 0, /**< no loop constraints: least-squares gammas, then registration */
    /** sequential LP on the linearised loop constraints (CDKS §3.1-3.2, GLPK). The first
     *  LP starts from the per-triplet L1 fits' optimal bases; the environment variable
     *  TRINOCULAR_LP_COLD_START=1 makes it start from GLPK's own basis instead (the same
     *  iterates, 10x slower: bench_network's lp-cold row, docs/network.md). */
    TRN_NETWORK_LP = 1,
    /** alternating linear minimisation (CDKS §4, Algorithm 1: ::trn_loop_alternating) on the
     *  weighted transfer rows (L2), from the per-triplet fits; needs no LP solver. Requires
     *  camera centres that are not coplanar (a turntable at one height is degenerate for it:
     *  ::trn_loop_linear_system) */
    TRN_NETWORK_ALTERNATING = 2
} trn_network_approach;

/** @brief How the triplets' frames are brought into one (CDKS §3.3). */
typedef enum trn_network_registration {
    TRN_REGISTRATION_SVD = 0,  /**< Prop. 2 / Eq. 14: every link weighted, the loop's error spread (a ring) */
    TRN_REGISTRATION_CHAIN = 1 /**< the naive chain from the last triplet, the closing link ignored: the drift
                                    the paper's Fig. 1 shows, for comparison */
} trn_network_registration;

/** @brief Options of ::trn_network_calibrate; ::trn_network_options_init sets the defaults. */
typedef struct trn_network_options {
    int approach;           /**< ::trn_network_approach; TRN_NETWORK_ALTERNATING */
    int closed;             /**< 1: the views form a ring (view m-1 meets view 0); 1 */
    int max_correspondences; /**< per triplet, the ones most compatible with the two F's; 50 (0: all) */
    double lp_epsilon;      /**< initial epsilon of Eq. 11; 1e-6 (multiplied by 10 while the LP is infeasible, up to 1e-1) */
    int lp_max_iterations;  /**< sequential LP iterations; 20 */
    double lp_step_bound;   /**< max |Gamma - Gamma_k| per entry and iteration, 0 = none; 0 */
    int weighted;           /**< 1: per-triplet weights 1/sigma_v (CDKS §3.2); 1 */
    int final_ba;           /**< max iterations of the final ::trn_network_bundle_adjust, 0 = none;
                                 ::TRN_NETWORK_FINAL_BA */
    double fundamental_threshold; /**< px: the inlier threshold of ::trn_fundamental_estimate; 1.5 */
    int registration;       /**< ::trn_network_registration; TRN_REGISTRATION_SVD */
    double alt_k;           /**< K of Algorithm 1 (TRN_NETWORK_ALTERNATING), in (1, 20); 19 */
    int alt_max_iterations; /**< its iterations at most; 20000 */
    double gamma_ransac_threshold; /**< px: > 0 fits each gamma by RANSAC on four correspondences first
                                        (::trn_triplet_gamma_ransac, transfer distance in view j), 0 = least
                                        squares on the most compatible correspondences only; 2 */
    double outlier_threshold; /**< px: > 0 removes, before the final bundle adjustment, the observations
                                   that no point triangulated from two of the track's views reprojects
                                   within it (wrong matches; report->outliers); the RMSEs are then over
                                   what is kept; 0 = keep all; 4 */
    /* large rings (docs/network.md, "At scale"): */
    int segment_views;     /**< views per segment, >= 4 (::TRN_NETWORK_SEGMENT_VIEWS) */
    int segment_threshold; /**< a closed ring of more views than this is calibrated by overlapping segments
                                (see ::trn_network_calibrate); 0 = never; ::TRN_NETWORK_SEGMENT_THRESHOLD */
    int threads;           /**< threads for the segments, 0 = the online cores; the cameras do not
                                depend on it; 0 */
} trn_network_options;

/** @brief The defaults documented in ::trn_network_options. */
TRN_API void trn_network_options_init(trn_network_options *options);

/** @brief What ::trn_network_calibrate did and measured. */
typedef struct trn_network_report {
    int triplets;              /**< nodes of the graph of triplets */
    int loops;                 /**< independent loops (0 or 1 for a sequence) */
    double closure_initial;    /**< loop-closure error (::trn_loop_closure_error) of the least-squares gammas */
    double closure_final;      /**< after the loop-constraint solver */
    int lp_iterations;         /**< sequential LP iterations run */
    int alt_iterations;        /**< alternating iterations run (TRN_NETWORK_ALTERNATING) */
    int alt_converged;         /**< 1 when they ended on a full step (the loop closes) */
    double lp_epsilon;         /**< the epsilon of the last LP */
    double algebraic_initial;  /**< ‖M Gamma - m‖_1 / rows (weighted rows), least squares */
    double algebraic_final;    /**< the same after the solver */
    double rmse;               /**< reprojection RMSE (px) of the tracks triangulated with the cameras of Eq. 18 */
    double rmse_ba;            /**< after the final bundle adjustment (= rmse without it) */
    int ba_iterations;         /**< its iterations */
    int loops_registered;      /**< ::trn_network_calibrate_graph: loops registered (Eq. 15-16); 0 otherwise */
    int outliers;              /**< observations removed as wrong matches before the final BA (outlier_threshold) */
    int components_calibrated; /**< ::trn_network_calibrate_graph: components calibrated, each in its own frame */
    double seconds_fundamental;  /**< time per phase: F of every pair */
    double seconds_gamma;        /**< the gammas */
    double seconds_loop;         /**< the loop-constraint solver */
    double seconds_registration; /**< registration, cameras and the RMSE */
    double seconds_ba;           /**< the final bundle adjustment */
    /* ::trn_network_calibrate on a ring (closed) that does not close: */
    int ring_open;          /**< 1 when some consecutive triplets lacked data and a chain was calibrated instead */
    int weak_triplets;      /**< consecutive triplets (v, v+1, v+2) with fewer than ::TRN_RING_MIN_TRACKS common
                             *   tracks, or a pair of them with fewer than 8 */
    int first_weak_triplet; /**< the first of them (its view v; 0 when ring_open is 0) */
    int weakest_tracks;     /**< the fewest common tracks among them */
    int chain_first;        /**< the first view of the chain calibrated (views chain_first, chain_first + 1, ... mod m) */
    int chain_views;        /**< its views; the others get zero cameras */
    /* the consensus check after the wrong-match removal (outlier_threshold > 0): */
    double rejected_share;      /**< observations removed over those of the calibrated views (the graph: of
                                 *   its worst component) */
    int inconsistent_views;     /**< calibrated views that lost more than ::TRN_NETWORK_MAX_REJECTED of theirs */
    int worst_view;             /**< the view that lost the largest share (-1: none lost any) */
    double worst_view_rejected; /**< that share */
    /* a large ring by overlapping segments (segment_threshold): */
    int segments;            /**< segments calibrated and registered (0: the ring was calibrated as one) */
    int segments_failed;     /**< segments that could not be calibrated (then segments is 0 and the ring
                                  was calibrated as one) */
    int segment_ba_iterations; /**< the segments' bundle adjustments' iterations, summed */
    double seconds_segments; /**< wall time of the segments' calibrations */
    int segment_stride;      /**< the segments' views are every segment_stride-th view of the ring (1: all);
                                  the others resected */
    int adjusted_first;      /**< 1 when the registered cameras were bundle adjusted on every observation
                                  before the wrong-match removal (a graph's clusters) */
    int ring_order;          /**< 1 when ::trn_network_calibrate_graph found its views in a closed band and
                                  calibrated them as a ring in that order (the ring's fields above are then
                                  in the band's order) */
} trn_network_report;

/** @brief The calibration is refused (::TRN_ERR_NO_CONSENSUS) when the wrong-match removal
 *         takes more than this share of all observations, or of one calibrated view's: the
 *         data do not support it (random tracks: 88% of them; a view registered wrong). */
#define TRN_NETWORK_MAX_REJECTED 0.5

/** @brief Default ::trn_network_options.final_ba: the final bundle adjustment's iterations at
 *         most (it stops earlier on its tolerances; docs/network.md, "At scale"). */
#define TRN_NETWORK_FINAL_BA 200

/** @brief Default views per segment of a large ring (::trn_network_options.segment_views):
 *         consecutive segments share half of them. */
#define TRN_NETWORK_SEGMENT_VIEWS 20

/** @brief Default ::trn_network_options.segment_threshold: rings of more views go by segments. */
#define TRN_NETWORK_SEGMENT_THRESHOLD 120

/** @brief Each segment of a large ring is bundle adjusted for at most this many iterations
 *         (at least final_ba; whatever final_ba, 0 included: registering the segments needs
 *         them at their minimum). */
#define TRN_NETWORK_SEGMENT_BA_ITERATIONS 500

/** @brief The largest stride ::trn_network_calibrate tries for a large ring's segments. */
#define TRN_NETWORK_MAX_STRIDE 4

/** @brief A consecutive triplet of a ring needs this many tracks seen by its three views. */
#define TRN_RING_MIN_TRACKS 8

/**
 * @brief Calibrate an ordered sequence (or ring) of m uncalibrated views from point tracks (CDKS §3).
 *
 * The graph of cameras links consecutive views (and view m-1 to view 0 when closed);
 * its triplets are (v, v+1, v+2) with base view v+1 and the fundamental matrices
 * F^{v+1,v}, F^{v+1,v+2}; consecutive triplets share one F, so the graph of triplets
 * is a chain, or one loop when closed. Steps: per-view normalisation (Hartley);
 * F by ::trn_fundamental_estimate (RANSAC, Sampson LM) on the tracks seen by both views;
 * per triplet, gamma over the correspondences with the smallest Sampson distances (at most
 * max_correspondences): by RANSAC on four correspondences (gamma_ransac_threshold > 0; the
 * least squares of ::trn_triplet_gamma_transfer when fewer than 8 confirm it) or by least
 * squares alone, and sigma_v, the RMS transfer distance with the fit's 4 degrees of freedom
 * taken out; for a ring, the loop constraints: with TRN_NETWORK_ALTERNATING (the default)
 * alternating linear minimisation (::trn_loop_alternating, CDKS §4, on the weighted transfer
 * rows), with TRN_NETWORK_LP the sequential LP of Eq. 11
 * (min sum_v ‖M_v gamma_v - m_v‖_1 / sigma_v subject to the linearised Eq. 7,
 * |f + grad f (Gamma - Gamma_k)| <= epsilon, iterated while max |f| > epsilon, within a
 * box |Gamma - Gamma_k| <= lp_step_bound (by default 0.25 (1 + max |Gamma_k|)), halved
 * while a step would increase the loop-closure error); then homography registration (Prop. 2,
 * Eq. 14: the four eigenvectors of the smallest eigenvalues of the 4n x 4n quadratic
 * form) and the cameras of Eq. 18 (per view, the unit-norm least-squares P over its
 * estimates from every triplet that contains it), mapped back to pixels; then, with
 * outlier_threshold > 0, the wrong matches removed (observations no point triangulated from
 * two of the track's views reprojects within it); finally, unless final_ba is 0, the
 * projective bundle adjustment of ::trn_network_bundle_adjust on what is kept, the removal
 * redone from the adjusted cameras and BA run again when the kept set changed.
 * A ring (closed) whose consecutive triplets do not all share ::TRN_RING_MIN_TRACKS tracks
 * (or whose consecutive pairs do not share 8) does not close: then the longest chain of
 * consecutive triplets that do is calibrated as an open sequence (its views keep their
 * indices; the others get zero cameras), and the report says so (ring_open, the weak
 * triplets, the chain). The VGG Dinosaur's views 35 and 0 share no track: its 36 views are
 * calibrated as the chain 0..35. A closed ring of more than segment_threshold views
 * (::TRN_NETWORK_SEGMENT_THRESHOLD, 120) whose consecutive triplets all have data is
 * calibrated by overlapping segments instead (the loop constraints stop scaling there:
 * Algorithm 1's iterations grow like the square of the views and its four-node systems
 * turn degenerate on a turntable's coplanar centres, docs/network.md): K = ceil(m / s)
 * segments of L = segment_views consecutive views, a new one every s = L / 2 views (the
 * last wrapping onto the first), each calibrated as an open sequence by the steps above and
 * bundle adjusted (at most ::TRN_NETWORK_SEGMENT_BA_ITERATIONS), on `threads` threads;
 * consecutive segments related by the change of frame of the cameras they share (CDKS
 * Eq. 15-16 on cameras, each segment's frame whitened first), the K frames registered
 * around the ring by Prop. 2 / Eq. 14 (links weighted by the segments' RMSE), each view's
 * camera Eq. 18 over the segments holding it; then the wrong-match removal and the final
 * bundle adjustment of the whole ring as above (report->segments; when a segment cannot be
 * calibrated the ring is calibrated as one, report->segments_failed). A chain that leaves views out (a view that sees nothing,
 * two unrelated scenes in one file) is a partial result: its cameras are written (the
 * others zero), the report too, and the status is ::TRN_ERR_DISCONNECTED.
 * @param m       views (>= 3; >= 4 when closed).
 * @param n       tracks.
 * @param tracks  n x m x 2 pixel coordinates, track t view v at tracks + 2 (t m + v);
 *                NaN (both coordinates) where the view does not see the track.
 * @param P       out: m x 12, the cameras (projective frame, pixel coordinates).
 * @param report  out (may be NULL).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (bad options, m too
 *         small); ::TRN_ERR_NONFINITE (an Inf, or a NaN paired with a number);
 *         ::TRN_ERR_TOO_FEW_POINTS (fewer than 8 tracks for a pair, or 4 for a triplet);
 *         ::TRN_ERR_DEGENERATE; ::TRN_ERR_UNSUPPORTED (TRN_NETWORK_LP in a build without
 *         GLPK); ::TRN_ERR_NO_MEMORY; ::TRN_ERR_LAPACK; ::TRN_ERR_NO_CONSENSUS (the wrong-match
 *         removal took more than ::TRN_NETWORK_MAX_REJECTED of all observations or of one
 *         view's: random tracks; the report, not the cameras, is written);
 *         ::TRN_ERR_DISCONNECTED (a ring calibrated as a chain that leaves views out: the
 *         chain's cameras and the report are written).
 */
TRN_API trn_status trn_network_calibrate(size_t m, size_t n, const double *tracks,
                                         const trn_network_options *options, double *P, trn_network_report *report);

/**
 * @brief d_proj of CDKS Eq. 23: inf over scales a_j and a homography H of sum_j ‖a_j P_j H - P*_j‖²_F.
 *
 * Both camera sets are first scaled to unit Frobenius norm per camera (as in §5.4).
 * Solved as in the paper: the unit-norm least-squares solution of
 * min sum_j ‖P_j H - b_j P*_j‖² in (H, b), then alternating minimisation (a_j in closed
 * form, H by linear least squares) until the decrease is below 1e-12 relative, at most
 * 200 rounds.
 * @param m  cameras.  @param P, P_true  m x 12 each.  @param d out.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (m < 2);
 *         ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR (a zero camera); ::TRN_ERR_NO_MEMORY;
 *         ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_network_dproj(size_t m, const double *P, const double *P_true, double *d);

/**
 * @brief Reprojection RMSE (px) of tracks over a subset of the views: per triplet (CDKS §5's
 *        quality measure, with the three views of a triplet) or overall (views = NULL).
 *
 * Each track seen by two or more of the views (whose cameras are not zero) is triangulated
 * by DLT from those observations only (in per-view normalised coordinates) and reprojected
 * into them; the RMSE is over all those observations.
 * @param m, n, tracks  as ::trn_network_calibrate.   @param P m x 12 pixel cameras.
 * @param k      views in the subset (0: all m; otherwise >= 2).   @param views k distinct view indices.
 * @param rmse   out, px.   @param observations out (may be NULL): the observations measured.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (m < 2, k = 1, k > m,
 *         a view out of range or repeated); ::TRN_ERR_NONFINITE; ::TRN_ERR_TOO_FEW_POINTS (no
 *         track seen twice in the subset); ::TRN_ERR_DEGENERATE (no point could be
 *         triangulated); ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_network_rmse(size_t m, size_t n, const double *tracks, const double *P, size_t k,
                                    const int *views, double *rmse, size_t *observations);

/** @brief Options of ::trn_network_ring_scene; ::trn_ring_scene_options_init sets the defaults. */
typedef struct trn_ring_scene_options {
    double radius;      /**< camera distance to the centre of the object (unit ball); 4 */
    double height;      /**< amplitude of the cameras' height, h sin(3 a); 0.3 */
    double focal;       /**< px; 800 */
    double width;       /**< image width, px (principal point at the centre); 720 */
    double height_px;   /**< image height, px; 576 */
    double noise;       /**< Gaussian noise on each image coordinate, px; 0.5 */
    int min_length;     /**< each track is seen by a run of consecutive views of a length
                             drawn uniformly in [min_length, max_length]; 4 */
    int max_length;     /**< 8 */
    int closed;         /**< 1: runs wrap around (a turntable); 0: clipped to views 0..m-1; 1 */
    double outliers;    /**< fraction in [0, 1) of the observations replaced by a uniform point of the
                             image (wrong matches); 0 (the random stream is then as without the option) */
} trn_ring_scene_options;

/** @brief The defaults documented in ::trn_ring_scene_options. */
TRN_API void trn_ring_scene_options_init(trn_ring_scene_options *options);

/**
 * @brief A synthetic turntable: m cameras on a circle around n points of the unit ball.
 *
 * Camera v sits at angle 2 pi v / m, looks at the origin (y axis along the turntable's
 * axis), K = [f 0 w/2; 0 f h/2; 0 0 1]; the tracks are the noisy projections over each
 * track's run of views, NaN elsewhere (the paper's Dinosaur setting: 36 views; Calvary:
 * 52). The same seed gives the same scene, bit for bit, with the same C math library.
 * @param P  out (may be NULL): m x 12 true cameras.  @param X out (may be NULL): n x 4 points.
 * @param tracks out: n x m x 2 (layout of ::trn_network_calibrate).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (m < 3, n = 0, a
 *         non-positive size, radius <= 1.5, negative noise, bad lengths);
 *         ::TRN_ERR_RANGE if n m overflows.
 */
TRN_API trn_status trn_network_ring_scene(const trn_ring_scene_options *options, uint64_t seed, size_t m,
                                          size_t n, double *P, double *X, double *tracks);

/** @brief What ::trn_network_bundle_adjust did. */
typedef struct trn_network_ba_report {
    double rmse_initial;  /**< reprojection RMSE (px) of the start: cameras and DLT points */
    double rmse_final;    /**< after the adjustment */
    int iterations;       /**< LM iterations, accepted or not */
    int observations;     /**< image points used (tracks seen by >= 2 views) */
    int termination;      /**< why LM stopped (::trn_lm_termination; ::TRN_LM_ABORTED: the RMS fell
                               below 1e-9 px, exact data; ::TRN_LM_MAX_ITERATIONS with max_iterations 0) */
    int sparse;           /**< 1 when the reduced camera system was solved by CHOLMOD, 0 dense */
    int points;           /**< points adjusted (tracks seen by >= 2 views) */
} trn_network_ba_report;

/** @brief Up to this many views ::trn_network_bundle_adjust factors its reduced camera
 *         system densely (LAPACK); above, with CHOLMOD (when built with it; the crossover:
 *         docs/speed.md). */
#define TRN_NETWORK_BA_DENSE_MAX_VIEWS 64

/**
 * @brief Projective bundle adjustment of m cameras and every track seen twice or more (CDKS §3.4, step 7).
 *
 * Minimises the sum of squared reprojection errors (px) over all cameras (12 entries
 * each, on their unit spheres) and homogeneous points (4 each) on the shared LM driver
 * (::trn_lm_solve: Marquardt's scaling, the projective gauge left to the damping), the
 * design of ::trn_bundle_adjust for m views: every point is eliminated in closed form at
 * each linearisation (its 4x4 block inverted; its contribution to the reduced camera system
 * has the Kronecker form M (x) X X^T on each pair of views that see it) and follows each
 * camera step by back-substitution, then one Gauss-Newton step of its own for the trial
 * cameras, kept when it lowers its cost (Ceres' inner iterations; docs/network.md). The
 * reduced camera system
 * is block-sparse on the pairs of views that share a point; it is factored densely (LAPACK
 * Cholesky) up to ::TRN_NETWORK_BA_DENSE_MAX_VIEWS views and by CHOLMOD's supernodal
 * Cholesky above (analysed once; dense when built without CHOLMOD; the environment variable
 * TRINOCULAR_NETWORK_BA_SOLVER=dense|sparse overrides the choice, CHOLMOD builds only).
 * Points start from DLT
 * triangulation with the given cameras; work is done in per-view normalised coordinates.
 * Stops when the cost decreases by less than 1e-10 relative, when the step is below
 * 1e-12 relative, when the RMS is below 1e-9 px (exact data), or after max_iterations
 * (report->termination says which).
 * @param m, n, tracks  as ::trn_network_calibrate.
 * @param P   in: m x 12 start cameras; out: the adjusted cameras (each of unit norm).
 * @param X   out (may be NULL): n x 4 points (zeros for tracks seen by fewer than 2 views).
 * @param max_iterations  >= 0 (0: only measure the start; X then receives the DLT points).
 * @param report out (may be NULL).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (m < 2 or > 4096,
 *         max_iterations < 0); ::TRN_ERR_NONFINITE; ::TRN_ERR_TOO_FEW_POINTS (no track seen
 *         twice); ::TRN_ERR_DEGENERATE (a zero camera, a view with no point, a point at
 *         infinity or not fixed by its rays at the start); ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_network_bundle_adjust(size_t m, size_t n, const double *tracks, double *P, double *X,
                                             int max_iterations, trn_network_ba_report *report);

/**
 * @brief ::trn_network_bundle_adjust's problem through Ceres (its second backend, CDKS §3.4
 *        step 7): the same cost over the m cameras (SphereManifold<12>) and every track seen
 *        twice or more (SphereManifold<4>), in the same per-view normalised coordinates, Ceres'
 *        Levenberg-Marquardt with SPARSE_SCHUR on one thread, function tolerance 1e-10, from
 *        the same start (the own backend's DLT points). Same arguments, outputs and
 *        statuses (its argument checks are the own backend's: it runs it with
 *        max_iterations 0 first); rmse_final is the RMSE of the adjusted points.
 *
 * Defined in **libtrinocular_ceres** (built when Ceres is found; see
 * ::trn_bundle_adjust_ceres). Python: `network_bundle_adjust(..., backend='ceres')`.
 * @return as ::trn_network_bundle_adjust; ::TRN_ERR_DEGENERATE also when Ceres returns no
 *         usable solution; ::TRN_ERR_NO_MEMORY when Ceres cannot allocate.
 */
TRN_API trn_status trn_network_bundle_adjust_ceres(size_t m, size_t n, const double *tracks, double *P, double *X,
                                                   int max_iterations, trn_network_ba_report *report);

/* ------------------------------------------------------------------------------------
 * Graphs: the graph of triplets of any view graph, its components and loops (CDKS §2.2)
 * ---------------------------------------------------------------------------------- */

/**
 * @brief Connected components and a cycle basis of an undirected graph (the loops of CDKS §2.2.2).
 *
 * Breadth-first search from the lowest node of each component gives a spanning forest of
 * minimal depth; every edge outside it closes one fundamental cycle (the tree paths from
 * its two ends to their lowest common ancestor, and the edge). The cycles are independent
 * and span the cycle space: there are n_edges - n_nodes + n_components of them. Self-loops
 * and repeated edges are allowed (a repeated edge closes a cycle of two nodes).
 * @param edges      2 n_edges node indices in 0..n_nodes-1.
 * @param component  out (may be NULL): n_nodes component indices, 0.. in order of their lowest node.
 * @param n_components out (may be NULL).
 * @param cycles     out (may be NULL): the cycles as node sequences, each followed by -1
 *                   (a cycle through k nodes takes k + 1 ints).
 * @param capacity   ints available in cycles.
 * @param length     out: ints the cycles take (call with cycles = NULL to size the buffer).
 * @param n_cycles   out (may be NULL).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER (edges with n_edges > 0, or length);
 *         ::TRN_ERR_INVALID_ARGUMENT (an index out of range, n_nodes > INT_MAX);
 *         ::TRN_ERR_RANGE (cycles given and capacity < *length: nothing written to cycles);
 *         ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_graph_cycle_basis(size_t n_nodes, size_t n_edges, const int *edges, int *component,
                                         size_t *n_components, int *cycles, size_t capacity, size_t *length,
                                         size_t *n_cycles);

/** @brief Options of ::trn_triplet_graph_build; ::trn_triplet_graph_options_init sets the defaults. */
typedef struct trn_triplet_graph_options {
    int min_pair_tracks;     /**< tracks two views must share for their F to be estimated; 16 */
    int min_pair_inliers;    /**< inliers an F needs to count as known; 16 */
    int min_triplet_tracks;  /**< three-view correspondences of a valid triplet (the paper: 4); 8 */
    double noise;            /**< sigma of GRIC, px; 0.5 */
    int registration_loops;  /**< ::trn_network_calibrate_graph: loops of the cycle basis registered by Prop. 2
                                  and joined by Eq. 15-16 (CDKS §3.3.2), chosen longest first, each sharing a
                                  triplet with those kept and adding one; 0: the spanning tree only; 8 */
    double gamma_ransac_threshold; /**< ::trn_network_calibrate_graph: as in ::trn_network_options; 2 */
    double outlier_threshold;      /**< ::trn_network_calibrate_graph: as in ::trn_network_options; 4 */
    trn_fundamental_options fundamental; /**< for every pair (::trn_fundamental_options_init) */
    /** ::trn_network_calibrate_graph: the graph is built first with triplets of at least this
     *  many common tracks, with min_triplet_tracks only where that leaves the views in more
     *  components (or no triplet); <= min_triplet_tracks: off; 30. With min_triplet_tracks
     *  alone (8), the VGG Dinosaur's weak triplets across its turntable (16-29 tracks, some
     *  of them wrong) registered wrong cameras through the graph: d_proj 1.68 to the
     *  published ones at RMSE 0.39 px after BA, 2505 observations removed as outliers;
     *  with 30: d_proj 0.006, RMSE 0.385 px, 122 removed. */
    int strong_triplet_tracks;
    /* large graphs (::trn_network_calibrate_graph; docs/network.md, "At scale"): */
    int cluster_views;     /**< views per cluster, >= 6; 20 */
    int cluster_threshold; /**< a graph of more views than this is calibrated by overlapping clusters; 0 = never; 120 */
    int threads;           /**< threads for the clusters, 0 = the online cores; the cameras do not depend on it; 0 */
    int ring_order;        /**< 1: a graph of more than cluster_threshold views that forms a closed band (a
                                turntable or interleaved orbits in any order; found from the view graph's
                                Laplacian) is calibrated as a ring in the band's order (::trn_network_calibrate),
                                before the clusters are tried; 0 = never; 1 */
} trn_triplet_graph_options;

/** @brief The defaults documented in ::trn_triplet_graph_options. */
TRN_API void trn_triplet_graph_options_init(trn_triplet_graph_options *options);

/** @brief The graph of triplets of a set of views (opaque; ::trn_triplet_graph_free releases it). */
typedef struct trn_triplet_graph trn_triplet_graph;

/**
 * @brief Build the graph of triplets from tracks over m views (CDKS §2.2).
 *
 * Every pair of views sharing min_pair_tracks tracks gets F by ::trn_fundamental_estimate;
 * it is known when it has min_pair_inliers inliers. A triple of views is a valid triplet
 * when at least two of its three pairs are known and min_triplet_tracks tracks are seen
 * by all three; when all three are known, the one with the highest GRIC
 * (::trn_fundamental_gric) on the triplet's correspondences is dropped. The base view
 * is the one the two kept pairs share; j and k are the other two, j < k. Two triplets are
 * adjacent when they keep the same pair. Components and loops come from
 * ::trn_graph_cycle_basis on that graph.
 * @param tracks as ::trn_network_calibrate.
 * @param graph  out: the graph, or NULL on an error.
 * @return ::TRN_OK (also for a graph with no triplet); ::TRN_ERR_NULL_POINTER;
 *         ::TRN_ERR_INVALID_ARGUMENT (m < 3, bad options); ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_triplet_graph_build(size_t m, size_t n, const double *tracks,
                                           const trn_triplet_graph_options *options, trn_triplet_graph **graph);

/** @brief Release a graph of ::trn_triplet_graph_build (NULL is allowed). */
TRN_API void trn_triplet_graph_free(trn_triplet_graph *graph);

/** @brief What a graph holds.
 *  @return ::TRN_OK; ::TRN_ERR_NULL_POINTER (graph); any output may be NULL. */
TRN_API trn_status trn_triplet_graph_counts(const trn_triplet_graph *graph, size_t *known_pairs, size_t *triplets,
                                            size_t *edges, size_t *components, size_t *loops);

/**
 * @brief Triplet t: its views (base, j, k), correspondences and component.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (t out of range).
 */
TRN_API trn_status trn_triplet_graph_triplet(const trn_triplet_graph *graph, size_t t, int views[3],
                                             size_t *correspondences, int *component);

/**
 * @brief Edge e: the two adjacent triplets (ends[0] < ends[1]).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (e out of range).
 */
TRN_API trn_status trn_triplet_graph_edge(const trn_triplet_graph *graph, size_t e, int ends[2]);

/**
 * @brief Loop l of the cycle basis as a sequence of triplet indices.
 * @param nodes    out (may be NULL): the triplets.  @param capacity ints available.
 * @param length   out: the loop's number of triplets.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (l out of range);
 *         ::TRN_ERR_RANGE (nodes given and capacity < *length).
 */
TRN_API trn_status trn_triplet_graph_loop(const trn_triplet_graph *graph, size_t l, int *nodes, size_t capacity,
                                          size_t *length);

/**
 * @brief The estimated F^{ab} (pixels) of a known pair, with x_a^T F x_b = 0.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (a view out of range,
 *         a == b, or the pair is not known).
 */
TRN_API trn_status trn_triplet_graph_fundamental(const trn_triplet_graph *graph, int a, int b, double F[9]);

/**
 * @brief Calibrate any set of views through its graph of triplets (no ordering needed).
 *
 * Builds the graph (::trn_triplet_graph_build), fits gamma per triplet (in per-view
 * normalised coordinates, on the 50 correspondences most compatible with its F's; with
 * gamma_ransac_threshold > 0 by RANSAC on four correspondences first, a triplet that fewer
 * than 8 correspondences confirm being left out), registers up to registration_loops loops
 * of the cycle basis (CDKS §3.3.2: chosen by greedy cover, each by Prop. 2 / Eq. 14, joined
 * by Eq. 15-16 along a minimal-depth spanning tree of their intersection graph), chains the
 * other triplets' frames along a breadth-first forest from them (the change of frame of two
 * adjacent triplets from the two cameras they share; a component without a registered loop
 * from its best-fitting triplet), and takes each view's camera by Eq. 17-18 over every
 * (triplet, loop) estimate of the largest component that contains it. **Every component is
 * calibrated, each in its own projective frame** (report->components_calibrated,
 * view_component); per component, wrong matches are removed (outlier_threshold) and, unless
 * final_ba is 0, the component's views are bundle adjusted (::trn_network_bundle_adjust).
 * The loop constraints themselves are not enforced here (docs/network.md). When the
 * wrong-match removal refuses a result registered with loops (::TRN_ERR_NO_CONSENSUS), the
 * graph is calibrated again on the spanning forest alone (report->loops_registered is then 0):
 * nearly degenerate loops (views a fraction of a degree apart) can place a view wrong.
 * **A connected graph of more than cluster_threshold views** (120) goes by overlapping
 * clusters first (the registration above drifts at that size, docs/network.md): balls of
 * cluster_views views (20)
 * around seeds taken in breadth-first order over the views that share min_pair_tracks tracks
 * (each view's strongest neighbours first), each ball's inner half covered so that the next overlap it; each ball calibrated as a graph
 * of its own (its largest component kept) and bundle adjusted, on `threads` threads; every two
 * balls sharing three or more cameras linked by the change of frame those give (CDKS
 * Eq. 15-16 on cameras), the frames registered at once (Prop. 2 / Eq. 14 generalised to the
 * graph of balls, links more than 5x the median off the registration dropped), each view's
 * camera Eq. 18 over the balls it is inner to; then a bundle adjustment on every observation,
 * the wrong-match removal and the final bundle adjustment (report->segments,
 * report->adjusted_first). When a ball cannot be calibrated, or the views are not connected,
 * the graph is calibrated whole as above.
 * @param graph_options NULL for the defaults (strong triplets first: see
 *        trn_triplet_graph_options::strong_triplet_tracks).
 * @param final_ba      max iterations of the final bundle adjustment (0: none).
 * @param P             out: m x 12; views in no fitted triplet (or alone in their component) are zero.
 * @param report        out (may be NULL): triplets, loops, loops_registered, components_calibrated,
 *                      outliers, rmse, rmse_ba (over all components, weighted by their
 *                      observations), ba_iterations (the most of any component) and times.
 * @param view_component out (may be NULL): m, the component a view was calibrated in, -1 if none.
 * @return ::TRN_OK; the errors of ::trn_triplet_graph_build; ::TRN_ERR_TOO_FEW_POINTS (no
 *         valid triplet); ::TRN_ERR_INVALID_ARGUMENT (final_ba < 0, cluster_views < 6 or
 *         > 1000, cluster_threshold or threads < 0); ::TRN_ERR_NO_MEMORY;
 *         ::TRN_ERR_LAPACK; ::TRN_ERR_DEGENERATE; ::TRN_ERR_NO_CONSENSUS (as for
 *         ::trn_network_calibrate, per component); ::TRN_ERR_DISCONNECTED (the views fall in
 *         several components, or some in none: every output is written, each component's
 *         cameras in its own frame, the others zero).
 */
TRN_API trn_status trn_network_calibrate_graph(size_t m, size_t n,
                                               const double *tracks, const trn_triplet_graph_options *graph_options,
                                               int final_ba, double *P,
                                               trn_network_report *report, int *view_component);

/**
 * @brief The overlapping clusters of a large graph, as ::trn_network_calibrate_graph makes and
 * calibrates them (docs/network.md, "At scale"): the unit to distribute past one machine.
 *
 * Cluster k holds the views views[first[k] .. first[k + 1]) in breadth-first order; inner[i]
 * is 1 where views[i] is in the inner half of cluster k (a view's camera is taken from the
 * clusters it is inner to). ::trn_graph_clusters_make fills it, ::trn_graph_clusters_free
 * releases its arrays. The three steps ::trn_network_calibrate_graph runs on them, each
 * callable on its own (so that the middle one can run on other machines):
 * ::trn_graph_cluster_tracks (a cluster's sub-problem), ::trn_graph_cluster_calibrate (one
 * cluster, alone), ::trn_graph_clusters_register (every cluster's cameras into one frame,
 * then the finish). Run so, with the same options, they give the cameras
 * ::trn_network_calibrate_graph gives, bitwise.
 */
typedef struct trn_graph_clusters {
    size_t count;         /**< K, the clusters */
    size_t *first;        /**< K + 1 offsets into views and inner */
    size_t *views;        /**< first[K] view indices */
    unsigned char *inner; /**< first[K] flags */
} trn_graph_clusters;

/**
 * @brief The clusters of ::trn_network_calibrate_graph: balls of cluster_views views around
 * seeds taken in breadth-first order over the views sharing min_pair_tracks tracks (each
 * view's neighbours taken by shared tracks, most first, so that a ball is the views nearest
 * its seed), each ball's first uncovered half (in breadth-first order) its inner views, so
 * that the next balls overlap it; a seed whose ball has fewer than 6 views is left to its
 * neighbours'.
 * @param options  NULL for the defaults; cluster_views and min_pair_tracks are used.
 * @param clusters out: its arrays allocated here (zeroed on an error).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (m < 3 or > 4096,
 *         cluster_views < 6 or > 1000); ::TRN_ERR_NONFINITE (a track coordinate infinite);
 *         ::TRN_ERR_NO_MEMORY; ::TRN_ERR_DISCONNECTED (the views are not one connected graph,
 *         or they make fewer than two clusters).
 */
TRN_API trn_status trn_graph_clusters_make(size_t m, size_t n, const double *tracks,
                                           const trn_triplet_graph_options *options, trn_graph_clusters *clusters);

/** @brief Release the arrays of ::trn_graph_clusters_make (NULL and a zeroed struct are allowed). */
TRN_API void trn_graph_clusters_free(trn_graph_clusters *clusters);

/**
 * @brief Cluster k's sub-problem: the tracks that two or more of its views see, restricted to
 * its views (in the cluster's order): count x L x 2, L = first[k + 1] - first[k].
 * @param count out: the tracks.  @param sub out (may be NULL: count only): count x L x 2.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (k out of range, a view
 *         of the clusters not below m).
 */
TRN_API trn_status trn_graph_cluster_tracks(size_t m, size_t n, const double *tracks, const trn_graph_clusters *clusters,
                                            size_t k, size_t *count, double *sub);

/**
 * @brief One cluster calibrated alone, as ::trn_network_calibrate_graph calibrates each: its
 * L views as a graph of their own (the whole-graph path of ::trn_network_calibrate_graph),
 * its largest calibrated component kept (the other views' cameras zero), bundle adjusted to
 * its minimum (at most max(final_ba, ::TRN_NETWORK_SEGMENT_BA_ITERATIONS) iterations).
 * @param views  L, its views.  @param tracks n x L x 2 (::trn_graph_cluster_tracks).
 * @param P      out: L x 12 pixel cameras in the cluster's own frame.
 * @param rmse   out (may be NULL): its RMSE after its bundle adjustment, px (0 when none ran).
 * @param iterations out (may be NULL): its bundle adjustment's iterations.
 * @return ::TRN_OK; the errors of ::trn_network_calibrate_graph; ::TRN_ERR_DEGENERATE (fewer
 *         than 4 views calibrated together).
 */
TRN_API trn_status trn_graph_cluster_calibrate(size_t views, size_t n, const double *tracks,
                                               const trn_triplet_graph_options *options, int final_ba, double *P,
                                               double *rmse, int *iterations);

/**
 * @brief Every cluster's cameras into one frame, then the finish (::trn_network_calibrate_graph's
 * last steps): two clusters sharing three or more calibrated views linked by the change of frame
 * those give (CDKS Eq. 15-16 on cameras, each cluster's frame whitened), the frames registered at
 * once (Prop. 2 / Eq. 14 generalised to the graph of clusters, each link weighed by 1 / rmse,
 * links more than 5x the median off dropped), each view's camera by Eq. 18 over the clusters it
 * is inner to (else over those holding it); then, with final_ba > 0 and outlier_threshold > 0, a
 * bundle adjustment on every observation, the wrong-match removal and the final bundle adjustment.
 * @param cameras    first[K] x 12: cluster k's pixel cameras (::trn_graph_cluster_calibrate) at
 *                   entries first[k] .. first[k + 1]; zero ones are views it left out.
 * @param rmse       K: each cluster's RMSE (its links' weights; <= 0 counts as 1 px).
 * @param iterations K (may be NULL): each cluster's bundle adjustment iterations, summed into
 *                   report->segment_ba_iterations.
 * @param options    NULL for the defaults; outlier_threshold is used.
 * @param P          out: m x 12.  @param report out (may be NULL): as ::trn_network_calibrate_graph's.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (final_ba < 0, a view
 *         not below m, fewer than two clusters); ::TRN_ERR_NONFINITE; ::TRN_ERR_NO_MEMORY;
 *         ::TRN_ERR_LAPACK; ::TRN_ERR_DEGENERATE (a cluster with fewer than two cameras, clusters
 *         not linked into one graph); ::TRN_ERR_NO_CONSENSUS (the wrong-match removal refuses).
 */
TRN_API trn_status trn_graph_clusters_register(size_t m, size_t n, const double *tracks,
                                               const trn_graph_clusters *clusters, const double *cameras,
                                               const double *rmse, const int *iterations,
                                               const trn_triplet_graph_options *options, int final_ba, double *P,
                                               trn_network_report *report);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_NETWORK_H */
