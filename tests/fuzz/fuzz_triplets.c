/* libFuzzer target: the triplet-file reader of `trinocular estimate` on arbitrary bytes,
 * and, when it accepts them, the estimator (linear start, few iterations), the geometric
 * error and the bundle adjustment on the numbers read: arbitrary doubles into the public
 * numeric entry points. Any crash, sanitizer report or non-finite output on TRN_OK is a
 * finding. Built with -DTRN_BUILD_FUZZ=ON under clang (see README, "Fuzzing"). */
#define _POSIX_C_SOURCE 200809L
#include "cli/cli.h"
#include "trinocular.h"
#include "fuzz_util.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0)
        return 0;
    FILE *in = fmemopen((void *)data, size, "r");
    if (!in)
        return 0;
    double *t = NULL;
    size_t n = 0;
    const int rc = trn_cli_read_triplets(in, "fuzz", NULL, &t, &n);
    fclose(in);
    if (rc != 0)
        return 0;
    if (n > 64)
        n = 64; /* keep each input fast */
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    o.init = TRN_INIT_LINEAR;
    o.lm.max_iterations = 10;
    trn_estimate_result r;
    r.inliers = NULL;
    /* TRI_EPI and EPI with FULL; EPI and TRI_EPI with MINIMAL (its atlas of charts) */
    for (int e = 0; e < 4; ++e) {
        o.error = e % 2 ? TRN_ERROR_EPI : TRN_ERROR_TRI_EPI;
        o.params = e < 2 ? TRN_PARAMS_FULL : TRN_PARAMS_MINIMAL;
        if (trn_estimate(n, t, 6, &o, &r) == TRN_OK) {
            if (o.params == TRN_PARAMS_MINIMAL ? r.charts < 1 : r.charts != 0)
                abort();
            fuzz_check_finite(r.cameras, 36);
            fuzz_check_finite(r.table, r.table_count);
            double g;
            if (trn_geometric_error(r.cameras, n, t, 6, &g, NULL) == TRN_OK && !(g >= 0.0))
                abort();
            double C[36];
            trn_lm_options lo;
            trn_lm_options_init(&lo);
            lo.max_iterations = 5;
            if (trn_bundle_adjust(r.cameras, n, t, 6, &lo, C, NULL, &g, NULL) == TRN_OK) {
                fuzz_check_finite(C, 36);
                if (!(g >= 0.0) || !isfinite(g))
                    abort();
            }
        }
    }
    free(t);
    return 0;
}
