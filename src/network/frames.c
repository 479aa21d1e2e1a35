/* A view's camera from its estimates in several frames (CDKS Eq. 17-18) and the change of frame
 * between two triplets from the two cameras they share (Eq. 15-16). */
#include "network/internal.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

trn_status trn_net_camera_from_estimates(int S, const double *Q, const double *w, double P[12])
{
    /* rows (alpha_s Q_s - P) w_s: unknowns (P (12), alpha (S)) */
    const size_t rows = 12 * (size_t)S, cols = 12 + (size_t)S;
    double *B = calloc(rows * cols + cols + cols * cols + cols, sizeof(double));
    if (!B)
        return TRN_ERR_NO_MEMORY;
    double *sv = B + rows * cols, *vt = sv + cols, *superb = vt + cols * cols;
    for (size_t q = 0; q < (size_t)S; ++q)
        for (size_t i = 0; i < 12; ++i) {
            B[(12 * q + i) * cols + i] = -w[q];
            B[(12 * q + i) * cols + 12 + q] = w[q] * Q[12 * q + i];
        }
    trn_status st = TRN_OK;
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', (lapack_int)rows, (lapack_int)cols, B, (lapack_int)cols, sv, NULL,
                       1, vt, (lapack_int)cols, superb) != 0)
        st = TRN_ERR_LAPACK;
    else
        for (int i = 0; i < 12; ++i)
            P[i] = vt[(cols - 1) * cols + (size_t)i];
    free(B);
    return st;
}

trn_status trn_net_frame_change(const double *PBa, const double *PBb, const double *PAa, const double *PAb,
                                double G[16])
{
    /* P_B^a G - s_a P_A^a = 0, P_B^b G - s_b P_A^b = 0: unknowns vec G (16, row-major), s_a, s_b */
    double A[24 * 18] = {0}, sv[18], vt[18 * 18], superb[17];
    const double *PB[2] = {PBa, PBb}, *PA[2] = {PAa, PAb};
    for (int c = 0; c < 2; ++c) {
        const double nb = trn_norm(PB[c], 12), na = trn_norm(PA[c], 12);
        if (!(nb > 0.0) || !(na > 0.0))
            return TRN_ERR_DEGENERATE;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) {
                double *row = A + (12 * c + 4 * r + k) * 18;
                for (int q = 0; q < 4; ++q)
                    row[4 * q + k] = PB[c][4 * r + q] / nb;
                row[16 + c] = -PA[c][4 * r + k] / na;
            }
    }
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', 24, 18, A, 18, sv, NULL, 1, vt, 18, superb) != 0)
        return TRN_ERR_LAPACK;
    if (!(sv[16] > 1e-9 * sv[0])) /* not unique: the two centres coincide */
        return TRN_ERR_DEGENERATE;
    memcpy(G, vt + 17 * 18, 16 * sizeof(double));
    return trn_normalize(G, 16, G) > 0.0 ? TRN_OK : TRN_ERR_DEGENERATE;
}

/* The inverse of S = [s 0 -s cx; 0 s -s cy; 0 0 1]: [1/s 0 cx; 0 1/s cy; 0 0 1]. */
