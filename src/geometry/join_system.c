/* PHT Appendix I and II: the join-matrix system (Eq. 19), the reduced minors (Eq. 20-21)
 * and the convergence test of Prop. B. */
#include "geometry/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>

trn_status trn_geometry_unit_triple(const double *xi1, const double *xi2, const double *xi3,
                                    double tol, trn_unit_triple *t)
{
    if (!trn_tol_ok(tol))
        return TRN_ERR_INVALID_ARGUMENT;
    const double *in[3] = {xi1, xi2, xi3};
    for (int k = 0; k < 3; ++k) {
        const trn_status st = trn_geometry_unit_line(in[k], tol, t->l[k]);
        if (st != TRN_OK)
            return st;
    }
    t->distinct = trn_geometry_sine6(t->l[0], t->l[1]) > tol &&
                  trn_geometry_sine6(t->l[0], t->l[2]) > tol &&
                  trn_geometry_sine6(t->l[1], t->l[2]) > tol;
    return TRN_OK;
}

trn_status trn_geometry_join_svd(const trn_unit_triple *t, double s[4], double point[4])
{
    double M[48], vt[16], superb[3];
    for (int k = 0; k < 3; ++k)
        trn_geometry_join(t->l[k], M + 16 * k);
    const lapack_int info =
        LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', 12, 4, M, 4, s, NULL, 1, vt, 4, superb);
    if (info != 0 || !trn_all_finite(vt, 16))
        return TRN_ERR_LAPACK;
    for (int i = 0; i < 4; ++i)
        point[i] = vt[12 + i];
    trn_la_canonical_sign_unit(point, 4);
    return TRN_OK;
}

trn_status trn_join_system_converges(const double xi1[6], const double xi2[6], const double xi3[6],
                                     double tol, int *converge, double point[4], double *residual)
{
    if (!xi1 || !xi2 || !xi3 || !converge)
        return TRN_ERR_NULL_POINTER;
    trn_unit_triple t;
    trn_status st = trn_geometry_unit_triple(xi1, xi2, xi3, tol, &t);
    if (st != TRN_OK)
        return st;
    double s[4], p[4];
    st = trn_geometry_join_svd(&t, s, p);
    if (st != TRN_OK)
        return st;
    const double r3 = s[2] / sqrt(3.0), r4 = s[3] / sqrt(3.0);
    if (r3 <= tol)
        return TRN_ERR_DEGENERATE;
    *converge = r4 <= tol;
    if (point)
        for (int i = 0; i < 4; ++i)
            point[i] = p[i];
    if (residual)
        *residual = r4;
    return TRN_OK;
}

/* Row r of [xi∨] as the plane [xi∨]^T x_r (Appendix I): rows 1..3 are the first three rows
 * of the matrix, row 0 the fourth. */
static void join_row(const double xi[6], int r, double plane[4])
{
    double J[16];
    trn_geometry_join(xi, J);
    const int row = r == 0 ? 3 : r - 1;
    for (int c = 0; c < 4; ++c)
        plane[c] = J[4 * row + c];
}

double trn_geometry_reduced_minor(const double lam[6], const double mu[6], const double nu[6], int k, int l)
{
    double pk[4], ql[4], m[6];
    join_row(mu, k, pk);
    join_row(nu, l, ql);
    trn_geometry_join_points(pk, ql, m); /* Eq. 1 on planes: their meet, in dual coordinates */
    double a = 0.0;
    for (int i = 0; i < 6; ++i)
        a += lam[i] * m[i];
    return -a;
}

static int index_ok(int r)
{
    return r >= 0 && r <= 3;
}

trn_status trn_reduced_minor(const double xi1[6], const double xi2[6], const double xi3[6],
                             int i, int j, int k, int l, double *A)
{
    if (!xi1 || !xi2 || !xi3 || !A)
        return TRN_ERR_NULL_POINTER;
    trn_unit_triple t;
    const trn_status st = trn_geometry_unit_triple(xi1, xi2, xi3, trn_default_tolerance(), &t);
    if (st != TRN_OK)
        return st;
    if (!index_ok(i) || !index_ok(j) || !index_ok(k) || !index_ok(l) || i == j)
        return TRN_ERR_INVALID_ARGUMENT;
    /* Computed on the unit lines and scaled back, so that only a result that does not fit
     * a double overflows. */
    const double a = trn_geometry_reduced_minor(t.l[0], t.l[1], t.l[2], k, l);
    const double scale[3] = {trn_norm(xi1, 6), trn_norm(xi2, 6), trn_norm(xi3, 6)};
    const double out = a * scale[0] * scale[1] * scale[2];
    if (!isfinite(out) || (out == 0.0 && a != 0.0))
        return TRN_ERR_RANGE;
    *A = out;
    return TRN_OK;
}

/* (xi | x_j ∨ x_k) for unit xi: the Plücker coordinate of Appendix I's divisor table. */
static double edge_coordinate(const double xi[6], int j, int k)
{
    static const double fundamental[4][4] = {{0, 0, 0, 1}, {1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
    double e[6];
    trn_geometry_join_points(fundamental[j], fundamental[k], e);
    return trn_geometry_bilinear(xi, e);
}

static double pair_conditioning(const trn_unit_triple *t, int j, int k)
{
    return fmin(fabs(edge_coordinate(t->l[1], j, k)), fabs(edge_coordinate(t->l[2], j, k)));
}

trn_status trn_reduced_minors_converge(const double xi1[6], const double xi2[6], const double xi3[6],
                                       int j, int k, double tol, int *converge, int pair[2])
{
    if (!xi1 || !xi2 || !xi3 || !converge)
        return TRN_ERR_NULL_POINTER;
    trn_unit_triple t;
    const trn_status st = trn_geometry_unit_triple(xi1, xi2, xi3, tol, &t);
    if (st != TRN_OK)
        return st;
    const int automatic = j == -1 && k == -1;
    if (!automatic && !(index_ok(j) && index_ok(k) && j < k))
        return TRN_ERR_INVALID_ARGUMENT;
    if (!t.distinct)
        return TRN_ERR_DEGENERATE;
    if (automatic) {
        double best = -1.0;
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) {
                const double c = pair_conditioning(&t, a, b);
                if (c > best) {
                    best = c;
                    j = a;
                    k = b;
                }
            }
    }
    if (!(pair_conditioning(&t, j, k) > tol))
        return TRN_ERR_DEGENERATE;
    const int rows[2] = {j, k};
    double worst = 0.0;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            worst = fmax(worst, fabs(trn_geometry_reduced_minor(t.l[0], t.l[1], t.l[2], rows[a], rows[b])));
    *converge = worst <= tol;
    if (pair) {
        pair[0] = j;
        pair[1] = k;
    }
    return TRN_OK;
}
