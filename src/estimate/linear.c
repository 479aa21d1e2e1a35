/* Initial cameras from the normalised linear trifocal tensor (Hartley & Zisserman,
 * Alg. 16.1 for the tensor, Alg. 15.1 for the cameras). */
#include "trinocular/estimate.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

static void skew(const double *v, double S[9])
{
    S[0] = 0.0, S[1] = -v[2], S[2] = v[1];
    S[3] = v[2], S[4] = 0.0, S[5] = -v[0];
    S[6] = -v[1], S[7] = v[0], S[8] = 0.0;
}

/* Unit right null vector of a 3x3 matrix and its s3 / s1. */
static int null3(const double *A, double *v, double *ratio)
{
    return trn_la_null_vector(3, 3, A, v, ratio);
}

trn_status trn_linear_cameras(size_t n, const double *triplets, size_t stride, double P[36])
{
    if (!triplets || !P)
        return TRN_ERR_NULL_POINTER;
    const trn_status checked = trn_check_triplets(triplets, n, stride);
    if (checked != TRN_OK)
        return checked;
    if (n < 7)
        return TRN_ERR_TOO_FEW_POINTS;
    double Tn[3][9];
    static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int j = 0; j < 3; ++j) /* Hartley's; an image whose points coincide is left as it is */
        if (trn_la_hartley(n, triplets + 2 * j, stride, Tn[j], NULL) != 0)
            memcpy(Tn[j], eye, sizeof eye);
    /* A^T A of the 9 equations [x']x (sum_i x_i T_i) [x'']x = 0 per triplet */
    double AtA[27 * 27];
    memset(AtA, 0, sizeof AtA);
    for (size_t k = 0; k < n; ++k) {
        double u[3][3];
        for (int j = 0; j < 3; ++j) {
            const double h[3] = {triplets[k * stride + 2 * j], triplets[k * stride + 2 * j + 1], 1.0};
            for (int r = 0; r < 3; ++r)
                u[j][r] = trn_dot3(Tn[j] + 3 * r, h);
        }
        double S2[9], S3[9];
        skew(u[1], S2);
        skew(u[2], S3);
        for (int s = 0; s < 3; ++s)
            for (int t = 0; t < 3; ++t) {
                double row[27];
                for (int i = 0; i < 3; ++i)
                    for (int q = 0; q < 3; ++q)
                        for (int r = 0; r < 3; ++r)
                            row[9 * i + 3 * q + r] = u[0][i] * S2[3 * s + q] * S3[3 * r + t];
                for (int a = 0; a < 27; ++a)
                    for (int b = a; b < 27; ++b)
                        AtA[27 * a + b] += row[a] * row[b];
            }
    }
    double w[27], work[3 * 27];
    if (LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'V', 'L', 27, AtA, 27, w, work, 3 * 27) != 0)
        return TRN_ERR_LAPACK;
    /* column-major with the upper triangle filled by rows == lower triangle by columns */
    if (!(w[1] > 1e-20 * w[26]))
        return TRN_ERR_DEGENERATE; /* the tensor is not fixed by the data */
    const double *tvec = AtA; /* eigenvector of the smallest eigenvalue: column 0 */
    double T[3][9];
    for (int i = 0; i < 3; ++i)
        memcpy(T[i], tvec + 9 * i, 9 * sizeof(double));
    /* epipoles: e2 perpendicular to the left null vectors, e3 to the right ones */
    double U[9], Vn[9], ratio;
    for (int i = 0; i < 3; ++i) {
        double Tt[9], ui[3], vi[3];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                Tt[3 * a + b] = T[i][3 * b + a];
        if (null3(Tt, ui, &ratio) != 0 || null3(T[i], vi, &ratio) != 0)
            return TRN_ERR_LAPACK;
        memcpy(U + 3 * i, ui, sizeof ui);
        memcpy(Vn + 3 * i, vi, sizeof vi);
    }
    double e2[3], e3[3];
    if (null3(U, e2, &ratio) != 0 || null3(Vn, e3, &ratio) != 0)
        return TRN_ERR_LAPACK;
    double Pn[3][12];
    memset(Pn, 0, sizeof Pn);
    for (int r = 0; r < 3; ++r)
        Pn[0][4 * r + r] = 1.0;
    for (int i = 0; i < 3; ++i) {
        double a[3], b[3], tb[3];
        for (int r = 0; r < 3; ++r) {
            a[r] = trn_dot3(T[i] + 3 * r, e3); /* T_i e3 */
            tb[r] = T[i][r] * e2[0] + T[i][3 + r] * e2[1] + T[i][6 + r] * e2[2]; /* T_i^T e2 */
        }
        const double d = trn_dot3(e3, tb);
        for (int r = 0; r < 3; ++r)
            b[r] = e3[r] * d - tb[r]; /* (e3 e3^T - I) T_i^T e2 */
        for (int r = 0; r < 3; ++r) {
            Pn[1][4 * r + i] = a[r];
            Pn[2][4 * r + i] = b[r];
        }
    }
    for (int r = 0; r < 3; ++r) {
        Pn[1][4 * r + 3] = e2[r];
        Pn[2][4 * r + 3] = e3[r];
    }
    /* back to pixels: P = T^-1 P_normalised */
    for (int j = 0; j < 3; ++j) {
        double Ti[9], out[12];
        if (trn_la_inverse(3, Tn[j], Ti) != 0)
            return TRN_ERR_DEGENERATE;
        trn_la_matmul(3, 3, 4, Ti, Pn[j], out);
        if (!trn_all_finite(out, 12) || trn_max_abs(out, 12) == 0.0)
            return TRN_ERR_DEGENERATE;
        trn_la_canonical_sign_unit(out, 12);
        memcpy(P + 12 * j, out, sizeof out);
    }
    return TRN_OK;
}
