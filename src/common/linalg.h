/* Internal: small dense linear algebra on row-major matrices (LAPACKE underneath). */
#ifndef TRN_LINALG_H
#define TRN_LINALG_H

#include <stddef.h>

/* Singular values (descending) and right singular vectors (rows of vt, n x n) of the
 * m x n matrix a (m*n doubles, not modified). Returns 0, or -1 if LAPACK fails.
 * Sizes up to 32 x 32. */
int trn_la_svd(int m, int n, const double *a, double *s, double *vt);

/* Unit null vector of an m x n matrix (the last right singular vector), its sign made
 * so that the largest-magnitude entry is positive, and s_min / s_max (1 for a zero
 * matrix: nothing to trust). Returns 0, or -1 if LAPACK fails. */
int trn_la_null_vector(int m, int n, const double *a, double *v, double *ratio);

/* Add one row (n entries, overwritten) to the n x n upper-triangular R (row-major) by Givens
 * rotations: R^T R gains row row^T, and R keeps the right singular vectors of every row added
 * (start from R = 0). The network's triangulation: tracks of any length into a 4 x 4. */
void trn_la_qr_add_row(int n, double *R, double *row);

/* The nearest rank-2 matrix to the 3 x 3 a (Frobenius), a - (a v) v^T with v a's last right
 * singular vector (trn_la_svd): U diag(s1, s2, 0) V^T without U. Returns 0, or -1 if the SVD
 * fails. */
int trn_la_rank2(const double a[9], double out[9]);

/* Orthonormal basis of the orthogonal complement of the row space of the m x n matrix a
 * (m <= n <= 32): Householder QR with column pivoting of a^T; rank = the pivots above
 * rtol times the first. basis is n x n row-major, its columns 0 .. n-rank-1 the basis.
 * Returns n - rank. */
int trn_la_row_complement(int m, int n, const double *a, double rtol, double *basis, int *rank);

/* Inverse of an n x n matrix (n <= 4) by LU with partial pivoting. Returns 0, or -1 if
 * it is exactly singular or LAPACK fails. */
int trn_la_inverse(int n, const double *a, double *inv);

/* Solve a x = b in place (x into b) for a symmetric positive definite n x n a (row-major,
 * the lower triangle read; a is overwritten by its Cholesky factor L, lower). Returns 0, or
 * -1 when a is not numerically positive definite or x is not finite (b then undefined).
 * The LM driver's small systems and the sample triangulation's 4 x 4 ones. */
int trn_la_spd_solve(int n, double *a, double *b);

/* c = a b for row-major a (m x k) and b (k x n); c must not alias a or b. */
void trn_la_matmul(int m, int k, int n, const double *a, const double *b, double *c);

/* c = b^T a b (k x k, row-major) and, when g is not NULL, h = b^T g (k), for a symmetric
 * n x n a and the n x k matrix b stored row-major with row stride ldb (n, k <= 32). BLAS
 * dgemm (at 27 x 27 and k = 17, FULL's tangent projection, 1.5-2x the plain loops;
 * single-threaded at these sizes whatever OpenBLAS is set to). */
void trn_la_congruence(int n, int k, const double *a, const double *b, int ldb, const double *g, double *c,
                       double *h);

/* Solve the 2x2 system [a b; c d] x = r; returns the normalised |det| / (‖row 1‖ ‖row 2‖)
 * (0 when a row is zero), and x only if it is non-zero. */
double trn_la_solve2(double a, double b, double c, double d, const double r[2], double x[2]);

/* Determinant of a row-major 4x4 matrix (Laplace expansion on the 2x2 minors of rows 0-1
 * and 2-3). */
double trn_la_det4(const double a[16]);

/* Scale v (n entries) to unit norm with its largest-magnitude entry positive. */
void trn_la_canonical_sign_unit(double *v, int n);

/* Hartley's normalising similarity of n image points (x[p * stride], x[p * stride + 1]): T
 * (row-major 3x3) maps them to centroid 0 and mean distance sqrt 2 from it; Ti (may be NULL)
 * is its inverse. Returns 0, or -1 when the points coincide (T and Ti untouched). The one
 * such helper of the library (the two-view, linear and six-point solvers); the network's
 * per-view pass over tracks with missing points and the estimator's one common scale for
 * three images are their own (trn_net_normalise_views, trn_normalise_triplets). */
int trn_la_hartley(size_t n, const double *x, size_t stride, double T[9], double Ti[9]);

/* The median of a[0..m-1] (a is reordered: Wirth's selection; NaN for m = 0). */
double trn_median(double *a, size_t m);

#endif
