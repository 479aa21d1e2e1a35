/* The LM driver on the Moré–Garbow–Hillstrom problems (ACM TOMS 7(1), 1981) from their
 * standard starting points, against the published minima of F = sum f_i^2 (= 2 cost);
 * plus a rank-deficient problem, a callback abort, NaN from the callback, and the fused
 * path. */
#include "trinocular.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct mgh {
    const char *name;
    int n, m;
    double x0[4];
    double fmin[2]; /* published minima of F (Freudenstein-Roth has a local one too) */
    int nmin;
    void (*f)(const double *x, double *r, double *J);
} mgh;

static void rosenbrock(const double *x, double *r, double *J)
{
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    if (J) {
        J[0] = -20 * x[0], J[1] = 10;
        J[2] = -1, J[3] = 0;
    }
}

static void freudenstein_roth(const double *x, double *r, double *J)
{
    r[0] = -13 + x[0] + ((5 - x[1]) * x[1] - 2) * x[1];
    r[1] = -29 + x[0] + ((x[1] + 1) * x[1] - 14) * x[1];
    if (J) {
        J[0] = 1, J[1] = 10 * x[1] - 3 * x[1] * x[1] - 2;
        J[2] = 1, J[3] = 3 * x[1] * x[1] + 2 * x[1] - 14;
    }
}

static void powell_badly_scaled(const double *x, double *r, double *J)
{
    r[0] = 1e4 * x[0] * x[1] - 1;
    r[1] = exp(-x[0]) + exp(-x[1]) - 1.0001;
    if (J) {
        J[0] = 1e4 * x[1], J[1] = 1e4 * x[0];
        J[2] = -exp(-x[0]), J[3] = -exp(-x[1]);
    }
}

static void brown_badly_scaled(const double *x, double *r, double *J)
{
    r[0] = x[0] - 1e6;
    r[1] = x[1] - 2e-6;
    r[2] = x[0] * x[1] - 2;
    if (J) {
        J[0] = 1, J[1] = 0;
        J[2] = 0, J[3] = 1;
        J[4] = x[1], J[5] = x[0];
    }
}

static void beale(const double *x, double *r, double *J)
{
    static const double y[3] = {1.5, 2.25, 2.625};
    for (int i = 0; i < 3; ++i) {
        const double p = pow(x[1], i + 1);
        r[i] = y[i] - x[0] * (1 - p);
        if (J) {
            J[2 * i] = -(1 - p);
            J[2 * i + 1] = x[0] * (i + 1) * pow(x[1], i);
        }
    }
}

static void helical_valley(const double *x, double *r, double *J)
{
    const double tpi = 8.0 * atan(1.0);
    const double theta = atan(x[1] / x[0]) / tpi + (x[0] < 0 ? 0.5 : 0.0);
    const double rr = sqrt(x[0] * x[0] + x[1] * x[1]);
    r[0] = 10 * (x[2] - 10 * theta);
    r[1] = 10 * (rr - 1);
    r[2] = x[2];
    if (J) {
        const double d = x[0] * x[0] + x[1] * x[1];
        J[0] = 100 * x[1] / (tpi * d), J[1] = -100 * x[0] / (tpi * d), J[2] = 10;
        J[3] = 10 * x[0] / rr, J[4] = 10 * x[1] / rr, J[5] = 0;
        J[6] = 0, J[7] = 0, J[8] = 1;
    }
}

static void bard(const double *x, double *r, double *J)
{
    static const double y[15] = {0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39,
                                 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39};
    for (int i = 0; i < 15; ++i) {
        const double u = i + 1, v = 15 - i, w = u < v ? u : v;
        const double den = v * x[1] + w * x[2];
        r[i] = y[i] - (x[0] + u / den);
        if (J) {
            J[3 * i] = -1;
            J[3 * i + 1] = u * v / (den * den);
            J[3 * i + 2] = u * w / (den * den);
        }
    }
}

static void box3d(const double *x, double *r, double *J)
{
    for (int i = 0; i < 10; ++i) {
        const double t = 0.1 * (i + 1);
        r[i] = exp(-t * x[0]) - exp(-t * x[1]) - x[2] * (exp(-t) - exp(-10 * t));
        if (J) {
            J[3 * i] = -t * exp(-t * x[0]);
            J[3 * i + 1] = t * exp(-t * x[1]);
            J[3 * i + 2] = -(exp(-t) - exp(-10 * t));
        }
    }
}

static void powell_singular(const double *x, double *r, double *J)
{
    const double s5 = sqrt(5.0), s10 = sqrt(10.0);
    r[0] = x[0] + 10 * x[1];
    r[1] = s5 * (x[2] - x[3]);
    r[2] = (x[1] - 2 * x[2]) * (x[1] - 2 * x[2]);
    r[3] = s10 * (x[0] - x[3]) * (x[0] - x[3]);
    if (J) {
        memset(J, 0, 16 * sizeof(double));
        J[0] = 1, J[1] = 10;
        J[6] = s5, J[7] = -s5;
        J[9] = 2 * (x[1] - 2 * x[2]), J[10] = -4 * (x[1] - 2 * x[2]);
        J[12] = 2 * s10 * (x[0] - x[3]), J[15] = -2 * s10 * (x[0] - x[3]);
    }
}

static void wood(const double *x, double *r, double *J)
{
    const double s90 = sqrt(90.0), s10 = sqrt(10.0);
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    r[2] = s90 * (x[3] - x[2] * x[2]);
    r[3] = 1 - x[2];
    r[4] = s10 * (x[1] + x[3] - 2);
    r[5] = (x[1] - x[3]) / s10;
    if (J) {
        memset(J, 0, 24 * sizeof(double));
        J[0] = -20 * x[0], J[1] = 10;
        J[4] = -1;
        J[10] = -2 * s90 * x[2], J[11] = s90;
        J[14] = -1;
        J[17] = s10, J[19] = s10;
        J[21] = 1 / s10, J[23] = -1 / s10;
    }
}

static const mgh problems[] = {
    {"Rosenbrock", 2, 2, {-1.2, 1}, {0}, 1, rosenbrock},
    {"Freudenstein-Roth", 2, 2, {0.5, -2}, {0, 48.98425367924}, 2, freudenstein_roth},
    {"Powell badly scaled", 2, 2, {0, 1}, {0}, 1, powell_badly_scaled},
    {"Brown badly scaled", 2, 3, {1, 1}, {0}, 1, brown_badly_scaled},
    {"Beale", 2, 3, {1, 1}, {0}, 1, beale},
    {"Helical valley", 3, 3, {-1, 0, 0}, {0}, 1, helical_valley},
    {"Bard", 3, 15, {1, 1, 1}, {8.21487730657897e-3}, 1, bard},
    {"Box 3D", 3, 10, {0, 10, 20}, {0}, 1, box3d},
    {"Powell singular", 4, 4, {3, -1, 0, 1}, {0}, 1, powell_singular},
    {"Wood", 4, 6, {-3, -1, -3, -1}, {0}, 1, wood},
};
#define NPROB ((int)(sizeof problems / sizeof problems[0]))

static trn_status eval_mgh(void *user, const double *x, double *r, double *J)
{
    ((const mgh *)user)->f(x, r, J);
    return TRN_OK;
}

/* Solve one problem through the evaluate path; returns F = 2 cost. */
static double solve(const mgh *p, const trn_lm_options *o, double *x, trn_lm_report *rep)
{
    trn_lm_problem pr = {p->n, p->m, eval_mgh, NULL, NULL, (void *)p};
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
    trn_lm_problem pr = {p->n, 0, NULL, fused_mgh, NULL, &u};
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
        trn_lm_problem pr = {2, 3, rank_deficient, NULL, NULL, NULL};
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
    trn_lm_problem pr = {2, 2, eval_mgh, NULL, abort_at_3, (void *)&problems[0]};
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
    trn_lm_problem pr = {2, 2, nan_region, NULL, NULL, NULL};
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
    trn_lm_problem pr = {2, 2, eval_mgh, NULL, NULL, (void *)&problems[0]};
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
    suite_add_tcase(s, t);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
