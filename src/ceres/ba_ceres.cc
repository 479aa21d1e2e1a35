// libtrinocular_ceres: the bundle adjustment of trinocular/ba.h through Ceres, the second
// backend of issue 6. A separate shared library (built when Ceres is found) so that the C
// library itself keeps no C++ or Ceres dependency; it calls libtrinocular's public API only.
#include <cmath>
#include <new>
#include <vector>

#include <ceres/ceres.h>

#include "trinocular/ba.h"
#include "trinocular/triangulate.h"

namespace {

// Reprojection residual of one homogeneous point in one camera (Eq. 15's terms).
struct Reprojection {
    double x, y;
    template <typename T>
    bool operator()(const T *P, const T *X, T *r) const
    {
        const T p0 = P[0] * X[0] + P[1] * X[1] + P[2] * X[2] + P[3] * X[3];
        const T p1 = P[4] * X[0] + P[5] * X[1] + P[6] * X[2] + P[7] * X[3];
        const T p2 = P[8] * X[0] + P[9] * X[1] + P[10] * X[2] + P[11] * X[3];
        r[0] = p0 / p2 - x;
        r[1] = p1 / p2 - y;
        return true;
    }
};

// Unit norm, the largest-magnitude entry positive (the convention of trn_bundle_adjust).
void canonical_sign_unit(double *v, int n)
{
    double s = 0.0;
    int big = 0;
    for (int i = 0; i < n; ++i) {
        s += v[i] * v[i];
        if (std::fabs(v[i]) > std::fabs(v[big]))
            big = i;
    }
    const double k = (v[big] < 0.0 ? -1.0 : 1.0) / std::sqrt(s);
    for (int i = 0; i < n; ++i)
        v[i] *= k;
}

int termination(const ceres::Solver::Summary &s)
{
    if (s.termination_type == ceres::NO_CONVERGENCE)
        return TRN_LM_MAX_ITERATIONS;
    if (s.termination_type != ceres::CONVERGENCE)
        return TRN_LM_NUMERICAL_FAILURE;
    // Ceres says which tolerance in its message
    if (s.message.find("Gradient") != std::string::npos)
        return TRN_LM_CONVERGED_GRADIENT;
    if (s.message.find("Parameter") != std::string::npos)
        return TRN_LM_CONVERGED_PARAMETER;
    return TRN_LM_CONVERGED_FUNCTION;
}

trn_status adjust(const double cameras_in[36], size_t n, const double *triplets, size_t stride,
                  const trn_lm_options *lm, double cameras_out[36], double *points, double *rms, trn_lm_report *report)
{
    if (!cameras_out)
        return TRN_ERR_NULL_POINTER;
    trn_lm_options o;
    if (lm) {
        o = *lm;
    } else {
        trn_lm_options_init(&o);
        o.max_iterations = 100;
        o.function_tolerance = 1e-10;
    }
    if (o.max_iterations < 0 || !(o.function_tolerance >= 0.0) || !(o.gradient_tolerance >= 0.0) ||
        !(o.parameter_tolerance >= 0.0))
        return TRN_ERR_INVALID_ARGUMENT;
    // the argument checks and the start points of trn_triangulate (as trn_bundle_adjust)
    std::vector<double> X(4 * (n ? n : 1)), delta(n ? n : 1);
    double P[36];
    for (int i = 0; i < 36; ++i)
        P[i] = cameras_in ? cameras_in[i] : 0.0;
    trn_status st = trn_triangulate(cameras_in, n, triplets, stride, X.data(), delta.data());
    if (st != TRN_OK)
        return st;
    if (n < 7)
        return TRN_ERR_TOO_FEW_POINTS;
    for (size_t k = 0; k < n; ++k)
        if (!std::isfinite(delta[k]))
            return TRN_ERR_DEGENERATE; // a point at infinity at the start
    for (int j = 0; j < 3; ++j)
        canonical_sign_unit(P + 12 * j, 12);

    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (size_t k = 0; k < n; ++k)
        for (int j = 0; j < 3; ++j) {
            const double *u = triplets + k * stride;
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Reprojection, 2, 12, 4>(
                                         new Reprojection{u[2 * j], u[2 * j + 1]}),
                                     nullptr, P + 12 * j, X.data() + 4 * k);
        }
    for (size_t k = 0; k < n; ++k)
        problem.SetManifold(X.data() + 4 * k, new ceres::SphereManifold<4>());
    for (int j = 0; j < 3; ++j)
        problem.SetManifold(P + 12 * j, new ceres::SphereManifold<12>());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = o.max_iterations;
    so.function_tolerance = o.function_tolerance;
    so.gradient_tolerance = o.gradient_tolerance;
    so.parameter_tolerance = o.parameter_tolerance;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary s;
    ceres::Solve(so, &problem, &s);
    if (!s.IsSolutionUsable())
        return TRN_ERR_DEGENERATE;
    for (int j = 0; j < 3; ++j)
        canonical_sign_unit(P + 12 * j, 12);
    // one final triangulation (as trn_bundle_adjust): the points and the geometric error
    st = trn_triangulate(P, n, triplets, stride, X.data(), delta.data());
    if (st != TRN_OK)
        return st;
    double sum = 0.0;
    for (size_t k = 0; k < n; ++k) {
        if (!std::isfinite(delta[k]))
            return TRN_ERR_DEGENERATE; // a point at infinity at the end
        sum += delta[k];
    }
    const double g = std::sqrt(sum / (3.0 * static_cast<double>(n)));
    for (int i = 0; i < 36; ++i)
        cameras_out[i] = P[i];
    if (points)
        for (size_t i = 0; i < 4 * n; ++i)
            points[i] = X[i];
    if (rms)
        *rms = g;
    if (report) {
        trn_lm_report r{};
        r.initial_cost = s.initial_cost;
        r.final_cost = s.final_cost;
        r.iterations = s.iterations.empty() ? 0 : static_cast<int>(s.iterations.size()) - 1;
        r.accepted_steps = s.num_successful_steps;
        r.evaluations = s.num_residual_evaluations;
        r.jacobian_evaluations = s.num_jacobian_evaluations;
        r.gradient_max_norm = s.iterations.empty() ? 0.0 : s.iterations.back().gradient_max_norm;
        r.final_damping = s.iterations.empty() ? 0.0 : 1.0 / s.iterations.back().trust_region_radius;
        r.eigen_fallbacks = 0;
        r.termination = termination(s);
        *report = r;
    }
    return TRN_OK;
}

} // namespace

extern "C" TRN_API trn_status trn_bundle_adjust_ceres(const double cameras_in[36], size_t n, const double *triplets,
                                                      size_t stride, const trn_lm_options *lm, double cameras_out[36],
                                                      double *points, double *rms, trn_lm_report *report)
{
    try {
        return adjust(cameras_in, n, triplets, stride, lm, cameras_out, points, rms, report);
    } catch (const std::bad_alloc &) {
        return TRN_ERR_NO_MEMORY;
    } catch (...) {
        return TRN_ERR_DEGENERATE;
    }
}
