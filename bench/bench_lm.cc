// Time of trinocular's LM driver against Ceres (DENSE_QR) on the MGH problems, same
// tolerances, alternating A B A B; JSON lines on stdout, a table on stderr.
// usage: bench_lm [repetitions]

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "mgh_ceres.h"

namespace {

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char **argv)
{
    const int reps = argc > 1 ? std::atoi(argv[1]) : 200;
    std::fprintf(stderr, "%-20s %14s %14s %8s\n", "problem", "trinocular us", "Ceres us", "ratio");
    for (int k = 0; k < MGH_COUNT; ++k) {
        const mgh *p = &mgh_problems[k];
        double best_t = 1e300, best_c = 1e300, Ft = 0, Fc = 0;
        for (int round = 0; round < 4; ++round) {
            double t0 = now();
            for (int r = 0; r < reps; ++r) {
                double x[4], ws[256];
                std::memcpy(x, p->x0, sizeof x);
                trn_lm_problem pr = {p->n, p->m, mgh_evaluate, nullptr, nullptr, const_cast<mgh *>(p), nullptr, 0, nullptr};
                trn_lm_options o;
                trn_lm_options_init(&o);
                trn_lm_report rep;
                trn_lm_solve(&pr, &o, x, ws, 256, &rep);
                Ft = 2 * rep.final_cost;
            }
            best_t = std::min(best_t, (now() - t0) / reps);
            t0 = now();
            for (int r = 0; r < reps; ++r) {
                double x[4];
                std::memcpy(x, p->x0, sizeof x);
                ceres::Solver::Summary s;
                mgh_ceres_solve(p, x, 100, 1e-10, 1e-12, 1e-10, &s);
                Fc = 2 * s.final_cost;
            }
            best_c = std::min(best_c, (now() - t0) / reps);
        }
        std::printf("{\"bench\":\"lm_mgh\",\"problem\":\"%s\",\"trinocular_us\":%.3f,\"ceres_us\":%.3f,"
                    "\"ratio\":%.2f,\"F_trinocular\":%.6g,\"F_ceres\":%.6g}\n",
                    p->name, 1e6 * best_t, 1e6 * best_c, best_c / best_t, Ft, Fc);
        std::fprintf(stderr, "%-20s %14.2f %14.2f %8.1f\n", p->name, 1e6 * best_t, 1e6 * best_c, best_c / best_t);
    }
    return 0;
}
