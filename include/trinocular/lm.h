/**
 * @file trinocular/lm.h
 * @brief A dense Levenberg–Marquardt solver on callbacks. It knows nothing about
 *        geometry: a problem is a parameter count, a residual count and either an
 *        evaluate callback (residuals and, on request, the Jacobian) or a fused callback
 *        (cost, J^T J and J^T r directly, the path the estimator uses).
 *
 * Cost is 1/2 sum r_i^2 (as in Ceres). Each iteration solves
 * (J^T J + mu D) delta = -J^T r, D = diag(J^T J) clamped to [min_diagonal, max_diagonal]
 * (Marquardt's scaling, on by default) or the identity, by Cholesky (its own for up to 128
 * unknowns, so that small fits never wake a threaded BLAS; LAPACKE dpotrf above; no
 * allocation); when the factorisation fails it falls back to a
 * symmetric eigendecomposition (dsyev_work) and the minimum-norm solution over the
 * eigenvalues above 1e-14 of the largest, so rank-deficient J^T J (gauge freedoms) is
 * handled. A step is accepted when the actual decrease is positive relative to the
 * decrease the quadratic model predicts (ratio > 1e-3); mu then shrinks by
 * max(1/3, 1 - (2 rho - 1)^3) (Nielsen), otherwise it grows by 2, 4, 8, ... A step whose
 * cost is not finite is rejected like any other, so the parameters never come back NaN.
 * With a plus callback the iterate lives on a manifold of dimension n_params embedded in
 * R^n_ambient (gauge-free parameterisations); the parameter tolerance then compares
 * |delta| with |x| of the ambient vector.
 * Termination, as in Ceres: |delta cost| / cost <= function_tolerance after an accepted
 * step, or (MINPACK's predicted-reduction test) a rejected step whose predicted decrease
 * was at most function_tolerance * cost; max_i |g_i| <= gradient_tolerance; |delta| <= parameter_tolerance (|x| +
 * parameter_tolerance); or max_iterations. The solver allocates nothing: the caller
 * passes a workspace of ::trn_lm_workspace_size doubles.
 */
#ifndef TRINOCULAR_LM_H
#define TRINOCULAR_LM_H

#include "trinocular/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/** @brief Why ::trn_lm_solve stopped. */
typedef enum trn_lm_termination {
    TRN_LM_CONVERGED_FUNCTION = 0,  /**< relative cost decrease (or a rejected step's predicted one) below function_tolerance */
    TRN_LM_CONVERGED_GRADIENT = 1,  /**< max |J^T r| below gradient_tolerance */
    TRN_LM_CONVERGED_PARAMETER = 2, /**< step below parameter_tolerance */
    TRN_LM_MAX_ITERATIONS = 3,      /**< max_iterations reached */
    TRN_LM_NUMERICAL_FAILURE = 4,   /**< no finite cost at the start, or no acceptable step at any damping */
    TRN_LM_ABORTED = 5              /**< the iteration callback asked to stop */
} trn_lm_termination;

/** @brief Name of a ::trn_lm_termination; "unknown" out of range. */
TRN_API const char *trn_lm_termination_string(int termination);

/**
 * @brief Residuals and, when J is not NULL, the Jacobian (row-major, n_residuals x n_params)
 *        at x. Return ::TRN_OK, or any other status to reject the point.
 */
typedef trn_status (*trn_lm_evaluate_fn)(void *user, const double *x, double *residuals, double *jacobian);

/**
 * @brief Cost (1/2 sum r^2) and, when JtJ is not NULL, J^T J (n x n, row-major, both
 *        triangles) and J^T r at x. Return ::TRN_OK, or any other status to reject the point.
 */
typedef trn_status (*trn_lm_fused_fn)(void *user, const double *x, double *cost, double *JtJ, double *Jtr);

/** @brief Called after every iteration (accepted or not); a non-zero return stops the solver. */
typedef int (*trn_lm_iteration_fn)(void *user, int iteration, const double *x, double cost);

/**
 * @brief Optional manifold step (as Ceres' Manifold::Plus): x_new = x [+] delta, x of
 *        n_ambient doubles, delta of n_params (the tangent space at x, in which the
 *        callbacks return J, J^T J and J^T r at x). Return ::TRN_OK, or an error to have
 *        the step rejected like a non-finite one.
 */
typedef trn_status (*trn_lm_plus_fn)(void *user, const double *x, const double *delta, double *x_new);

/**
 * @brief Optional, with a fused callback: the problem solves its own normal equations (a
 *        structured or sparse J^T J the dense driver never sees). fused then receives in
 *        JtJ a buffer of n_params doubles for the diagonal of J^T J only, and keeps the
 *        matrix itself; solve returns the delta of (J^T J + mu diag(D)) delta = -g and, in
 *        dAd, delta^T J^T J delta (for the model's predicted decrease).
 * @return 0; a positive value when the damped matrix is not positive definite (the driver
 *         raises mu, as for a failed factorisation); a negative one on a failure.
 */
typedef int (*trn_lm_solve_fn)(void *user, double mu, const double *D, const double *g, double *delta, double *dAd);

/** @brief A least-squares problem. Exactly one of evaluate and fused is set; plus and
 *         n_ambient are zero (NULL) for an ordinary vector of n_params unknowns; solve is
 *         NULL for the driver's dense Cholesky (n_params <= 4096; with solve, up to 2^24). */
typedef struct trn_lm_problem {
    int n_params;                  /**< > 0: the tangent dimension (the size of x without plus) */
    int n_residuals;               /**< > 0 with evaluate; ignored with fused */
    trn_lm_evaluate_fn evaluate;   /**< residuals / Jacobian callback, or NULL */
    trn_lm_fused_fn fused;         /**< cost / normal equations callback, or NULL */
    trn_lm_iteration_fn iteration; /**< optional */
    void *user;                    /**< passed to the callbacks */
    trn_lm_plus_fn plus;           /**< optional: steps go x [+] delta instead of x + delta */
    int n_ambient;                 /**< with plus: the size of x (>= n_params); 0 = n_params */
    trn_lm_solve_fn solve;         /**< optional (fused only): the problem's own linear solver */
} trn_lm_problem;

/** @brief Options; ::trn_lm_options_init sets the defaults written beside each field. */
typedef struct trn_lm_options {
    int max_iterations;         /**< 100 */
    double function_tolerance;  /**< 1e-10 */
    double gradient_tolerance;  /**< 1e-12 */
    double parameter_tolerance; /**< 1e-10 */
    double initial_damping;     /**< mu at the start: 1e-4 (Ceres' initial radius 1e4) */
    int diagonal_scaling;       /**< 1: Marquardt's D = diag(J^T J); 0: D = I */
    double min_diagonal;        /**< 1e-6 */
    double max_diagonal;        /**< 1e32 */
} trn_lm_options;

/** @brief The defaults documented in ::trn_lm_options. */
TRN_API void trn_lm_options_init(trn_lm_options *options);

/** @brief What ::trn_lm_solve did. */
typedef struct trn_lm_report {
    double initial_cost;      /**< 1/2 sum r^2 at the start */
    double final_cost;        /**< 1/2 sum r^2 at the returned x */
    int iterations;           /**< iterations run, accepted or not */
    int accepted_steps;       /**< iterations whose step was taken */
    int evaluations;          /**< cost evaluations (incl. the rejected trial points) */
    int jacobian_evaluations; /**< Jacobian / normal-equation evaluations */
    double gradient_max_norm; /**< max |J^T r| at the returned x */
    double final_damping;     /**< mu at the end */
    int eigen_fallbacks;      /**< solves that needed the eigendecomposition */
    int termination;          /**< ::trn_lm_termination */
} trn_lm_report;

/** @brief Doubles of workspace ::trn_lm_solve needs for this problem; 0 for a bad problem. */
TRN_API size_t trn_lm_workspace_size(const trn_lm_problem *problem);

/**
 * @brief Minimise 1/2 sum r^2 from x (in: the start; out: the best point found).
 * @return ::TRN_OK whenever a report was produced (see report->termination, including
 *         ::TRN_LM_NUMERICAL_FAILURE and ::TRN_LM_ABORTED; x is then the best finite point);
 *         ::TRN_ERR_NULL_POINTER; ::TRN_ERR_INVALID_ARGUMENT for a bad problem or options;
 *         ::TRN_ERR_BAD_STRIDE for a workspace smaller than ::trn_lm_workspace_size;
 *         ::TRN_ERR_NONFINITE for a non-finite start.
 */
TRN_API trn_status trn_lm_solve(const trn_lm_problem *problem, const trn_lm_options *options, double *x,
                                double *workspace, size_t workspace_size, trn_lm_report *report);

#ifdef __cplusplus
}
#endif

#endif /* TRINOCULAR_LM_H */
