/* libFuzzer target: the track-file reader of `trinocular calibrate` on arbitrary bytes,
 * and, when it accepts them, the network pipeline (no LP; the alternating approach on a
 * ring, at most 50 iterations; a short final bundle adjustment) and the bundle adjustment from those cameras: arbitrary doubles into the
 * network's public entry points. Any crash, sanitizer report or non-finite output on
 * TRN_OK is a finding. Built with -DTRN_BUILD_FUZZ=ON under clang (see README, "Fuzzing"). */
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
    size_t n = 0, m = 0;
    const int rc = trn_cli_read_tracks(in, "fuzz", NULL, &t, &n, &m);
    fclose(in);
    if (rc != 0)
        return 0;
    if (n > 96)
        n = 96; /* keep each input fast */
    if (m <= 16) {
        double P[16 * 12];
        trn_network_options o;
        trn_network_options_init(&o);
        o.approach = TRN_NETWORK_NONE;
        o.final_ba = 3;
        o.alt_max_iterations = 50;
        for (int run = 0; run <= 2; ++run) {
            o.closed = run > 0;
            o.approach = run == 2 ? TRN_NETWORK_ALTERNATING : TRN_NETWORK_NONE;
            trn_network_report r;
            if (trn_network_calibrate(m, n, t, &o, P, &r) == TRN_OK) {
                fuzz_check_finite(P, 12 * m);
                trn_network_ba_report b;
                if (trn_network_bundle_adjust(m, n, t, P, NULL, 3, &b) == TRN_OK) {
                    fuzz_check_finite(P, 12 * m);
                    if (!(b.rmse_final >= 0.0))
                        abort();
                }
            }
        }
    }
    free(t);
    return 0;
}
