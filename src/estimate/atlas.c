/* MINIMAL's atlas of normal forms: see atlas.h. */
#include "atlas.h"
#include "common/linalg.h"
#include "common/rng.h"

#include <math.h>
#include <string.h>

/* Pi_j <- Pi_j A_j for the three cameras (A_j row-major 3 x 3). */
static void model_times(trn_model *m, const double *A0, const double *A1, const double *A2)
{
    const double *A[3] = {A0, A1, A2};
    for (int j = 0; j < 3; ++j) {
        double pi[12];
        trn_la_matmul(4, 3, 3, m->pi[j], A[j], pi);
        memcpy(m->pi[j], pi, sizeof pi);
    }
}

void trn_est_atlas_unframe(const trn_est_atlas_chart *c, trn_model *m)
{
    model_times(m, c->T[0], c->T[1], c->T[2]);
}

/* The frame T (rotation theta, origin at (a, b) of the normalised image) and its inverse. */
static void euclidean_frame(double theta, double a, double b, double T[9], double Ti[9])
{
    const double c = cos(theta), s = sin(theta);
    const double t[9] = {c, -s, a, s, c, b, 0.0, 0.0, 1.0};
    const double ti[9] = {c, s, -(c * a + s * b), -s, c, s * a - c * b, 0.0, 0.0, 1.0};
    memcpy(T, t, sizeof t);
    memcpy(Ti, ti, sizeof ti);
}

double trn_est_atlas_best(const trn_model *m, trn_est_atlas_chart *best, trn_model *nf)
{
    trn_rng rng;
    trn_rng_seed(&rng, 0x7472696eu);
    double qbest = -1.0;
    for (int k = 0; k < TRN_EST_ATLAS_FRAMES; ++k) {
        trn_est_atlas_chart c;
        double Ti[3][9];
        for (int j = 0; j < 3; ++j) {
            const double th = k ? 1.5707963267948966 * trn_rng_uniform(&rng) : 0.0;
            const double a = k ? 2.0 * trn_rng_uniform(&rng) - 1.0 : 0.0;
            const double b = k ? 2.0 * trn_rng_uniform(&rng) - 1.0 : 0.0;
            euclidean_frame(th, a, b, c.T[j], Ti[j]);
        }
        trn_model mt = *m, n;
        model_times(&mt, Ti[0], Ti[1], Ti[2]);
        double q;
        if (trn_model_best_chart(&mt, c.chart, &q) != TRN_OK || !(q > qbest) ||
            trn_model_normal_form(&mt, c.chart, &n) != TRN_OK)
            continue;
        qbest = q;
        *best = c;
        *nf = n;
    }
    return qbest;
}

void trn_est_atlas_data(const trn_est_atlas_chart *c, size_t n, const double *t, double *tc)
{
    for (size_t i = 0; i < n; ++i)
        for (int j = 0; j < 3; ++j) {
            const double *T = c->T[j], x = t[6 * i + 2 * j], y = t[6 * i + 2 * j + 1];
            tc[6 * i + 2 * j] = T[0] * x + T[1] * y + T[2];
            tc[6 * i + 2 * j + 1] = T[3] * x + T[4] * y + T[5];
        }
}
