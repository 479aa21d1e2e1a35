// The Ceres side of bench_estimate: the estimator's TRI_EPI problem with the minimal
// parameterisation (the 27 normal-form rows, the entries the chart fixes held constant by
// a SubsetManifold) and with the full one (the 27 rows on FULL's manifold: the tangent space
// off the gauge and x0 directions at each point, steps retracted to the balanced
// representative, the estimator's own functions), solved by Ceres' Levenberg-Marquardt with
// DENSE_NORMAL_CHOLESKY.
#include <algorithm>
#include <chrono>
#include <vector>

#include "tri_epi_ceres.h"

extern "C" {
#include "bench_estimate_ceres.h"
#include "estimate/full_chart.h"
}

namespace {

// Ceres' LM with the estimator's tolerances, one thread; the result in out.
int solve(ceres::Problem &problem, ceres::LinearSolverType linear, int max_iterations, double function_tolerance,
          std::chrono::steady_clock::time_point t0, bench_ceres_result *out)
{
    ceres::Solver::Options o;
    o.linear_solver_type = linear;
    o.max_num_iterations = max_iterations;
    o.function_tolerance = function_tolerance;
    o.gradient_tolerance = 1e-12;
    o.parameter_tolerance = 1e-10;
    o.num_threads = 1;
    ceres::Solver::Summary s;
    ceres::Solve(o, &problem, &s);
    out->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out->solve_seconds = s.total_time_in_seconds;
    out->initial_cost = s.initial_cost;
    out->final_cost = s.final_cost;
    out->iterations = static_cast<int>(s.iterations.size()) - 1;
    out->usable = s.IsSolutionUsable() ? 1 : 0;
    return 0;
}

// FULL's manifold (non-collinear): ambient 27, tangent nz; Plus retracts like trn_estimate's.
class FullManifold : public ceres::Manifold {
public:
    explicit FullManifold(int nz) : nz_(nz) {}
    int AmbientSize() const override { return 27; }
    int TangentSize() const override { return nz_; }
    bool Plus(const double *x, const double *delta, double *x_plus_delta) const override
    {
        double B[27 * 27];
        if (trn_est_full_tangent(x, 0, 0, B) != nz_)
            return false;
        for (int i = 0; i < 27; ++i) {
            double acc = x[i];
            for (int k = 0; k < nz_; ++k)
                acc += B[27 * i + k] * delta[k];
            x_plus_delta[i] = acc;
        }
        return trn_est_full_retract(x_plus_delta, 0, 0) == TRN_OK;
    }
    bool PlusJacobian(const double *x, double *jacobian) const override
    {
        double B[27 * 27];
        if (trn_est_full_tangent(x, 0, 0, B) != nz_)
            return false;
        for (int i = 0; i < 27; ++i)
            for (int k = 0; k < nz_; ++k)
                jacobian[nz_ * i + k] = B[27 * i + k];
        return true;
    }
    bool Minus(const double *y, const double *x, double *y_minus_x) const override
    {
        double B[27 * 27];
        if (trn_est_full_tangent(x, 0, 0, B) != nz_)
            return false;
        for (int k = 0; k < nz_; ++k) {
            double acc = 0.0;
            for (int i = 0; i < 27; ++i)
                acc += B[27 * i + k] * (y[i] - x[i]);
            y_minus_x[k] = acc;
        }
        return true;
    }
    bool MinusJacobian(const double *x, double *jacobian) const override
    {
        double B[27 * 27];
        if (trn_est_full_tangent(x, 0, 0, B) != nz_)
            return false;
        for (int k = 0; k < nz_; ++k)
            for (int i = 0; i < 27; ++i)
                jacobian[27 * k + i] = B[27 * i + k];
        return true;
    }

private:
    int nz_;
};

ceres::Problem::Options problem_options()
{
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    return po;
}

// The TRI_EPI residuals of the n normalised triplets t on the 27 rows x.
void add_residuals(ceres::Problem &problem, size_t n, const double *t, double *x)
{
    for (size_t k = 0; k < n; ++k) {
        auto *f = new TriEpi;
        for (int c = 0; c < 6; ++c)
            f->u[c] = t[6 * k + c];
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TriEpi, 9, 27>(f), nullptr, x);
    }
}

}  // namespace

extern "C" int bench_estimate_ceres_full(size_t n, const double *t, double x[27], int max_iterations,
                                         double function_tolerance, bench_ceres_result *out)
{
    const auto t0 = std::chrono::steady_clock::now();
    if (trn_est_full_retract(x, 0, 0) != TRN_OK)
        return -1;
    double B[27 * 27];
    const int nz = trn_est_full_tangent(x, 0, 0, B);
    ceres::Problem problem(problem_options());
    add_residuals(problem, n, t, x);
    problem.SetManifold(x, new FullManifold(nz));
    return solve(problem, ceres::DENSE_NORMAL_CHOLESKY, max_iterations, function_tolerance, t0, out);
}

extern "C" int bench_estimate_ceres(size_t n, const double *t, double x[27], const int *free_index, int nfree,
                                    int max_iterations, double function_tolerance, bench_ceres_result *out)
{
    const auto t0 = std::chrono::steady_clock::now();
    ceres::Problem problem(problem_options());
    add_residuals(problem, n, t, x);
    std::vector<int> fixed;
    for (int i = 0; i < 27; ++i)
        if (std::find(free_index, free_index + nfree, i) == free_index + nfree)
            fixed.push_back(i);
    if (!fixed.empty())
        problem.SetManifold(x, new ceres::SubsetManifold(27, fixed));
    return solve(problem, ceres::DENSE_NORMAL_CHOLESKY, max_iterations, function_tolerance, t0, out);
}
