/* d_proj of CDKS Eq. 23: the distance of two camera sets up to per-camera scales and one
 * homography. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static double cost(size_t m, const double *P, const double *Q, const double *a, const double H[16])
{
    double d = 0.0;
    for (size_t j = 0; j < m; ++j) {
        double PH[12];
        trn_la_matmul(3, 4, 4, P + 12 * j, H, PH);
        for (int i = 0; i < 12; ++i) {
            const double e = a[j] * PH[i] - Q[12 * j + i];
            d += e * e;
        }
    }
    return d;
}

trn_status trn_network_dproj(size_t m, const double *P_in, const double *Q_in, double *d)
{
    if (!P_in || !Q_in || !d)
        return TRN_ERR_NULL_POINTER;
    if (m < 2 || m > 100000)
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(P_in, 12 * (int)m) || !trn_all_finite(Q_in, 12 * (int)m))
        return TRN_ERR_NONFINITE;
    const size_t cols = 16 + m, rows = 12 * m;
    double *P = malloc(24 * m * sizeof(double)), *B = calloc(rows * cols, sizeof(double));
    double *sv = malloc(cols * sizeof(double)), *vt = malloc(cols * cols * sizeof(double));
    double *superb = malloc(cols * sizeof(double)), *a = malloc(m * sizeof(double));
    trn_status st = TRN_OK;
    if (!P || !B || !sv || !vt || !superb || !a) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    double *Q = P + 12 * m;
    for (size_t j = 0; j < m; ++j) {
        if (trn_normalize(P_in + 12 * j, 12, P + 12 * j) == 0.0 || trn_normalize(Q_in + 12 * j, 12, Q + 12 * j) == 0.0) {
            st = TRN_ERR_ZERO_VECTOR;
            goto done;
        }
    }
    /* P_j H - b_j Q_j = 0: unknowns vec H (16, row-major), b (m) */
    for (size_t j = 0; j < m; ++j)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) {
                double *row = B + (12 * j + 4 * (size_t)r + (size_t)c) * cols;
                for (int k = 0; k < 4; ++k)
                    row[4 * k + c] = P[12 * j + 4 * (size_t)r + (size_t)k];
                row[16 + j] = -Q[12 * j + 4 * (size_t)r + (size_t)c];
            }
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', (lapack_int)rows, (lapack_int)cols, B, (lapack_int)cols, sv,
                       NULL, 1, vt, (lapack_int)cols, superb) != 0) {
        st = TRN_ERR_LAPACK;
        goto done;
    }
    double H[16];
    const double *z = vt + (cols - 1) * cols;
    memcpy(H, z, sizeof H);
    for (size_t j = 0; j < m; ++j)
        a[j] = 0.0;
    double prev = INFINITY, cur = INFINITY;
    for (int round = 0; round < 200; ++round) {
        /* scales in closed form */
        for (size_t j = 0; j < m; ++j) {
            double PH[12];
            trn_la_matmul(3, 4, 4, P + 12 * j, H, PH);
            const double nn = trn_dot4(PH, PH) + trn_dot4(PH + 4, PH + 4) + trn_dot4(PH + 8, PH + 8);
            double dot = 0.0;
            for (int i = 0; i < 12; ++i)
                dot += PH[i] * Q[12 * j + i];
            a[j] = nn > 0.0 ? dot / nn : 0.0;
        }
        /* H by least squares: (sum a² P^T P) H = sum a P^T Q */
        double N[16] = {0}, Rhs[16] = {0}, Ni[16];
        for (size_t j = 0; j < m; ++j) {
            const double *Pj = P + 12 * j, *Qj = Q + 12 * j;
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    for (int k = 0; k < 3; ++k) {
                        N[4 * r + c] += a[j] * a[j] * Pj[4 * k + r] * Pj[4 * k + c];
                        Rhs[4 * r + c] += a[j] * Pj[4 * k + r] * Qj[4 * k + c];
                    }
        }
        if (trn_la_inverse(4, N, Ni) != 0)
            break;
        trn_la_matmul(4, 4, 4, Ni, Rhs, H);
        cur = cost(m, P, Q, a, H);
        if (!(prev - cur > 1e-12 * prev))
            break;
        prev = cur;
    }
    if (!isfinite(cur)) {
        st = TRN_ERR_DEGENERATE;
        goto done;
    }
    *d = cur;
done:
    free(P), free(B), free(sv), free(vt), free(superb), free(a);
    return st;
}
