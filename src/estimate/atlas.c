/* MINIMAL's atlas of normal forms: see atlas.h. */
#include "atlas.h"
#include "common/linalg.h"
#include "common/rng.h"
#include "model/internal.h"

#include <math.h>
#include <stddef.h>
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

/* The frame T = [R, -R o; 0 0 1] (rotation theta, origin at the point o of the normalised
 * image) and its inverse [R^T, o; 0 0 1]: basis points o (column 2) and the directions
 * (cos theta, -sin theta), (sin theta, cos theta) (columns 0, 1). */
static void euclidean_frame(double theta, double ox, double oy, double T[9], double Ti[9])
{
    const double c = cos(theta), s = sin(theta);
    const double t[9] = {c, -s, -(c * ox - s * oy), s, c, -(s * ox + c * oy), 0.0, 0.0, 1.0};
    const double ti[9] = {c, s, ox, -s, c, oy, 0.0, 0.0, 1.0};
    memcpy(T, t, sizeof t);
    memcpy(Ti, ti, sizeof ti);
}

/* One frame of the x0-keeping family for image j whose chart point must lie on the line l
 * (l . u = 0): origin on l (column 2) or axis 0 along l (column 0), by a coin. */
static void keeping_frame(trn_rng *rng, const double l[3], double T[9], double Ti[9], int *column)
{
    const double n = hypot(l[0], l[1]);
    const double theta = 1.5707963267948966 * trn_rng_uniform(rng);
    const int along = trn_rng_uniform(rng) < 0.5 || !(n > 1e-12 * fabs(l[2]));
    if (along) { /* the point at infinity of l: direction (-l1, l0) / n; origin anywhere */
        const double ox = 2.0 * trn_rng_uniform(rng) - 1.0, oy = 2.0 * trn_rng_uniform(rng) - 1.0;
        const double th = n > 1e-12 * fabs(l[2]) ? atan2(-l[0], -l[1]) : 4.0 * theta; /* (c, -s) = (-l1, l0) / n */
        euclidean_frame(th, ox, oy, T, Ti);
        *column = 0;
        return;
    }
    const double s = 3.0 * trn_rng_uniform(rng) - 1.5; /* along l, from its point nearest the centre */
    const double ox = -l[2] * l[0] / (n * n) - s * l[1] / n, oy = -l[2] * l[1] / (n * n) + s * l[0] / n;
    euclidean_frame(theta, ox, oy, T, Ti);
    *column = 2;
}

double trn_est_atlas_best(const trn_model *m, int keep_x0, trn_est_atlas_chart *best, trn_model *nf)
{
    trn_rng rng;
    trn_rng_seed(&rng, 0x7472696eu);
    keep_x0 = keep_x0 && !m->collinear;
    /* the rows whose zero at the chart column keeps x0 (Q diagonal): pi_21, pi_32, pi_13 */
    const double *row[3] = {m->pi[0] + 3, m->pi[1] + 6, m->pi[2]};
    double qbest = -1.0;
    for (int k = 0; k < TRN_EST_ATLAS_FRAMES; ++k) {
        trn_est_atlas_chart c;
        double Ti[3][9];
        for (int j = 0; j < 3; ++j) {
            if (keep_x0) {
                keeping_frame(&rng, row[j], c.T[j], Ti[j], &c.chart[j]);
                continue;
            }
            const double th = k ? 1.5707963267948966 * trn_rng_uniform(&rng) : 0.0;
            const double a = k ? 2.0 * trn_rng_uniform(&rng) - 1.0 : 0.0;
            const double b = k ? 2.0 * trn_rng_uniform(&rng) - 1.0 : 0.0;
            euclidean_frame(th, a, b, c.T[j], Ti[j]);
        }
        trn_model mt = *m, n;
        model_times(&mt, Ti[0], Ti[1], Ti[2]);
        /* only what beats the best so far is built */
        const double q = keep_x0 ? trn_model_normal_form_above(&mt, c.chart, qbest, &n)
                                 : trn_model_best_chart_above(&mt, qbest, c.chart, &n);
        if (!(q > qbest) || !(q >= TRN_CHART_MIN_QUALITY))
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
