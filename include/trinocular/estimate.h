/**
 * @file trinocular/estimate.h
 * @brief Estimating three cameras from point triplets (PHT §4): the initial solvers
 *        (six-point, RANSAC over it, linear) and the estimator, which refines the cameras
 *        by Levenberg–Marquardt on the epipolar (Eq. 16) or trinocular-epipolar (Eq. 17 /
 *        18) error through the fused normal-equation kernels.
 */
#ifndef TRINOCULAR_ESTIMATE_H
#define TRINOCULAR_ESTIMATE_H

#include "trinocular/common.h"
#include "trinocular/lm.h"
#include "trinocular/model.h"
#include "trinocular/residual.h"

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

/**
 * @brief Projective reconstructions of six point triplets in three views (Quan 1995;
 *        Schaffalitzky, Zisserman, Hartley, Torr 2000): every real solution, up to three.
 *
 * Points 1-4 are the projective basis of each image and of space (E1..E4), point 5 is
 * (1, 1, 1, 1); each camera is then "reduced" to [[a,0,0,d],[0,b,0,d],[0,0,c,d]] and, by
 * Carlsson's duality, the images of points 5 and 6 become seven correspondences of a dual
 * two-view problem (with e_i <-> e_i). Its fundamental matrix has a zero diagonal and
 * entries summing to 0, so three correspondences leave a pencil F1 + x F2 and det = 0 is
 * a cubic. Each real root gives point 6 from the dual epipoles and the cameras by linear
 * solves. Minimal: on noisy data too, every solution reproduces the six triplets exactly.
 * @param triplets six pixel rows x1 y1 x2 y2 x3 y3 (row k at triplets + k * stride).
 * @param cameras out: count x 36 doubles (108 room), pixel frame, each camera unit norm.
 * @param points out (may be NULL): count x 24 doubles, the six homogeneous points.
 * @param count out: 1..3.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_DEGENERATE for three collinear image points in a view (normalised
 *         determinant <= 1e-9), four coplanar scene points (plane-parallax test <= 1e-7,
 *         docs/estimate.md), a dual system without a two-dimensional null space, or a root
 *         whose reconstruction does not reproduce the triplets to 1e-6 (normalised units);
 *         ::TRN_ERR_LAPACK.
 */
TRN_API trn_status trn_six_point(const double *triplets, size_t stride, double cameras[108], double points[72],
                                 int *count);

/** @brief RANSAC settings; ::trn_ransac_options_init sets the defaults written beside each field.
 *  Distances are the first-order geometric distance of a triplet to the cameras: the norm
 *  of its ::TRN_ERROR_SAMPSON residuals, px (to first order the distance of Eq. 15 from the
 *  six coordinates to the nearest exactly corresponding triplet). */
typedef struct trn_ransac_options {
    /** px: 0 (the default) takes the threshold from the data: sqrt(chi^2_3(0.995)) = 3.58
     *  times the noise sigma of the best model's inliers (robust: their median distance,
     *  corrected for the 18 degrees of freedom a fit removes), within
     *  [0.05, max_threshold]. > 0: a triplet is an inlier when its distance is below this,
     *  whatever the noise. */
    double threshold;
    double confidence;  /**< stop when a better model is this unlikely to be missed; 0.999 */
    int max_iterations; /**< samples drawn at most; 2000 */
    uint64_t seed;      /**< the sampler's seed; 0 */
    /** px: the threshold while no model has been found, and the most it can grow to from
     *  the data; 10 */
    double max_threshold;
    /** ::trn_estimate's default path: a consensus of fewer than max(8, this * n) triplets
     *  is no model (::TRN_ERR_NO_CONSENSUS); 0.1 */
    double min_inlier_ratio;
} trn_ransac_options;

/** @brief The defaults documented in ::trn_ransac_options. */
TRN_API void trn_ransac_options_init(trn_ransac_options *options);

/** @brief The estimator's own error (trn_estimate_options::error), beside those of
 *         ::trn_error_kind. */
typedef enum trn_estimate_error {
    /** the geometric distance of Eq. 15, minimised by bundle adjustment (trinocular/ba.h);
     *  the residual kernels refuse it */
    TRN_ERROR_GEOMETRIC = 2
} trn_estimate_error;

/** @brief Which start won the estimator's robust default (trn_ransac_report::winner). */
typedef enum trn_candidate {
    TRN_CANDIDATE_SAMPLED = 0,        /**< a six-point sample, locally optimised and re-grown */
    TRN_CANDIDATE_PLANE_PARALLAX = 1, /**< plane-and-parallax completion of a dominant plane */
    TRN_CANDIDATE_LINEAR = 2          /**< ::trn_linear_cameras on every triplet, refined */
} trn_candidate;

/** @brief "sampled", "plane-and-parallax" or "linear" for a ::trn_candidate; "unknown" otherwise. */
TRN_API const char *trn_candidate_name(int candidate);

/** @brief What ::trn_ransac_six_point (the first fields) and the estimator's robust default
 *         (all of them) found. */
typedef struct trn_ransac_report {
    int iterations;     /**< samples drawn */
    int models;         /**< reconstructions scored (up to three per sample) */
    int degenerate;     /**< samples refused: by the sample check (duplicated or nearly collinear
                         *   image points, five of the six on a plane) or by ::trn_six_point */
    int local_optimisations; /**< improvements by refitting the linear cameras to the inliers */
    size_t inliers;     /**< inliers of the result: the sampled best model's
                         *   (::trn_ransac_six_point), the final cameras' (::trn_estimate) */
    size_t sampled_inliers; /**< inliers of the sampled best model, before re-growth */
    double threshold;   /**< px: the inlier threshold in force at the end */
    double noise;       /**< px: the noise sigma it came from (-1: not estimated) */
    /* the estimator's robust default only (0 from ::trn_ransac_six_point) */
    int regrowth_rounds;    /**< refits of the winner (refine on the inliers, re-classify all) */
    size_t plane_inliers;   /**< triplets of the sampled consensus on its dominant plane (0: none checked) */
    int plane_parallax_samples; /**< two-triplet samples of plane-and-parallax completion */
    int candidates;         /**< starts refined: the sampled one, plane-and-parallax, linear on all */
    int winner;             /**< ::trn_candidate of the returned cameras */
} trn_ransac_report;

/**
 * @brief RANSAC over ::trn_six_point: draws six triplets at a time, refuses a degenerate
 *        sample (two image points closer than 1e-3 of the images' extent, the median
 *        distance of their points to their median, three nearly
 *        collinear, five of the six on one plane to within 1.5 min(threshold, 1 px), a
 *        check dropped while the first 100 samples gave no model),
 *        scores every reconstruction by MSAC (sum of min(d^2, threshold^2)) on the
 *        first-order geometric distance d of each triplet (see ::trn_ransac_options) over
 *        an evenly spread subset of at most 1000 triplets, and keeps the model of least
 *        cost; the number of samples adapts to the confidence. Each new best model is
 *        refined by refitting ::trn_linear_cameras to its inliers and rescoring, up to three
 *        times while the cost falls (LO-RANSAC); with threshold 0 the threshold then
 *        follows that model's noise (it only shrinks). The final inliers are scored on all
 *        triplets. Deterministic for a given seed and ISA.
 * @param cameras out: 36 doubles, the best model's cameras (pixel frame).
 * @param inliers out (may be NULL): n bytes, 1 for an inlier of the best model.
 * @param report out (may be NULL).
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE;
 *         ::TRN_ERR_INVALID_ARGUMENT (threshold < 0, max_threshold <= 0, confidence
 *         outside (0, 1), max_iterations < 1, min_inlier_ratio outside [0, 1]);
 *         ::TRN_ERR_TOO_FEW_POINTS (n < 6); ::TRN_ERR_DEGENERATE when no sample gave a
 *         model with at least six inliers; ::TRN_ERR_NO_MEMORY.
 */
TRN_API trn_status trn_ransac_six_point(size_t n, const double *triplets, size_t stride,
                                        const trn_ransac_options *options, double cameras[36],
                                        unsigned char *inliers, trn_ransac_report *report);

/* ------------------------------------------------------------------ the estimator */

/** @brief How the estimator starts. */
typedef enum trn_init {
    /** The robust default (see ::trn_estimate): six-point RANSAC with the threshold from the
     *  data, dominant-plane completion, re-growth, the linear start as a second candidate */
    TRN_INIT_SIX_POINT_RANSAC = 0,
    TRN_INIT_LINEAR = 1,           /**< ::trn_linear_cameras on every triplet */
    TRN_INIT_GIVEN = 2             /**< the caller's cameras (trn_estimate_options.cameras) */
} trn_init;

/** @brief Pinhole arrangement the estimator assumes. */
typedef enum trn_pinholes {
    TRN_PINHOLES_AUTO = -1, /**< decide from the initial cameras (the model options' tolerance) */
    TRN_PINHOLES_NONCOLLINEAR = 0,
    TRN_PINHOLES_COLLINEAR = 1
} trn_pinholes;

/** @brief Where the start model puts x0 (the point the trinocular lines are built on, PHT
 *         §3.3). Whether the fit then holds it there or lets it move with the parameters is
 *         ::trn_x0_motion's. Held: FULL's steps are off the directions that move x0 (to first
 *         order); non-collinear MINIMAL starts in a chart whose normal form keeps it there,
 *         collinear MINIMAL's normal form moves x0 and x3 where its Q puts them. EPI does
 *         not see x0. */
typedef enum trn_x0_placement {
    /** The point the initial cameras see at the centroid of every image's points
     *  (triangulated): in the middle of the scene (why: docs/estimate.md). When that point lies
     *  within a sine of 0.05 of the trifocal plane (a scene in a slab around it; seen: at
     *  a pinhole), the default place is taken instead. */
    TRN_X0_CENTRE = 0,
    /** Where ::trn_model_from_cameras puts it by default: it projects at infinity in the three
     *  initial images (PHT §4.1), tilted off the trifocal plane to a sine of at least 0.05. */
    TRN_X0_INFINITY = 1,
    /** Collinear pinholes: x0 and x3 where the first-order distances of the triplets (a
     *  sample of at most 128) best match their geometric distances at the initial cameras:
     *  among 30 ordered pairs of points in six planes through the baseline, 30 degrees
     *  apart, the pair minimising sum |s_k - delta_k| / sum delta_k (s_k the squared norm of
     *  the ::TRN_ERROR_SAMPSON residuals, delta_k the Eq. 15 term of the optimal
     *  triangulation). The planes of x0 and x3 then avoid the data's epipolar planes,
     *  near which the trilinear constraints of Eq. 13 curve strongly (docs/estimate.md).
     *  After each fit the mismatch of the held placement
     *  is measured again at the fitted cameras; while it exceeds 1% and twice the best
     *  candidate's, x0 and x3 are placed anew and the fit repeated (at most 4 fits). Only for
     *  ::TRN_ERROR_SAMPSON: ::TRN_ERROR_TRI_EPI takes ::TRN_X0_INFINITY (the paper's), EPI and
     *  non-collinear SAMPSON ::TRN_X0_CENTRE (the choices: docs/estimate.md). */
    TRN_X0_MATCHED = 2
} trn_x0_placement;

/** @brief Whether the fit holds x0 (and x3) where ::trn_x0_placement put them or lets them move
 *         with the parameters. */
typedef enum trn_x0_motion {
    /** ::TRN_ERROR_TRI_EPI with ::TRN_PARAMS_FULL: three fits from the same start cameras, x0
     *  free from where ::trn_x0_placement puts it (the paper's refinement of every entry of
     *  the retinal bases), x0 held there, and x0 held at the scene's centre (when
     *  ::TRN_X0_CENTRE accepts it); the result is the one whose cameras have the lowest
     *  geometric error (Eq. 15, optimal triangulation) on an evenly spaced sample of at
     *  most 128 of the fitted triplets; its report's costs are that fit's own (each x0 makes
     *  its own cost function), its counts (iterations, evaluations) those of every run (none of the
     *  three alone is reliable: docs/estimate.md). ::TRN_PARAMS_MINIMAL (whose normal form fixes x0): three MINIMAL fits, x0 held
     *  where ::trn_x0_placement puts it, at the centre, and where a FULL fit with x0 free
     *  from the same start left it, chosen the same way. The centre is tried only for
     *  ::TRN_X0_MATCHED (the default placement). ::TRN_X0_HELD for every other error. */
    TRN_X0_MOTION_AUTO = -1,
    /** x0 held (see ::trn_x0_placement). */
    TRN_X0_HELD = 0,
    /** ::TRN_PARAMS_FULL only (MINIMAL's normal form fixes x0: ::TRN_ERR_INVALID_ARGUMENT):
     *  each step also moves along the directions that move x0 (and x3) relative to the
     *  cameras (Eq. 33 / 42: the tangent space is the complement of the gauge alone, 21 / 22
     *  variables). Every trial point must keep pixel cameras that give a model (the guard of
     *  ::trn_estimate) and keep x0 off the trifocal plane: in each camera the volume sine of
     *  the images of the other two pinholes and of x0 (normalised image) at least a tenth of
     *  its start's. Unbounded, the iterate was seen drifting along the nearly flat x0
     *  directions (x0 towards the trifocal plane, the cost still falling by 1e-6 a step) to
     *  cameras of sigma_3 / sigma_1 down to 1e-10. ::TRN_ERROR_EPI does not see x0 and holds
     *  it whatever this says. */
    TRN_X0_FREE = 1
} trn_x0_motion;

/** @brief Options; ::trn_estimate_options_init sets the defaults written beside each field. */
typedef struct trn_estimate_options {
    int error;                 /**< ::trn_error_kind: ::TRN_ERROR_SAMPSON (the paper's: ::TRN_ERROR_TRI_EPI) */
    int params;                /**< ::trn_param_kind: ::TRN_PARAMS_FULL (see the note below on both) */
    int pinholes;              /**< ::trn_pinholes: ::TRN_PINHOLES_AUTO */
    int x0;                    /**< ::trn_x0_placement: ::TRN_X0_MATCHED */
    int init;                  /**< ::trn_init: ::TRN_INIT_SIX_POINT_RANSAC */
    const double *cameras;     /**< 36 doubles (pixel frame) for ::TRN_INIT_GIVEN; NULL */
    int loss;                  /**< ::trn_loss: ::TRN_LOSS_NONE */
    double loss_scale;         /**< px (> 0 and finite with a loss, else ::TRN_ERR_INVALID_ARGUMENT): 1 */
    trn_ransac_options ransac; /**< ::trn_ransac_options_init */
    trn_lm_options lm;         /**< ::trn_lm_options_init with max_iterations 200, function_tolerance 1e-8 */
    int x0_motion;             /**< ::trn_x0_motion: ::TRN_X0_MOTION_AUTO */
} trn_estimate_options;

/** @brief The defaults documented in ::trn_estimate_options. */
TRN_API void trn_estimate_options_init(trn_estimate_options *options);

/** @brief Columns of the paper's Table 1 (9) / Table 3 (12). */
#define TRN_TABLE_MAX 12

/** @brief What ::trn_estimate found. Set `inliers` (n bytes, or NULL) before the call. */
typedef struct trn_estimate_result {
    /** in: n bytes or NULL; out: 1 for an inlier. The robust default: the triplets the final
     *  cameras put within the final threshold (the final fit ran on the set of the round
     *  before, which differs from it by at most 0.5%); other starts: every triplet */
    unsigned char *inliers;
    size_t inlier_count;          /**< how many (the robust default: ransac.inliers) */
    double cameras[36];           /**< the three 3x4 cameras, pixel frame, unit Frobenius norm */
    double initial_cameras[36];   /**< the start of the final fit, same frame */
    trn_model model;              /**< the fitted model of the pixel cameras (x0 where the fit held it) */
    int collinear;                /**< 1 if fitted with collinear pinholes */
    int table_count;              /**< 9 or 12 */
    double table[TRN_TABLE_MAX];  /**< mean |distance| in px per column (::trn_table_column_name), inliers */
    double initial_table[TRN_TABLE_MAX]; /**< the same at the start, with the same x0 */
    double initial_rms;           /**< RMS of the error's residuals in px at the start (SAMPSON: per
                                   *   image point, sqrt(sum |r|^2 / 3n), comparable to Eq. 15's) */
    double final_rms;             /**< and at the end */
    trn_lm_report report;         /**< costs in normalised units (px / scale)^2 */
    trn_ransac_report ransac;     /**< with ::TRN_INIT_SIX_POINT_RANSAC: what each stage of the robust default did */
    double scale;                 /**< px per normalised unit */
    /** ::TRN_ERROR_SAMPSON: sum_k | |r_k|^2 - delta_k | / sum_k delta_k at its fit, over a
     *  sample of at most 128 inliers (delta_k the Eq. 15 term of the optimal triangulation):
     *  how far the first-order distances are from the geometric ones (docs/estimate.md).
     *  -1 for the other errors. */
    double first_order_mismatch;
    /** 1 when, with non-collinear pinholes, first_order_mismatch exceeded
     *  ::TRN_SAMPSON_MISMATCH_MAX (or could not be measured) and the cameras are those of
     *  the bundle adjustment (::trn_bundle_adjust) from the same start; report is then BA's
     *  (iterations: both fits'), and initial_rms / final_rms are the geometric error of
     *  Eq. 15 as for ::TRN_ERROR_GEOMETRIC. Collinear pinholes never fall back (that BA
     *  frees them); their mismatch is reported. */
    int ba_fallback;
    /** The charts the fit went through: 0 for ::TRN_PARAMS_FULL and the bundle adjustment;
     *  ::TRN_PARAMS_MINIMAL: 1, more when, with ::TRN_ERROR_EPI, LM left a degrading chart
     *  for the best one at its iterate (an atlas of Prop. 7 / 8's normal forms, see
     *  ::trn_estimate). */
    int charts;
    /** ::trn_estimate_many: this set's status (what ::trn_estimate returned for it);
     *  ::trn_estimate itself does not write it. */
    int status;
} trn_estimate_result;

/** @brief ::TRN_ERROR_SAMPSON's limit on trn_estimate_result::first_order_mismatch. */
#define TRN_SAMPSON_MISMATCH_MAX 0.05

/**
 * @brief Name of table column k: non-collinear Epi12 Epi13 Tr1 Epi23 Epi21 Tr2 Epi31 Epi32 Tr3
 *        (Table 1); collinear Epi12 Epi13 Tr1A Tr1B Epi23 Epi21 Tr2A Tr2B Epi31 Epi32 Tr3A Tr3B
 *        (Table 3). "unknown" out of range.
 */
TRN_API const char *trn_table_column_name(int collinear, int k);

/**
 * @brief Estimate three cameras from n pixel triplets.
 *
 * Initial cameras (the robust default, linear, or given), the model (collinear or not; x0
 * as options->x0 says), then LM through ::trn_normal_equations.
 *
 * The robust default (::TRN_INIT_SIX_POINT_RANSAC, what ::trn_estimate_options_init sets),
 * in stages (src/estimate/robust.h):
 * 1. sampling: ::trn_ransac_six_point's MSAC on the first-order geometric distance of each
 *    triplet, degenerate samples refused, the threshold following the noise
 *    (::trn_ransac_options); the best model and up to three runners-up whose consensus sets
 *    differ by more than a tenth within 1.5 times its cost;
 * 2. degeneracy: when a homography pair holds half of the best consensus (a dominant
 *    plane), plane-and-parallax completion (cameras from the plane and two triplets off it,
 *    DEGENSAC's idea) gives one more start;
 * 3. the non-robust candidate: the linear cameras of every triplet (of a random 1000 beyond
 *    that), refined on every triplet, unless they explain fewer than half as many;
 * 4. local optimisation and re-growth of every start: LM on its inliers (on a random 300 of
 *    them beyond that), every triplet re-classified from the refined cameras at
 *    sqrt(chi^2_3(0.995)) = 3.58 sigma of their noise (corrected for the 18 degrees of
 *    freedom the fit removes), until the set changes by at most 0.5%; a start far behind
 *    the best one stops; from the leader, refits on every triplet within 4 and 16 times its
 *    threshold (a wrong minimum of a near-degenerate scene leaves a few good triplets at
 *    5-40 px);
 * 5. the choice: the least MSAC cost over all triplets at the largest of the starts'
 *    thresholds (so that clean data are never worse than ::TRN_INIT_LINEAR's fit);
 * 6. the final fit: LM on every inlier of the winner until its set is stable;
 * 7. the consensus check: fewer than max(8, min_inlier_ratio n) inliers, or inliers that a
 *    homography pair explains as well as the cameras do (Torr's GRIC, two standard
 *    deviations in its favour: every point on one plane, seen from about 100 triplets on),
 *    return ::TRN_ERR_NO_CONSENSUS instead of cameras.
 * With ::TRN_ERROR_TRI_EPI every refit of stages 4-6 is by ::TRN_ERROR_SAMPSON (FULL, the
 * default x0), and the winner's inliers are then fitted by TRI_EPI once from its cameras
 * (TRI_EPI refits there let x0 drift round after round: docs/estimate.md).
 * trn_estimate_result::ransac reports each stage (what it reaches, clean and with wrong
 * matches: docs/estimate.md; its cost: bench/bench_robust.c).
 *
 * Inside, each image is centred and all are scaled by one common factor, so that the
 * minimiser is the pixels' one; cameras and tables come back in pixels.
 * Parameterisations: ::TRN_PARAMS_MINIMAL runs on the normal form of Prop. 7 / 8 over an
 * atlas of charts. A chart is, per image, a Euclidean motion of the normalised image
 * (which changes no distance) and one of the 27 column charts (::trn_model_normal_form) in
 * those frames: any origin and pair of orthogonal directions can be basis points. LM
 * starts in the chart of best quality (::trn_model_chart_quality) among 64 frame triples
 * and takes the best chart at its iterate whenever the current chart's quality has fallen
 * below a quarter of its start, the runs joined into one descent (damping carried over;
 * trn_estimate_result::charts counts the charts). The cost must not jump there: for
 * ::TRN_ERROR_EPI (which does not see x0) any chart will do; for ::TRN_ERROR_TRI_EPI with
 * non-collinear pinholes only charts whose normal form keeps x0 where it is (the Q of
 * Eq. 33 diagonal: each camera's chart point on a plane through x0 and two pinholes), so
 * that MINIMAL starts with x0 where options->x0 put it, as FULL does; collinear TRI_EPI
 * keeps its first chart, whose normal form moves x0 and x3. ::TRN_ERROR_SAMPSON sees x0
 * only through the trilinear constraints it keeps and FULL moves it along its orbits as
 * for EPI: MINIMAL takes the best chart of the whole atlas and keeps it (why the atlas and these
 * charts: docs/estimate.md). ::TRN_PARAMS_FULL runs on the 27 entries of the
 * model (x0 placed by options->x0) as a manifold: each step lies in the tangent space orthogonal
 * to the gauge (block scales, diagonal homographies) and to the directions that move x0
 * (Eq. 33 / 42) at the current point, 18 / 16 variables, and the new point is moved back
 * along the gauge (and, for EPI, along the x0 orbits) to a balanced representative.
 * TRI_EPI FULL can end in ::TRN_ERR_DEGENERATE (the iterate drifting to degenerate
 * cameras; docs/estimate.md).
 * ::TRN_ERROR_SAMPSON (the default) runs the same machinery on the first-order error of
 * residual.h (x0 held, as for EPI); with collinear pinholes and ::TRN_X0_MATCHED, x0 and
 * x3 are placed, and re-placed between fits, where its distances match the geometric
 * ones. After the fit its mismatch with the geometric distances is measured
 * (trn_estimate_result::first_order_mismatch); a non-collinear fit beyond
 * ::TRN_SAMPSON_MISMATCH_MAX returns the bundle adjustment from the same start instead.
 * How close to bundle adjustment and how much faster: docs/estimate.md, docs/speed.md.
 * A FULL SAMPSON step into cameras whose pixel model cannot be built is
 * rejected.
 * Error ::TRN_ERROR_GEOMETRIC runs ::trn_bundle_adjust from the same start in the same
 * normalised frame (no robust loss: ::TRN_ERR_INVALID_ARGUMENT otherwise); params is then
 * ignored, and initial_rms / final_rms are the geometric error of Eq. 15 in px.
 * @return ::TRN_OK (see result->report for how LM ended); ::TRN_ERR_NULL_POINTER;
 *         ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE; ::TRN_ERR_INVALID_ARGUMENT (bad options,
 *         ::TRN_INIT_GIVEN without cameras); ::TRN_ERR_TOO_FEW_POINTS (n < 6, or < 7 linear);
 *         ::TRN_ERR_DEGENERATE (every RANSAC sample degenerate, no chart for the minimal
 *         form, degenerate cameras); ::TRN_ERR_NO_CONSENSUS (the robust default: no model
 *         explains a meaningful share of the data, see above); the errors of
 *         ::trn_linear_cameras and ::trn_model_from_cameras; ::TRN_ERR_NO_MEMORY. When
 *         the robust default refuses, only trn_estimate_result::ransac is written (what
 *         each stage found: the counts say why).
 */
TRN_API trn_status trn_estimate(size_t n, const double *triplets, size_t stride, const trn_estimate_options *options,
                                trn_estimate_result *result);

/**
 * @brief ::trn_estimate on `count` independent sets of triplets at once, on a pool of
 *        threads: set i is triplets[i] (n[i] rows, `stride` doubles apart), its result
 *        results[i] (set results[i].inliers to n[i] bytes or NULL before the call, as for
 *        ::trn_estimate), its status results[i].status.
 *
 * The sets are taken in turn by `threads` workers (<= 0: the online cores; never more
 * than count); each result is exactly what ::trn_estimate returns for that set alone, so
 * the results are bitwise the same whatever the number of threads (the robust default is
 * seeded by options->ransac.seed, per set, not by a shared generator). While the call runs,
 * OpenBLAS (when the library is linked to it) is held to one thread, so that the small
 * LAPACK calls inside each fit do not oversubscribe the cores; its previous setting is
 * restored at the end (a process-wide setting: a BLAS call of another of the caller's
 * threads during this call runs single-threaded too). Its speed-up: bench/bench_many.c,
 * docs/parallel.md.
 * @param options one set of options for every set (NULL: the defaults). With
 *                ::TRN_INIT_GIVEN, options->cameras is every set's start.
 * @return ::TRN_OK when every set succeeded; ::TRN_ERR_NULL_POINTER (triplets, n or
 *         results NULL with count > 0, or one triplets[i] NULL: nothing is run);
 *         ::TRN_ERR_INVALID_ARGUMENT for count 0; otherwise the status of the first set
 *         (lowest i) that failed, every set's own in its result (a worker thread that
 *         cannot be started leaves its sets to the others, down to the calling thread).
 */
TRN_API trn_status trn_estimate_many(size_t count, const double *const *triplets, const size_t *n, size_t stride,
                                     const trn_estimate_options *options, int threads,
                                     trn_estimate_result *results);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_ESTIMATE_H */
