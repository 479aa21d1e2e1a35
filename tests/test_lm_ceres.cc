// The MGH problems through Ceres (when it is found) reach the same minima as trinocular's
// LM driver. Prints one line per problem and closes with "N passed, N failed".

#include <cmath>
#include <cstdio>

#include "mgh_ceres.h"


int main()
{
    int passed = 0, failed = 0;
    for (int k = 0; k < MGH_COUNT; ++k) {
        const mgh *p = &mgh_problems[k];
        double xc[4], xt[4], ws[256];
        std::memcpy(xc, p->x0, sizeof xc);
        std::memcpy(xt, p->x0, sizeof xt);
        ceres::Solver::Summary summary;
        mgh_ceres_solve(p, xc, 2000, 1e-15, 1e-20, 1e-15, &summary);
        trn_lm_problem pr = {p->n, p->m, mgh_evaluate, nullptr, nullptr, const_cast<mgh *>(p), nullptr, 0, nullptr};
        trn_lm_options lo;
        trn_lm_options_init(&lo);
        lo.max_iterations = 2000;
        lo.function_tolerance = 1e-15;
        lo.gradient_tolerance = 1e-20;
        lo.parameter_tolerance = 1e-15;
        trn_lm_report rep;
        trn_lm_solve(&pr, &lo, xt, ws, 256, &rep);
        const double Fc = 2 * summary.final_cost, Ft = 2 * rep.final_cost;
        // same minimum: both zero (1e-12), or equal to 1e-8 relative
        const bool ok = (Fc <= 1e-12 && Ft <= 1e-12) || std::fabs(Fc - Ft) <= 1e-8 * std::fmax(Fc, Ft);
        std::printf("%s %-20s Ceres F = %.12g (%d it.), trinocular F = %.12g (%d it.)\n", ok ? "ok  " : "FAIL",
                    p->name, Fc, static_cast<int>(summary.iterations.size()) - 1, Ft, rep.iterations);
        ok ? ++passed : ++failed;
    }
    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 && passed > 0 ? 0 : 1;
}
