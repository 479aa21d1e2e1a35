/* The LM driver on the Moré–Garbow–Hillstrom problems (ACM TOMS 7(1), 1981) from their
 * standard starting points, against the published minima of F = sum f_i^2 (= 2 cost);
 * plus a rank-deficient problem, a callback abort, NaN from the callback, and the fused
 * path. */
#include "trinocular.h"
#include "test_util.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mgh.h"

#define NPROB MGH_COUNT
#define problems mgh_problems

static trn_status eval_mgh(void *user, const double *x, double *r, double *J)
{
    ((const mgh *)user)->f(x, r, J);
    return TRN_OK;
}

/* Solve one problem through the evaluate path; returns F = 2 cost. */
static double solve(const mgh *p, const trn_lm_options *o, double *x, trn_lm_report *rep)
{
    trn_lm_problem pr = {p->n, p->m, eval_mgh, NULL, NULL, (void *)p, NULL, 0, NULL};
    double ws[256];
    ck_assert_uint_le(trn_lm_workspace_size(&pr), 256);
    memcpy(x, p->x0, sizeof(double) * (size_t)p->n);
    ck_assert_int_eq(trn_lm_solve(&pr, o, x, ws, 256, rep), TRN_OK);
    return 2.0 * rep->final_cost;
}

static void strict(trn_lm_options *o)
{
    trn_lm_options_init(o);
    o->max_iterations = 2000;
    o->function_tolerance = 1e-15;
    o->gradient_tolerance = 1e-20;
    o->parameter_tolerance = 1e-15;
}

START_TEST(test_mgh_minima)
{
    const mgh *p = &problems[_i];
    trn_lm_options o;
    strict(&o);
    double x[4];
    trn_lm_report rep;
    const double F = solve(p, &o, x, &rep);
    int hit = 0;
    for (int k = 0; k < p->nmin; ++k) /* zero minima to 1e-12 absolute, the others to 1e-9 relative */
        hit |= p->fmin[k] == 0.0 ? F <= 1e-12 : fabs(F - p->fmin[k]) <= 1e-9 * p->fmin[k];
    ck_assert_msg(hit, "%s: F = %.17g after %d iterations (%s)", p->name, F, rep.iterations,
                  trn_lm_termination_string(rep.termination));
    ck_assert_int_ne(rep.termination, TRN_LM_NUMERICAL_FAILURE);
    ck_assert_int_ne(rep.termination, TRN_LM_MAX_ITERATIONS);
    double r0[16];
    p->f(p->x0, r0, NULL);
    double c0 = 0.0;
    for (int i = 0; i < p->m; ++i)
        c0 += r0[i] * r0[i];
    ck_assert_double_eq_tol(rep.initial_cost, 0.5 * c0, 1e-14 * c0);
    ck_assert_double_le(rep.final_cost, rep.initial_cost);
    for (int i = 0; i < p->n; ++i)
        ck_assert(isfinite(x[i]));
    ck_assert_int_ge(rep.evaluations + rep.jacobian_evaluations, rep.iterations);
}
END_TEST

/* The same problems through the fused path give the same minima. */
typedef struct fused_user {
    const mgh *p;
} fused_user;

static trn_status fused_mgh(void *user, const double *x, double *cost, double *JtJ, double *Jtr)
{
    const mgh *p = ((fused_user *)user)->p;
    double r[16], J[64];
    p->f(x, r, JtJ ? J : NULL);
    double c = 0.0;
    for (int i = 0; i < p->m; ++i)
        c += r[i] * r[i];
    *cost = 0.5 * c;
    if (JtJ) {
        for (int a = 0; a < p->n; ++a) {
            Jtr[a] = 0.0;
            for (int i = 0; i < p->m; ++i)
                Jtr[a] += J[i * p->n + a] * r[i];
            for (int b = 0; b < p->n; ++b) {
                double s = 0.0;
                for (int i = 0; i < p->m; ++i)
                    s += J[i * p->n + a] * J[i * p->n + b];
                JtJ[a * p->n + b] = s;
            }
        }
    }
    return TRN_OK;
}

START_TEST(test_fused_path_same_minima)
{
    const mgh *p = &problems[_i];
    trn_lm_options o;
    strict(&o);
    double x[4], xf[4], ws[256];
    trn_lm_report rep, repf;
    const double F = solve(p, &o, x, &rep);
    fused_user u = {p};
    trn_lm_problem pr = {p->n, 0, NULL, fused_mgh, NULL, &u, NULL, 0, NULL};
    memcpy(xf, p->x0, sizeof xf);
    ck_assert_int_eq(trn_lm_solve(&pr, &o, xf, ws, 256, &repf), TRN_OK);
    ck_assert_double_eq_tol(2.0 * repf.final_cost, F, 1e-10 * (1.0 + F));
}
END_TEST

/* Residuals of x1 + x2 only: J^T J has rank 1 everywhere (a gauge freedom). */
static trn_status rank_deficient(void *user, const double *x, double *r, double *J)
{
    (void)user;
    const double s = x[0] + x[1];
    r[0] = s - 2.0;
    r[1] = exp(0.5 * s) - exp(1.0); /* monotone in s: one minimum, s = 2 */
    r[2] = 0.5 * (s - 2.0);
    if (J)
        J[0] = J[1] = 1.0, J[2] = J[3] = 0.5 * exp(0.5 * s), J[4] = J[5] = 0.5;
    return TRN_OK;
}

START_TEST(test_rank_deficient)
{
    for (int scaling = 0; scaling <= 1; ++scaling) {
        trn_lm_problem pr = {2, 3, rank_deficient, NULL, NULL, NULL, NULL, 0, NULL};
        trn_lm_options o;
        trn_lm_options_init(&o);
        o.diagonal_scaling = scaling;
        double x[2] = {5.0, -7.0}, ws[64];
        trn_lm_report rep;
        ck_assert_int_eq(trn_lm_solve(&pr, &o, x, ws, 64, &rep), TRN_OK);
        ck_assert(isfinite(x[0]) && isfinite(x[1]));
        ck_assert_double_le(2.0 * rep.final_cost, 1e-16);
        ck_assert_double_eq_tol(x[0] + x[1], 2.0, 1e-8);
        ck_assert_int_ne(rep.termination, TRN_LM_NUMERICAL_FAILURE);
    }
}
END_TEST

static int abort_at_3(void *user, int iteration, const double *x, double cost)
{
    (void)user, (void)x, (void)cost;
    return iteration >= 3;
}

START_TEST(test_callback_abort)
{
    trn_lm_problem pr = {2, 2, eval_mgh, NULL, abort_at_3, (void *)&problems[0], NULL, 0, NULL};
    double x[2] = {-1.2, 1}, ws[64];
    trn_lm_report rep;
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, x, ws, 64, &rep), TRN_OK);
    ck_assert_int_eq(rep.termination, TRN_LM_ABORTED);
    ck_assert_int_eq(rep.iterations, 3);
    ck_assert(isfinite(x[0]) && isfinite(x[1]));
    ck_assert_double_le(rep.final_cost, rep.initial_cost);
}
END_TEST

/* NaN beyond x0 > 0.5: Rosenbrock's path crosses it; the steps there are rejected. */
static trn_status nan_region(void *user, const double *x, double *r, double *J)
{
    (void)user;
    rosenbrock(x, r, J);
    if (x[0] > 0.5 && x[0] < 0.9)
        r[0] = NAN;
    return TRN_OK;
}

static trn_status always_nan(void *user, const double *x, double *r, double *J)
{
    (void)user, (void)x;
    r[0] = r[1] = NAN;
    if (J)
        J[0] = J[1] = J[2] = J[3] = 0.0;
    return TRN_OK;
}

static trn_status refuses(void *user, const double *x, double *r, double *J)
{
    (void)user;
    rosenbrock(x, r, J);
    return x[1] > 0.8 && x[1] < 0.95 ? TRN_ERR_DEGENERATE : TRN_OK;
}

START_TEST(test_nan_from_callback)
{
    double x[2] = {-1.2, 1}, ws[64];
    trn_lm_report rep;
    trn_lm_problem pr = {2, 2, nan_region, NULL, NULL, NULL, NULL, 0, NULL};
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, x, ws, 64, &rep), TRN_OK);
    ck_assert(isfinite(x[0]) && isfinite(x[1]));
    ck_assert(isfinite(rep.final_cost));
    ck_assert_double_le(rep.final_cost, rep.initial_cost);
    /* NaN at the start: a numerical failure, x untouched */
    pr.evaluate = always_nan;
    x[0] = -1.2, x[1] = 1;
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, x, ws, 64, &rep), TRN_OK);
    ck_assert_int_eq(rep.termination, TRN_LM_NUMERICAL_FAILURE);
    ck_assert_double_eq(x[0], -1.2);
    /* a callback that refuses points (a status, not NaN) is treated the same way */
    pr.evaluate = refuses;
    x[0] = -1.2, x[1] = 1;
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, x, ws, 64, &rep), TRN_OK);
    ck_assert(isfinite(x[0]) && isfinite(x[1]));
    ck_assert_double_le(rep.final_cost, rep.initial_cost);
}
END_TEST

START_TEST(test_bad_arguments)
{
    double x[2] = {1, 1}, ws[64];
    trn_lm_report rep;
    trn_lm_problem pr = {2, 2, eval_mgh, NULL, NULL, (void *)&problems[0], NULL, 0, NULL};
    trn_lm_options o;
    ck_assert_int_eq(trn_lm_solve(NULL, NULL, x, ws, 64, &rep), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, NULL, ws, 64, &rep), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, x, ws, 3, &rep), TRN_ERR_BAD_STRIDE);
    x[1] = NAN;
    ck_assert_int_eq(trn_lm_solve(&pr, NULL, x, ws, 64, &rep), TRN_ERR_NONFINITE);
    x[1] = 1;
    trn_lm_problem both = pr;
    both.fused = fused_mgh;
    ck_assert_int_eq(trn_lm_solve(&both, NULL, x, ws, 64, &rep), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_uint_eq(trn_lm_workspace_size(&both), 0);
    trn_lm_problem none = pr;
    none.n_params = 0;
    ck_assert_int_eq(trn_lm_solve(&none, NULL, x, ws, 64, &rep), TRN_ERR_INVALID_ARGUMENT);
    trn_lm_options_init(&o);
    o.initial_damping = 0.0;
    ck_assert_int_eq(trn_lm_solve(&pr, &o, x, ws, 64, &rep), TRN_ERR_INVALID_ARGUMENT);
    trn_lm_options_init(&o);
    o.function_tolerance = NAN;
    ck_assert_int_eq(trn_lm_solve(&pr, &o, x, ws, 64, &rep), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_str_eq(trn_lm_termination_string(9), "unknown");
}
END_TEST

/* ---------------------------------------------------------------- manifold steps */

/* The point of the unit sphere S^2 nearest a target b: residuals x - b on the sphere,
 * tangent basis at x from the two unit vectors orthogonal to x. Minimum x = b / |b|,
 * cost 1/2 (|b| - 1)^2. */
static void sphere_tangent(const double *x, double T[3][2])
{
    /* the axis least aligned with x, Gram-Schmidt */
    int k = fabs(x[0]) < fabs(x[1]) ? (fabs(x[0]) < fabs(x[2]) ? 0 : 2) : (fabs(x[1]) < fabs(x[2]) ? 1 : 2);
    double a[3] = {0, 0, 0}, d = 0.0;
    a[k] = 1.0;
    for (int i = 0; i < 3; ++i)
        d += a[i] * x[i];
    double na = 0.0;
    for (int i = 0; i < 3; ++i)
        a[i] -= d * x[i], na += a[i] * a[i];
    na = sqrt(na);
    const double b[3] = {x[1] * a[2] - x[2] * a[1], x[2] * a[0] - x[0] * a[2], x[0] * a[1] - x[1] * a[0]};
    for (int i = 0; i < 3; ++i)
        T[i][0] = a[i] / na, T[i][1] = b[i] / na;
}

static trn_status sphere_eval(void *user, const double *x, double *r, double *J)
{
    const double *b = (const double *)user;
    for (int i = 0; i < 3; ++i)
        r[i] = x[i] - b[i];
    if (J) {
        double T[3][2];
        sphere_tangent(x, T);
        for (int i = 0; i < 3; ++i)
            J[2 * i] = T[i][0], J[2 * i + 1] = T[i][1];
    }
    return TRN_OK;
}

static int plus_calls;

static trn_status sphere_plus(void *user, const double *x, const double *delta, double *xn)
{
    (void)user;
    double T[3][2], nn = 0.0;
    sphere_tangent(x, T);
    for (int i = 0; i < 3; ++i)
        xn[i] = x[i] + T[i][0] * delta[0] + T[i][1] * delta[1], nn += xn[i] * xn[i];
    for (int i = 0; i < 3; ++i)
        xn[i] /= sqrt(nn);
    ++plus_calls;
    return TRN_OK;
}

START_TEST(test_manifold_plus)
{
    double b[3] = {3.0, -1.0, 2.0}, x[3] = {0.0, 0.0, 1.0}, ws[64];
    const double nb = sqrt(14.0);
    trn_lm_problem pr = {2, 3, sphere_eval, NULL, NULL, b, sphere_plus, 3, NULL};
    ck_assert_uint_le(trn_lm_workspace_size(&pr), 64);
    trn_lm_options o;
    trn_lm_options_init(&o);
    o.function_tolerance = 0.0; /* stop on the gradient or the step */
    o.parameter_tolerance = 1e-14;
    trn_lm_report rep;
    plus_calls = 0;
    ck_assert_int_eq(trn_lm_solve(&pr, &o, x, ws, 64, &rep), TRN_OK);
    ck_assert_int_le(rep.termination, TRN_LM_CONVERGED_PARAMETER);
    ck_assert_int_gt(plus_calls, 0);
    for (int i = 0; i < 3; ++i)
        ck_assert_double_eq_tol(x[i], b[i] / nb, 1e-9);
    ck_assert_double_eq_tol(rep.final_cost, 0.5 * (nb - 1.0) * (nb - 1.0), 1e-12);
    /* n_ambient without plus, or smaller than n_params, is a bad problem */
    trn_lm_problem bad = {2, 3, sphere_eval, NULL, NULL, b, NULL, 3, NULL};
    ck_assert_int_eq(trn_lm_solve(&bad, &o, x, ws, 64, &rep), TRN_ERR_INVALID_ARGUMENT);
    bad.plus = sphere_plus, bad.n_ambient = 1;
    ck_assert_int_eq(trn_lm_solve(&bad, &o, x, ws, 64, &rep), TRN_ERR_INVALID_ARGUMENT);
}
END_TEST

int main(void)
{
Suite *s = suite_create("lm");
    TCase *t = tcase_create("lm");
    tcase_add_loop_test(t, test_mgh_minima, 0, NPROB);
    tcase_add_loop_test(t, test_fused_path_same_minima, 0, NPROB);
    tcase_add_test(t, test_rank_deficient);
    tcase_add_test(t, test_callback_abort);
    tcase_add_test(t, test_nan_from_callback);
    tcase_add_test(t, test_bad_arguments);
    tcase_add_test(t, test_manifold_plus);
    suite_add_tcase(s, t);
    return tu_run(s);
}
