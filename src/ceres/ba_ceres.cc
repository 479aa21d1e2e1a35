// libtrinocular_ceres: the bundle adjustments of trinocular/ba.h (three views) and
// trinocular/network.h (m views) through Ceres, their second backends. A separate shared
// library (built when Ceres is found) so that the C library itself keeps no C++ or Ceres
// dependency; it calls libtrinocular's public API only.
#include <cmath>
#include <new>
#include <vector>

#include <ceres/ceres.h>

#include "trinocular/ba.h"
#include "trinocular/network.h"
#include "trinocular/triangulate.h"

namespace {

// Reprojection residual of one homogeneous point in one camera (Eq. 15's terms), times w
// (the network backend works in normalised coordinates and weighs by px per unit).
struct Reprojection {
    double x, y, w;
    template <typename T>
    bool operator()(const T *P, const T *X, T *r) const
    {
        const T p0 = P[0] * X[0] + P[1] * X[1] + P[2] * X[2] + P[3] * X[3];
        const T p1 = P[4] * X[0] + P[5] * X[1] + P[6] * X[2] + P[7] * X[3];
        const T p2 = P[8] * X[0] + P[9] * X[1] + P[10] * X[2] + P[11] * X[3];
        r[0] = w * (p0 / p2 - x);
        r[1] = w * (p1 / p2 - y);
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

// Ceres' Levenberg-Marquardt with this Schur solver (points eliminated), one thread,
// silent, with these limits; true if the solution is usable.
bool solve(ceres::Problem &problem, ceres::ParameterBlockOrdering *ordering, ceres::LinearSolverType type,
           int max_iterations, double function_tolerance, double gradient_tolerance, double parameter_tolerance,
           ceres::Solver::Summary *s)
{
    ceres::Solver::Options so;
    so.linear_solver_type = type;
    if (ordering)
        so.linear_solver_ordering.reset(ordering);
    so.max_num_iterations = max_iterations;
    so.function_tolerance = function_tolerance;
    so.gradient_tolerance = gradient_tolerance;
    so.parameter_tolerance = parameter_tolerance;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solve(so, &problem, s);
    return s->IsSolutionUsable();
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
    if (lm)
        o = *lm;
    else
        trn_bundle_adjust_options_init(&o);
    if (o.max_iterations < 0 || !(o.function_tolerance >= 0.0) || !(o.gradient_tolerance >= 0.0) ||
        !(o.parameter_tolerance >= 0.0))
        return TRN_ERR_INVALID_ARGUMENT;
    // the argument checks and the start points of trn_bundle_adjust (linear, normalised frame)
    std::vector<double> X(4 * (n ? n : 1));
    trn_status st = trn_triangulate_linear(cameras_in, n, triplets, stride, X.data());
    if (st != TRN_OK)
        return st;
    if (n < 7)
        return TRN_ERR_TOO_FEW_POINTS;
    // in pixels, as a Ceres user writes it (the estimator's normalised frame was measured
    // slower: with 10^5 points Ceres' damped point steps crawled there for 100 iterations
    // where it took 42 in pixels, bench/bench_ba.c)
    double P[36];
    for (int i = 0; i < 36; ++i)
        P[i] = cameras_in[i];
    for (int j = 0; j < 3; ++j)
        canonical_sign_unit(P + 12 * j, 12);

    // autodiff, the residual in px, SphereManifold on
    // cameras and points, DENSE_SCHUR with the points in the first elimination group
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (size_t k = 0; k < n; ++k)
        for (int j = 0; j < 3; ++j) {
            const double *u = triplets + k * stride;
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Reprojection, 2, 12, 4>(
                                         new Reprojection{u[2 * j], u[2 * j + 1], 1.0}),
                                     nullptr, P + 12 * j, X.data() + 4 * k);
        }
    auto *ordering = new ceres::ParameterBlockOrdering;
    for (size_t k = 0; k < n; ++k) {
        problem.SetManifold(X.data() + 4 * k, new ceres::SphereManifold<4>());
        ordering->AddElementToGroup(X.data() + 4 * k, 0);
    }
    for (int j = 0; j < 3; ++j) {
        problem.SetManifold(P + 12 * j, new ceres::SphereManifold<12>());
        ordering->AddElementToGroup(P + 12 * j, 1);
    }
    ceres::Solver::Summary sum;
    if (!solve(problem, ordering, ceres::DENSE_SCHUR, o.max_iterations, o.function_tolerance, o.gradient_tolerance,
               o.parameter_tolerance, &sum))
        return TRN_ERR_DEGENERATE;
    // the points are Ceres' own (the joint optimum's)
    for (int j = 0; j < 3; ++j)
        canonical_sign_unit(P + 12 * j, 12);
    double ss = 0.0;
    for (size_t k = 0; k < n; ++k) {
        const double *u = triplets + k * stride, *Xk = X.data() + 4 * k;
        for (int j = 0; j < 3; ++j) {
            const double *Pj = P + 12 * j;
            double p[3];
            for (int r = 0; r < 3; ++r)
                p[r] = Pj[4 * r] * Xk[0] + Pj[4 * r + 1] * Xk[1] + Pj[4 * r + 2] * Xk[2] + Pj[4 * r + 3] * Xk[3];
            const double dx = p[0] / p[2] - u[2 * j], dy = p[1] / p[2] - u[2 * j + 1];
            ss += dx * dx + dy * dy;
        }
    }
    if (!std::isfinite(ss))
        return TRN_ERR_DEGENERATE; // a point at infinity at the end
    for (int i = 0; i < 36; ++i)
        cameras_out[i] = P[i];
    if (points)
        for (size_t k = 0; k < n; ++k) {
            for (int i = 0; i < 4; ++i)
                points[4 * k + i] = X[4 * k + i];
            canonical_sign_unit(points + 4 * k, 4);
        }
    if (rms)
        *rms = std::sqrt(ss / (3.0 * static_cast<double>(n)));
    if (report) {
        trn_lm_report r{};
        r.initial_cost = sum.initial_cost;
        r.final_cost = sum.final_cost;
        r.iterations = sum.iterations.empty() ? 0 : static_cast<int>(sum.iterations.size()) - 1;
        r.accepted_steps = sum.num_successful_steps;
        r.evaluations = sum.num_residual_evaluations;
        r.jacobian_evaluations = sum.num_jacobian_evaluations;
        r.gradient_max_norm = sum.iterations.empty() ? 0.0 : sum.iterations.back().gradient_max_norm;
        r.final_damping = sum.iterations.empty() ? 0.0 : 1.0 / sum.iterations.back().trust_region_radius;
        r.eigen_fallbacks = 0;
        r.termination = termination(sum);
        *report = r;
    }
    return TRN_OK;
}

// Per-view similarity (centroid to the origin, mean distance sqrt 2) of its observations:
// T (3x3 row-major) and its inverse; identity for a view with no observation.
void view_similarity(size_t m, size_t n, const double *tracks, size_t v, double T[9], double Ti[9])
{
    double cx = 0.0, cy = 0.0, d = 0.0;
    size_t c = 0;
    for (size_t t = 0; t < n; ++t) {
        const double *u = tracks + 2 * (t * m + v);
        if (std::isfinite(u[0]) && std::isfinite(u[1]))
            cx += u[0], cy += u[1], ++c;
    }
    if (c)
        cx /= static_cast<double>(c), cy /= static_cast<double>(c);
    for (size_t t = 0; t < n; ++t) {
        const double *u = tracks + 2 * (t * m + v);
        if (std::isfinite(u[0]) && std::isfinite(u[1]))
            d += std::hypot(u[0] - cx, u[1] - cy);
    }
    const double s = c && d > 0.0 ? std::sqrt(2.0) * static_cast<double>(c) / d : 1.0;
    const double t9[9] = {s, 0, -s * cx, 0, s, -s * cy, 0, 0, 1};
    const double i9[9] = {1 / s, 0, cx, 0, 1 / s, cy, 0, 0, 1};
    for (int i = 0; i < 9; ++i)
        T[i] = t9[i], Ti[i] = i9[i];
}

// out (3x4) = A (3x3) B (3x4)
void mul34(const double *A, const double *B, double *out)
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            out[4 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[4 + c] + A[3 * r + 2] * B[8 + c];
}

trn_status network_adjust(size_t m, size_t n, const double *tracks, double *P, double *X, int max_iterations,
                          trn_network_ba_report *report)
{
    if (!P || !tracks)
        return TRN_ERR_NULL_POINTER;
    if (max_iterations < 0)
        return TRN_ERR_INVALID_ARGUMENT;
    // the argument checks, the start points (DLT) and the start's RMSE of the own backend
    std::vector<double> X0(4 * (n ? n : 1)), P0(P, P + 12 * m);
    trn_network_ba_report r0{};
    trn_status st = trn_network_bundle_adjust(m, n, tracks, P0.data(), X0.data(), 0, &r0);
    if (st != TRN_OK)
        return st;
    // per-view normalised frame, residuals in px (times px per unit), as the own backend works
    std::vector<double> T(9 * m), Ti(9 * m), Pn(12 * m), obs;
    for (size_t v = 0; v < m; ++v) {
        view_similarity(m, n, tracks, v, &T[9 * v], &Ti[9 * v]);
        mul34(&T[9 * v], P + 12 * v, &Pn[12 * v]);
        canonical_sign_unit(&Pn[12 * v], 12);
    }
    std::vector<char> used(n, 0);
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    std::vector<bool> camera_used(m, false);
    for (size_t t = 0; t < n; ++t) {
        int seen = 0;
        for (size_t v = 0; v < m; ++v) {
            const double *u = tracks + 2 * (t * m + v);
            seen += std::isfinite(u[0]) && std::isfinite(u[1]);
        }
        if (seen < 2)
            continue;
        used[t] = 1;
        canonical_sign_unit(&X0[4 * t], 4);
        for (size_t v = 0; v < m; ++v) {
            const double *u = tracks + 2 * (t * m + v);
            if (!(std::isfinite(u[0]) && std::isfinite(u[1])))
                continue;
            const double *Tv = &T[9 * v];
            const double x = Tv[0] * u[0] + Tv[2], y = Tv[4] * u[1] + Tv[5];
            problem.AddResidualBlock(
                new ceres::AutoDiffCostFunction<Reprojection, 2, 12, 4>(new Reprojection{x, y, Ti[9 * v]}), nullptr,
                &Pn[12 * v], &X0[4 * t]);
            camera_used[v] = true;
        }
        problem.SetManifold(&X0[4 * t], new ceres::SphereManifold<4>());
    }
    for (size_t v = 0; v < m; ++v)
        if (camera_used[v])
            problem.SetManifold(&Pn[12 * v], new ceres::SphereManifold<12>());
    int iterations = 0, termination_code = TRN_LM_MAX_ITERATIONS;
    if (max_iterations > 0) {
        ceres::Solver::Summary s;
        /* the own backend's stop (1e-10 relative decrease); its other tolerances are 0 */
        // many cameras: SPARSE_SCHUR, as Ceres' BA users (and its bundle_adjuster example) do
        if (!solve(problem, nullptr, ceres::SPARSE_SCHUR, max_iterations, 1e-10, 1e-14, 1e-14, &s))
            return TRN_ERR_DEGENERATE;
        iterations = s.iterations.empty() ? 0 : static_cast<int>(s.iterations.size()) - 1;
        termination_code = termination(s);
    }
    // back to pixels; the RMSE of the adjusted points in px
    double ss = 0.0;
    size_t nobs = 0;
    for (size_t v = 0; v < m; ++v) {
        mul34(&Ti[9 * v], &Pn[12 * v], P + 12 * v);
        canonical_sign_unit(P + 12 * v, 12);
    }
    for (size_t t = 0; t < n; ++t) {
        if (!used[t])
            continue;
        for (size_t v = 0; v < m; ++v) {
            const double *u = tracks + 2 * (t * m + v);
            if (!(std::isfinite(u[0]) && std::isfinite(u[1])))
                continue;
            const double *Pv = P + 12 * v, *Xt = &X0[4 * t];
            double p[3];
            for (int r = 0; r < 3; ++r)
                p[r] = Pv[4 * r] * Xt[0] + Pv[4 * r + 1] * Xt[1] + Pv[4 * r + 2] * Xt[2] + Pv[4 * r + 3] * Xt[3];
            const double dx = p[0] / p[2] - u[0], dy = p[1] / p[2] - u[1];
            ss += dx * dx + dy * dy;
            ++nobs;
        }
    }
    if (X)
        for (size_t t = 0; t < n; ++t)
            for (int c = 0; c < 4; ++c)
                X[4 * t + c] = used[t] ? X0[4 * t + c] : 0.0;
    if (report) {
        report->rmse_initial = r0.rmse_initial;
        report->rmse_final = nobs ? std::sqrt(ss / static_cast<double>(nobs)) : 0.0;
        report->iterations = iterations;
        report->observations = static_cast<int>(nobs);
        report->termination = termination_code;
        report->sparse = 1; // Ceres' SPARSE_SCHUR
        report->points = 0;
        for (size_t t = 0; t < n; ++t)
            report->points += used[t] ? 1 : 0;
    }
    return std::isfinite(ss) ? TRN_OK : TRN_ERR_DEGENERATE;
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

extern "C" TRN_API trn_status trn_network_bundle_adjust_ceres(size_t m, size_t n, const double *tracks, double *P,
                                                              double *X, int max_iterations,
                                                              trn_network_ba_report *report)
{
    try {
        return network_adjust(m, n, tracks, P, X, max_iterations, report);
    } catch (const std::bad_alloc &) {
        return TRN_ERR_NO_MEMORY;
    } catch (...) {
        return TRN_ERR_DEGENERATE;
    }
}
