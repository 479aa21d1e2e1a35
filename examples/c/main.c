/* Embedding trinocular in C: the three cameras of a synthetic scene from pixel triplets
 * (PHT), then a 12-view turntable calibrated from its tracks (CDKS). Built against the
 * installed library by tests/consumer/run.cmake, through find_package and pkg-config
 * (examples/README.md shows both by hand). Exits non-zero when a result is off. */
#include <trinocular.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    /* 1. Three views: 40 point triplets, 0.5 px noise */
    enum { N = 40 };
    double P[36], X[4 * N], t[6 * N];
    trn_scene_options so;
    trn_scene_options_init(&so);
    if (trn_scene_generate(&so, 7, N, P, X, t) != TRN_OK)
        return 1;
    trn_estimate_options eo;
    trn_estimate_options_init(&eo); /* six-point RANSAC, then the trinocular-epipolar error */
    trn_estimate_result r;
    r.inliers = NULL;
    trn_status st = trn_estimate(N, t, 6, &eo, &r);
    if (st != TRN_OK) {
        fprintf(stderr, "estimate: %s\n", trn_status_string(st));
        return 1;
    }
    double geo = 0.0;
    if (trn_geometric_error(r.cameras, N, t, 6, &geo, NULL) != TRN_OK || !(geo < 1.0))
        return 1;
    printf("three views: %zu inliers, geometric error %.3f px\n", r.inlier_count, geo);

    /* 2. A ring of 12 views */
    enum { M = 12, T = 720 };
    double *Pt = malloc(12 * M * sizeof(double)), *Pe = malloc(12 * M * sizeof(double));
    double *tracks = malloc(2 * (size_t)T * M * sizeof(double));
    if (!Pt || !Pe || !tracks)
        return 1;
    trn_network_ring_scene(NULL, 7, M, T, Pt, NULL, tracks);
    trn_network_options no;
    trn_network_options_init(&no); /* sequential LP when the library has GLPK */
    trn_network_report nr;
    st = trn_network_calibrate(M, T, tracks, &no, Pe, &nr);
    if (st == TRN_ERR_UNSUPPORTED) {
        no.approach = TRN_NETWORK_NONE;
        st = trn_network_calibrate(M, T, tracks, &no, Pe, &nr);
    }
    double d = 1.0;
    if (st != TRN_OK || trn_network_dproj(M, Pe, Pt, &d) != TRN_OK || !(nr.rmse_ba < 0.75) || !(d < 1e-3)) {
        fprintf(stderr, "calibrate: %s\n", trn_status_string(st));
        return 1;
    }
    printf("ring of %d views: RMSE %.3f px after bundle adjustment, d_proj %.1e\n", M, nr.rmse_ba, d);
    free(Pt), free(Pe), free(tracks);
    return 0;
}
