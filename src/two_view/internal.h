/* Internal helpers of the two-view module (3x3 algebra, epipoles), shared with the network
 * layer above it. */
#ifndef TRN_TWO_VIEW_INTERNAL_H
#define TRN_TWO_VIEW_INTERNAL_H

#include "trinocular/two_view.h"

/* [v]x, row-major 3x3. */
void trn_net_skew(const double v[3], double S[9]);

/* c = a b for 3x3 matrices. */
void trn_net_mul3(const double a[9], const double b[9], double c[9]);

/* The transpose of a 3x3 matrix. */
void trn_net_transpose3(const double a[9], double t[9]);

/* Epipoles of F without argument checks beyond rank (status as trn_fundamental_epipoles). */
trn_status trn_net_epipoles(const double F[9], double e_ab[3], double e_ba[3]);

#endif
