/* The minors T0..T3 of three lines (PHT Eq. 3, Lemma 3). */
#include "geometry/internal.h"
#include "common/vec.h"

#include <math.h>

/* D_abc with 0-based rows a, b, c of [xi1 xi2 xi3]. */
static double minor3(const double *xi1, const double *xi2, const double *xi3, int a, int b, int c)
{
    const double ra[3] = {xi1[a], xi2[a], xi3[a]};
    const double rb[3] = {xi1[b], xi2[b], xi3[b]};
    const double rc[3] = {xi1[c], xi2[c], xi3[c]};
    return trn_det3_rows(ra, rb, rc);
}

void trn_geometry_minors(const double xi1[6], const double xi2[6], const double xi3[6], double T[4])
{
    T[0] = minor3(xi1, xi2, xi3, 3, 4, 5); /* D456 */
    T[1] = minor3(xi1, xi2, xi3, 1, 2, 3); /* D234 */
    T[2] = minor3(xi1, xi2, xi3, 2, 0, 4); /* D315 */
    T[3] = minor3(xi1, xi2, xi3, 0, 1, 5); /* D126 */
}

static int minors_finite(const double *xi1, const double *xi2, const double *xi3, double *T)
{
    trn_geometry_minors(xi1, xi2, xi3, T);
    return trn_all_finite(T, 4);
}

trn_status trn_line_minors(const double xi1[6], const double xi2[6], const double xi3[6], double T[4])
{
    if (!xi1 || !xi2 || !xi3 || !T)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(xi1, 6) || !trn_all_finite(xi2, 6) || !trn_all_finite(xi3, 6))
        return TRN_ERR_NONFINITE;
    double t[4];
    if (!minors_finite(xi1, xi2, xi3, t))
        return TRN_ERR_RANGE;
    for (int j = 0; j < 4; ++j)
        T[j] = t[j];
    return TRN_OK;
}

static int input_stride_ok(size_t stride)
{
    return stride == 0 || stride >= 6;
}

trn_status trn_line_minors_batch(size_t n,
                                 const double *xi1, size_t stride1,
                                 const double *xi2, size_t stride2,
                                 const double *xi3, size_t stride3,
                                 double *T, size_t strideT)
{
    if (!xi1 || !xi2 || !xi3 || !T)
        return TRN_ERR_NULL_POINTER;
    if (!input_stride_ok(stride1) || !input_stride_ok(stride2) || !input_stride_ok(stride3) ||
        strideT < 4)
        return TRN_ERR_BAD_STRIDE;
    for (size_t k = 0; k < n; ++k)
        if (!trn_all_finite(xi1 + k * stride1, 6) || !trn_all_finite(xi2 + k * stride2, 6) ||
            !trn_all_finite(xi3 + k * stride3, 6))
            return TRN_ERR_NONFINITE;
    for (size_t k = 0; k < n; ++k)
        if (!minors_finite(xi1 + k * stride1, xi2 + k * stride2, xi3 + k * stride3, T + k * strideT))
            return TRN_ERR_RANGE;
    return TRN_OK;
}
