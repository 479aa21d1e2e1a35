/**
 * @file trinocular/model.h
 * @brief The trinocular model: three cameras as retinal bases in the paper's
 *        coordinates, fundamental matrices, epipolar and trinocular lines, the
 *        convergence test of image points, and the full and minimal
 *        parameterisations (PHT §3, §4, Appendix III).
 *
 * @section model_frame Frames and indices
 * The caller gives three 3x4 projection matrices P_j in any projective frame of P^3
 * (the "caller frame"). The model works in the paper's frame, reached by the 4x4
 * homography H (X_model = H X_caller):
 * - non-collinear pinholes: c_1, c_2, c_3 go to x1, x2, x3 and the point w
 *   (the "place of x0") to x0: H^-1 = [c1 c2 c3 w];
 * - collinear pinholes: c_1 -> x1, c_2 -> x2, c_3 = a c_1 + b c_2 -> x1 + x2, and two
 *   further points go to x3 and x0: H^-1 = [a c1, b c2, w3, w].
 * Camera j is its pinhole and its retinal basis Pi_j (4x3, row-major double[12]);
 * pi_ij is row i of Pi_j (1-based i = 1..4), pi_ij^k its entry in column k. An image
 * point is u = (x, y, 1) in pixels. Rows that no constraint uses (row j of Pi_j;
 * for collinear camera 3, rows 1 and 2 enter only through omega3 = pi23 - pi13) only
 * move the basis points along the rays through the pinhole; the model stores them
 * as zero (collinear camera 3: pi13 = 0, pi23 = omega3).
 *
 * @section model_x0 What the trinocular distances depend on
 * Epipolar distances depend on the camera geometry only. The trinocular lines come
 * from the minor T0 (Eq. 7 / Eq. 9), which tests for a transversal through x0, and,
 * for collinear pinholes, from T3 (Eq. 13), through x3: they also depend on where
 * x0 (and x3) sit in the scene, i.e. on the last column (and the third, collinear)
 * of H^-1. A trinocular line is undefined when x0 projects onto one of the other two
 * image points; ::trn_model_from_cameras places x0 where it projects at infinity in
 * all three images (PHT §4.1) unless the caller gives the point. The diagonal gauge
 * diag(a, b, c, d) of P^3 (collinear: diag(a, a, c, d)) and the scale of each Pi_j
 * change no distance.
 *
 * @section model_order Orders of residuals (PHT Table 1 and Table 3)
 * Epipolar distances, 6 per triplet: Epi12, Epi13, Epi23, Epi21, Epi31, Epi32, where
 * EpiIJ is the distance of u_I to the epipolar line E_IJ(u_J) = F_IJ u_J in image I.
 * Trinocular distances: Tr1, Tr2, Tr3 (non-collinear, Eq. 9), or Tr1A, Tr1B, Tr2A,
 * Tr2B, Tr3A, Tr3B (collinear, Eq. 13: A from T0, B from T3). Distances are signed:
 * d(u, l) = (l . u) / (w hypot(l1, l2)) for u = (x, y, w), with the sign of l as the
 * formulas give it.
 */
#ifndef TRINOCULAR_MODEL_H
#define TRINOCULAR_MODEL_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Three cameras in the paper's frame (see @ref model_frame). Plain data: copy freely. */
typedef struct trn_model {
    double pi[3][12]; /**< Pi_1, Pi_2, Pi_3: 4x3 row-major retinal bases in the model frame */
    double H[16];     /**< caller frame -> model frame, row-major 4x4 */
    int collinear;    /**< 1 if the pinholes are at x1, x2, x1 + x2; 0 if at x1, x2, x3 */
} trn_model;

/** @brief How ::trn_model_from_cameras builds the model. Set defaults with ::trn_model_options_init. */
typedef struct trn_model_options {
    /** Pinholes are collinear when s3 / s1 <= collinear_tol, s_k the singular values of the
     *  4x3 matrix of unit pinholes [c1 c2 c3] (the sine of how far c3 is from the line c1 c2,
     *  for scale-free inputs). Default 1e-8. */
    double collinear_tol;
    /** -1: decide with collinear_tol (default); 0: non-collinear (fails if they are);
     *  1: collinear (c3 is projected onto the line c1 c2 and P3 onto the cameras with that centre). */
    int collinear;
    /** The place of x0 in the caller frame (double[4]), or NULL (default): a point that
     *  projects at infinity in all three images (PHT §4.1), the one farthest from the
     *  trifocal plane when there are several (parallel principal planes). When all of them
     *  lie within a sine of 0.05 of the trifocal plane (e.g. coplanar centres, one
     *  orientation), it is tilted off the plane to that sine and projects some 20 focal
     *  lengths from the principal points. */
    const double *x0;
    /** Collinear only: the place of x3 in the caller frame, or NULL (default): the point
     *  nearest to projecting at infinity in all three images once x0 is taken (right
     *  singular vectors of the stacked unit third rows of the P_j), as far as possible
     *  from the plane through the baseline and x0 and tilted off it to a sine of at least
     *  0.05 (collinear x0 likewise keeps that sine from the baseline). */
    const double *x3;
} trn_model_options;

/** @brief Default options: collinear_tol = 1e-8, collinear = -1 (auto), x0 = x3 = NULL. */
TRN_API void trn_model_options_init(trn_model_options *options);

/**
 * @brief Build the model of three cameras from their 3x4 projection matrices (PHT §3.3, §4).
 *
 * Pinholes are the null vectors of the P_j. In the model frame Pi_j is the retinal
 * basis with P_j H^-1 Pi_j = I and row j zero (the inverse of P_j H^-1 without its
 * column j); collinear camera 3 gets (omega3; pi33; pi43) = inv([-q r s]) where
 * P_3 H^-1 = [q, -q, r, s].
 * @param P       three row-major 3x4 matrices, 36 doubles (P_1, P_2, P_3).
 * @param options NULL for the defaults.
 * @param model   out.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_INVALID_ARGUMENT
 *         (bad options); ::TRN_ERR_DEGENERATE for a camera of rank < 3 (s3/s1 < 1e-12),
 *         coincident pinholes, collinear pinholes when options->collinear = 0, or an x0
 *         (x3) on the trifocal plane (the plane through the baseline and x0), where the
 *         trinocular lines are undefined; ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_model_from_cameras(const double P[36], const trn_model_options *options,
                                          trn_model *model);

/**
 * @brief The cameras in the caller frame: P_j = (first three rows of inv([Pi_j | c_j])) H,
 *        each scaled to unit Frobenius norm with its largest-magnitude entry positive.
 * @param P out: 36 doubles.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_DEGENERATE if a
 *         retinal basis spans a plane through its pinhole or H is singular.
 */
TRN_API trn_status trn_model_cameras(const trn_model *model, double P[36]);

/**
 * @brief The place of x0 (and of x3) in the caller frame: columns 4 (and 3) of H^-1,
 *        unit norm, largest-magnitude entry positive.
 * @param x3 out, may be NULL; meaningful for collinear models (the trinocular lines B).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_DEGENERATE if H is singular.
 */
TRN_API trn_status trn_model_x0(const trn_model *model, double x0[4], double x3[4]);

/**
 * @brief Fundamental matrix F_ij with u_i^T F_ij u_j = 0 (PHT Prop. 5, Prop. 6), 1-based i != j.
 *
 * Non-collinear: F12 = pi41 pi32^T - pi31 pi42^T, F13 = pi41 pi23^T - pi21 pi43^T,
 * F23 = pi42 pi13^T - pi12 pi43^T; collinear: F12 as above, F13 = pi41 pi33^T - pi31 pi43^T,
 * F23 = pi42 pi33^T - pi32 pi43^T; F_ji = F_ij^T. Not normalised. Image coordinates are
 * the same in both frames, so F needs no H.
 * @param F out: row-major 3x3.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for i, j not in 1..3 or i == j.
 */
TRN_API trn_status trn_model_fundamental(const trn_model *model, int i, int j, double F[9]);

/**
 * @brief Epipolar line E_ij(u_j) = F_ij u_j in image i of the point u_j of image j (PHT Eq. 16).
 * @param uj   homogeneous image point of image j (double[3]).
 * @param line out: the line (a, b, c) of image i, a x + b y + c w = 0.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_INVALID_ARGUMENT.
 */
TRN_API trn_status trn_model_epipolar_line(const trn_model *model, int i, int j, const double uj[3],
                                           double line[3]);

/**
 * @brief Trinocular lines of a triplet of homogeneous image points (PHT Eq. 9, Eq. 13).
 *
 * Non-collinear (3 lines): tau_1 = (pi32.u2)(pi13.u3) pi21 - (pi12.u2)(pi23.u3) pi31 and its
 * cyclic versions: the line of image i on which u_i must lie given the other two points.
 * Collinear (6 lines, order Tr1A, Tr1B, Tr2A, Tr2B, Tr3A, Tr3B): the coefficient vector
 * of u_i in each trilinearity of Eq. 13.
 * @param u     u1, u2, u3 (9 doubles).
 * @param lines out: 9 doubles (non-collinear) or 18 (collinear).
 * @param count out (may be NULL): 3 or 6.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE.
 */
TRN_API trn_status trn_model_trinocular_lines(const trn_model *model, const double u[9], double *lines,
                                              int *count);

/**
 * @brief Signed distance of an image point to an image line, d = (l . u) / (w hypot(l1, l2)).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_DEGENERATE if
 *         w = 0 (a point at infinity) or l1 = l2 = 0 (no line: the line at infinity or zero).
 */
TRN_API trn_status trn_point_line_distance(const double u[3], const double line[3], double *distance);

/** @brief Number of trinocular distances per triplet: 3, or 6 for a collinear model. */
TRN_API int trn_model_trinocular_count(const trn_model *model);

/**
 * @brief Epipolar and trinocular distances of n pixel triplets (PHT Eq. 16-18), in the
 *        orders of @ref model_order. The reference implementation, one triplet at a time.
 *
 * Triplet k is the 6 doubles x1 y1 x2 y2 x3 y3 at triplets + k*stride (stride >= 6).
 * @param epi     out (may be NULL): n rows of 6 at epi + k*epi_stride (epi_stride >= 6).
 * @param tri     out (may be NULL): n rows of 3 (collinear 6) at tri + k*tri_stride.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE (input);
 *         ::TRN_ERR_RANGE when finite input overflows (a line or a distance beyond double,
 *         e.g. coordinates of 1e300); ::TRN_ERR_DEGENERATE if a line is undefined for some
 *         triplet (l1 = l2 = 0: e.g. the image point is an epipole, or x0 projects onto an
 *         image point); the outputs of earlier triplets are then written, later ones
 *         unspecified.
 */
TRN_API trn_status trn_model_distances(const trn_model *model, size_t n, const double *triplets,
                                       size_t stride, double *epi, size_t epi_stride, double *tri,
                                       size_t tri_stride);

/** @brief Outcome of the convergence test of three image points (PHT Prop. 3, Prop. 4). */
typedef enum trn_convergence {
    TRN_CONVERGENT = 0,                   /**< the three visual rays meet in one point */
    TRN_NOT_CONVERGENT_EPIPOLAR = 1,      /**< an epipolar constraint fails: two rays are skew */
    TRN_NOT_CONVERGENT_TRIFOCAL_PLANE = 2, /**< non-collinear: epipolar constraints hold, T0 does not:
                                                the rays lie in the trifocal plane with no common point */
    TRN_NOT_CONVERGENT_BASELINE_PLANE = 3 /**< collinear: epipolar constraints hold (the rays lie in one
                                               plane through the baseline), T0 or T3 does not */
} trn_convergence;

/** @brief Short description of a ::trn_convergence; "unknown" out of range. */
TRN_API const char *trn_convergence_string(int convergence);

/**
 * @brief Do the visual rays of three image points converge (PHT Prop. 3 / Prop. 4)?
 *
 * In the model frame the rays are xi_j = c_j ∨ (Pi_j u_j) (trn_ray). They converge iff
 * the three pairs are coplanar and T0 = 0 (Prop. 3; x0 is off the trifocal plane by
 * construction), or, collinear, T0 = T3 = 0 (Prop. 4). Tests are relative as in
 * geometry.h (@ref tolerances), after scaling each ray to unit norm.
 * @param u      homogeneous image points u1, u2, u3 (9 doubles).
 * @param tol    relative tolerance (finite, >= 0), e.g. ::trn_default_tolerance().
 * @param result out.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_INVALID_ARGUMENT;
 *         ::TRN_ERR_DEGENERATE if an image point has no ray (Pi_j u_j at the pinhole or zero).
 */
TRN_API trn_status trn_model_converges(const trn_model *model, const double u[9], double tol,
                                       trn_convergence *result);

/* ------------------------------------------------------------------ parameterisations */

/** @brief Kinds of parameter vectors of a model. */
typedef enum trn_param_kind {
    /** The 27 entries of the rows the constraints use, camera by camera, each row's three
     *  columns in order: (pi21, pi31, pi41; pi12, pi32, pi42; pi13, pi23, pi43), collinear
     *  (pi21, pi31, pi41; pi12, pi32, pi42; omega3, pi33, pi43). Gauge: each camera block is
     *  defined up to scale (3 dof) and the diagonal gauge diag(a,b,c,d) (collinear
     *  diag(a,a,c,d)) changes no distance; the remaining directions of the homographies
     *  fixing the pinholes (Eq. 33 / Eq. 42) move x0 (and x3) and so change the
     *  trinocular distances, not the epipolar ones. */
    TRN_PARAMS_FULL = 0,
    /** The minimal form: 18 dof (Eq. 8 / Prop. 7) or 16 dof (Eq. 14 / Prop. 8). The model
     *  is first moved to its normal form (::trn_model_normal_form) for a chart; then, per
     *  camera, the entries of the used rows outside the chart column, rows in order,
     *  columns in increasing order (collinear camera 3: pi33 then pi43, four values). The
     *  normal form fixes x0 (and x3) where its Q puts them: the trinocular distances are
     *  those of the model with x0 at that place. */
    TRN_PARAMS_MINIMAL = 1
} trn_param_kind;

/** @brief Length of a parameter vector: 27 (full), 18 (minimal), 16 (minimal, collinear); -1 for a bad kind. */
TRN_API int trn_param_count(int kind, int collinear);

/**
 * @brief Where each parameter of a kind sits in the full vector: full_index[k] in 0..26.
 *
 * Full: the identity. Minimal: the entries that the chart leaves free, in the order of
 * ::trn_model_to_params; a Jacobian with respect to the minimal parameters is the full
 * one restricted to these columns (at a model in normal form for the chart).
 * @param full_index out: ::trn_param_count entries.
 * @return the count, or -1 for a bad kind, collinear flag or chart (NULL chart for minimal).
 */
TRN_API int trn_param_map(int kind, int collinear, const int chart[3], int *full_index);

/**
 * @brief Quality of a chart for the minimal form: the smallest of the normalised
 *        determinants of the 2x2 systems of Eq. 35 (collinear: the systems of the
 *        normal form, see docs/model.md), of |pi_4j^{c_j}| / ‖column c_j of the used rows‖
 *        and, where those allow a normal form, of the balance of its three blocks.
 *
 * The balance of camera j's block B (the 3 x 3 used rows of the normal form) is
 * |det B| 3^{3/2} / ‖B‖_F^3: 1 for a multiple of an orthogonal matrix, 0 for a singular one.
 * Charts whose solvable systems still gave normal forms with blocks near rank deficiency
 * (entries from 1e-5 to 1e5) made LM crawl towards the chart's boundary (docs/estimate.md).
 *
 * A chart is one column index per camera, chart[j] in 0..2 (column c_j of Pi_j carries
 * the constraints; the paper's Eq. 8 / Eq. 14 is chart {2, 2, 2}). The quality is in
 * [0, 1]; 0 means the normal form does not exist for this chart.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for a bad chart.
 */
TRN_API trn_status trn_model_chart_quality(const trn_model *model, const int chart[3], double *quality);

/** Charts of quality below this (1e-9) are rejected as degenerate. */
#define TRN_CHART_MIN_QUALITY 1e-9

/**
 * @brief The chart of best quality among the 27.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_DEGENERATE if no chart reaches
 *         ::TRN_CHART_MIN_QUALITY (then chart and quality still say the best one).
 */
TRN_API trn_status trn_model_best_chart(const trn_model *model, int chart[3], double *quality);

/**
 * @brief Lemma 4 / Lemma 5: are the cameras in general configuration, i.e. do no two
 *        basis points of different retinal planes correspond?
 *
 * Tested on the rays c_i ∨ Pi_i e_k: for every pair of cameras and every pair of
 * columns, |(r|r')| > tol ‖r‖ ‖r'‖ (the rays are skew); collinear models also need the
 * 2x2 matrix of Lemma 5 (Eq. 37) to have rank 2 (normalised |det| > tol).
 * @param general  out: 1 or 0.
 * @param margin   out (may be NULL): the smallest normalised value tested.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for a bad tol.
 */
TRN_API trn_status trn_model_general_configuration(const trn_model *model, double tol, int *general,
                                                   double *margin);

/**
 * @brief The normal form for a chart (PHT Prop. 7 / Prop. 8): out = Q model with
 *        Q fixing the pinholes (Eq. 33 / Eq. 42) so that the chart column of the Pi_j
 *        satisfies Eq. 8 (non-collinear) or Eq. 14 (collinear), each block scaled so
 *        that its chart entries are 0 and 1 as in Eq. 32 / Eq. 41, and H replaced by Q H.
 *
 * The cameras in the caller frame are unchanged; x0 (and x3) move to the place Q
 * implies. out may be model.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (bad chart);
 *         ::TRN_ERR_DEGENERATE if the chart's quality is below ::TRN_CHART_MIN_QUALITY or Q
 *         is singular.
 */
TRN_API trn_status trn_model_normal_form(const trn_model *model, const int chart[3], trn_model *out);

/**
 * @brief The parameter vector of a model (see ::trn_param_kind).
 * @param chart  the chart for ::TRN_PARAMS_MINIMAL (ignored for full; may then be NULL).
 * @param params out: ::trn_param_count doubles.
 * @return ::TRN_OK; the errors of ::trn_model_normal_form; ::TRN_ERR_INVALID_ARGUMENT for a bad kind.
 */
TRN_API trn_status trn_model_to_params(const trn_model *model, int kind, const int chart[3],
                                       double *params);

/**
 * @brief A model from a parameter vector: the inverse of ::trn_model_to_params.
 *
 * Unused rows are zero; for the minimal kind the chart entries are set as in Eq. 32 /
 * Eq. 41. H is the given matrix (NULL: the identity, the caller frame is the model frame).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_NONFINITE; ::TRN_ERR_INVALID_ARGUMENT.
 */
TRN_API trn_status trn_model_from_params(int kind, int collinear, const int chart[3], const double *params,
                                         const double H[16], trn_model *model);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_MODEL_H */
