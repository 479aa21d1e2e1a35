/* Benchmark of the initial solvers: time per solve and rate of valid solutions, on
 * generated problems with ground truth (as PoseLib's benchmark does). JSON lines on
 * stdout, a table on stderr. usage: bench_solvers [problems] */
#define _POSIX_C_SOURCE 199309L
#include "trinocular.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* F12 of cameras P, unit norm, largest entry positive */
static int unit_F12(const double *P, double F[9])
{
    trn_model m;
    if (trn_model_from_cameras(P, NULL, &m) != TRN_OK || trn_model_fundamental(&m, 1, 2, F) != TRN_OK)
        return -1;
    double n = 0.0;
    int big = 0;
    for (int i = 0; i < 9; ++i) {
        n += F[i] * F[i];
        if (fabs(F[i]) > fabs(F[big]))
            big = i;
    }
    const double s = (F[big] < 0 ? -1.0 : 1.0) / sqrt(n);
    for (int i = 0; i < 9; ++i)
        F[i] *= s;
    return 0;
}

int main(int argc, char **argv)
{
    const int problems = argc > 1 ? atoi(argv[1]) : 2000;
    trn_scene_options so;
    trn_scene_options_init(&so);
    int valid = 0, solved = 0, sols = 0;
    double t_six = 0.0;
    for (int k = 0; k < problems; ++k) {
        double P[36], t[36], C[108], Ft[9];
        int n = 0;
        trn_scene_generate(&so, (uint64_t)k, 6, P, NULL, t);
        const double t0 = now();
        const trn_status st = trn_six_point(t, 6, C, NULL, &n);
        t_six += now() - t0;
        if (st != TRN_OK || unit_F12(P, Ft) != 0)
            continue;
        ++solved;
        sols += n;
        for (int s = 0; s < n; ++s) {
            double Fs[9], d = 0.0;
            if (unit_F12(C + 36 * s, Fs) != 0)
                continue;
            for (int i = 0; i < 9; ++i)
                d = fmax(d, fabs(Fs[i] - Ft[i]));
            if (d < 1e-6) {
                ++valid;
                break;
            }
        }
    }
    printf("{\"bench\":\"six_point\",\"problems\":%d,\"solved\":%d,\"valid_rate\":%.4f,\"mean_solutions\":%.3f,"
           "\"us_per_solve\":%.3f}\n",
           problems, solved, (double)valid / problems, solved ? (double)sols / solved : 0.0, 1e6 * t_six / problems);
    fprintf(stderr, "six_point: %d problems, %.2f%% with the true solution among the returned ones, %.2f solutions on "
                    "average, %.2f us per solve\n",
            problems, 100.0 * valid / problems, solved ? (double)sols / solved : 0.0, 1e6 * t_six / problems);
    /* linear cameras and RANSAC, 200 triplets, 30% outliers */
    static double t[6 * 200];
    double P[36], C[36];
    so.noise = 0.5;
    trn_scene_generate(&so, 7, 200, P, NULL, t);
    double best_lin = 1e300, best_ran = 1e300;
    for (int r = 0; r < 20; ++r) {
        double t0 = now();
        trn_linear_cameras(200, t, 6, C);
        best_lin = fmin(best_lin, now() - t0);
    }
    for (int k = 0; k < 200; k += 3)
        t[6 * k + 4] = fmod(37.0 * k, 500.0), t[6 * k + 5] = fmod(91.0 * k, 500.0);
    trn_ransac_options ro;
    trn_ransac_options_init(&ro);
    trn_ransac_report rep;
    for (int r = 0; r < 5; ++r) {
        const double t0 = now();
        trn_ransac_six_point(200, t, 6, &ro, C, NULL, &rep);
        best_ran = fmin(best_ran, now() - t0);
    }
    printf("{\"bench\":\"linear_cameras\",\"n\":200,\"us\":%.2f}\n", 1e6 * best_lin);
    printf("{\"bench\":\"ransac_six_point\",\"n\":200,\"outliers\":0.33,\"ms\":%.3f,\"iterations\":%d,\"inliers\":%zu}\n",
           1e3 * best_ran, rep.iterations, rep.inliers);
    fprintf(stderr, "linear_cameras n=200: %.1f us; ransac_six_point n=200 (1/3 outliers): %.2f ms, %d samples, %zu "
                    "inliers\n",
            1e6 * best_lin, 1e3 * best_ran, rep.iterations, rep.inliers);
    return 0;
}
