// The peer: a plain Ceres program for projective bundle adjustment, written as a Ceres user
// writes one, reading the same scene file the library's benchmarks write (bench/scene.h).
// It knows nothing of trinocular: autodiff reprojection residuals in pixels, SphereManifold
// on every camera (3x4) and point (4), Levenberg-Marquardt, the points in the first
// elimination group, one thread.
//
// usage: ceres_ba SCENE [--solver dense_schur|sparse_schur|iterative_schur]
//                       [--function-tolerance F] [--max-iterations K] [--repeat R] [--progress 1]
// Ceres' own defaults unless told (function tolerance 1e-6, 50 iterations). With --repeat,
// the problem is built and solved R times from the file's start and the fastest is kept.
// Prints one JSON line: seconds (problem building + solve), solve_seconds, iterations,
// initial and final cost (1/2 sum of squared px residuals), termination.
#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cctype>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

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

struct Scene {
    int m = 0;                      // cameras
    std::vector<double> cameras;    // 12 m
    std::vector<double> points;     // 4 n
    std::vector<int> obs_camera;    // per observation
    std::vector<int> obs_point;
    std::vector<double> obs_xy;     // 2 per observation
};

// The scene file (bench/scene.h): "trinocular-ba-scene 1", then "m n o", m lines of 12
// camera entries, n lines of 4 point entries, o lines "camera point x y".
bool read_scene(const char *path, Scene *s)
{
    FILE *f = std::fopen(path, "r");
    if (!f)
        return false;
    char magic[64];
    int version = 0;
    long n = 0, o = 0;
    bool ok = std::fscanf(f, "%63s %d", magic, &version) == 2 && std::strcmp(magic, "trinocular-ba-scene") == 0 &&
              version == 1 && std::fscanf(f, "%d %ld %ld", &s->m, &n, &o) == 3 && s->m > 0 && n > 0 && o > 0;
    if (ok) {
        s->cameras.resize(12 * static_cast<size_t>(s->m));
        s->points.resize(4 * static_cast<size_t>(n));
        s->obs_camera.resize(o), s->obs_point.resize(o), s->obs_xy.resize(2 * static_cast<size_t>(o));
        for (auto &v : s->cameras)
            ok = ok && std::fscanf(f, "%lf", &v) == 1;
        for (auto &v : s->points)
            ok = ok && std::fscanf(f, "%lf", &v) == 1;
        for (long i = 0; ok && i < o; ++i)
            ok = std::fscanf(f, "%d %d %lf %lf", &s->obs_camera[i], &s->obs_point[i], &s->obs_xy[2 * i],
                             &s->obs_xy[2 * i + 1]) == 4 &&
                 s->obs_camera[i] >= 0 && s->obs_camera[i] < s->m && s->obs_point[i] >= 0 && s->obs_point[i] < n;
    }
    std::fclose(f);
    return ok;
}

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char **argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: ceres_ba SCENE [--solver S] [--function-tolerance F] [--max-iterations K] "
                             "[--repeat R]\n");
        return 2;
    }
    ceres::Solver::Options so; // Ceres' defaults, then what a BA user sets
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    std::string solver = "dense_schur";
    int repeat = 1;
    for (int a = 2; a + 1 < argc; a += 2) {
        const std::string k = argv[a];
        if (k == "--solver") {
            solver = argv[a + 1];
            std::string up = solver;
            for (auto &c : up)
                c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
            if (!ceres::StringToLinearSolverType(up, &so.linear_solver_type)) {
                std::fprintf(stderr, "ceres_ba: unknown solver %s\n", argv[a + 1]);
                return 2;
            }
        } else if (k == "--function-tolerance") {
            so.function_tolerance = std::atof(argv[a + 1]);
        } else if (k == "--max-iterations") {
            so.max_num_iterations = std::atoi(argv[a + 1]);
        } else if (k == "--progress") {
            so.minimizer_progress_to_stdout = std::atoi(argv[a + 1]) != 0;
            so.logging_type = so.minimizer_progress_to_stdout ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
        } else if (k == "--repeat") {
            repeat = std::atoi(argv[a + 1]);
        } else {
            std::fprintf(stderr, "ceres_ba: unknown option %s\n", argv[a]);
            return 2;
        }
    }
    Scene scene;
    if (!read_scene(argv[1], &scene)) {
        std::fprintf(stderr, "ceres_ba: cannot read scene %s\n", argv[1]);
        return 1;
    }
    double best = 1e300, best_solve = 0.0;
    ceres::Solver::Summary kept;
    for (int r = 0; r < (repeat > 0 ? repeat : 1); ++r) {
        std::vector<double> P = scene.cameras, X = scene.points;
        const double t0 = now();
        ceres::Problem problem;
        for (size_t i = 0; i < scene.obs_camera.size(); ++i)
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Reprojection, 2, 12, 4>(
                                         new Reprojection{scene.obs_xy[2 * i], scene.obs_xy[2 * i + 1]}),
                                     nullptr, &P[12 * static_cast<size_t>(scene.obs_camera[i])],
                                     &X[4 * static_cast<size_t>(scene.obs_point[i])]);
        auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
        for (size_t k = 0; k < X.size() / 4; ++k) {
            problem.SetManifold(&X[4 * k], new ceres::SphereManifold<4>());
            ordering->AddElementToGroup(&X[4 * k], 0);
        }
        for (int j = 0; j < scene.m; ++j) {
            problem.SetManifold(&P[12 * static_cast<size_t>(j)], new ceres::SphereManifold<12>());
            ordering->AddElementToGroup(&P[12 * static_cast<size_t>(j)], 1);
        }
        so.linear_solver_ordering = ordering;
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        const double t = now() - t0;
        if (t < best)
            best = t, best_solve = summary.total_time_in_seconds, kept = summary;
    }
    std::printf("{\"solver\":\"ceres_%s\",\"cameras\":%d,\"points\":%zu,\"observations\":%zu,\"seconds\":%.6g,"
                "\"solve_seconds\":%.6g,\"iterations\":%d,\"initial_cost\":%.17g,\"final_cost\":%.17g,"
                "\"function_tolerance\":%g,\"termination\":\"%s\",\"usable\":%d}\n",
                solver.c_str(), scene.m, scene.points.size() / 4, scene.obs_camera.size(), best, best_solve,
                kept.iterations.empty() ? 0 : static_cast<int>(kept.iterations.size()) - 1, kept.initial_cost,
                kept.final_cost, so.function_tolerance, ceres::TerminationTypeToString(kept.termination_type),
                kept.IsSolutionUsable() ? 1 : 0);
    return kept.IsSolutionUsable() ? 0 : 1;
}
