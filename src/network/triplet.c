/* The 4-vector parameterisation of a triplet (CDKS Prop. 1): cameras (Eq. 3), trifocal
 * tensor (Eq. 2), the linear system of three-view correspondences (Eq. 9), least-squares
 * gamma, and the homography between adjacent triplets (Eq. 5, re-derived). */
#include "network/internal.h"
#include "common/rng.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

trn_status trn_net_frame_make(const double F_ij[9], const double F_ik[9], trn_net_frame *t)
{
    double e_ji[3], e_ki[3], S[9], Ft[9];
    trn_status st = trn_net_epipoles(F_ij, t->e_ij, e_ji);
    if (st == TRN_OK)
        st = trn_net_epipoles(F_ik, t->e_ik, e_ki);
    if (st != TRN_OK)
        return st;
    trn_net_skew(t->e_ij, S);
    trn_net_transpose3(F_ij, Ft);
    trn_net_mul3(S, Ft, t->Gj);
    trn_net_skew(t->e_ik, S);
    trn_net_transpose3(F_ik, Ft);
    trn_net_mul3(S, Ft, t->Gk);
    return TRN_OK;
}

void trn_net_frame_cameras(const trn_net_frame *t, const double g[4], double P[36])
{
    memset(P, 0, 36 * sizeof(double));
    for (int r = 0; r < 3; ++r) {
        P[4 * r + r] = 1.0; /* P^i = [I | 0] */
        for (int c = 0; c < 3; ++c) {
            P[12 + 4 * r + c] = t->e_ij[r] * g[1 + c] - g[0] * t->Gj[3 * r + c];
            P[24 + 4 * r + c] = t->Gk[3 * r + c];
        }
        P[12 + 4 * r + 3] = t->e_ij[r];
        P[24 + 4 * r + 3] = t->e_ik[r];
    }
}

static trn_status check_two_f(const double *F_ij, const double *F_ik, const double *gamma)
{
    if (!F_ij || !F_ik || !gamma)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(F_ij, 9) || !trn_all_finite(F_ik, 9) || !trn_all_finite(gamma, 4))
        return TRN_ERR_NONFINITE;
    return TRN_OK;
}

trn_status trn_triplet_cameras(const double F_ij[9], const double F_ik[9], const double gamma[4], double P[36])
{
    trn_status st = check_two_f(F_ij, F_ik, gamma);
    if (st != TRN_OK)
        return st;
    if (!P)
        return TRN_ERR_NULL_POINTER;
    trn_net_frame t;
    st = trn_net_frame_make(F_ij, F_ik, &t);
    if (st != TRN_OK)
        return st;
    trn_net_frame_cameras(&t, gamma, P);
    return TRN_OK;
}

trn_status trn_triplet_trifocal(const double F_ij[9], const double F_ik[9], const double gamma[4], double T[27])
{
    double P[36];
    const trn_status st = T ? trn_triplet_cameras(F_ij, F_ik, gamma, P) : TRN_ERR_NULL_POINTER;
    if (st != TRN_OK)
        return st;
    const double *Pj = P + 12, *Pk = P + 24;
    for (int t = 0; t < 3; ++t)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                T[9 * t + 3 * r + c] = Pj[4 * r + t] * Pk[4 * c + 3] - Pj[4 * r + 3] * Pk[4 * c + t];
    return TRN_OK;
}

/* The four rows of one correspondence: l_j^T (sum_t x_i[t] T_t) l_k = 0, T_t affine in gamma:
 * T_t = (e g_t - g0 Gj[:,t]) b4^T - e B[:,t]^T with P^k = [B | b4]. */
static void correspondence_rows(const trn_net_frame *t, const double *x, double M[16], double m[4])
{
    const double xi[3] = {x[0], x[1], 1.0};
    const double lj[2][3] = {{1.0, 0.0, -x[2]}, {0.0, 1.0, -x[3]}};
    const double lk[2][3] = {{1.0, 0.0, -x[4]}, {0.0, 1.0, -x[5]}};
    double Gx[3], Bx[3];
    for (int r = 0; r < 3; ++r) {
        Gx[r] = t->Gj[3 * r] * xi[0] + t->Gj[3 * r + 1] * xi[1] + t->Gj[3 * r + 2] * xi[2];
        Bx[r] = t->Gk[3 * r] * xi[0] + t->Gk[3 * r + 1] * xi[1] + t->Gk[3 * r + 2] * xi[2];
    }
    int row = 0;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b, ++row) {
            const double le = trn_dot3(lj[a], t->e_ij), lb4 = trn_dot3(lk[b], t->e_ik);
            M[4 * row] = -lb4 * trn_dot3(lj[a], Gx);
            for (int c = 0; c < 3; ++c)
                M[4 * row + 1 + c] = le * lb4 * xi[c];
            m[row] = le * trn_dot3(lk[b], Bx);
        }
}

/* The argument checks of the correspondence systems (NULL, stride, finite F's, optional
 * gamma and correspondences, in that order), then the triplet's frame. */
static trn_status system_frame(const double *F_ij, const double *F_ik, size_t n, const double *x, size_t stride,
                               const double *gamma, int present, trn_net_frame *t)
{
    if (!F_ij || !F_ik || !x || !present) /* present: the caller's outputs are all given */
        return TRN_ERR_NULL_POINTER;
    if (stride < 6)
        return TRN_ERR_BAD_STRIDE;
    if (!trn_all_finite(F_ij, 9) || !trn_all_finite(F_ik, 9) || (gamma && !trn_all_finite(gamma, 4)))
        return TRN_ERR_NONFINITE;
    for (size_t p = 0; p < n; ++p)
        if (!trn_all_finite(x + p * stride, 6))
            return TRN_ERR_NONFINITE;
    return trn_net_frame_make(F_ij, F_ik, t);
}

trn_status trn_triplet_system(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                              size_t stride, double *M, double *m)
{
    trn_net_frame t;
    const trn_status st = system_frame(F_ij, F_ik, n, x, stride, NULL, M && m, &t);
    if (st != TRN_OK)
        return st;
    for (size_t p = 0; p < n; ++p)
        correspondence_rows(&t, x + p * stride, M + 16 * p, m + 4 * p);
    return TRN_OK;
}

trn_status trn_triplet_gamma(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                             size_t stride, double gamma[4], double *rms)
{
    if (!gamma)
        return TRN_ERR_NULL_POINTER;
    if (x && stride >= 6 && n < 4)
        return TRN_ERR_TOO_FEW_POINTS;
    double *M = malloc((n ? n : 1) * 20 * sizeof(double));
    if (!M)
        return TRN_ERR_NO_MEMORY;
    double *m = M + 16 * n;
    trn_status st = trn_triplet_system(F_ij, F_ik, n, x, stride, M, m);
    if (st == TRN_OK && n < 4)
        st = TRN_ERR_TOO_FEW_POINTS;
    if (st != TRN_OK) {
        free(M);
        return st;
    }
    const size_t rows = 4 * n;
    for (size_t r = 0; r < rows; ++r) {
        const double s = trn_norm(M + 4 * r, 4);
        const double inv = s > 0.0 ? 1.0 / s : 0.0;
        for (int c = 0; c < 4; ++c)
            M[4 * r + c] *= inv;
        m[r] *= inv;
    }
    double *A = malloc(rows * 5 * sizeof(double));
    if (!A) {
        free(M);
        return TRN_ERR_NO_MEMORY;
    }
    double *b = A + 4 * rows;
    memcpy(A, M, rows * 4 * sizeof(double));
    memcpy(b, m, rows * sizeof(double));
    /* QR least squares; the conditioning of R decides degeneracy */
    lapack_int info = LAPACKE_dgels(LAPACK_ROW_MAJOR, 'N', (lapack_int)rows, 4, 1, A, 4, b, 1);
    if (info != 0) {
        st = info > 0 ? TRN_ERR_DEGENERATE : TRN_ERR_LAPACK;
    } else {
        double rcond = 0.0;
        info = LAPACKE_dtrcon(LAPACK_ROW_MAJOR, '1', 'U', 'N', 4, A, 4, &rcond);
        if (info != 0)
            st = TRN_ERR_LAPACK;
        else if (!(rcond > 1e-12))
            st = TRN_ERR_DEGENERATE;
    }
    if (st == TRN_OK) {
        double g[4] = {b[0], b[1], b[2], b[3]};
        if (!trn_all_finite(g, 4)) {
            st = TRN_ERR_DEGENERATE;
        } else {
            if (rms) {
                double ss = 0.0;
                for (size_t r = 0; r < rows; ++r) {
                    const double e = trn_dot4(M + 4 * r, g) - m[r];
                    ss += e * e;
                }
                *rms = sqrt(ss / (double)rows);
            }
            memcpy(gamma, g, sizeof g);
        }
    }
    free(A);
    free(M);
    return st;
}

trn_status trn_triplet_homography(const double F_ik[9], const double gamma_B[4], double H[16], double dH[64])
{
    if (!F_ik || !gamma_B || !H)
        return TRN_ERR_NULL_POINTER;
    if (!trn_all_finite(F_ik, 9) || !trn_all_finite(gamma_B, 4))
        return TRN_ERR_NONFINITE;
    double e_ik[3], e_ki[3];
    const trn_status st = trn_net_epipoles(F_ik, e_ik, e_ki);
    if (st != TRN_OK)
        return st;
    double S_ik[9], S_ki[9], F_ki[9], G[9], K[9], GK[9];
    trn_net_skew(e_ik, S_ik);
    trn_net_skew(e_ki, S_ki);
    trn_net_transpose3(F_ik, F_ki);
    trn_net_mul3(S_ik, F_ki, G); /* [e^{ik}]x F^{ki} */
    trn_net_mul3(S_ki, F_ik, K); /* [e^{ki}]x F^{ik} */
    trn_net_mul3(G, K, GK);
    const double lambda = -0.5 * (GK[0] + GK[4] + GK[8]);
    /* basis matrices: H = D0 + sum_a gamma_a D_a */
    double D[5][16];
    memset(D, 0, sizeof D);
    for (int r = 0; r < 3; ++r) {
        D[4][4 * r + 3] = e_ki[r]; /* constant part (index 4 here) */
        for (int c = 0; c < 3; ++c) {
            D[0][4 * r + c] = -K[3 * r + c];
            D[1 + c][4 * r + c] = e_ki[r];
        }
        D[0][12 + r] = lambda * e_ik[r];
    }
    for (int i = 0; i < 16; ++i) {
        H[i] = D[4][i];
        for (int a = 0; a < 4; ++a)
            H[i] += gamma_B[a] * D[a][i];
    }
    if (dH)
        for (int a = 0; a < 4; ++a)
            memcpy(dH + 16 * a, D[a], 16 * sizeof(double));
    return TRN_OK;
}

/* The line through p perpendicular to the line joining p and the epipole e (unit normal). */
static int perpendicular_line(const double e[3], const double *p, double l[3])
{
    const double x[3] = {p[0], p[1], 1.0};
    double le[3];
    trn_cross3(e, x, le); /* the epipolar line through p */
    const double nn = hypot(le[0], le[1]);
    if (!(nn > 0.0))
        return -1;
    l[0] = -le[1] / nn;
    l[1] = le[0] / nn;
    l[2] = -(l[0] * x[0] + l[1] * x[1]);
    return 0;
}

/* The transfer row of one correspondence, and y3(gamma) = (a3; a) . (1, gamma) of the
 * transferred point's third coordinate (affine in gamma). Returns -1 at an epipole. */
static int transfer_row(const trn_net_frame *t, const double *x, double row[4], double *rhs, double y3[5])
{
    double lj[3], lk[3];
    if (perpendicular_line(t->e_ij, x + 2, lj) != 0 || perpendicular_line(t->e_ik, x + 4, lk) != 0)
        return -1;
    const double xi[3] = {x[0], x[1], 1.0};
    double Gx[3], Bx[3];
    for (int r = 0; r < 3; ++r) {
        Gx[r] = trn_dot3(t->Gj + 3 * r, xi);
        Bx[r] = trn_dot3(t->Gk + 3 * r, xi);
    }
    const double le = trn_dot3(lj, t->e_ij), lb4 = trn_dot3(lk, t->e_ik), lkB = trn_dot3(lk, Bx);
    row[0] = -lb4 * trn_dot3(lj, Gx);
    for (int c = 0; c < 3; ++c)
        row[1 + c] = le * lb4 * xi[c];
    *rhs = le * lkB;
    /* y = lb4 (e (g . x_i) - g0 G x_i) - e lkB */
    y3[0] = -t->e_ij[2] * lkB;
    y3[1] = -lb4 * Gx[2];
    for (int c = 0; c < 3; ++c)
        y3[2 + c] = lb4 * t->e_ij[2] * xi[c];
    return 0;
}

/* A transfer row and its right-hand side divided by |y3(gamma_w)| (the transfer distance's
 * scale), or by the row's norm when gamma_w is NULL: 0, or -1 for a transferred point at
 * infinity. */
static int scale_row(const double y3[5], const double *gamma_w, double row[4], double *rhs)
{
    const double s = gamma_w ? fabs(y3[0] + y3[1] * gamma_w[0] + y3[2] * gamma_w[1] + y3[3] * gamma_w[2] +
                                    y3[4] * gamma_w[3])
                             : trn_norm(row, 4);
    if (!(s > 0.0) || !isfinite(1.0 / s))
        return -1;
    for (int c = 0; c < 4; ++c)
        row[c] /= s;
    *rhs /= s;
    return 0;
}

/* Row p of the transfer system in frame t (trn_triplet_transfer_system): 0, or -1 at an
 * epipole or for a transferred point at infinity. */
static int transfer_row_scaled(const trn_net_frame *t, const double *xp, const double *gamma_w, double row[4],
                               double *rhs)
{
    double y3[5];
    if (transfer_row(t, xp, row, rhs, y3) != 0)
        return -1;
    return scale_row(y3, gamma_w, row, rhs);
}

trn_status trn_triplet_transfer_system(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                                       size_t stride, const double *gamma_w, double *M, double *m)
{
    trn_net_frame t;
    const trn_status st = system_frame(F_ij, F_ik, n, x, stride, gamma_w, M && m, &t);
    if (st != TRN_OK)
        return st;
    for (size_t p = 0; p < n; ++p)
        if (transfer_row_scaled(&t, x + p * stride, gamma_w, M + 4 * p, m + p) != 0)
            return TRN_ERR_DEGENERATE;
    return TRN_OK;
}

/* Least squares on an n x 4 system (rows modified); rms of the residual. */
static trn_status solve_ls4(size_t n, double *A, double *b, double g[4])
{
    const lapack_int info = LAPACKE_dgels(LAPACK_ROW_MAJOR, 'N', (lapack_int)n, 4, 1, A, 4, b, 1);
    if (info > 0)
        return TRN_ERR_DEGENERATE;
    if (info < 0)
        return TRN_ERR_LAPACK;
    double rcond = 0.0;
    if (LAPACKE_dtrcon(LAPACK_ROW_MAJOR, '1', 'U', 'N', 4, A, 4, &rcond) != 0)
        return TRN_ERR_LAPACK;
    if (!(rcond > 1e-12))
        return TRN_ERR_DEGENERATE;
    memcpy(g, b, 4 * sizeof(double));
    return trn_all_finite(g, 4) ? TRN_OK : TRN_ERR_DEGENERATE;
}

trn_status trn_triplet_gamma_transfer(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                                      size_t stride, double gamma[4], double *rms)
{
    if (!gamma)
        return TRN_ERR_NULL_POINTER;
    double *buf = malloc((n ? n : 1) * 10 * sizeof(double));
    if (!buf)
        return TRN_ERR_NO_MEMORY;
    double *M = buf, *m = buf + 4 * n, *A = m + n, *b = A + 4 * n;
    double g[4] = {0};
    trn_status st = trn_triplet_transfer_system(F_ij, F_ik, n, x, stride, NULL, M, m);
    if (st == TRN_OK && n < 4)
        st = TRN_ERR_TOO_FEW_POINTS;
    for (int pass = 0; pass < 4 && st == TRN_OK; ++pass) {
        if (pass > 0)
            st = trn_triplet_transfer_system(F_ij, F_ik, n, x, stride, g, M, m);
        if (st != TRN_OK)
            break;
        memcpy(A, M, 4 * n * sizeof(double));
        memcpy(b, m, n * sizeof(double));
        st = solve_ls4(n, A, b, g);
    }
    if (st == TRN_OK) {
        st = trn_triplet_transfer_system(F_ij, F_ik, n, x, stride, g, M, m);
        if (st == TRN_OK && rms) {
            double ss = 0.0;
            for (size_t r = 0; r < n; ++r) {
                const double e = trn_dot4(M + 4 * r, g) - m[r];
                ss += e * e;
            }
            *rms = sqrt(ss / (double)n);
        }
        if (st == TRN_OK)
            memcpy(gamma, g, sizeof g);
    }
    free(buf);
    return st;
}

/* Every correspondence's transfer row, right-hand side and y3 in frame t, which do not depend
 * on gamma (10 doubles a point: row, rhs, y3; rhs NaN at an epipole): computed once per RANSAC,
 * not once per sample (the rows were 18% of a 20-view cluster's time). */
static void transfer_rows(const trn_net_frame *t, size_t n, const double *x, size_t stride, double *rows)
{
    for (size_t p = 0; p < n; ++p) {
        double *r = rows + 10 * p;
        if (transfer_row(t, x + p * stride, r, r + 4, r + 5) != 0)
            r[4] = NAN;
    }
}

/* Correspondence p's precomputed row scaled as transfer_row_scaled scales it (gamma_w NULL:
 * by its norm): 0, or -1 at an epipole or for a transferred point at infinity. */
static int stored_row_scaled(const double *rows, size_t p, const double *gamma_w, double row[4], double *rhs)
{
    const double *r = rows + 10 * p;
    if (r[4] != r[4])
        return -1;
    memcpy(row, r, 4 * sizeof(double));
    *rhs = r[4];
    return scale_row(r + 5, gamma_w, row, rhs);
}

/* |transfer distance| of each correspondence at g from its precomputed row; +inf where
 * undefined (at an epipole, or transferred to infinity): an outlier, not a failed sample. */
static void transfer_distances(const double *rows, size_t n, const double g[4], double *d)
{
    for (size_t p = 0; p < n; ++p) {
        double row[4], rhs;
        d[p] = stored_row_scaled(rows, p, g, row, &rhs) == 0 ? fabs(trn_dot4(row, g) - rhs) : INFINITY;
    }
}

trn_status trn_triplet_gamma_ransac(const double F_ij[9], const double F_ik[9], size_t n, const double *x,
                                    size_t stride, double threshold, double confidence, int max_iterations,
                                    uint64_t seed, double gamma[4], unsigned char *inliers, size_t *inlier_count,
                                    double *rms)
{
    if (!gamma)
        return TRN_ERR_NULL_POINTER;
    if (!(threshold > 0.0) || !isfinite(threshold) || !(confidence > 0.0 && confidence < 1.0) || max_iterations < 1)
        return TRN_ERR_INVALID_ARGUMENT;
    trn_net_frame t;
    trn_status st = system_frame(F_ij, F_ik, n, x, stride, NULL, 1, &t);
    if (st != TRN_OK)
        return st;
    if (n < 4)
        return TRN_ERR_TOO_FEW_POINTS;
    double *buf = malloc((11 * n + 1) * sizeof(double));
    unsigned char *best = malloc(n), *cur = malloc(n);
    if (!buf || !best || !cur) {
        free(buf), free(best), free(cur);
        return TRN_ERR_NO_MEMORY;
    }
    double *d = buf, *rows = d + n; /* distances; the rows (transfer_rows) */
    transfer_rows(&t, n, x, stride, rows);
    trn_rng rng;
    trn_rng_seed(&rng, seed);
    size_t best_count = 0;
    long needed = max_iterations;
    for (long it = 0; it < needed; ++it) {
        size_t pick[4];
        trn_rng_distinct(&rng, n, 4, pick);
        double g[4], A[16], b[4];
        int ok = 1; /* the sample's four rows, from the rows computed once */
        for (int k = 0; k < 4 && ok; ++k)
            ok = stored_row_scaled(rows, pick[k], NULL, A + 4 * k, b + k) == 0;
        if (!ok || solve_ls4(4, A, b, g) != TRN_OK)
            continue;
        transfer_distances(rows, n, g, d);
        size_t count = 0;
        for (size_t p = 0; p < n; ++p)
            count += (cur[p] = (unsigned char)(d[p] <= threshold));
        if (count > best_count) {
            best_count = count;
            memcpy(best, cur, n);
            needed = count == n ? 0
                                : (long)ceil(fmin((double)max_iterations,
                                                  trn_ransac_samples_needed((double)count / (double)n, 4, confidence)));
        }
    }
    if (best_count < 4) {
        free(buf), free(best), free(cur);
        return TRN_ERR_DEGENERATE;
    }
    /* refit on the inliers and recount at the refitted gamma, until the set settles (so
     * that gamma is the fit on the inliers returned), at most 10 times */
    double *xi = malloc(6 * n * sizeof(double));
    if (!xi) {
        free(buf), free(best), free(cur);
        return TRN_ERR_NO_MEMORY;
    }
    double g[4];
    size_t k = best_count;
    for (int pass = 0; pass < 10 && st == TRN_OK; ++pass) {
        size_t q = 0;
        for (size_t p = 0; p < n; ++p)
            if (best[p])
                memcpy(xi + 6 * q++, x + p * stride, 6 * sizeof(double));
        st = trn_triplet_gamma_transfer(F_ij, F_ik, q, xi, 6, g, NULL);
        if (st != TRN_OK)
            break;
        transfer_distances(rows, n, g, d);
        int same = 1;
        k = 0;
        for (size_t p = 0; p < n; ++p) {
            cur[p] = (unsigned char)(d[p] <= threshold);
            same &= cur[p] == best[p];
            k += cur[p];
        }
        if (same || k < 4)
            break;
        memcpy(best, cur, n);
    }
    if (st == TRN_OK && k < 4)
        st = TRN_ERR_DEGENERATE;
    if (st == TRN_OK) {
        double ss = 0.0;
        for (size_t p = 0; p < n; ++p)
            if (best[p])
                ss += d[p] * d[p];
        memcpy(gamma, g, sizeof g);
        if (inliers)
            memcpy(inliers, best, n);
        if (inlier_count)
            *inlier_count = k;
        if (rms)
            *rms = k ? sqrt(ss / (double)k) : 0.0;
    }
    free(xi), free(buf), free(best), free(cur);
    return st;
}
