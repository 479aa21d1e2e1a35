/* Internal helpers of the geometry layer, shared by its source files. */
#ifndef TRN_GEOMETRY_INTERNAL_H
#define TRN_GEOMETRY_INTERNAL_H

#include "trinocular/geometry.h"

/* Validate a line (finite, non-zero, Klein test at tol) and write its unit copy. */
trn_status trn_geometry_unit_line(const double xi[6], double tol, double unit[6]);

/* Eq. 1 without checks or scaling: x ∨ y of two points (or, read dually, the meet of two
 * planes in dual coordinates). */
void trn_geometry_join_points(const double x[4], const double y[4], double xi[6]);

/* (l|m) without checks. */
double trn_geometry_bilinear(const double l[6], const double m[6]);

/* Join matrix of xi without checks (row-major 4x4). */
void trn_geometry_join(const double xi[6], double J[16]);

/* Minors T0..T3 without checks. */
void trn_geometry_minors(const double xi1[6], const double xi2[6], const double xi3[6], double T[4]);

/* ‖l ∧ m‖ / (‖l‖ ‖m‖) for unit vectors: the sine of their angle in R^6. */
double trn_geometry_sine6(const double l[6], const double m[6]);

/* Three validated unit lines, and whether two of them are the same line. */
typedef struct trn_unit_triple {
    double l[3][6];
    int distinct; /* no two are the same line: pairwise sine in R^6 above tol */
} trn_unit_triple;

/* Check tol and the three lines (as trn_geometry_unit_line) and fill t. */
trn_status trn_geometry_unit_triple(const double *xi1, const double *xi2, const double *xi3,
                                    double tol, trn_unit_triple *t);

/* Singular values (descending) of the 12x4 stack of the join matrices of t (Eq. 19) and
 * the unit right singular vector of the smallest, largest-magnitude entry positive. */
trn_status trn_geometry_join_svd(const trn_unit_triple *t, double s[4], double point[4]);

/* The reduced minor A_ijkl = -lam . (mu_k ∨ nu_l) (Eq. 20, any i != j), without checks. */
double trn_geometry_reduced_minor(const double lam[6], const double mu[6], const double nu[6], int k, int l);

#endif
