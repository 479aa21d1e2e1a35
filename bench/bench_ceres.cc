// Peer benchmark: the same trinocular-epipolar residuals (9 per triplet, PHT Eq. 17) as a
// Ceres AutoDiffCostFunction, evaluated with Jacobians, against trinocular's fused normal
// equations on the same data, alternating A B A B in one run. JSON lines on stdout.
// usage: bench_ceres [n]
#include <ceres/ceres.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

extern "C" {
#include "trinocular.h"
}

#include "tri_epi_ceres.h"

namespace {

double seconds()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char **argv)
{
    const size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 65536;
    trn_scene_options o;
    trn_scene_options_init(&o);
    o.noise = 1.0;
    std::vector<double> P(36), t(6 * n);
    trn_model m;
    if (trn_scene_generate(&o, 1, n, P.data(), nullptr, t.data()) != TRN_OK ||
        trn_model_from_cameras(P.data(), nullptr, &m) != TRN_OK)
        return 1;
    std::vector<double> params(27);
    trn_model_to_params(&m, TRN_PARAMS_FULL, nullptr, params.data());

    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (size_t k = 0; k < n; ++k) {
        auto *f = new TriEpi;
        for (int c = 0; c < 6; ++c)
            f->u[c] = t[6 * k + c];
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TriEpi, 9, 27>(f), nullptr, params.data());
    }
    double best_ceres = 1e300, best_ours = 1e300, cost_c = 0, cost_o = 0;
    std::vector<double> grad, JtJ(27 * 27), Jtr(27);
    ceres::CRSMatrix J;
    for (int round = 0; round < 4; ++round) {
        double t0 = seconds();
        problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost_c, nullptr, &grad, &J);
        best_ceres = std::min(best_ceres, seconds() - t0);
        t0 = seconds();
        if (trn_normal_equations(&m, n, t.data(), 6, nullptr, &cost_o, JtJ.data(), Jtr.data()) != TRN_OK)
            return 1;
        best_ours = std::min(best_ours, seconds() - t0);
    }
    std::printf("{\"bench\":\"peer_ceres\",\"n\":%zu,\"ceres_autodiff_ns_per_triplet\":%.2f,"
                "\"trinocular_normal_ns_per_triplet\":%.2f,\"ratio\":%.2f,\"isa\":\"%s\","
                "\"cost_ceres\":%.10g,\"cost_trinocular\":%.10g}\n",
                n, 1e9 * best_ceres / n, 1e9 * best_ours / n, best_ceres / best_ours, trn_kernel_isa(), cost_c, cost_o);
    std::fprintf(stderr, "Ceres autodiff (residuals + J): %.1f ns/triplet; trinocular fused normal equations: "
                 "%.1f ns/triplet (%s); ratio %.1fx; costs %.10g / %.10g\n",
                 1e9 * best_ceres / n, 1e9 * best_ours / n, trn_kernel_isa(), best_ceres / best_ours, cost_c, cost_o);
    return 0;
}
