#define _POSIX_C_SOURCE 200112L
/* The network pipeline on the paper's ring sizes (36 views: Dinosaur; 52: Calvary), 0.5 px:
 * time per phase, per sequential-LP iteration and per alternating iteration (CDKS §4), and
 * the quality figures, as JSON lines. Variants in one run, per seed: none, lp, chain, lp-cold,
 * alternating.
 * Usage: bench_network [--runs N]   (each size runs N seeds, default 3). */
#include "trinocular.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    int runs = 3;
    if (argc == 3 && strcmp(argv[1], "--runs") == 0)
        runs = atoi(argv[2]);
    const size_t sizes[2] = {36, 52};
    for (int k = 0; k < 2; ++k) {
        const size_t m = sizes[k], n = 60 * m;
        double *P = malloc(12 * m * sizeof(double)), *t = malloc(2 * n * m * sizeof(double));
        double *E = malloc(12 * m * sizeof(double));
        if (!P || !t || !E)
            return 1;
        for (int seed = 0; seed < runs; ++seed) {
            trn_ring_scene_options so;
            trn_ring_scene_options_init(&so);
            if (trn_network_ring_scene(&so, (uint64_t)seed, m, n, P, NULL, t) != TRN_OK)
                return 1;
            /* chain: the naive registration without the loop (the drift of CDKS Fig. 1);
             * lp-cold: the LP from GLPK's own basis, A/B beside lp (its separable start) */
            static const char *const names[5] = {"none", "lp", "chain", "lp-cold", "alternating"};
            static const int approaches[5] = {TRN_NETWORK_NONE, TRN_NETWORK_LP, TRN_NETWORK_NONE, TRN_NETWORK_LP,
                                              TRN_NETWORK_ALTERNATING};
            for (int variant = 0; variant < 5; ++variant) {
                const int approach = approaches[variant];
                if (variant == 3)
                    setenv("TRINOCULAR_LP_COLD_START", "1", 1);
                trn_network_options o;
                trn_network_options_init(&o);
                o.approach = approach;
                o.registration = variant == 2 ? TRN_REGISTRATION_CHAIN : TRN_REGISTRATION_SVD;
                trn_network_report r;
                memset(&r, 0, sizeof r);
                double d = -1.0, d0 = -1.0;
                o.final_ba = 0; /* the cameras of Eq. 18 first, for d_proj before BA */
                trn_status st = trn_network_calibrate(m, n, t, &o, E, &r);
                if (st == TRN_OK)
                    trn_network_dproj(m, E, P, &d0);
                o.final_ba = 50;
                if (st == TRN_OK)
                    st = trn_network_calibrate(m, n, t, &o, E, &r);
                if (st == TRN_OK)
                    trn_network_dproj(m, E, P, &d);
                printf("{\"views\": %zu, \"tracks\": %zu, \"seed\": %d, \"approach\": \"%s\", \"status\": %d, "
                       "\"closure_initial\": %.3e, \"closure_final\": %.3e, \"lp_iterations\": %d, "
                       "\"seconds_per_lp_iteration\": %.4f, \"alt_iterations\": %d, \"alt_converged\": %d, "
                       "\"seconds_per_alt_iteration\": %.3e, \"seconds_fundamental\": %.4f, \"seconds_gamma\": %.4f, "
                       "\"seconds_loop\": %.4f, \"seconds_registration\": %.4f, \"seconds_ba\": %.4f, \"rmse_px\": %.4f, \"rmse_ba_px\": %.4f, \"dproj\": %.3e, "
                       "\"dproj_before_ba\": %.3e}\n",
                       m, n, seed, names[variant], (int)st, r.closure_initial, r.closure_final,
                       r.lp_iterations, r.lp_iterations ? r.seconds_loop / r.lp_iterations : 0.0,
                       r.alt_iterations, r.alt_converged, r.alt_iterations ? r.seconds_loop / r.alt_iterations : 0.0,
                       r.seconds_fundamental, r.seconds_gamma, r.seconds_loop, r.seconds_registration, r.seconds_ba, r.rmse,
                       r.rmse_ba, d, d0);
                fflush(stdout);
                unsetenv("TRINOCULAR_LP_COLD_START");
            }
        }
        free(P), free(t), free(E);
    }
    return 0;
}
