/* Internal: the estimator's normalisation of pixel triplets (per-image centring, one
 * common scale), shared by trn_estimate and bench/bench_estimate so that both solve
 * exactly the same problem. */
#ifndef TRN_ESTIMATE_NORMALISE_H
#define TRN_ESTIMATE_NORMALISE_H

#include "trinocular/common.h"

#include <stddef.h>

/* t (n x 6, contiguous) = S_j u_j for each image j, where S_j centres image j on the mean
 * of its points and divides by s, the mean distance of all points to their image's
 * centre; Si_j is the inverse of S_j (both 3x3, row-major). Returns 0, or -1 when s is
 * not positive (every point of each image the same). t may be NULL (S, Si and s only). */
int trn_normalise_triplets(size_t n, const double *triplets, size_t stride, double *t, double S[3][9],
                           double Si[3][9], double *s);

/* TRN_X0_CENTRE's x0 for normalised cameras Pn (36): the point they see at the centroid
 * of every image (normalised coordinates 0), triangulated (Gauss-Newton from the DLT point,
 * trn_tri_gauss_newton). Returns
 * TRN_ERR_NONFINITE for non-finite cameras, or TRN_ERR_DEGENERATE when the point lies within a sine of
 * TRN_X0_CENTRE_MIN_SINE of the trifocal plane (collinear: of the baseline); the
 * estimator then takes the default place. */
#define TRN_X0_CENTRE_MIN_SINE 0.05
trn_status trn_estimate_centre_x0(const double Pn[36], double x0[4]);

#endif
