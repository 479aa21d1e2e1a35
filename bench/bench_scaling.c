/* Cost against n: the bundle adjustment (trn_bundle_adjust) and the default point-free fit
 * (trn_estimate, init GIVEN, its defaults) from the same 4 px-off start (as bench_ba), for
 * n = 10^3 .. 10^6 (or the n given), one run each: time, iterations, time per iteration
 * per triplet (what must stay flat for the cost to be linear in n).
 * usage: bench_scaling [n ...]   JSON lines on stdout, a table on stderr. */
#define _POSIX_C_SOURCE 200809L
#include "trinocular.h"
#include "common/rng.h"
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define now bench_now

int main(int argc, char **argv)
{
    size_t ns[16] = {1000, 10000, 100000, 1000000};
    int count = 4;
    if (argc > 1) {
        count = 0;
        for (int a = 1; a < argc && count < 16; ++a)
            ns[count++] = strtoul(argv[a], NULL, 10);
    }
    fprintf(stderr, "%9s %-4s %10s %6s %16s\n", "n", "", "ms", "iters", "ns/iter/triplet");
    for (int c = 0; c < count; ++c) {
        const size_t n = ns[c];
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36], P0[36], C[36], g;
        double *u = malloc(6 * n * sizeof *u);
        if (!u || n < 20 || trn_scene_generate(&so, 7, n, P, NULL, u) != TRN_OK)
            return 1;
        trn_rng rng; /* the relative perturbation bench_ba finds for 4 px at n = 1000 */
        trn_rng_seed(&rng, 11);
        for (int i = 0; i < 36; ++i)
            P0[i] = P[i] * (1.0 + 1.2e-3 * trn_rng_normal(&rng));
        trn_lm_report rep;
        double t0 = now();
        trn_status st = trn_bundle_adjust(P0, n, u, 6, NULL, C, NULL, &g, &rep);
        double dt = now() - t0;
        printf("{\"bench\":\"scaling\",\"solver\":\"ba\",\"n\":%zu,\"status\":%d,\"seconds\":%.6g,\"iterations\":%d,"
               "\"ns_per_iteration_triplet\":%.4g}\n",
               n, st, dt, rep.iterations, 1e9 * dt / ((double)rep.iterations + 1.0) / (double)n);
        fprintf(stderr, "%9zu %-4s %10.1f %6d %16.1f\n", n, "ba", 1e3 * dt, rep.iterations,
                1e9 * dt / ((double)rep.iterations + 1.0) / (double)n);
        trn_estimate_options o;
        trn_estimate_options_init(&o);
        o.init = TRN_INIT_GIVEN;
        o.cameras = P0;
        trn_estimate_result r;
        memset(&r, 0, sizeof r);
        t0 = now();
        st = trn_estimate(n, u, 6, &o, &r);
        dt = now() - t0;
        printf("{\"bench\":\"scaling\",\"solver\":\"fit\",\"n\":%zu,\"status\":%d,\"seconds\":%.6g,\"iterations\":%d,"
               "\"ns_per_iteration_triplet\":%.4g}\n",
               n, st, dt, r.report.iterations, 1e9 * dt / ((double)r.report.iterations + 1.0) / (double)n);
        fprintf(stderr, "%9zu %-4s %10.1f %6d %16.1f\n", n, "fit", 1e3 * dt, r.report.iterations,
                1e9 * dt / ((double)r.report.iterations + 1.0) / (double)n);
        free(u);
    }
    return 0;
}
