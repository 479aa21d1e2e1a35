/* Internal: FULL's manifold of the 27 model rows (estimate.c), for the estimator and for the
 * benchmark's Ceres peer of the same problem. */
#ifndef TRN_ESTIMATE_FULL_CHART_H
#define TRN_ESTIMATE_FULL_CHART_H

#include "trinocular/common.h"

/* The tangent space at x: an orthonormal basis (columns 0..nz-1 of the row-major 27 x 27 B)
 * of the complement of the gauge (block scales, diagonal homographies) and, unless free_x0,
 * of the directions that move x0 (Eq. 33 / 42) at x. Returns nz (18 non-collinear, 16
 * collinear; free_x0 21 / 22). */
int trn_est_full_tangent(const double x[27], int collinear, int free_x0, double B[27 * 27]);

/* Back to the balanced representative of x's gauge orbit (every coordinate's rows, then
 * every camera block, to unit norm); with hold_x0 first along the x0 orbits to the smallest
 * norm (errors that do not see x0). TRN_ERR_DEGENERATE for a zero group. */
trn_status trn_est_full_retract(double x[27], int collinear, int hold_x0);

#endif
