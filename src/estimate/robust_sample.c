/* The robust default's sample check (robust.h): a six-triplet sample defines a consensus
 * only when its points are spread in every image and off any plane of five. */
#include "robust.h"

#include <math.h>

static int spread_ok(const double sample[36], int j, double min_dist)
{
    const double *p[6];
    for (int a = 0; a < 6; ++a)
        p[a] = sample + 6 * a + 2 * j;
    for (int a = 0; a < 6; ++a)
        for (int b = a + 1; b < 6; ++b) {
            const double ab = hypot(p[b][0] - p[a][0], p[b][1] - p[a][1]);
            if (!(ab > min_dist))
                return 0; /* a duplicated point */
            for (int c = b + 1; c < 6; ++c) {
                const double ac = hypot(p[c][0] - p[a][0], p[c][1] - p[a][1]);
                const double bc = hypot(p[c][0] - p[b][0], p[c][1] - p[b][1]);
                const double area2 = fabs((p[b][0] - p[a][0]) * (p[c][1] - p[a][1]) -
                                          (p[b][1] - p[a][1]) * (p[c][0] - p[a][0]));
                const double longest = fmax(ab, fmax(ac, bc));
                if (!(area2 > 1e-3 * longest * longest))
                    return 0; /* three nearly collinear */
            }
        }
    return 1;
}

int trn_est_sample_ok(const double sample[36], double min_dist, double plane_thr)
{
    for (int j = 0; j < 3; ++j)
        if (!spread_ok(sample, j, min_dist))
            return 0;
    const double thr2 = plane_thr * plane_thr;
    /* every four of the six (15 choices): the plane through them must not carry a fifth */
    for (int skip_a = 0; skip_a < 6; ++skip_a)
        for (int skip_b = skip_a + 1; skip_b < 6; ++skip_b) {
            const double *rows[4];
            int q = 0;
            for (int a = 0; a < 6; ++a)
                if (a != skip_a && a != skip_b)
                    rows[q++] = sample + 6 * a;
            double H[18];
            if (trn_est_homography4(rows, H) != 0)
                return 0;
            if (trn_est_plane_error(H, sample + 6 * skip_a) <= thr2 ||
                trn_est_plane_error(H, sample + 6 * skip_b) <= thr2)
                return 0;
        }
    return 1;
}
