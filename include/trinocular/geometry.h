/**
 * @file trinocular/geometry.h
 * @brief Line geometry of P^3: Plücker vectors, join matrices, the minors T0..T3,
 *        the six configurations of three lines and their convergence (PHT §2);
 *        the join-matrix system, reduced minors and Prop. A/B of Appendices I and II.
 *
 * Coordinates (PHT §2.2.1): points and planes are 4-vectors; the fundamental
 * points are x0 = (0,0,0,1), x1 = (1,0,0,0), x2 = (0,1,0,0), x3 = (0,0,1,0) (x0 is
 * the *last* axis). A line is its Plücker vector xi = (u; v) in R^6, defined up to
 * a non-zero scale.
 *
 * @section tolerances Tolerances (scale invariance)
 * Every test takes a relative tolerance `tol` (finite, >= 0; ::trn_default_tolerance()
 * gives the library's default, 1e-9) and compares a quantity with its natural
 * bound, so that the answer does not change when any input is multiplied by a
 * non-zero scale:
 * | test                          | quantity q                 | passes when                    |
 * |-------------------------------|----------------------------|--------------------------------|
 * | xi is a line (Klein)          | (xi|xi) = 2 u.v            | abs(q) <= tol ‖xi‖²            |
 * | l, m coplanar (intersect)     | (l|m)                      | abs(q) <= tol ‖l‖ ‖m‖          |
 * | x lies on xi                  | [xi∨] x                    | ‖q‖ <= tol ‖xi‖ ‖x‖            |
 * | T_j = 0                       | T_j(xi1, xi2, xi3)         | abs(q) <= tol ‖xi1‖ ‖xi2‖ ‖xi3‖ |
 * | l, m are the same line        | l ∧ m (15 2x2 minors)      | ‖q‖ <= tol ‖l‖ ‖m‖             |
 * Each bound is attained (Cauchy–Schwarz, the singular values of the join matrix,
 * Hadamard's inequality, Lagrange's identity), so every normalised quantity lies
 * in [0, 1] and `tol` reads as "sine of an angle". Norms are Euclidean.
 * Functions that require a line but take no `tol` (::trn_join_matrix and the
 * functions built on it) apply the Klein test with ::trn_default_tolerance().
 *
 * Results that are "numerically zero" by construction (the line through two
 * coincident points, the plane through a line and a point on it) are detected with
 * the fixed relative threshold ::TRN_DEGENERACY_RTOL (64 machine epsilons), i.e.
 * where the result is dominated by rounding.
 */
#ifndef TRINOCULAR_GEOMETRY_H
#define TRINOCULAR_GEOMETRY_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Relative size below which a computed join (line or plane) is taken as zero: 64 DBL_EPSILON. */
#define TRN_DEGENERACY_RTOL (64.0 * 2.220446049250313080847e-16)

/** @brief The library's default relative tolerance for geometric tests: 1e-9. */
TRN_API double trn_default_tolerance(void);

/**
 * @brief Plücker vector of the line x ∨ y through two points (PHT Eq. 1).
 *
 * u = x4 y[0:3] - y4 x[0:3], v = x[0:3] × y[0:3]; not normalised, so that
 * ‖xi‖ = ‖x‖ ‖y‖ sin(angle between x and y) (Lagrange's identity).
 * @param x, y  points of P^3 (double[4]).
 * @param xi    out: the line (double[6]).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR
 *         if x or y is zero; ::TRN_ERR_DEGENERATE if the points coincide in P^3
 *         (‖xi‖ <= ::TRN_DEGENERACY_RTOL ‖x‖ ‖y‖); ::TRN_ERR_RANGE.
 */
TRN_API trn_status trn_plucker(const double x[4], const double y[4], double xi[6]);

/**
 * @brief The symmetric bilinear form (l|m) = a·d + b·c for l = (a; b), m = (c; d) (PHT §2.2.1).
 *
 * Two lines are coplanar (they intersect) iff (l|m) = 0; a non-zero xi is a line iff (xi|xi) = 0.
 * Defined for any 6-vectors (no Klein test).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_RANGE.
 */
TRN_API trn_status trn_bilinear(const double l[6], const double m[6], double *out);

/**
 * @brief Klein test: is the non-zero 6-vector xi a line, abs((xi|xi)) <= tol ‖xi‖² (PHT §2.2.1)?
 * @param is_line out: 1 or 0.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_INVALID_ARGUMENT if tol is negative or not finite.
 */
TRN_API trn_status trn_is_line(const double xi[6], double tol, int *is_line);

/**
 * @brief Are two lines coplanar, i.e. do they intersect: abs((l|m)) <= tol ‖l‖ ‖m‖ (PHT §2.2.1)?
 * @param coplanar out: 1 or 0 (two equal lines count as coplanar).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE if l or m fails the Klein test at `tol`;
 *         ::TRN_ERR_INVALID_ARGUMENT for a bad tol.
 */
TRN_API trn_status trn_lines_coplanar(const double l[6], const double m[6], double tol, int *coplanar);

/**
 * @brief Join matrix [xi∨] = [[u]×, v; -v^T, 0] of a line (PHT Eq. 2).
 *
 * A 4x4 skew matrix of rank 2 whose two non-zero singular values are both ‖xi‖;
 * [xi∨] x is the plane xi ∨ x through xi and the point x, and x lies on xi iff
 * [xi∨] x = 0.
 * @param J out: row-major double[16].
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE (Klein test at ::trn_default_tolerance()).
 */
TRN_API trn_status trn_join_matrix(const double xi[6], double J[16]);

/**
 * @brief The plane xi ∨ x = [xi∨] x through a line and a point not on it (PHT §2.2.1, Eq. 2).
 * @param plane out: double[4], not normalised.
 * @return ::TRN_OK; the errors of ::trn_join_matrix; ::TRN_ERR_ZERO_VECTOR for x = 0;
 *         ::TRN_ERR_DEGENERATE if x lies on xi (‖[xi∨]x‖ <= ::TRN_DEGENERACY_RTOL ‖xi‖ ‖x‖).
 */
TRN_API trn_status trn_plane_through_line_point(const double xi[6], const double x[4], double plane[4]);

/**
 * @brief Does the point x lie on the line xi: ‖[xi∨] x‖ <= tol ‖xi‖ ‖x‖ (PHT §2.2.1)?
 * @param on_line out: 1 or 0.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE (Klein test at `tol`); ::TRN_ERR_INVALID_ARGUMENT for a bad tol.
 */
TRN_API trn_status trn_point_on_line(const double xi[6], const double x[4], double tol, int *on_line);

/**
 * @brief The visual ray c ∨ (Pi u) of the image point u (PHT §3.3).
 *
 * A camera is its pinhole c and its retinal basis Pi (4x3: the columns are basis
 * points of the retinal plane); the image point u sits at y = Pi u in P^3 and its
 * visual ray is the line through c and y (Eq. 1).
 * @param c  pinhole, double[4].
 * @param Pi retinal basis, row-major 4x3 (double[12]).
 * @param u  image point, homogeneous double[3].
 * @param xi out: the ray, double[6].
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR
 *         (c = 0, u = 0 or Pi u = 0); ::TRN_ERR_DEGENERATE if Pi u coincides with c
 *         (a degenerate camera); ::TRN_ERR_RANGE.
 */
TRN_API trn_status trn_ray(const double c[4], const double Pi[12], const double u[3], double xi[6]);

/**
 * @brief The minors T0 = D456, T1 = D234, T2 = D315, T3 = D126 of [xi1 xi2 xi3] (PHT Eq. 3).
 *
 * D_ijk is the determinant of rows i, j, k (1-based, in that order) of the 6x3
 * matrix whose columns are the three lines. By Lemma 3, T_j = 0 iff the three
 * lines have a transversal through the fundamental point x_j. Defined for any
 * 6-vectors (no Klein test).
 * @param T out: double[4] = (T0, T1, T2, T3).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_RANGE.
 */
TRN_API trn_status trn_line_minors(const double xi1[6], const double xi2[6], const double xi3[6], double T[4]);

/**
 * @brief Batched ::trn_line_minors over n line triples (PHT Eq. 3).
 *
 * Triple k reads xi1 + k*stride1, xi2 + k*stride2, xi3 + k*stride3 (6 doubles each)
 * and writes 4 doubles at T + k*strideT. Strides count doubles; an input stride of
 * 0 repeats one line for every triple (broadcast); otherwise input strides must be
 * >= 6 and strideT >= 4. n = 0 is a valid empty batch.
 * All inputs are checked before anything is written: on an error, T is untouched.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER (also for NULL arrays with n = 0);
 *         ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE; ::TRN_ERR_RANGE (then T holds
 *         the triples computed before the first overflowing one and is unspecified after it).
 */
TRN_API trn_status trn_line_minors_batch(size_t n,
                                         const double *xi1, size_t stride1,
                                         const double *xi2, size_t stride2,
                                         const double *xi3, size_t stride3,
                                         double *T, size_t strideT);

/**
 * @brief The six configurations of three distinct lines (PHT Lemma 1), and "not distinct".
 *
 * The value k = 1..6 is also the case number of the transversal family of Lemma 2
 * (see ::trn_transversal_family_string).
 */
typedef enum trn_line_config {
    TRN_LINES_NOT_DISTINCT = 0,        /**< two of the lines are the same line */
    TRN_LINES_CONCURRENT = 1,          /**< (1) not all coplanar, meet in exactly one point */
    TRN_LINES_FLAT_PENCIL = 2,         /**< (2) coplanar and meet in exactly one point */
    TRN_LINES_TRIANGLE = 3,            /**< (3) coplanar, meet pairwise in three different points */
    TRN_LINES_TWO_PAIRS_COPLANAR = 4,  /**< (4) exactly two pairs of them are coplanar */
    TRN_LINES_ONE_PAIR_COPLANAR = 5,   /**< (5) exactly two of them are coplanar */
    TRN_LINES_PAIRWISE_SKEW = 6        /**< (6) pairwise skew */
} trn_line_config;

/** @brief Short description of a ::trn_line_config (Lemma 1); "unknown" out of range. */
TRN_API const char *trn_line_config_string(int config);

/** @brief The family of transversals of a ::trn_line_config (Lemma 2), e.g. "a bundle of lines". */
TRN_API const char *trn_transversal_family_string(int config);

/**
 * @brief Classify three lines into the configurations of Lemma 1 (PHT §2.1).
 *
 * Rule, with every test relative (see @ref tolerances):
 * 1. if two lines are the same line: ::TRN_LINES_NOT_DISTINCT;
 * 2. count the coplanar pairs, abs((xi_i|xi_j)) <= tol ‖xi_i‖ ‖xi_j‖: 0 -> (6), 1 -> (5), 2 -> (4);
 * 3. three coplanar pairs: the lines are concurrent iff T0..T3 vanish (Prop. 2) and
 *    coplanar iff the minors of the dual lines vanish (the dual of (u; v) is (v; u),
 *    whose minors are D123, D156, D246, D345 of the original); concurrent and coplanar
 *    -> (2), concurrent only -> (1), coplanar only -> (3). When rounding makes neither
 *    hold (pairwise coplanar, distinct lines are always one or the other), the smaller
 *    normalised residual decides.
 * @param config out: the configuration.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE (Klein test at `tol`); ::TRN_ERR_INVALID_ARGUMENT for a bad tol.
 */
TRN_API trn_status trn_classify_lines(const double xi1[6], const double xi2[6], const double xi3[6],
                                      double tol, trn_line_config *config);

/**
 * @brief Do three distinct lines converge (meet in one point)? Prop. 2 of PHT.
 *
 * They converge iff (xi_i|xi_j) = 0 for all pairs and T0 = T1 = T2 = T3 = 0, each
 * tested relative to the norms as in @ref tolerances.
 * @param converge out: 1 or 0.
 * @param point    out (may be NULL): when they converge, the common point, the
 *                 unit null vector of the stacked join matrices (PHT Eq. 19) with its
 *                 largest-magnitude entry positive; untouched otherwise.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE; ::TRN_ERR_INVALID_ARGUMENT for a bad tol;
 *         ::TRN_ERR_DEGENERATE if two of the lines are the same line (Prop. 2 needs
 *         distinct lines); ::TRN_ERR_LAPACK if the SVD for the point fails.
 */
TRN_API trn_status trn_lines_converge(const double xi1[6], const double xi2[6], const double xi3[6],
                                      double tol, int *converge, double point[4]);

/**
 * @brief Generate an example of a configuration of Lemma 1 from a seed.
 *
 * Built from random points (standard normal 4-vectors from a generator seeded by
 * `seed`): (1) three lines through a point P; (2) three lines through P in one
 * plane; (3) the sides of a triangle; (4) a chain l1 ∩ l2 = A, l2 ∩ l3 = B; (5) two
 * lines through a point and a third random line; (6) three random lines;
 * (0) a random line, a second one, and the first one again rescaled. The same seed
 * gives the same lines, bit for bit, with the same C math library.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT if config is
 *         not in 0..6.
 */
TRN_API trn_status trn_line_config_example(int config, uint64_t seed,
                                           double xi1[6], double xi2[6], double xi3[6]);

/* ------------------------------------------------------------------------------------
 * Appendix I: the join-matrix system (Eq. 19) and the reduced minors (Eq. 20-21)
 * ---------------------------------------------------------------------------------- */

/**
 * @brief Do three lines meet in a point: the 12x4 system of Eq. 19 of PHT (Appendix I).
 *
 * Stacks the join matrices of the three lines, each scaled to unit norm, into a
 * 12x4 matrix M and takes its singular values s1 >= .. >= s4 (LAPACKE). A point x
 * lies on every line iff M x = 0. Since [xi∨]^T [xi∨] = ‖xi‖² (I - P) with P the
 * projector on the 2-plane of R^4 spanned by the points of xi, s4² / 3 is the mean
 * over the three lines of sin² of the angle between the best unit point and that
 * 2-plane: the normalised residual r = s4 / √3 lies in [0, 1] and reads as a sine,
 * as in @ref tolerances. The lines meet iff r <= tol. This route needs no
 * distinctness: two equal lines and a third meeting them converge.
 * An independent second route to the answer of ::trn_lines_converge (Prop. 2).
 * @param converge out: 1 or 0.
 * @param point    out (may be NULL): the unit right singular vector of s4 with its
 *                 largest-magnitude entry positive, i.e. the common point when the
 *                 lines converge and the least-squares point otherwise.
 * @param residual out (may be NULL): r = s4 / √3.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER (xi1, xi2, xi3 or converge);
 *         ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR; ::TRN_ERR_NOT_A_LINE (Klein test
 *         at `tol`); ::TRN_ERR_INVALID_ARGUMENT for a bad tol; ::TRN_ERR_DEGENERATE if
 *         s3 / √3 <= tol as well (the three are the same line: no unique common point);
 *         ::TRN_ERR_LAPACK. Outputs are untouched on an error.
 */
TRN_API trn_status trn_join_system_converges(const double xi1[6], const double xi2[6], const double xi3[6],
                                             double tol, int *converge, double point[4], double *residual);

/**
 * @brief The reduced minor A_ijkl of three lines λ = xi1, μ = xi2, ν = xi3 (PHT Eq. 20).
 *
 * Row r of a join matrix (r = 0..3) is the plane ξ̄_r = [ξ∨]^T x_r through the line
 * and the fundamental point x_r: rows 1, 2, 3 are the first three rows of the
 * matrix and row 0 is the fourth (Appendix I). The reduced minor is
 *
 *     A_ijkl = Det[λ̄_i; λ̄_j; μ̄_k; ν̄_l] / (λ | x_i ∨ x_j),
 *
 * where the divisor is one Plücker coordinate of λ: (0,1) -> v1, (0,2) -> v2,
 * (0,3) -> v3, (1,2) -> u3, (1,3) -> -u2, (2,3) -> u1 (x_i ∨ x_j by Eq. 1). For
 * (i, j) = (1, 2) the divisor is λ3 = u3 and this is Eq. 20 as printed; Eq. 20 keeps
 * 1/λ3 for every pair, which makes A_ijkl a rational function for the other pairs,
 * while dividing by the pair's own coordinate keeps it trilinear, as Appendices I and
 * II use it. Indeed Det[λ̄_i; λ̄_j; p; q] = -(λ | x_i ∨ x_j) λ · (p ∨ q), where p ∨ q
 * is Eq. 1 applied to the planes p, q (their intersection line in dual coordinates),
 * so that
 *
 *     A_ijkl = -λ · (μ̄_k ∨ ν̄_l),
 *
 * the same for every pair i != j, defined (and computed, without a division) even
 * when λ meets the line x_i x_j. A_ijkl = 0 iff the line μ̄_k ∧ ν̄_l where the two
 * planes meet is a transversal of the three lines (Fig. 13). With this definition
 * Eq. 21 holds: A_1211 = -D234, A_1222 = -D315, A_1212 + A_1221 = D134 - D235,
 * A_1212 - A_1221 = λ3 (μ|ν) - μ3 (ν|λ) - ν3 (λ|μ) (D_abc as in ::trn_line_minors).
 * |A_ijkl| <= ‖λ‖ ‖μ‖ ‖ν‖.
 * @param i, j rows of [λ∨], 0..3, i != j;  k row of [μ∨];  l row of [ν∨] (0..3).
 * @param A    out: the reduced minor.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE (Klein test at ::trn_default_tolerance());
 *         ::TRN_ERR_INVALID_ARGUMENT for an index outside 0..3 or i == j;
 *         ::TRN_ERR_RANGE on overflow.
 */
TRN_API trn_status trn_reduced_minor(const double xi1[6], const double xi2[6], const double xi3[6],
                                     int i, int j, int k, int l, double *A);

/**
 * @brief Prop. B of PHT (Appendix II): convergence from the four reduced minors of a pair.
 *
 * For a pair 0 <= j < k <= 3, three distinct lines λ = xi1, μ = xi2, ν = xi3 such
 * that the line x_j x_k meets neither μ nor ν converge if A_jkjj = A_jkjk = A_jkkj =
 * A_jkkk = 0 (::trn_reduced_minor). The converse holds too: when the lines meet in z,
 * every line μ̄_a ∧ ν̄_b passes through z and meets λ there. So under its hypotheses
 * the test is exact: converge iff max |A| <= tol ‖λ‖ ‖μ‖ ‖ν‖.
 * The general-position hypothesis is checked as abs((μ | x_j ∨ x_k)) > tol ‖μ‖ and the
 * same for ν (x_j ∨ x_k has unit norm). With j = k = -1 the pair is chosen
 * automatically: the one that maximises min(abs((μ|x_j∨x_k)) / ‖μ‖, abs((ν|x_j∨x_k)) / ‖ν‖),
 * the best-conditioned choice.
 * @param j, k  the pair (0 <= j < k <= 3), or both -1.
 * @param converge out: 1 or 0.
 * @param pair  out (may be NULL): the pair used, {j, k}.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_NOT_A_LINE (Klein test at `tol`); ::TRN_ERR_INVALID_ARGUMENT for a
 *         bad tol or pair; ::TRN_ERR_DEGENERATE if two lines are the same line, or the
 *         line x_j x_k meets μ or ν (for the automatic choice: for every pair).
 *         Outputs are untouched on an error.
 */
TRN_API trn_status trn_reduced_minors_converge(const double xi1[6], const double xi2[6], const double xi3[6],
                                               int j, int k, double tol, int *converge, int pair[2]);

/* ------------------------------------------------------------------------------------
 * Appendix II, Prop. A: triples of rays that satisfy T0..T3 = 0 and do not meet
 * ---------------------------------------------------------------------------------- */

/**
 * @brief The quadrics through the four fundamental points and three pinholes (PHT Eq. 23).
 *
 * A quadric through x0..x3 is a x1x2 + b x1x3 + c x1x4 + d x2x3 + e x2x4 + f x3x4 = 0
 * (Eq. 23; symmetric matrix Eq. 24). Passing through c1, c2, c3 is three linear
 * equations in (a, .., f); their solutions form the 3-dimensional subspace Q of R^6
 * (a projective plane of quadrics). For the paper's pinholes (1,0,1,1), (0,1,1,1),
 * (1,1,0,1), Q is the family of Eq. 26: (a, b, c, a+b+2c, -a-c, -b-c).
 * @param Q out: row-major 3x6, an orthonormal basis of Q (rows (a, b, c, d, e, f)).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_ZERO_VECTOR;
 *         ::TRN_ERR_DEGENERATE if the three equations are dependent (smallest over largest
 *         singular value <= ::trn_default_tolerance()), e.g. a pinhole at a fundamental
 *         point or two equal pinholes; ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_fundamental_quadrics(const double c1[4], const double c2[4], const double c3[4],
                                            double Q[18]);

/**
 * @brief Random triples of pairwise skew rays through c1, c2, c3 with T0 = .. = T3 = 0 (PHT Prop. A).
 *
 * Each triple is drawn from the two-dimensional family of Prop. A: a random quadric
 * of ::trn_fundamental_quadrics (standard normal coordinates in its basis) is kept
 * when it is ruled and well away from degenerate, det A / ‖(a..f)‖⁴ >= 1e-3 (det A is
 * a0 of Eq. 25: positive with trace 0 forces two positive and two negative
 * eigenvalues); through each pinhole c_j pass two lines of the quadric (solutions y of
 * (A c_j)·y = 0, y^T A y = 0: Eq. 27 in homogeneous form); the three rays are taken
 * in one ruling (a random one for the first pinhole; for the others the line skew to
 * the first ray). The lines of the other ruling through x0..x3 meet all three rays, so
 * T0..T3 vanish by Lemma 3, while the rays are pairwise skew. Kept only when the rays
 * are clearly skew, abs((ξ_a|ξ_b)) >= 1e-3 for unit rays, and max |T_j| <= 1e-10.
 * The same seed gives the same rays, bit for bit, with the same C math library.
 * @param n   number of triples (0 is a valid empty request).
 * @param xi  out: n x 18 doubles, triple t at xi + 18 t as (ray through c1, ray
 *            through c2, ray through c3), each a unit Plücker vector.
 * @return ::TRN_OK; the errors of ::trn_fundamental_quadrics; ::TRN_ERR_NULL_POINTER
 *         (also xi = NULL with n = 0); ::TRN_ERR_RANGE if n * 18 overflows size_t;
 *         ::TRN_ERR_DEGENERATE if 1000 draws in a row give no acceptable quadric (the
 *         pinholes are not in the "general configuration" of Prop. A's proof); then xi
 *         holds zeros.
 */
TRN_API trn_status trn_ambiguous_ray_triples(const double c1[4], const double c2[4], const double c3[4],
                                             size_t n, uint64_t seed, double *xi);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_GEOMETRY_H */
