/* Fundamental matrices, epipolar and trinocular lines, distances and the convergence
 * test of image points (PHT Prop. 3-6, Eq. 9, 13, 16-18). */
#include "model/internal.h"
#include "common/vec.h"
#include "trinocular/geometry.h"

#include <math.h>
#include <string.h>

/* a b^T - c d^T */
static void outer_diff(const double *a, const double *b, const double *c, const double *d, double F[9])
{
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            F[3 * r + k] = a[r] * b[k] - c[r] * d[k];
}

static void upper_fundamental(const trn_model *m, int i, int j, double F[9])
{
#define R(a, b) trn_model_row(m, a, b)
    if (i == 1 && j == 2)
        outer_diff(R(4, 1), R(3, 2), R(3, 1), R(4, 2), F);
    else if (i == 1 && j == 3)
        m->collinear ? outer_diff(R(4, 1), R(3, 3), R(3, 1), R(4, 3), F)
                     : outer_diff(R(4, 1), R(2, 3), R(2, 1), R(4, 3), F);
    else /* 2, 3 */
        m->collinear ? outer_diff(R(4, 2), R(3, 3), R(3, 2), R(4, 3), F)
                     : outer_diff(R(4, 2), R(1, 3), R(1, 2), R(4, 3), F);
#undef R
}

static int views_ok(int i, int j)
{
    return i >= 1 && i <= 3 && j >= 1 && j <= 3 && i != j;
}

trn_status trn_model_fundamental(const trn_model *model, int i, int j, double F[9])
{
    if (!model || !F)
        return TRN_ERR_NULL_POINTER;
    if (!views_ok(i, j))
        return TRN_ERR_INVALID_ARGUMENT;
    if (i < j) {
        upper_fundamental(model, i, j, F);
        return TRN_OK;
    }
    double G[9];
    upper_fundamental(model, j, i, G);
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            F[3 * r + k] = G[3 * k + r];
    return TRN_OK;
}

trn_status trn_model_epipolar_line(const trn_model *model, int i, int j, const double uj[3], double line[3])
{
    if (!model || !uj || !line)
        return TRN_ERR_NULL_POINTER;
    if (!views_ok(i, j))
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(uj, 3))
        return TRN_ERR_NONFINITE;
    double F[9];
    trn_model_fundamental(model, i, j, F);
    for (int r = 0; r < 3; ++r)
        line[r] = trn_dot3(F + 3 * r, uj);
    return TRN_OK;
}

int trn_model_trinocular_count(const trn_model *model)
{
    return model && model->collinear ? 6 : 3;
}

/* y = pi_ij . u_j */
#define Y(i, j) trn_dot3(trn_model_row(m, i, j), u + 3 * ((j)-1))

static void lin2(double a, const double *p, double b, const double *q, double *out)
{
    for (int k = 0; k < 3; ++k)
        out[k] = a * p[k] - b * q[k];
}

static void trinocular_noncollinear(const trn_model *m, const double *u, double *lines)
{
#define R(i, j) trn_model_row(m, i, j)
    const double y21 = Y(2, 1), y31 = Y(3, 1), y12 = Y(1, 2), y32 = Y(3, 2), y13 = Y(1, 3), y23 = Y(2, 3);
    lin2(y32 * y13, R(2, 1), y12 * y23, R(3, 1), lines);     /* tau1, Eq. 9 */
    lin2(y21 * y13, R(3, 2), y31 * y23, R(1, 2), lines + 3); /* tau2 */
    lin2(y21 * y32, R(1, 3), y31 * y12, R(2, 3), lines + 6); /* tau3 */
#undef R
}

/* The two trilinearities of Eq. 13 use rows a = 3 (T0, "A") and a = 4 (T3, "B"):
 *   (pi_a1.u1)(pi_a2.u2)(omega3.u3) + (pi_a3.u3)[(pi_a1.u1)(pi12.u2) - (pi21.u1)(pi_a2.u2)] = 0.
 * The line of image i is the coefficient vector of u_i. */
static void trinocular_collinear(const trn_model *m, const double *u, double *lines)
{
#define R(i, j) trn_model_row(m, i, j)
    double w[3];
    trn_model_omega3(m, w);
    const double yw = trn_dot3(w, u + 6), y21 = Y(2, 1), y12 = Y(1, 2);
    for (int t = 0; t < 2; ++t) {
        const int a = 3 + t;
        const double ya1 = Y(a, 1), ya2 = Y(a, 2), ya3 = Y(a, 3);
        double *l1 = lines + 3 * t, *l2 = lines + 6 + 3 * t, *l3 = lines + 12 + 3 * t;
        for (int k = 0; k < 3; ++k) {
            l1[k] = ya2 * yw * R(a, 1)[k] + ya3 * (y12 * R(a, 1)[k] - ya2 * R(2, 1)[k]);
            l2[k] = ya1 * yw * R(a, 2)[k] + ya3 * (ya1 * R(1, 2)[k] - y21 * R(a, 2)[k]);
            l3[k] = ya1 * ya2 * w[k] + (ya1 * y12 - y21 * ya2) * R(a, 3)[k];
        }
    }
#undef R
}
#undef Y

trn_status trn_model_trinocular_lines(const trn_model *model, const double u[9], double *lines, int *count)
{
    if (!model || !u || !lines)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(u, 9))
        return TRN_ERR_NONFINITE;
    if (model->collinear)
        trinocular_collinear(model, u, lines);
    else
        trinocular_noncollinear(model, u, lines);
    if (count)
        *count = trn_model_trinocular_count(model);
    return TRN_OK;
}

trn_status trn_point_line_distance(const double u[3], const double line[3], double *distance)
{
    if (!u || !line || !distance)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(u, 3) || !trn_all_finite(line, 3))
        return TRN_ERR_NONFINITE;
    const double h = hypot(line[0], line[1]);
    if (u[2] == 0.0 || h == 0.0)
        return TRN_ERR_DEGENERATE;
    const double d = trn_dot3(line, u) / (u[2] * h);
    if (!isfinite(d))
        return TRN_ERR_RANGE;
    *distance = d;
    return TRN_OK;
}

/* Epipolar lines in the order Epi12 Epi13 Epi23 Epi21 Epi31 Epi32: (image, other image). */
static const int epi_order[6][2] = {{1, 2}, {1, 3}, {2, 3}, {2, 1}, {3, 1}, {3, 2}};
/* Image of each trinocular distance: non-collinear Tr1..Tr3; collinear Tr1A Tr1B ... */
static const int tri_image3[3] = {1, 2, 3};
static const int tri_image6[6] = {1, 1, 2, 2, 3, 3};

trn_status trn_model_distances(const trn_model *model, size_t n, const double *triplets, size_t stride,
                               double *epi, size_t epi_stride, double *tri, size_t tri_stride)
{
    if (!model || !triplets)
        return TRN_ERR_NULL_POINTER;
    const int ntri = trn_model_trinocular_count(model);
    if (stride < 6 || (epi && epi_stride < 6) || (tri && tri_stride < (size_t)ntri))
        return TRN_ERR_BAD_STRIDE;
    for (size_t k = 0; k < n; ++k)
        if (!trn_all_finite(triplets + k * stride, 6))
            return TRN_ERR_NONFINITE;
    double F[6][9];
    for (int e = 0; e < 6; ++e)
        trn_model_fundamental(model, epi_order[e][0], epi_order[e][1], F[e]);
    for (size_t k = 0; k < n; ++k) {
        const double *t = triplets + k * stride;
        const double u[9] = {t[0], t[1], 1.0, t[2], t[3], 1.0, t[4], t[5], 1.0};
        trn_status st;
        if (epi) {
            for (int e = 0; e < 6; ++e) {
                const double *uj = u + 3 * (epi_order[e][1] - 1), *ui = u + 3 * (epi_order[e][0] - 1);
                double line[3];
                for (int r = 0; r < 3; ++r)
                    line[r] = trn_dot3(F[e] + 3 * r, uj);
                if (!trn_all_finite(line, 3))
                    return TRN_ERR_RANGE; /* finite input whose line overflowed */
                st = trn_point_line_distance(ui, line, epi + k * epi_stride + e);
                if (st != TRN_OK)
                    return st;
            }
        }
        if (tri) {
            double lines[18];
            trn_model_trinocular_lines(model, u, lines, NULL);
            if (!trn_all_finite(lines, 3 * ntri))
                return TRN_ERR_RANGE; /* finite input whose lines overflowed */
            const int *image = ntri == 3 ? tri_image3 : tri_image6;
            for (int q = 0; q < ntri; ++q) {
                st = trn_point_line_distance(u + 3 * (image[q] - 1), lines + 3 * q, tri + k * tri_stride + q);
                if (st != TRN_OK)
                    return st;
            }
        }
    }
    return TRN_OK;
}

static const char *const convergence_names[4] = {
    "the visual rays meet in one point",
    "an epipolar constraint fails: two visual rays are skew",
    "the epipolar constraints hold but T0 does not: the rays lie in the trifocal plane without a common point",
    "the epipolar constraints hold but a trilinearity does not: the rays lie in one plane through the baseline without a common point",
};

const char *trn_convergence_string(int convergence)
{
    if (convergence < 0 || convergence > 3)
        return "unknown";
    return convergence_names[convergence];
}

trn_status trn_model_converges(const trn_model *model, const double u[9], double tol, trn_convergence *result)
{
    if (!model || !u || !result)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(u, 9) || !trn_model_finite(model))
        return TRN_ERR_NONFINITE;
    if (!trn_tol_ok(tol))
        return TRN_ERR_INVALID_ARGUMENT;
    double rays[3][6];
    for (int j = 1; j <= 3; ++j) {
        double c[4], xi[6];
        trn_model_pinhole(model, j, c);
        const trn_status st = trn_ray(c, model->pi[j - 1], u + 3 * (j - 1), xi);
        if (st == TRN_ERR_ZERO_VECTOR || st == TRN_ERR_DEGENERATE)
            return TRN_ERR_DEGENERATE;
        if (st != TRN_OK)
            return st;
        trn_normalize(xi, 6, rays[j - 1]);
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) {
            int coplanar = 0;
            const trn_status st = trn_lines_coplanar(rays[a], rays[b], tol, &coplanar);
            if (st != TRN_OK)
                return st;
            if (!coplanar) {
                *result = TRN_NOT_CONVERGENT_EPIPOLAR;
                return TRN_OK;
            }
        }
    double T[4];
    const trn_status st = trn_line_minors(rays[0], rays[1], rays[2], T);
    if (st != TRN_OK)
        return st;
    const int meets = fabs(T[0]) <= tol && (!model->collinear || fabs(T[3]) <= tol);
    *result = meets ? TRN_CONVERGENT
                    : (model->collinear ? TRN_NOT_CONVERGENT_BASELINE_PLANE : TRN_NOT_CONVERGENT_TRIFOCAL_PLANE);
    return TRN_OK;
}
