/* Dense Levenberg–Marquardt on callbacks (see trinocular/lm.h). Knows nothing about geometry. */
#include "trinocular/lm.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

static const char *const termination_names[6] = {
    "converged: function tolerance", "converged: gradient tolerance", "converged: parameter tolerance",
    "maximum iterations",            "numerical failure",             "aborted by the iteration callback",
};

const char *trn_lm_termination_string(int termination)
{
    if (termination < 0 || termination > 5)
        return "unknown";
    return termination_names[termination];
}

void trn_lm_options_init(trn_lm_options *o)
{
    if (!o)
        return;
    o->max_iterations = 100;
    o->function_tolerance = 1e-10;
    o->gradient_tolerance = 1e-12;
    o->parameter_tolerance = 1e-10;
    o->initial_damping = 1e-4;
    o->diagonal_scaling = 1;
    o->min_diagonal = 1e-6;
    o->max_diagonal = 1e32;
}

/* The driver's dense limit, and the limit with the problem's own solver. */
#define LM_MAX_DENSE 4096
#define LM_MAX_SOLVE (1 << 24)

static int problem_ok(const trn_lm_problem *p)
{
    const int limit = p->solve ? LM_MAX_SOLVE : LM_MAX_DENSE;
    if (p->n_params <= 0 || p->n_params > limit || (!p->evaluate == !p->fused) || (p->solve && !p->fused))
        return 0;
    if (p->plus ? (p->n_ambient != 0 && (p->n_ambient < p->n_params || p->n_ambient > limit)) : p->n_ambient != 0)
        return 0;
    return !p->evaluate || p->n_residuals > 0;
}

static int options_ok(const trn_lm_options *o)
{
    const double v[6] = {o->function_tolerance, o->gradient_tolerance, o->parameter_tolerance, o->initial_damping,
                         o->min_diagonal, o->max_diagonal};
    for (int i = 0; i < 6; ++i)
        if (!isfinite(v[i]) || v[i] < 0.0)
            return 0;
    return o->max_iterations >= 0 && o->initial_damping > 0.0 && o->min_diagonal <= o->max_diagonal &&
           (o->diagonal_scaling == 0 || o->diagonal_scaling == 1);
}

static size_t ambient(const trn_lm_problem *p)
{
    return (size_t)(p->plus && p->n_ambient ? p->n_ambient : p->n_params);
}

size_t trn_lm_workspace_size(const trn_lm_problem *p)
{
    if (!p || !problem_ok(p))
        return 0;
    const size_t n = (size_t)p->n_params, m = p->evaluate ? (size_t)p->n_residuals : 0;
    if (p->solve) /* diag(A), g, D, delta, x_new (ambient): the problem keeps its matrix */
        return 4 * n + ambient(p) + 8;
    /* A, M (factor / eigenvectors), g, D, delta, x_new (ambient), eigenvalues, dsyev work
     * (3n), residuals and Jacobian for the evaluate path */
    return 2 * n * n + 7 * n + ambient(p) + m + m * n;
}

typedef struct lm_state {
    const trn_lm_problem *p;
    size_t n, m;
    double *r, *J; /* evaluate path */
    int evaluations, jacobian_evaluations;
} lm_state;

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Cost and, with A != NULL, the normal equations at x. Returns 0 if the point is rejected. */
static int evaluate(lm_state *s, const double *x, double *cost, double *A, double *g)
{
    const trn_lm_problem *p = s->p;
    const size_t n = s->n, m = s->m;
    if (A)
        ++s->jacobian_evaluations;
    else
        ++s->evaluations;
    if (p->fused) {
        if (p->fused(p->user, x, cost, A, g) != TRN_OK || !isfinite(*cost))
            return 0;
        return !A || (all_finite(A, p->solve ? n : n * n) && all_finite(g, n));
    }
    if (p->evaluate(p->user, x, s->r, A ? s->J : NULL) != TRN_OK || !all_finite(s->r, m))
        return 0;
    double c = 0.0;
    for (size_t i = 0; i < m; ++i)
        c += s->r[i] * s->r[i];
    *cost = 0.5 * c;
    if (!isfinite(*cost))
        return 0;
    if (!A)
        return 1;
    if (!all_finite(s->J, m * n))
        return 0;
    memset(A, 0, n * n * sizeof(double));
    memset(g, 0, n * sizeof(double));
    for (size_t i = 0; i < m; ++i) {
        const double *row = s->J + i * n;
        for (size_t a = 0; a < n; ++a) {
            if (row[a] == 0.0)
                continue;
            g[a] += row[a] * s->r[i];
            for (size_t b = a; b < n; ++b)
                A[a * n + b] += row[a] * row[b];
        }
    }
    for (size_t a = 0; a < n; ++a)
        for (size_t b = 0; b < a; ++b)
            A[a * n + b] = A[b * n + a];
    return all_finite(A, n * n);
}

static double norm2(const double *v, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; ++i)
        s += v[i] * v[i];
    return sqrt(s);
}

/* Up to this size the driver factors with its own Cholesky: the small systems of the
 * estimator's fits then never reach LAPACK, whose OpenBLAS would wake its threads for a
 * 27 x 27 triangular solve (seen: 14% of a 20-triplet fit's CPU in OpenBLAS's spinning
 * threads), and the fit runs on one thread whatever OpenBLAS is set to. */
#define LM_OWN_CHOLESKY_MAX 128

/* v within [lo, hi], lo for a NaN v (fmin(fmax(v, lo), hi) without the calls: the loops
 * of small problems, the per-point triangulations' among them, spent a tenth of LM's own
 * time in them). */
static inline double clamp(double v, double lo, double hi)
{
    return v > lo ? (v < hi ? v : hi) : lo;
}

/* Solve (A + mu D) delta = -g. M and the tail of the workspace are scratch. Returns 0 on
 * success, 1 if the eigen fallback was used, -1 on failure. */
static int solve_step(size_t n, const double *A, const double *D, double mu, const double *g, double *M, double *w,
                      double *work, double *delta)
{
    const lapack_int N = (lapack_int)n;
    for (size_t i = 0; i < n * n; ++i)
        M[i] = A[i];
    for (size_t i = 0; i < n; ++i)
        M[i * n + i] += mu * D[i];
    if (n <= LM_OWN_CHOLESKY_MAX) {
        for (size_t i = 0; i < n; ++i)
            delta[i] = -g[i];
        if (trn_la_spd_solve((int)n, M, delta) == 0)
            return 0;
    } else if (LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', N, M, N) == 0) {
        /* symmetric: row- and column-major are the same matrix; column-major needs no copy */
        for (size_t i = 0; i < n; ++i)
            delta[i] = -g[i];
        if (LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'U', N, 1, M, N, delta, N) == 0 && all_finite(delta, n))
            return 0;
    }
    for (size_t i = 0; i < n * n; ++i)
        M[i] = A[i];
    for (size_t i = 0; i < n; ++i)
        M[i * n + i] += mu * D[i];
    if (LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'V', 'U', N, M, N, w, work, (lapack_int)(3 * n)) != 0)
        return -1;
    const double wmax = fmax(fabs(w[n - 1]), fabs(w[0]));
    memset(delta, 0, n * sizeof(double));
    for (size_t k = 0; k < n; ++k) {
        if (!(w[k] > 1e-14 * wmax))
            continue; /* the null space of a gauge freedom: no step along it */
        const double *v = M + k * n; /* eigenvector k: column k in column-major */
        double c = 0.0;
        for (size_t i = 0; i < n; ++i)
            c += v[i] * g[i];
        c = -c / w[k];
        for (size_t i = 0; i < n; ++i)
            delta[i] += c * v[i];
    }
    return all_finite(delta, n) ? 1 : -1;
}

/* The driver's working arrays in the caller's workspace (trn_lm_workspace_size). */
typedef struct lm_arrays {
    double *A, *M, *g, *D, *delta, *xn, *w, *eigwork;
} lm_arrays;

/* The damped step (A + mu D) delta = -g, D = diag(A) clamped (or I): through the problem's own
 * solve (own: then dAd is its delta^T A delta) or solve_step. Returns 0 solved, 1 solved by the
 * eigen fallback, -1 not solved (more damping), -2 the problem's solve failed. */
static int lm_damped_step(const trn_lm_problem *problem, const trn_lm_options *o, size_t n, int own, double mu,
                          lm_arrays *a, double *dAd)
{
    for (size_t i = 0; i < n; ++i)
        a->D[i] = o->diagonal_scaling ? clamp(a->A[own ? i : i * n + i], o->min_diagonal, o->max_diagonal) : 1.0;
    *dAd = 0.0;
    if (!own)
        return solve_step(n, a->A, a->D, mu, a->g, a->M, a->w, a->eigwork, a->delta);
    const int r = problem->solve(problem->user, mu, a->D, a->g, a->delta, dAd);
    if (r < 0)
        return -2;
    return r == 0 && all_finite(a->delta, n) && isfinite(*dAd) ? 0 : -1;
}

/* The decrease the quadratic model predicts: -(g.delta + 1/2 delta^T A delta) (own: dAd given). */
static double lm_predicted(size_t n, int own, const lm_arrays *a, double dAd)
{
    double gd = 0.0;
    for (size_t i = 0; i < n; ++i) {
        gd += a->g[i] * a->delta[i];
        if (own)
            continue;
        double Ad = 0.0;
        for (size_t b = 0; b < n; ++b)
            Ad += a->A[i * n + b] * a->delta[b];
        dAd += a->delta[i] * Ad;
    }
    return -(gd + 0.5 * dAd);
}

/* The damping and the run's state between iterations. */
typedef struct lm_run {
    double mu, nu, cost;
    int term; /* TRN_LM_MAX_ITERATIONS while running */
} lm_run;

/* An accepted step to xn (cost cost_new, gain ratio rho): x moves, A and g are evaluated there,
 * the damping falls; 1 when the run ends here (term set). */
static int lm_accept(lm_state *s, const trn_lm_options *o, int it, double rho, double cost_new, double *x,
                     lm_arrays *a, lm_run *run, trn_lm_report *rep)
{
    const trn_lm_problem *problem = s->p;
    const double decrease = run->cost - cost_new, old = run->cost;
    memcpy(x, a->xn, ambient(problem) * sizeof(double));
    if (!evaluate(s, x, &run->cost, a->A, a->g)) {
        run->term = TRN_LM_NUMERICAL_FAILURE; /* x is finite: it had a finite cost */
        run->cost = cost_new;
        return 1;
    }
    ++rep->accepted_steps;
    const double q = 2.0 * rho - 1.0, f = 1.0 - q * q * q;
    run->mu *= fmax(1.0 / 3.0, f);
    run->nu = 2.0;
    if (problem->iteration && problem->iteration(problem->user, it + 1, x, run->cost)) {
        run->term = TRN_LM_ABORTED;
        return 1;
    }
    if (decrease <= o->function_tolerance * old) {
        run->term = TRN_LM_CONVERGED_FUNCTION;
        return 1;
    }
    return 0;
}

/* A rejected step (ok: its cost was evaluated; predicted: the model's decrease): the damping
 * rises; 1 when the run ends here (term set). */
static int lm_reject(const trn_lm_problem *problem, const trn_lm_options *o, int it, int ok, double predicted,
                     const double *x, lm_run *run)
{
    /* the model promised less than the function tolerance: a step it accepts cannot gain more
     * than about that (MINPACK's predicted-reduction test; the cost's rounding noise is then
     * what rejected it) */
    if (ok && predicted >= 0.0 && predicted <= o->function_tolerance * run->cost) {
        run->term = TRN_LM_CONVERGED_FUNCTION;
        return 1;
    }
    run->mu *= run->nu, run->nu *= 2.0;
    if (problem->iteration && problem->iteration(problem->user, it + 1, x, run->cost)) {
        run->term = TRN_LM_ABORTED;
        return 1;
    }
    if (!(run->mu < 1e32)) {
        run->term = TRN_LM_NUMERICAL_FAILURE;
        return 1;
    }
    return 0;
}

trn_status trn_lm_solve(const trn_lm_problem *problem, const trn_lm_options *options, double *x, double *workspace,
                        size_t workspace_size, trn_lm_report *report)
{
    if (!problem || !x || !workspace || !report)
        return TRN_ERR_NULL_POINTER;
    trn_lm_options defaults;
    trn_lm_options_init(&defaults);
    const trn_lm_options *o = options ? options : &defaults;
    if (!problem_ok(problem) || !options_ok(o))
        return TRN_ERR_INVALID_ARGUMENT;
    if (workspace_size < trn_lm_workspace_size(problem))
        return TRN_ERR_BAD_STRIDE;
    const size_t n = (size_t)problem->n_params, na = ambient(problem);
    if (!all_finite(x, na))
        return TRN_ERR_NONFINITE;

    lm_state s = {problem, n, problem->evaluate ? (size_t)problem->n_residuals : 0, NULL, NULL, 0, 0};
    const int own = problem->solve != NULL; /* the problem solves; A is diag(J^T J) */
    lm_arrays a;
    a.A = workspace, a.M = a.A + (own ? n : n * n), a.g = a.M + (own ? 0 : n * n), a.D = a.g + n;
    a.delta = a.D + n, a.xn = a.delta + n, a.w = a.xn + na, a.eigwork = a.w + n; /* dsyev: 3n */
    s.r = a.eigwork + 3 * n;
    s.J = s.r + s.m;

    trn_lm_report rep;
    memset(&rep, 0, sizeof rep);
    lm_run run = {o->initial_damping, 2.0, 0.0, TRN_LM_MAX_ITERATIONS};
    if (!evaluate(&s, x, &run.cost, a.A, a.g)) {
        rep.termination = TRN_LM_NUMERICAL_FAILURE;
        rep.initial_cost = rep.final_cost = NAN;
        rep.evaluations = s.evaluations;
        rep.jacobian_evaluations = s.jacobian_evaluations;
        *report = rep;
        return TRN_OK;
    }
    rep.initial_cost = run.cost;
    int it = 0;
    for (; it < o->max_iterations; ++it) {
        if (trn_max_abs(a.g, (int)n) <= o->gradient_tolerance) {
            run.term = TRN_LM_CONVERGED_GRADIENT;
            break;
        }
        double dAd;
        const int solved = lm_damped_step(problem, o, n, own, run.mu, &a, &dAd);
        if (solved == -2) {
            run.term = TRN_LM_NUMERICAL_FAILURE;
            break;
        }
        if (solved < 0) {
            run.mu *= run.nu, run.nu *= 2.0;
            if (!(run.mu < 1e32)) {
                run.term = TRN_LM_NUMERICAL_FAILURE;
                break;
            }
            continue;
        }
        rep.eigen_fallbacks += solved;
        if (norm2(a.delta, n) <= o->parameter_tolerance * (norm2(x, na) + o->parameter_tolerance)) {
            run.term = TRN_LM_CONVERGED_PARAMETER;
            break;
        }
        int stepped = 1;
        if (problem->plus)
            stepped = problem->plus(problem->user, x, a.delta, a.xn) == TRN_OK;
        else
            for (size_t i = 0; i < n; ++i)
                a.xn[i] = x[i] + a.delta[i];
        const double predicted = lm_predicted(n, own, &a, dAd);
        double cost_new;
        const int ok = stepped && all_finite(a.xn, na) && evaluate(&s, a.xn, &cost_new, NULL, NULL);
        const double rho = ok && predicted > 0.0 ? (run.cost - cost_new) / predicted : -1.0;
        const int done = ok && rho > 1e-3 ? lm_accept(&s, o, it, rho, cost_new, x, &a, &run, &rep)
                                          : lm_reject(problem, o, it, ok, predicted, x, &run);
        if (done) {
            ++it;
            break;
        }
    }
    rep.iterations = it;
    rep.final_cost = run.cost;
    rep.gradient_max_norm = trn_max_abs(a.g, (int)n);
    rep.final_damping = run.mu;
    rep.termination = run.term;
    rep.evaluations = s.evaluations;
    rep.jacobian_evaluations = s.jacobian_evaluations;
    *report = rep;
    return TRN_OK;
}
