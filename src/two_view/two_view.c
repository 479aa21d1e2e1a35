/* Two-view geometry (trinocular/two_view.h): the normalised eight-point algorithm, the
 * epipoles and the Sampson distance. */
#include "two_view/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void trn_net_skew(const double v[3], double S[9])
{
    S[0] = 0.0;   S[1] = -v[2]; S[2] = v[1];
    S[3] = v[2];  S[4] = 0.0;   S[5] = -v[0];
    S[6] = -v[1]; S[7] = v[0];  S[8] = 0.0;
}

void trn_net_mul3(const double a[9], const double b[9], double c[9])
{
    trn_la_matmul(3, 3, 3, a, b, c);
}

void trn_net_transpose3(const double a[9], double t[9])
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            t[3 * c + r] = a[3 * r + c];
}

static int points_finite(size_t n, const double *x, size_t stride)
{
    for (size_t p = 0; p < n; ++p)
        if (!trn_all_finite(x + p * stride, 2))
            return 0;
    return 1;
}

static void canonical_scale(double *v, int n)
{
    trn_la_canonical_sign_unit(v, n);
}

trn_status trn_fundamental_8point(size_t n, const double *xa, size_t stride_a,
                                  const double *xb, size_t stride_b, double F[9])
{
    if (!xa || !xb || !F)
        return TRN_ERR_NULL_POINTER;
    if (stride_a < 2 || stride_b < 2)
        return TRN_ERR_BAD_STRIDE;
    if (n < 8)
        return TRN_ERR_TOO_FEW_POINTS;
    if (!points_finite(n, xa, stride_a) || !points_finite(n, xb, stride_b))
        return TRN_ERR_NONFINITE;
    double Ta[9], Tb[9];
    if (trn_la_hartley(n, xa, stride_a, Ta, NULL) != 0 || trn_la_hartley(n, xb, stride_b, Tb, NULL) != 0)
        return TRN_ERR_DEGENERATE;
    /* A^T A (9x9) accumulated: x_a^T F x_b = sum_rc xa_r xb_c F_rc */
    double AtA[81] = {0};
    for (size_t p = 0; p < n; ++p) {
        const double *a = xa + p * stride_a, *b = xb + p * stride_b;
        const double ua[3] = {Ta[0] * a[0] + Ta[2], Ta[4] * a[1] + Ta[5], 1.0};
        const double ub[3] = {Tb[0] * b[0] + Tb[2], Tb[4] * b[1] + Tb[5], 1.0};
        double row[9];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                row[3 * r + c] = ua[r] * ub[c];
        for (int i = 0; i < 9; ++i)
            for (int j = 0; j < 9; ++j)
                AtA[9 * i + j] += row[i] * row[j];
    }
    double w[9];
    if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'U', 9, AtA, 9, w) != 0)
        return TRN_ERR_LAPACK;
    /* eigenvalues ascending: a second (near-)zero one means a pencil of solutions */
    if (!(w[1] > 1e-12 * w[8]))
        return TRN_ERR_DEGENERATE;
    double f[9], f2[9];
    for (int i = 0; i < 9; ++i)
        f[i] = AtA[9 * i];
    /* rank 2: zero the smallest singular value */
    if (trn_la_rank2(f, f2) != 0)
        return TRN_ERR_LAPACK;
    /* F = Ta^T f2 Tb */
    double TaT[9], t1[9], out[9];
    trn_net_transpose3(Ta, TaT);
    trn_net_mul3(TaT, f2, t1);
    trn_net_mul3(t1, Tb, out);
    canonical_scale(out, 9);
    if (!trn_all_finite(out, 9))
        return TRN_ERR_DEGENERATE;
    memcpy(F, out, sizeof out);
    return TRN_OK;
}

trn_status trn_net_epipoles(const double F[9], double e_ab[3], double e_ba[3])
{
    /* F e_ab = 0 and F^T e_ba = 0: the last right singular vectors of F and F^T (trn_la_svd) */
    double Ft[9], s[3], vt[9], sl[3], ut[9];
    trn_net_transpose3(F, Ft);
    if (trn_la_svd(3, 3, F, s, vt) != 0 || trn_la_svd(3, 3, Ft, sl, ut) != 0)
        return TRN_ERR_LAPACK;
    if (!(s[0] > 0.0))
        return TRN_ERR_ZERO_VECTOR;
    if (!(s[1] > 1e-9 * s[0]) || !(s[2] <= 1e-6 * s[0]))
        return TRN_ERR_DEGENERATE;
    for (int i = 0; i < 3; ++i) {
        e_ab[i] = vt[6 + i];
        e_ba[i] = ut[6 + i];
    }
    canonical_scale(e_ab, 3);
    canonical_scale(e_ba, 3);
    return TRN_OK;
}

trn_status trn_fundamental_epipoles(const double F[9], double e_ab[3], double e_ba[3])
{
    if (!F || !e_ab || !e_ba)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(F, 9))
        return TRN_ERR_NONFINITE;
    return trn_net_epipoles(F, e_ab, e_ba);
}

trn_status trn_sampson_distances(const double F[9], size_t n, const double *xa, size_t stride_a,
                                 const double *xb, size_t stride_b, double *d)
{
    if (!F || !xa || !xb || !d)
        return TRN_ERR_NULL_POINTER;
    if (stride_a < 2 || stride_b < 2)
        return TRN_ERR_BAD_STRIDE;
    if (!trn_all_finite(F, 9) || !points_finite(n, xa, stride_a) || !points_finite(n, xb, stride_b))
        return TRN_ERR_NONFINITE;
    for (size_t p = 0; p < n; ++p) {
        const double a[3] = {xa[p * stride_a], xa[p * stride_a + 1], 1.0};
        const double b[3] = {xb[p * stride_b], xb[p * stride_b + 1], 1.0};
        double Fb[3], Fta[3];
        for (int r = 0; r < 3; ++r) {
            Fb[r] = F[3 * r] * b[0] + F[3 * r + 1] * b[1] + F[3 * r + 2] * b[2];
            Fta[r] = F[r] * a[0] + F[3 + r] * a[1] + F[6 + r] * a[2];
        }
        const double g = sqrt(Fb[0] * Fb[0] + Fb[1] * Fb[1] + Fta[0] * Fta[0] + Fta[1] * Fta[1]);
        if (!(g > 0.0))
            return TRN_ERR_DEGENERATE;
        d[p] = trn_dot3(a, Fb) / g;
    }
    return TRN_OK;
}
