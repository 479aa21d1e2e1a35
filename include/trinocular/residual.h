/**
 * @file trinocular/residual.h
 * @brief Batched residual kernels: epipolar and trinocular distances (PHT Eq. 16-18),
 *        their Jacobians, fused normal equations with robust losses, a float32 variant,
 *        and the choice of the instruction set they run on.
 *
 * @section res_layout Data layout
 * Triplets are pixel rows x1 y1 x2 y2 x3 y3; row k starts at triplets + k * stride
 * (stride >= 6 doubles). The kernels work on structure-of-arrays blocks internally;
 * ::trn_residuals_soa takes that layout directly (six arrays of length ld: x1 at soa,
 * y1 at soa + ld, ..., y3 at soa + 5 ld), and ::trn_triplets_to_soa converts.
 *
 * @section res_order Residuals per triplet
 * ::TRN_ERROR_TRI_EPI: the 6 epipolar distances Epi12 Epi13 Epi23 Epi21 Epi31 Epi32, then
 * the trinocular ones Tr1 Tr2 Tr3 (collinear: Tr1A Tr1B Tr2A Tr2B Tr3A Tr3B): 9 or 12,
 * the same signed values as ::trn_model_distances. ::TRN_ERROR_EPI: the first 6.
 *
 * @section res_sampson The first-order error, TRN_ERROR_SAMPSON
 * Each triplet has four constraint polynomials, each linear in every image point: the
 * epipolar ones E12, E13, E23 and the trilinear one of Eq. 7 (collinear pinholes: E12,
 * E13 and the two of Eq. 13; E23 follows from E12 and E13 there). On exactly
 * corresponding triplets their gradients G (4 x 6, with respect to the six pixel
 * coordinates) have rank 3. The kernel keeps the three whose gradients are best
 * conditioned (it leaves out the constraint e maximising det(M_{-e}) M_ee, M = G G^T;
 * near the trifocal plane that keeps the trilinear one, elsewhere often the three
 * epipolar ones) and whitens them: with G3 G3^T = L L^T the residuals are r = L^{-1} c3,
 * so |r|^2 = c3^T (G3 G3^T)^{-1} c3 is the first-order (Sampson) approximation of the
 * triplet's squared geometric distance of Eq. 15, in px^2. The three residuals are
 * defined up to a rotation (only |r| means something). By default the choice of subset is
 * made anew at each evaluation, so the cost jumps (at second order in the distance) where
 * it changes; ::trn_normal_options.sampson_subset holds the choices instead (with
 * hysteresis), which makes the cost smooth along a Levenberg–Marquardt step (the
 * estimator's path: a step is judged on the subsets of the point it was linearised at).
 * The Jacobian is exact (docs/estimate.md), dense in the 27 entries (for the subset used).
 * The float32 kernel refuses it.
 *
 * @section res_params Parameters
 * Jacobians are taken with respect to the full parameters (27, ::TRN_PARAMS_FULL,
 * model.h) or the minimal ones (18 / 16, ::TRN_PARAMS_MINIMAL with a chart): the
 * columns of ::trn_param_map. For the minimal kind the model is expected in normal form
 * for the chart (::trn_model_normal_form, ::trn_model_from_params); elsewhere the
 * columns are still the partial derivatives with respect to those entries.
 *
 * @section res_isa Instruction sets
 * One algorithm source (kernels/residual_body.h) is compiled for scalar C99, SSE2,
 * AVX2+FMA, AVX-512F and NEON; the best one the CPU and the OS support is chosen once,
 * thread-safely, at the first call. The environment variable
 * TRINOCULAR_ISA=scalar|sse2|avx2|avx512|neon overrides the choice; an ISA this build or
 * machine cannot run makes every kernel call return ::TRN_ERR_UNSUPPORTED (and prints one
 * line on stderr, the library's only message) until ::trn_kernel_force_isa succeeds.
 * Results of different ISAs agree to rounding (FMA contracts differently); the scalar
 * kernel is the reference. Work per call is split into blocks; stack use stays below
 * 48 KiB and nothing is allocated. The functions that name and choose the ISA are in
 * trinocular/isa.h (included here).
 */
#ifndef TRINOCULAR_RESIDUAL_H
#define TRINOCULAR_RESIDUAL_H

#include "trinocular/common.h"
#include "trinocular/isa.h"
#include "trinocular/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Which error the residuals make up (PHT §4). */
typedef enum trn_error_kind {
    TRN_ERROR_TRI_EPI = 0, /**< trinocular-epipolar, Eq. 17 / Eq. 18 */
    TRN_ERROR_EPI = 1,     /**< epipolar only, Eq. 16 */
    /* 2 is ::TRN_ERROR_GEOMETRIC, which only the estimator accepts (trinocular/estimate.h) */
    /** first-order (Sampson) geometric error of the epipolar and trilinear constraints
     *  (Eq. 7 / Eq. 13 and the epipolar constraints behind Eq. 16): 3 residuals per
     *  triplet, @ref res_sampson. Not a PHT error: a better-conditioned variant of it. */
    TRN_ERROR_SAMPSON = 3
} trn_error_kind;

/** @brief Robust losses of the fused normal equations (IRLS form). */
typedef enum trn_loss {
    TRN_LOSS_NONE = 0,   /**< rho(s) = s */
    TRN_LOSS_HUBER = 1,  /**< rho(s) = s for |r| <= d, 2 d |r| - d^2 beyond; weight min(1, d / |r|) */
    TRN_LOSS_CAUCHY = 2  /**< rho(s) = d^2 log(1 + s / d^2); weight 1 / (1 + s / d^2) */
} trn_loss;

/** @brief Residuals per triplet: 6 (::TRN_ERROR_EPI), 9, or 12 (collinear), 3 (::TRN_ERROR_SAMPSON);
 *         -1 for bad arguments. */
TRN_API int trn_residual_count(const trn_model *model, int error);

/**
 * @brief Signed residuals of n triplets (PHT Eq. 16-18), in the order of @ref res_order.
 * @param r out: row k (trn_residual_count values) at r + k * r_stride.
 * @return ::TRN_OK; ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT (bad error kind);
 *         ::TRN_ERR_BAD_STRIDE; ::TRN_ERR_NONFINITE (triplets or model, checked before
 *         anything is written); ::TRN_ERR_DEGENERATE if a line is undefined for some triplet
 *         (the rows of that block and later ones are then unspecified);
 *         ::TRN_ERR_UNSUPPORTED (see @ref res_isa).
 */
TRN_API trn_status trn_residuals(const trn_model *model, int error, size_t n, const double *triplets,
                                 size_t stride, double *r, size_t r_stride);

/**
 * @brief ::trn_residuals on structure-of-arrays data: six arrays of length ld (x1, y1, ...,
 *        y3), residual t of triplet k written at r[t * ldr + k]. ld, ldr >= n. On
 *        ::TRN_ERR_DEGENERATE the residuals of that block and later ones are unspecified.
 * @return as ::trn_residuals.
 */
TRN_API trn_status trn_residuals_soa(const trn_model *model, int error, size_t n, const double *soa, size_t ld,
                                     double *r, size_t ldr);

/** @brief Interleaved rows (stride >= 6) to the six arrays of ::trn_residuals_soa (ld >= n). */
TRN_API trn_status trn_triplets_to_soa(size_t n, const double *triplets, size_t stride, double *soa, size_t ld);

/**
 * @brief Residuals and their Jacobian (@ref res_params).
 * @param r out: n * k residuals, triplet-major (k = ::trn_residual_count).
 * @param J out: (n k) x p row-major, p = trn_param_count(params, collinear) (::trn_param_count); row k*t + i
 *        is the gradient of residual i of triplet t.
 * @return as ::trn_residuals; ::TRN_ERR_INVALID_ARGUMENT for a bad params kind or chart.
 */
TRN_API trn_status trn_residuals_jacobian(const trn_model *model, int error, int params, const int chart[3],
                                          size_t n, const double *triplets, size_t stride, double *r, double *J);

/**
 * @brief First-order (Sampson) correction of triplets towards exact correspondence: row u
 *        becomes u - G3^T (G3 G3^T)^{-1} c3 (@ref res_sampson), to first order the nearest
 *        triplet on which the kept constraints vanish; |u - out| is the norm of the triplet's
 *        ::TRN_ERROR_SAMPSON residuals. A consistent triplet is a start for triangulation
 *        that does not depend on the projective frame (trinocular/triangulate.h).
 * @param out rows of 6 at out + k * out_stride (out may be triplets with the same stride).
 * @return as ::trn_residuals (::TRN_ERR_DEGENERATE when the kept constraints' gradients
 *         are singular for some triplet; out is then unspecified from its block on).
 */
TRN_API trn_status trn_sampson_correct(const trn_model *model, size_t n, const double *triplets, size_t stride,
                                       double *out, size_t out_stride);

/** @brief What ::trn_normal_equations accumulates. Defaults by ::trn_normal_options_init. */
typedef struct trn_normal_options {
    int error;         /**< ::trn_error_kind; default ::TRN_ERROR_TRI_EPI */
    int params;        /**< ::trn_param_kind; default ::TRN_PARAMS_FULL */
    int chart[3];      /**< the chart of the minimal kind; default {2, 2, 2} */
    int loss;          /**< ::trn_loss; default ::TRN_LOSS_NONE */
    double loss_scale; /**< d of the loss, in px (> 0); default 1 */
    /** ::TRN_ERROR_SAMPSON only (ignored otherwise). NULL (default): each triplet's kept
     *  constraints are chosen at the model (@ref res_sampson). Else n bytes, in and out:
     *  in, the constraint (0-3, residual order E12 E13 E23 trilinear; collinear: E12 E13
     *  and the two of Eq. 13) each triplet leaves out, or ::TRN_SAMPSON_SUBSET_NONE; out,
     *  the one it left out: the best-conditioned one where its score (det(M_-e) M_ee)
     *  exceeds sampson_hysteresis times the held one's or none is held, else the held one. */
    unsigned char *sampson_subset;
    /** >= 1, or INFINITY to hold every subset given; default 4. */
    double sampson_hysteresis;
} trn_normal_options;

/** @brief ::trn_normal_options.sampson_subset entry: nothing held, choose at the model. */
#define TRN_SAMPSON_SUBSET_NONE 255

/** @brief Defaults documented in ::trn_normal_options. */
TRN_API void trn_normal_options_init(trn_normal_options *options);

/**
 * @brief Fused normal equations: cost = 1/2 sum rho(r_i^2), J^T W J and J^T W r with the
 *        IRLS weights w_i = rho'(r_i^2), accumulated without storing J (memory independent
 *        of n). Each residual touches only the 12 (epipolar) or 18 (trinocular) parameters
 *        of the rows it uses, and only those products are formed. For ::TRN_ERROR_SAMPSON
 *        the loss acts on each triplet's |r| (one weight for its three residuals), which
 *        keeps it independent of the rotation of r.
 * @param JtJ out: p x p row-major, both triangles filled (p = ::trn_param_count).
 * @param Jtr out: p.
 * @return as ::trn_residuals (a degenerate triplet makes the sums non-finite: then
 *         ::TRN_ERR_DEGENERATE and the outputs are untouched); ::TRN_ERR_INVALID_ARGUMENT for
 *         bad options (loss_scale <= 0 with a loss, a bad kind or chart).
 */
TRN_API trn_status trn_normal_equations(const trn_model *model, size_t n, const double *triplets,
                                        size_t stride, const trn_normal_options *options, double *cost, double *JtJ,
                                        double *Jtr);

/**
 * @brief The cost of ::trn_normal_equations alone (1/2 sum rho(r_i^2), the same options,
 *        sampson_subset and hysteresis included), at the price of the residuals: what a
 *        Levenberg–Marquardt trial point needs.
 * @return as ::trn_normal_equations.
 */
TRN_API trn_status trn_normal_cost(const trn_model *model, size_t n, const double *triplets,
                                   size_t stride, const trn_normal_options *options, double *cost);

/**
 * @brief Float32 residuals for scoring many candidate models (RANSAC).
 *
 * Accuracy against ::trn_residuals on pixel-scale data, relative to max(|r|, 1 px):
 * median 5e-6; worst 2e-4 for the epipolar distances and 1e-2 for the trinocular ones
 * (measured, docs/kernels.md). Each line is a combination of two lines through one point
 * (an epipole; for trinocular lines the image of x0, at infinity by default), and float32
 * rounding of the dot products is amplified by that point's distance over |r|.
 *
 * Each image is first moved, in double, to coordinates centred on the data's centroid
 * and scaled to unit RMS distance (the model's rows follow), which keeps float32 away
 * from cancellation; distances are scaled back to pixels.
 * @param triplets float32 rows x1 y1 ... y3 with a stride in floats.
 * @return as ::trn_residuals; ::TRN_ERR_INVALID_ARGUMENT for ::TRN_ERROR_SAMPSON.
 */
TRN_API trn_status trn_residuals_f32(const trn_model *model, int error, size_t n, const float *triplets,
                                     size_t stride, float *r, size_t r_stride);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_RESIDUAL_H */
