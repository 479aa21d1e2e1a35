/* Internal: FULL's manifold of the 27 model rows (estimate.c), for the estimator and for the
 * benchmark's Ceres peer of the same problem. */
#ifndef TRN_ESTIMATE_FULL_CHART_H
#define TRN_ESTIMATE_FULL_CHART_H

#include "trinocular/common.h"

/* What the FULL tangent does with the directions that move x0 (Eq. 33 / 42). */
enum {
    TRN_EST_X0_TANGENT = 0, /* held by the tangent: the complement of those directions at x */
    TRN_EST_X0_FREE = 1,    /* free: they stay in the tangent */
    TRN_EST_X0_SETTLED = 2  /* held by the retraction (hold_x0: x0_settle after each step): the
                             * tangent of the slice it settles onto, so that a step leaves it
                             * only at second order (else the settle moved x0 back at first
                             * order and the cost, which sees x0, with it: SAMPSON's LM then
                             * rejected its tail's steps, the model's predicted 1e-8 undone
                             * by 4e-8) */
};

/* The tangent space at x: an orthonormal basis (columns 0..nz-1 of the row-major 27 x 27 B)
 * of the complement of the gauge (block scales, diagonal homographies) and of the x0
 * directions as x0 (TRN_EST_X0_*) says. Returns nz (18 non-collinear, 16 collinear; free
 * 21 / 22). */
int trn_est_full_tangent(const double x[27], int collinear, int x0, double B[27 * 27]);

/* Back to the balanced representative of x's gauge orbit (every coordinate's rows, then
 * every camera block, to unit norm); with hold_x0 first along the x0 orbits to the smallest
 * norm (errors that do not see x0). TRN_ERR_DEGENERATE for a zero group. */
trn_status trn_est_full_retract(double x[27], int collinear, int hold_x0);

#endif
