/* The estimator's normalisation of pixel triplets (normalise.h): per-image centring, one
 * common scale. Below the estimator, the bundle adjustment and the triangulation, which all
 * work in its frame. */
#include "normalise.h"

#include <math.h>
#include <string.h>

int trn_normalise_triplets(size_t n, const double *triplets, size_t stride, double *t, double S[3][9],
                           double Si[3][9], double *scale)
{
    double c[3][2] = {{0}}, s = 0.0;
    for (size_t k = 0; k < n; ++k)
        for (int j = 0; j < 3; ++j)
            c[j][0] += triplets[k * stride + 2 * j] / (double)n, c[j][1] += triplets[k * stride + 2 * j + 1] / (double)n;
    for (size_t k = 0; k < n; ++k)
        for (int j = 0; j < 3; ++j)
            s += hypot(triplets[k * stride + 2 * j] - c[j][0], triplets[k * stride + 2 * j + 1] - c[j][1]);
    s /= 3.0 * (double)n;
    if (!(s > 0.0))
        return -1;
    for (size_t k = 0; t && k < n; ++k)
        for (int j = 0; j < 3; ++j) {
            t[6 * k + 2 * j] = (triplets[k * stride + 2 * j] - c[j][0]) / s;
            t[6 * k + 2 * j + 1] = (triplets[k * stride + 2 * j + 1] - c[j][1]) / s;
        }
    /* S_j maps pixels to the normalised coordinates */
    for (int j = 0; j < 3; ++j) {
        const double M[9] = {1.0 / s, 0.0, -c[j][0] / s, 0.0, 1.0 / s, -c[j][1] / s, 0.0, 0.0, 1.0};
        const double Mi[9] = {s, 0.0, c[j][0], 0.0, s, c[j][1], 0.0, 0.0, 1.0};
        memcpy(S[j], M, sizeof M);
        memcpy(Si[j], Mi, sizeof Mi);
    }
    *scale = s;
    return 0;
}
