/* Internal: the pieces of triangulate.c that the bundle adjustment (ba.c) shares. */
#ifndef TRN_TRIANGULATE_INTERNAL_H
#define TRN_TRIANGULATE_INTERNAL_H

#include "trinocular/common.h"
#include "trinocular/model.h"

#include <stddef.h>

/* Orthonormal basis (4x3, row-major) of the tangent space of S^3 at X. */
void trn_tri_tangent(const double X[4], double T[16]);

/* Reprojection residuals r of X in the three views (P: 36) of the triplet u, and, if D is
 * not NULL, their derivatives with respect to X (6x4); 0 if X projects at infinity in one. */
int trn_tri_reproject(const double *P, const double *u, const double X[4], double r[6], double D[6][4]);

/* The argument checks of trn_triangulate (cameras of rank 3, finite data, stride, n > 0). */
trn_status trn_tri_check(const double *cameras, size_t n, const double *triplets, size_t stride);

/* The linear (DLT) point of a triplet, rows scaled to unit norm (unit X, canonical sign),
 * by repeated squaring of the inverse 4x4 normal matrix (a tenth of an SVD's time; the
 * SVD's last right singular vector when a step is not finite, equal to it to rounding
 * otherwise): trn_triangulate_linear's, the bundle adjustment's start, and the optimal
 * triangulation's starts. */
void trn_tri_dlt_fast(const double *P, const double *u, double X[4]);

/* n triplets: each point the better of the refinement from the raw DLT and that from the DLT of its
 * first-order corrected triplet (trn_sampson_correct; when a model of P exists), X 4n,
 * delta n. */
void trn_tri_all(const double *P, size_t n, const double *triplets, size_t stride, double *X, double *delta);

/* The optimal triangulation's LM stop (relative decrease of a point's cost). */
#define TRN_TRI_FTOL 1e-12

/* The sample's triangulation of the first-order checks (estimate.c's fo_sample): each point
 * from the DLT of its first-order corrected triplet (the second of trn_tri_all's starts), then
 * undamped Gauss-Newton steps, each kept when it lowers the point's cost, until one lowers
 * it by less than ftol relative (at most 5; the LM of trn_tri_refine when the start projects
 * at infinity). Measured against trn_tri_all on 20-triplet
 * fits: the same delta to 3e-8 relative, where the LM stopped at ftol = 1e-4 relative
 * decrease had points 15-82% above their optimum (its damped first steps are short), for a
 * sixth of the work. model: a model of P for the corrections (its x0 is any: the steps end
 * at the same optimum), NULL: one built here. X 4n (unit, canonical sign), delta n. */
void trn_tri_sample(const double *P, const trn_model *model, size_t n, const double *triplets, size_t stride,
                    double ftol, double *X, double *delta);

/* One triplet's point by undamped Gauss-Newton steps from start (unit 4-vector; NULL: the DLT
 * point), each kept while it lowers the point's cost, until one lowers it by ftol relative or
 * less (at most 5; trn_tri_refine's LM when the start projects at infinity): X (unit,
 * canonical sign) and its delta. The sample's per point (trn_tri_sample), and x0 at the
 * centroids' rays. */
void trn_tri_gauss_newton(const double *P, const double *u, const double *start, double ftol, double X[4],
                          double *delta);

/* One triplet: the optimal X (4, unit, canonical sign) and its Eq. 15 term delta (px^2,
 * +INFINITY when X projects at infinity), refined by LM to a relative decrease ftol from a
 * given start (unit 4-vector; NULL: the DLT point). X may not alias start. */
void trn_tri_refine(const double *P, const double *u, const double *start, double ftol, double X[4], double *delta);

#endif
