/* A view's camera from its estimates in several frames (CDKS Eq. 17-18) and the change of frame
 * between two triplets from the two cameras they share (Eq. 15-16). */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <float.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The smallest eigenpair of the symmetric 12 x 12 A (overwritten). */
static int smallest_eigenpair(double A[144], double *lambda, double v[12])
{
    lapack_int found = 0, support[2];
    double ev[12];
    if (LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'I', 'U', 12, A, 12, 0.0, 0.0, 1, 1, 0.0, &found, ev, v, 12, support) !=
            0 ||
        found != 1)
        return -1;
    *lambda = ev[0];
    return 0;
}

/* Eq. 18 is the last right singular vector x = (P, alpha) of the 12 S x (12 + S) matrix B of
 * the rows w_s (alpha_s Q_s - P); its SVD was 28% of a 20-view cluster's time (S in the
 * hundreds). The same vector from 12 x 12 problems: with q_s = |Q_s|, u_s = Q_s / q_s and
 * d_s = w_s q_s, |B x|^2 = sum_s w_s^2 |(I - u_s u_s^T) P|^2 + (d_s alpha_s - w_s u_s^T P)^2, so
 * B^T B = [G + sum a_s a_s^T, -a_s d_s; -d_s a_s^T, d_s^2] with a_s = w_s u_s and G = sum_s
 * w_s^2 (I - u_s u_s^T): an arrowhead matrix. Its smallest eigenvalue lambda lies in [0, min
 * d_s^2) and is the root there of f(lambda) = the smallest eigenvalue of the Schur complement
 * M(lambda) = G - lambda I - lambda sum_s a_s a_s^T / (d_s^2 - lambda); P is that eigenvector
 * and alpha_s = d_s a_s^T P / (d_s^2 - lambda). f decreases and is concave (each term is), so
 * Newton's steps from the root's right converge to it from there; bisection keeps them in the
 * bracket. tests/c/test_network.c's test_camera_from_estimates holds it to the SVD. P's sign:
 * its largest entry positive (the SVD's was LAPACK's). */
#define EQ18_MAX_STEPS 200

static void eq18_schur(int S, const double *u, const double *w, const double *d2, const double *G, double lambda,
                       double M[144])
{
    memcpy(M, G, 144 * sizeof(double));
    for (int i = 0; i < 12; ++i)
        M[13 * i] -= lambda;
    for (int s = 0; s < S; ++s) {
        const double c = lambda * w[s] * w[s] / (d2[s] - lambda);
        const double *us = u + 12 * s;
        for (int i = 0; i < 12; ++i)
            for (int j = 0; j < 12; ++j)
                M[12 * i + j] -= c * us[i] * us[j];
    }
}

trn_status trn_net_camera_from_estimates(int S, const double *Q, const double *w, double P[12])
{
    if (S < 1)
        return TRN_ERR_TOO_FEW_POINTS;
    double *u = malloc((13 * (size_t)S + 1) * sizeof(double)), *d2 = u ? u + 12 * (size_t)S : NULL;
    if (!u)
        return TRN_ERR_NO_MEMORY;
    double G[144] = {0}, M[144], v[12], f = 0.0, lo = 0.0, hi = INFINITY, scale = 0.0;
    trn_status st = TRN_OK;
    for (int s = 0; s < S && st == TRN_OK; ++s) {
        const double q = trn_norm(Q + 12 * s, 12);
        if (!isfinite(q) || !isfinite(w[s]))
            st = TRN_ERR_NONFINITE;
        else if (!(q > 0.0) || !(w[s] > 0.0))
            st = TRN_ERR_DEGENERATE;
        else {
            double *us = u + 12 * s;
            for (int i = 0; i < 12; ++i)
                us[i] = Q[12 * s + i] / q;
            d2[s] = w[s] * w[s] * q * q;
            hi = d2[s] < hi ? d2[s] : hi;
            scale += d2[s];
            for (int i = 0; i < 12; ++i)
                for (int j = 0; j < 12; ++j)
                    G[12 * i + j] += w[s] * w[s] * ((i == j) - us[i] * us[j]);
        }
    }
    /* f(0): the smallest eigenvalue of G (>= 0 but for rounding: then the root is 0) */
    double lambda = 0.0;
    memcpy(M, G, sizeof G);
    if (st == TRN_OK && smallest_eigenpair(M, &f, v) != 0)
        st = TRN_ERR_LAPACK;
    /* |f| below the eigensolver's own rounding (a few eps of the normal matrix's trace): the
       root is there (noiseless estimates give f(0) = 0 up to rounding) */
    const double ftol = 8.0 * DBL_EPSILON * scale;
    for (int step = 0; step < EQ18_MAX_STEPS && st == TRN_OK && fabs(f) > ftol; ++step) {
        if (f > 0.0) /* f(lambda) >= 0: the root is at or right of lambda */
            lo = lambda;
        else
            hi = lambda;
        /* f'(lambda) = -|v|^2 - sum_s w_s^2 (u_s^T v)^2 d_s^2 / (d_s^2 - lambda)^2 */
        double slope = -1.0;
        for (int s = 0; s < S; ++s) {
            const double uv = trn_dot(u + 12 * s, v, 12), r = d2[s] - lambda;
            slope -= w[s] * w[s] * uv * uv * d2[s] / (r * r);
        }
        const double delta = -f / slope;
        double next = lambda + delta;
        if (!(next > lo && next < hi)) /* outside the bracket: bisect it */
            next = 0.5 * (lo + hi);
        if (next == lambda || fabs(delta) <= 1e-15 * lambda)
            break;
        eq18_schur(S, u, w, d2, G, next, M);
        if (smallest_eigenpair(M, &f, v) != 0)
            st = TRN_ERR_LAPACK;
        lambda = next;
    }
    if (st == TRN_OK) {
        double norm2 = 1.0; /* |v| = 1, then the alphas */
        for (int s = 0; s < S; ++s) {
            const double alpha = sqrt(d2[s]) * w[s] * trn_dot(u + 12 * s, v, 12) / (d2[s] - lambda);
            norm2 += alpha * alpha;
        }
        trn_la_canonical_sign_unit(v, 12);
        const double unit = 1.0 / sqrt(norm2); /* |(P, alpha)| = 1 */
        for (int i = 0; i < 12; ++i)
            P[i] = v[i] * unit;
        if (!trn_all_finite(P, 12))
            st = TRN_ERR_DEGENERATE;
    }
    free(u);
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
