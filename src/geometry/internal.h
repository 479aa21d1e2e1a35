/* Internal helpers of the geometry layer, shared by its source files. */
#ifndef TRN_GEOMETRY_INTERNAL_H
#define TRN_GEOMETRY_INTERNAL_H

#include "trinocular/geometry.h"

/* Validate a line (finite, non-zero, Klein test at tol) and write its unit copy. */
trn_status trn_geometry_unit_line(const double xi[6], double tol, double unit[6]);

/* (l|m) without checks. */
double trn_geometry_bilinear(const double l[6], const double m[6]);

/* Join matrix of xi without checks (row-major 4x4). */
void trn_geometry_join(const double xi[6], double J[16]);

/* Minors T0..T3 without checks. */
void trn_geometry_minors(const double xi1[6], const double xi2[6], const double xi3[6], double T[4]);

/* ‖l ∧ m‖ / (‖l‖ ‖m‖) for unit vectors: the sine of their angle in R^6. */
double trn_geometry_sine6(const double l[6], const double m[6]);

#endif
