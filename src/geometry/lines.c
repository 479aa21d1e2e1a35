/* Plücker vectors, the bilinear form, join matrices and visual rays (PHT §2.2.1, §3.3). */
#include "geometry/internal.h"
#include "common/vec.h"

#include <math.h>

double trn_default_tolerance(void)
{
    return 1e-9;
}

double trn_geometry_bilinear(const double l[6], const double m[6])
{
    return trn_dot3(l, m + 3) + trn_dot3(l + 3, m);
}

double trn_geometry_sine6(const double l[6], const double m[6])
{
    double s = 0.0;
    for (int i = 0; i < 6; ++i)
        for (int j = i + 1; j < 6; ++j) {
            const double w = l[i] * m[j] - l[j] * m[i];
            s += w * w;
        }
    return sqrt(s);
}

void trn_geometry_join(const double xi[6], double J[16])
{
    const double *u = xi, *v = xi + 3;
    /* [[u]x, v; -v^T, 0] (Eq. 2) */
    J[0] = 0.0;    J[1] = -u[2];  J[2] = u[1];   J[3] = v[0];
    J[4] = u[2];   J[5] = 0.0;    J[6] = -u[0];  J[7] = v[1];
    J[8] = -u[1];  J[9] = u[0];   J[10] = 0.0;   J[11] = v[2];
    J[12] = -v[0]; J[13] = -v[1]; J[14] = -v[2]; J[15] = 0.0;
}

trn_status trn_geometry_unit_line(const double xi[6], double tol, double unit[6])
{
    if (!trn_all_finite(xi, 6))
        return TRN_ERR_NONFINITE;
    if (trn_normalize(xi, 6, unit) == 0.0)
        return TRN_ERR_ZERO_VECTOR;
    if (fabs(trn_geometry_bilinear(unit, unit)) > tol)
        return TRN_ERR_NOT_A_LINE;
    return TRN_OK;
}

void trn_geometry_join_points(const double x[4], const double y[4], double xi[6])
{
    for (int i = 0; i < 3; ++i)
        xi[i] = x[3] * y[i] - y[3] * x[i];
    trn_cross3(x, y, xi + 3);
}

static trn_status scale_out(const double *unit, int n, double scale, double *out)
{
    double tmp[6];
    int nonzero = 0;
    for (int i = 0; i < n; ++i) {
        tmp[i] = unit[i] * scale;
        if (!isfinite(tmp[i]))
            return TRN_ERR_RANGE;
        nonzero |= tmp[i] != 0.0;
    }
    if (!nonzero) /* unit[] is non-zero: the result underflowed */
        return TRN_ERR_RANGE;
    for (int i = 0; i < n; ++i)
        out[i] = tmp[i];
    return TRN_OK;
}

trn_status trn_plucker(const double x[4], const double y[4], double xi[6])
{
    if (!x || !y || !xi)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(x, 4) || !trn_all_finite(y, 4))
        return TRN_ERR_NONFINITE;
    double xu[4], yu[4], l[6];
    const double nx = trn_normalize(x, 4, xu);
    const double ny = trn_normalize(y, 4, yu);
    if (nx == 0.0 || ny == 0.0)
        return TRN_ERR_ZERO_VECTOR;
    trn_geometry_join_points(xu, yu, l);
    if (trn_norm(l, 6) <= TRN_DEGENERACY_RTOL)
        return TRN_ERR_DEGENERATE;
    /* nx * ny may overflow while the product with l does not: scale twice. */
    for (int i = 0; i < 6; ++i)
        l[i] *= nx;
    return scale_out(l, 6, ny, xi);
}

trn_status trn_bilinear(const double l[6], const double m[6], double *out)
{
    if (!l || !m || !out)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(l, 6) || !trn_all_finite(m, 6))
        return TRN_ERR_NONFINITE;
    const double b = trn_geometry_bilinear(l, m);
    if (!isfinite(b))
        return TRN_ERR_RANGE;
    *out = b;
    return TRN_OK;
}

trn_status trn_is_line(const double xi[6], double tol, int *is_line)
{
    if (!xi || !is_line)
        return TRN_ERR_NULL_POINTER;
    if (!trn_tol_ok(tol))
        return TRN_ERR_INVALID_ARGUMENT;
    double unit[6];
    const trn_status st = trn_geometry_unit_line(xi, tol, unit);
    if (st == TRN_ERR_NOT_A_LINE) {
        *is_line = 0;
        return TRN_OK;
    }
    if (st != TRN_OK)
        return st;
    *is_line = 1;
    return TRN_OK;
}

trn_status trn_lines_coplanar(const double l[6], const double m[6], double tol, int *coplanar)
{
    if (!l || !m || !coplanar)
        return TRN_ERR_NULL_POINTER;
    if (!trn_tol_ok(tol))
        return TRN_ERR_INVALID_ARGUMENT;
    double lu[6], mu[6];
    trn_status st = trn_geometry_unit_line(l, tol, lu);
    if (st == TRN_OK)
        st = trn_geometry_unit_line(m, tol, mu);
    if (st != TRN_OK)
        return st;
    *coplanar = fabs(trn_geometry_bilinear(lu, mu)) <= tol;
    return TRN_OK;
}

trn_status trn_join_matrix(const double xi[6], double J[16])
{
    if (!xi || !J)
        return TRN_ERR_NULL_POINTER;
    double unit[6];
    const trn_status st = trn_geometry_unit_line(xi, trn_default_tolerance(), unit);
    if (st != TRN_OK)
        return st;
    trn_geometry_join(xi, J);
    return TRN_OK;
}

/* ‖[xi∨] x‖ for unit xi and x, and the plane itself. */
static double join_point_unit(const double *xi_unit, const double *x_unit, double plane[4])
{
    double J[16];
    trn_geometry_join(xi_unit, J);
    for (int r = 0; r < 4; ++r)
        plane[r] = J[4 * r] * x_unit[0] + J[4 * r + 1] * x_unit[1] + J[4 * r + 2] * x_unit[2] +
                   J[4 * r + 3] * x_unit[3];
    return trn_norm(plane, 4);
}

static trn_status line_and_point(const double xi[6], const double x[4], double tol,
                                 double xi_unit[6], double x_unit[4], double *nxi, double *nx)
{
    const trn_status st = trn_geometry_unit_line(xi, tol, xi_unit);
    if (st != TRN_OK)
        return st;
    if (!trn_all_finite(x, 4))
        return TRN_ERR_NONFINITE;
    *nx = trn_normalize(x, 4, x_unit);
    if (*nx == 0.0)
        return TRN_ERR_ZERO_VECTOR;
    *nxi = trn_norm(xi, 6);
    return TRN_OK;
}

trn_status trn_plane_through_line_point(const double xi[6], const double x[4], double plane[4])
{
    if (!xi || !x || !plane)
        return TRN_ERR_NULL_POINTER;
    double xu[6], pu[4], p[4], nxi, nx;
    const trn_status st = line_and_point(xi, x, trn_default_tolerance(), xu, pu, &nxi, &nx);
    if (st != TRN_OK)
        return st;
    if (join_point_unit(xu, pu, p) <= TRN_DEGENERACY_RTOL)
        return TRN_ERR_DEGENERATE;
    for (int i = 0; i < 4; ++i)
        p[i] *= nxi;
    return scale_out(p, 4, nx, plane);
}

trn_status trn_point_on_line(const double xi[6], const double x[4], double tol, int *on_line)
{
    if (!xi || !x || !on_line)
        return TRN_ERR_NULL_POINTER;
    if (!trn_tol_ok(tol))
        return TRN_ERR_INVALID_ARGUMENT;
    double xu[6], pu[4], p[4], nxi, nx;
    const trn_status st = line_and_point(xi, x, tol, xu, pu, &nxi, &nx);
    if (st != TRN_OK)
        return st;
    *on_line = join_point_unit(xu, pu, p) <= tol;
    return TRN_OK;
}

trn_status trn_ray(const double c[4], const double Pi[12], const double u[3], double xi[6])
{
    if (!c || !Pi || !u || !xi)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(c, 4) || !trn_all_finite(Pi, 12) || !trn_all_finite(u, 3))
        return TRN_ERR_NONFINITE;
    if (trn_max_abs(u, 3) == 0.0)
        return TRN_ERR_ZERO_VECTOR;
    double y[4];
    for (int r = 0; r < 4; ++r) {
        y[r] = Pi[3 * r] * u[0] + Pi[3 * r + 1] * u[1] + Pi[3 * r + 2] * u[2];
        if (!isfinite(y[r]))
            return TRN_ERR_RANGE;
    }
    if (trn_max_abs(y, 4) == 0.0)
        return TRN_ERR_ZERO_VECTOR;
    return trn_plucker(c, y, xi);
}
