/* The second approach of CDKS (§4): the loop constraints of four (extended) triplets of a
 * loop as a linear system C Gamma = d (Prop. 3-5, Appendix D-F, re-derived in
 * docs/network.md), and alternating linear minimisation on it (Algorithm 1).
 *
 * Notation (the ring of trn_loop_constraints): node v has base view v+1, j-view v and
 * k-view v+2 (indices of a loop of n nodes); its F^{ik} is F + 9v and its F^{ij} is
 * (F + 9(v-1))^T; H_v = W_v D(gamma_{v+1}) maps node v+1's frame to node v's, with
 * D(g) = [-g0 I 0; g^T 1] and W_v fixed, so that H_v^{-1} ~ D'(g) W_v^{-1} with
 * D'(g) = [-I 0; g^T g0]: both directions are affine in gamma.
 *
 * An affine function of a 4-vector with values of len doubles is stored as 5 blocks of len:
 * block 0 the constant term, block 1 + a the coefficient of gamma_a. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define ROWS 30 /* 9 + 9 coherence equations of two F's, 12 of one camera */
/* Relative size below which a scale entry counts as vanished (four coplanar centres): the
 * system's relative error grows as 1e-16 over it. */
#define COPLANAR 1e-8

static void mul4(const double *a, const double *b, double *c)
{
    trn_la_matmul(4, 4, 4, a, b, c);
}

static void scale_unit(double *v, int len)
{
    const double s = trn_norm(v, len);
    if (s > 0.0)
        for (int i = 0; i < len; ++i)
            v[i] /= s;
}

/* D'(g) = [-I 0; g^T g0]. */
static void d_prime(const double g[4], double D[16])
{
    memset(D, 0, 16 * sizeof(double));
    D[0] = D[5] = D[10] = -1.0;
    D[12] = g[1], D[13] = g[2], D[14] = g[3], D[15] = g[0];
}

/* H(gamma) = Hc + sum_a gamma_a dH_a of trn_triplet_homography, as 5 blocks of 16. */
static trn_status homography_affine(const double F_ik[9], double Ha[80])
{
    static const double zero[4] = {0.0, 0.0, 0.0, 0.0};
    return trn_triplet_homography(F_ik, zero, Ha, Ha + 16);
}

/* W with H(g) = W D(g): its first three columns are -dH/dg0's, its last H's. */
static trn_status link_w(const double F_ik[9], double W[16])
{
    double Ha[80];
    const trn_status st = homography_affine(F_ik, Ha);
    if (st != TRN_OK)
        return st;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 3; ++c)
            W[4 * r + c] = -Ha[16 + 4 * r + c];
        W[4 * r + 3] = Ha[4 * r + 3];
    }
    return TRN_OK;
}

/* F^{ab} (x_a^T F x_b = 0) of two cameras: F_rc = (-1)^(r+c) det[Pa without row r; Pb without row c]. */
static void fundamental_of(const double Pa[12], const double Pb[12], double F[9])
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            double A[16];
            int k = 0;
            for (int i = 0; i < 3; ++i)
                if (i != r)
                    memcpy(A + 4 * k++, Pa + 4 * i, 4 * sizeof(double));
            for (int i = 0; i < 3; ++i)
                if (i != c)
                    memcpy(A + 4 * k++, Pb + 4 * i, 4 * sizeof(double));
            F[3 * r + c] = ((r + c) % 2 ? -1.0 : 1.0) * trn_la_det4(A);
        }
}

/* Prop. 3: F^{jk} of a canonical triplet divided by g0 is affine in gamma (the wedge of two
 * rows of P^j = e^{ij} (g, 1) - g0 [G^j | 0] carries the factor g0). Its 5 blocks of 9,
 * from values at g0 = 1 and 2. */
static void fjk_affine(const trn_net_frame *t, double Fa[45])
{
    double P[36], f1[9], f2[9], g[4] = {1.0, 0.0, 0.0, 0.0};
    trn_net_frame_cameras(t, g, P);
    fundamental_of(P + 12, P + 24, f1);
    g[0] = 2.0;
    trn_net_frame_cameras(t, g, P);
    fundamental_of(P + 12, P + 24, f2);
    for (int i = 0; i < 9; ++i) {
        Fa[9 + i] = 0.5 * f2[i] - f1[i]; /* d/dg0 */
        Fa[i] = f1[i] - Fa[9 + i];
    }
    for (int a = 1; a < 4; ++a) {
        double fa[9], ga[4] = {1.0, 0.0, 0.0, 0.0};
        ga[a] = 1.0;
        trn_net_frame_cameras(t, ga, P);
        fundamental_of(P + 12, P + 24, fa);
        for (int i = 0; i < 9; ++i)
            Fa[9 * (1 + a) + i] = fa[i] - f1[i];
    }
}

/* The four extended triplets of a loop for its chosen nodes s[0..3] (Prop. 4): triplet q
 * has base view s_q + 1, j-view s_{q-1} + 1 and k-view s_{q+1} + 1; its F's depend only on
 * the gammas of the nodes between the chosen ones, and its 4-vector is affine in gamma_{s_q}:
 * gamma^ext_q = E_q gamma_{s_q} + c_q (E: 4x4 row-major, c: 4). */
typedef struct extended {
    double Fij[4][9], Fik[4][9];
    trn_net_frame frame[4];
    double E[4][16], c[4][4];
} extended;

static size_t prev_node(size_t v, size_t n)
{
    return v == 0 ? n - 1 : v - 1;
}

/* The frame of node v: F^{ij} = (F + 9(v-1))^T, F^{ik} = F + 9v. */
static trn_status node_frame(size_t n, const double *F, size_t v, trn_net_frame *t)
{
    double Fij[9];
    trn_net_transpose3(F + 9 * prev_node(v, n), Fij);
    return trn_net_frame_make(Fij, F + 9 * v, t);
}

/* Camera of view s_{q+1} + 1 in node s's frame: node w = s_{q+1} - 1's k-camera brought back
 * through H_{w-1}^{-1} ... H_s^{-1}. */
static trn_status camera_next(size_t n, const double *F, const double *Winv, const double *gamma, size_t s,
                              size_t x, double Cn[12])
{
    const size_t w = prev_node(x, n);
    trn_net_frame fw;
    trn_status st = node_frame(n, F, w, &fw);
    if (st != TRN_OK)
        return st;
    double P[36];
    static const double zero[4] = {0.0, 0.0, 0.0, 0.0};
    trn_net_frame_cameras(&fw, zero, P);
    memcpy(Cn, P + 24, 12 * sizeof(double));
    for (size_t u = prev_node(w, n), steps = (w + n - s) % n; steps > 0; u = prev_node(u, n), --steps) {
        double D[16], DW[16], out[12];
        d_prime(gamma + 4 * ((u + 1) % n), D);
        mul4(D, Winv + 16 * u, DW);
        trn_la_matmul(3, 4, 4, Cn, DW, out);
        memcpy(Cn, out, sizeof out);
        scale_unit(Cn, 12);
    }
    return TRN_OK;
}

/* Camera of view s_{q-1} + 1 in node s's frame, affine in gamma_s (5 blocks of 12). */
static trn_status camera_prev(size_t n, const double *F, const double *gamma, size_t s, size_t p, double Ca[60])
{
    const size_t u0 = (p + 1) % n;
    trn_net_frame fu;
    trn_status st = node_frame(n, F, u0, &fu);
    if (st != TRN_OK)
        return st;
    double P[36];
    memset(Ca, 0, 60 * sizeof(double));
    if (u0 == s) { /* the node's own P^j = [e g^T - g0 G^j | e] */
        for (int r = 0; r < 3; ++r) {
            Ca[4 * r + 3] = fu.e_ij[r];
            for (int c = 0; c < 3; ++c) {
                Ca[12 + 4 * r + c] = -fu.Gj[3 * r + c];
                Ca[12 * (2 + c) + 4 * r + c] = fu.e_ij[r];
            }
        }
        return TRN_OK;
    }
    trn_net_frame_cameras(&fu, gamma + 4 * u0, P);
    double B[12];
    memcpy(B, P + 12, sizeof B);
    for (size_t u = u0; (u + 1) % n != s; u = (u + 1) % n) {
        double H[16], out[12];
        st = trn_triplet_homography(F + 9 * u, gamma + 4 * ((u + 1) % n), H, NULL);
        if (st != TRN_OK)
            return st;
        trn_la_matmul(3, 4, 4, B, H, out);
        memcpy(B, out, sizeof out);
        scale_unit(B, 12);
    }
    double Ha[80];
    st = homography_affine(F + 9 * prev_node(s, n), Ha);
    if (st != TRN_OK)
        return st;
    for (int b = 0; b < 5; ++b)
        trn_la_matmul(3, 4, 4, B, Ha + 16 * b, Ca + 12 * b);
    return TRN_OK;
}

static trn_status extend(size_t n, const double *F, const double *Winv, const double *gamma, const size_t s[4],
                         extended *x)
{
    double Cn[4][12], Ca[4][60];
    trn_status st = TRN_OK;
    for (int q = 0; q < 4 && st == TRN_OK; ++q) {
        st = camera_next(n, F, Winv, gamma, s[q], s[(q + 1) % 4], Cn[q]);
        if (st == TRN_OK)
            st = camera_prev(n, F, gamma, s[q], s[(q + 3) % 4], Ca[q]);
        if (st != TRN_OK)
            break;
        /* F^{n,b} = [a]x A for P^b = [I|0], P^n = [A|a]; F^{b,n} is its transpose */
        double S[9], A[9], Fnb[9];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                A[3 * r + c] = Cn[q][4 * r + c];
        const double a[3] = {Cn[q][3], Cn[q][7], Cn[q][11]};
        trn_net_skew(a, S);
        trn_net_mul3(S, A, Fnb);
        trn_net_transpose3(Fnb, x->Fik[q]);
        trn_la_canonical_sign_unit(x->Fik[q], 9);
    }
    for (int q = 0; q < 4 && st == TRN_OK; ++q) {
        trn_net_transpose3(x->Fik[(q + 3) % 4], x->Fij[q]);
        st = trn_net_frame_make(x->Fij[q], x->Fik[q], &x->frame[q]);
        if (st != TRN_OK)
            break;
        const trn_net_frame *t = &x->frame[q];
        /* Q = [I 0; q^T q4] with P^n Q ~ [G^k | e^{ik}] (Appendix E, Eq. 50-52) */
        const double *e = t->e_ik;
        const double a[3] = {Cn[q][3], Cn[q][7], Cn[q][11]};
        const double alpha = trn_dot3(e, a);
        if (!(fabs(alpha) > 1e-12 * trn_norm(a, 3)) || !(fabs(alpha) > 0.0)) {
            st = TRN_ERR_DEGENERATE;
            break;
        }
        double qv[3], mu_num = 0.0, mu_den = 0.0;
        for (int c = 0; c < 3; ++c) {
            double eA = 0.0;
            for (int r = 0; r < 3; ++r)
                eA += e[r] * Cn[q][4 * r + c];
            qv[c] = -eA / alpha;
            for (int r = 0; r < 3; ++r) {
                const double pa = Cn[q][4 * r + c] - e[r] * eA; /* (I - e e^T) A */
                mu_num += pa * t->Gk[3 * r + c];
                mu_den += t->Gk[3 * r + c] * t->Gk[3 * r + c];
            }
        }
        if (!(mu_den > 0.0) || !(fabs(mu_num) > 0.0)) {
            st = TRN_ERR_DEGENERATE;
            break;
        }
        const double q4 = mu_num / mu_den / alpha;
        /* P^j Q = [L + l q^T | q4 l] for each block [L | l] of the previous view's camera */
        double PQ[5][12];
        for (int b = 0; b < 5; ++b)
            for (int r = 0; r < 3; ++r) {
                const double l = Ca[q][12 * b + 4 * r + 3];
                for (int c = 0; c < 3; ++c)
                    PQ[b][4 * r + c] = Ca[q][12 * b + 4 * r + c] + l * qv[c];
                PQ[b][4 * r + 3] = q4 * l;
            }
        const double cj = PQ[0][3] * t->e_ij[0] + PQ[0][7] * t->e_ij[1] + PQ[0][11] * t->e_ij[2];
        double gg = 0.0;
        for (int i = 0; i < 9; ++i)
            gg += t->Gj[i] * t->Gj[i];
        if (!(fabs(cj) > 1e-12 * trn_norm(PQ[0], 12)) || !(gg > 0.0)) {
            st = TRN_ERR_DEGENERATE;
            break;
        }
        /* the canonical P^j = [e g^T - g0 G^j | e]: g = e^T L, g0 = -<L - e g^T, G^j> / ‖G^j‖² */
        for (int b = 0; b < 5; ++b) {
            double L[9], g[4];
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    L[3 * r + c] = PQ[b][4 * r + c] / cj;
            for (int c = 0; c < 3; ++c)
                g[1 + c] = t->e_ij[0] * L[c] + t->e_ij[1] * L[3 + c] + t->e_ij[2] * L[6 + c];
            double num = 0.0;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    num += (L[3 * r + c] - t->e_ij[r] * g[1 + c]) * t->Gj[3 * r + c];
            g[0] = -num / gg;
            if (b == 0)
                memcpy(x->c[q], g, sizeof g);
            else
                for (int r = 0; r < 4; ++r)
                    x->E[q][4 * r + (b - 1)] = g[r];
        }
    }
    return st;
}

/* One coherence equation per entry: lhs(gamma_a) = rhs(gamma_b), both affine (5 blocks of len). */
static void add_rows(int len, const double *lhs, int a, const double *rhs, int b, double sl, double sr, double *C,
                     double *d, int *rows)
{
    for (int i = 0; i < len; ++i) {
        double *row = C + 16 * *rows;
        memset(row, 0, 16 * sizeof(double));
        for (int k = 0; k < 4; ++k) {
            row[4 * a + k] += sl * lhs[len * (1 + k) + i];
            row[4 * b + k] -= sr * rhs[len * (1 + k) + i];
        }
        d[*rows] = sr * rhs[i] - sl * lhs[i];
        ++*rows;
    }
}

/* Prop. 5 on the loop of four canonical triplets of x, in their own 4-vectors: 30 rows. */
static trn_status loop4_rows(const extended *x, double *C, double *d)
{
    int rows = 0;
    /* Nodes q and q+2 both give the F of views q-1 and q+1 (Eq. 60-62): F_q / g0 and
     * (F_{q+2} / g0)^T, each scaled so that u^T F v = 1 with v = e^{ik} of node q and u =
     * e^{ik} of node q + 2 (that entry does not depend on gamma on either side). */
    for (int q = 0; q < 2; ++q) {
        double fs[45], ft[45], ftt[45];
        fjk_affine(&x->frame[q], fs);
        fjk_affine(&x->frame[q + 2], ft);
        for (int b = 0; b < 5; ++b)
            trn_net_transpose3(ft + 9 * b, ftt + 9 * b);
        const double *v = x->frame[q].e_ik, *u = x->frame[q + 2].e_ik;
        double ks = 0.0, kt = 0.0;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) {
                ks += u[r] * fs[3 * r + c] * v[c];
                kt += u[r] * ftt[3 * r + c] * v[c];
            }
        /* u^T F v vanishes when the four centres are coplanar (u and v then correspond):
         * the scales are lost there, and Prop. 5 with them (docs/network.md) */
        if (!(fabs(ks) > COPLANAR * trn_norm(fs, 9)) || !(fabs(kt) > COPLANAR * trn_norm(ftt, 9)))
            return TRN_ERR_DEGENERATE;
        add_rows(9, fs, q, ftt, q + 2, 1.0 / ks, 1.0 / kt, C, d, &rows);
    }
    /* Camera q = 3's view in node 1's frame, two ways (Appendix F, Eq. 63-74): through node 0,
     * [e]x P^j_0 H_0(gamma_1) = g0_0 R(gamma_1) with e = e^{ij} of node 0; through node 2,
     * [e]x P^k_2 H_1(gamma_2)^{-1} ~ L(gamma_2) = [e]x P^k_2 D'(gamma_2) W_1^{-1}. Then
     * L = rho R, rho fixed by the last columns seen through [d]x, d = e x e^{ik} of node 2
     * (R's last column is constant, L's varies along d only). */
    const trn_net_frame *t0 = &x->frame[0], *t2 = &x->frame[2];
    double Se[9], M[9], K2[12], W1[16], W1i[16], H0[80], R[60], L[60];
    trn_net_skew(t0->e_ij, Se);
    trn_net_mul3(Se, t0->Gj, M);
    for (int i = 0; i < 9; ++i)
        M[i] = -M[i];
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            K2[4 * r + c] = t2->Gk[3 * r + c];
        K2[4 * r + 3] = t2->e_ik[r];
    }
    trn_status st = link_w(x->Fik[1], W1);
    if (st == TRN_OK)
        st = homography_affine(x->Fik[0], H0);
    if (st != TRN_OK)
        return st;
    if (trn_la_inverse(4, W1, W1i) != 0)
        return TRN_ERR_DEGENERATE;
    double SK[12];
    trn_la_matmul(3, 3, 4, Se, K2, SK);
    for (int b = 0; b < 5; ++b) {
        trn_la_matmul(3, 3, 4, M, H0 + 16 * b, R + 12 * b);
        double D[16], DW[16];
        memset(D, 0, sizeof D);
        if (b == 0)
            D[0] = D[5] = D[10] = -1.0;
        else if (b == 1)
            D[15] = 1.0;
        else
            D[12 + (b - 2)] = 1.0;
        mul4(D, W1i, DW);
        trn_la_matmul(3, 4, 4, SK, DW, L + 12 * b);
    }
    double dv[3], dl[3], dr[3];
    trn_cross3(t0->e_ij, t2->e_ik, dv);
    const double l4[3] = {L[3], L[7], L[11]}, r4[3] = {R[3], R[7], R[11]};
    trn_cross3(dv, l4, dl);
    trn_cross3(dv, r4, dr);
    const double rr = trn_dot3(dr, dr);
    if (!(sqrt(rr) > COPLANAR * trn_norm(dv, 3) * trn_norm(r4, 3))) /* coplanar centres again */
        return TRN_ERR_DEGENERATE;
    const double rho = trn_dot3(dl, dr) / rr;
    add_rows(12, L, 2, R, 1, 1.0, rho, C, d, &rows);
    return TRN_OK;
}

/* The linear system in the chosen nodes' own gammas: rows scaled to unit norm, solved in
 * the least-squares sense through its SVD. Outputs the 15 x 16 system (S15 V15^T, U15^T d),
 * the minimum-norm solution and the unit null vector. */
static trn_status loop_system(size_t n, const double *F, const double *Winv, const double *gamma, const size_t s[4],
                              double C15[240], double d15[15], double sol[16], double null[16])
{
    extended x;
    trn_status st = extend(n, F, Winv, gamma, s, &x);
    double Ce[ROWS * 16], de[ROWS];
    if (st == TRN_OK)
        st = loop4_rows(&x, Ce, de);
    if (st != TRN_OK)
        return st;
    /* gamma^ext = E gamma + c per block: C_orig = C_ext E, d_orig = d_ext - C_ext c */
    double C[ROWS * 16], d[ROWS], nr[ROWS], big = 0.0;
    for (int r = 0; r < ROWS; ++r) {
        double *row = C + 16 * r;
        d[r] = de[r];
        for (int q = 0; q < 4; ++q)
            for (int k = 0; k < 4; ++k) {
                double sum = 0.0;
                for (int i = 0; i < 4; ++i)
                    sum += Ce[16 * r + 4 * q + i] * x.E[q][4 * i + k];
                row[4 * q + k] = sum;
                d[r] -= Ce[16 * r + 4 * q + k] * x.c[q][k];
            }
        nr[r] = trn_norm(row, 16);
        if (!isfinite(nr[r]) || !isfinite(d[r]))
            return TRN_ERR_DEGENERATE;
        big = fmax(big, nr[r]);
    }
    /* unit rows; those that vanish identically (an entry no gamma moves) are dropped */
    int kept = 0;
    for (int r = 0; r < ROWS; ++r)
        if (nr[r] > 1e-10 * big) {
            for (int k = 0; k < 16; ++k)
                C[16 * kept + k] = C[16 * r + k] / nr[r];
            d[kept++] = d[r] / nr[r];
        }
    if (kept < 15)
        return TRN_ERR_DEGENERATE;
    double sv[16], vt[256];
    if (trn_la_svd(kept, 16, C, sv, vt) != 0)
        return TRN_ERR_LAPACK;
    if (!(sv[14] > 1e-9 * sv[0]))
        return TRN_ERR_DEGENERATE; /* rank below 15: the four triplets do not fix a line */
    double Ctd[16] = {0};
    for (int r = 0; r < kept; ++r)
        for (int k = 0; k < 16; ++k)
            Ctd[k] += C[16 * r + k] * d[r];
    memset(sol, 0, 16 * sizeof(double));
    for (int i = 0; i < 15; ++i) {
        const double ud = trn_dot4(vt + 16 * i, Ctd) + trn_dot4(vt + 16 * i + 4, Ctd + 4) +
                          trn_dot4(vt + 16 * i + 8, Ctd + 8) + trn_dot4(vt + 16 * i + 12, Ctd + 12);
        const double u = ud / sv[i]; /* (U^T d)_i = v_i . C^T d / s_i */
        if (C15) {
            for (int k = 0; k < 16; ++k)
                C15[16 * i + k] = sv[i] * vt[16 * i + k];
            d15[i] = u;
        }
        for (int k = 0; k < 16; ++k)
            sol[k] += vt[16 * i + k] * u / sv[i];
    }
    memcpy(null, vt + 16 * 15, 16 * sizeof(double));
    return TRN_OK;
}

static trn_status link_inverses(size_t n, const double *F, double *Winv)
{
    for (size_t v = 0; v < n; ++v) {
        double W[16];
        const trn_status st = link_w(F + 9 * v, W);
        if (st != TRN_OK)
            return st;
        if (trn_la_inverse(4, W, Winv + 16 * v) != 0)
            return TRN_ERR_DEGENERATE;
    }
    return TRN_OK;
}

/* Four distinct nodes in increasing order; 0 or -1. */
static int sort_nodes(size_t n, const int in[4], size_t s[4])
{
    for (int q = 0; q < 4; ++q) {
        if (in[q] < 0 || (size_t)in[q] >= n)
            return -1;
        s[q] = (size_t)in[q];
    }
    for (int a = 1; a < 4; ++a)
        for (int b = a; b > 0 && s[b - 1] > s[b]; --b) {
            const size_t t = s[b];
            s[b] = s[b - 1];
            s[b - 1] = t;
        }
    for (int q = 1; q < 4; ++q)
        if (s[q] == s[q - 1])
            return -1;
    return 0;
}

trn_status trn_loop_linear_system(size_t n, const double *F, const double *gamma, const int nodes[4], double C[240],
                                  double d[15], double solution[16], double null_vector[16])
{
    if (!F || !gamma || !nodes || !C || !d)
        return TRN_ERR_NULL_POINTER;
    if (n < 4 || n > (size_t)1 << 24)
        return TRN_ERR_INVALID_ARGUMENT;
    size_t s[4];
    if (sort_nodes(n, nodes, s) != 0)
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(F, 9 * (int)n) || !trn_all_finite(gamma, 4 * (int)n))
        return TRN_ERR_NONFINITE;
    double *Winv = malloc(16 * n * sizeof(double));
    if (!Winv)
        return TRN_ERR_NO_MEMORY;
    double sol[16], nul[16];
    trn_status st = link_inverses(n, F, Winv);
    if (st == TRN_OK)
        st = loop_system(n, F, Winv, gamma, s, C, d, sol, nul);
    free(Winv);
    if (st == TRN_OK) {
        if (solution)
            memcpy(solution, sol, sizeof sol);
        if (null_vector)
            memcpy(null_vector, nul, sizeof nul);
    }
    return st;
}

void trn_loop_alternating_options_init(trn_loop_alternating_options *o)
{
    if (!o)
        return;
    o->K = 19.0;
    o->max_iterations = 20000;
}

/* Per node the weighted normal equations of its rows: ‖W_v (M_v g - m_v)‖² = g^T N g - 2 b^T g + c. */
typedef struct node_ls {
    double N[16], b[4], c;
} node_ls;

static double node_error2(const node_ls *L, const double g[4])
{
    double e = L->c;
    for (int r = 0; r < 4; ++r) {
        e -= 2.0 * L->b[r] * g[r];
        for (int k = 0; k < 4; ++k)
            e += g[r] * L->N[4 * r + k] * g[k];
    }
    return fmax(e, 0.0);
}

static double total_error(size_t n, const node_ls *L, const double *gamma)
{
    double e = 0.0;
    for (size_t v = 0; v < n; ++v)
        e += node_error2(L + v, gamma + 4 * v);
    return sqrt(e);
}

/* The nodes choose4 may take: the three of smallest E and up to four alternates. */
#define CANDIDATES 7

/* The min(n, CANDIDATES) node indices of smallest E in increasing E (ties by index), the
 * first entries of a stable sort of all n, in O(n). */
static void order_by(size_t n, const double *E, size_t *order)
{
    size_t have = 0;
    for (size_t v = 0; v < n; ++v) {
        if (have == CANDIDATES && !(E[v] < E[order[have - 1]]))
            continue;
        size_t k = have < CANDIDATES ? have++ : have - 1;
        for (; k > 0 && E[order[k - 1]] > E[v]; --k)
            order[k] = order[k - 1];
        order[k] = v;
    }
}

/* The three nodes of smallest E and the (3 + alt)-th (alt > 0 after a degenerate choice), in
 * increasing index order. */
static void choose4(const size_t *order, int alt, size_t s[4])
{
    for (int q = 0; q < 3; ++q)
        s[q] = order[q];
    s[3] = order[3 + alt];
    for (int a = 1; a < 4; ++a)
        for (int b = a; b > 0 && s[b - 1] > s[b]; --b) {
            const size_t t = s[b];
            s[b] = s[b - 1];
            s[b - 1] = t;
        }
}

trn_status trn_loop_alternating(size_t n, const double *F, size_t R, const int *node,
                                const double *M, const double *m, const double *w,
                                const trn_loop_alternating_options *options, double *gamma,
                                trn_loop_alternating_report *report)
{
    if (!F || !gamma || (R > 0 && (!node || !M || !m)))
        return TRN_ERR_NULL_POINTER;
    trn_loop_alternating_options o;
    if (options)
        o = *options;
    else
        trn_loop_alternating_options_init(&o);
    if (!(o.K > 1.0) || !(o.K < 20.0) || o.max_iterations < 0 || n < 4 || n > (size_t)1 << 24)
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(F, 9 * (int)n) || !trn_all_finite(gamma, 4 * (int)n))
        return TRN_ERR_NONFINITE;
    for (size_t r = 0; r < R; ++r) {
        if (node[r] < 0 || (size_t)node[r] >= n)
            return TRN_ERR_INVALID_ARGUMENT;
        if (!trn_all_finite(M + 4 * r, 4) || !isfinite(m[r]) || (w && (!isfinite(w[r]) || w[r] < 0.0)))
            return TRN_ERR_NONFINITE;
    }
    const double t0 = trn_net_seconds();
    node_ls *L = calloc(n, sizeof(node_ls));
    double *Winv = malloc(16 * n * sizeof(double)), *E = malloc(n * sizeof(double)),
           *e0 = malloc(n * sizeof(double)), *g = malloc(4 * n * sizeof(double));
    size_t order[CANDIDATES];
    if (!L || !Winv || !E || !e0 || !g) {
        free(L), free(Winv), free(E), free(e0), free(g);
        return TRN_ERR_NO_MEMORY;
    }
    memcpy(g, gamma, 4 * n * sizeof(double));
    for (size_t r = 0; r < R; ++r) {
        node_ls *l = L + node[r];
        const double ww = w ? w[r] * w[r] : 1.0, *row = M + 4 * r;
        for (int a = 0; a < 4; ++a) {
            l->b[a] += ww * row[a] * m[r];
            for (int k = 0; k < 4; ++k)
                l->N[4 * a + k] += ww * row[a] * row[k];
        }
        l->c += ww * m[r] * m[r];
    }
    trn_loop_alternating_report rep;
    memset(&rep, 0, sizeof rep);
    trn_status st = link_inverses(n, F, Winv);
    if (st == TRN_OK)
        st = trn_loop_closure_error(n, F, gamma, &rep.closure_initial);
    rep.error_initial = total_error(n, L, gamma);
    for (size_t v = 0; v < n; ++v)
        e0[v] = sqrt(node_error2(L + v, g + 4 * v));
    int it = 0;
    while (st == TRN_OK && it < o.max_iterations) {
        /* E[v] = ‖M_v gamma_v - m_v‖ / ‖M_v gamma_v^init - m_v‖ (Algorithm 1, line 4) */
        for (size_t v = 0; v < n; ++v) {
            const double ev = sqrt(node_error2(L + v, g + 4 * v));
            E[v] = e0[v] > 0.0 ? ev / e0[v] : (ev > 0.0 ? DBL_MAX : 0.0);
        }
        order_by(n, E, order);
        size_t s[4];
        double sol[16], nul[16];
        int alt = 0;
        do { /* a degenerate choice: the next node in order instead of the fourth */
            choose4(order, alt, s);
            st = loop_system(n, F, Winv, g, s, NULL, NULL, sol, nul);
        } while (st == TRN_ERR_DEGENERATE && ++alt < 4 && (size_t)(3 + alt) < n);
        if (st != TRN_OK)
            break;
        ++it;
        /* Gamma_s = Gamma_sol + alpha Gamma_null minimising ‖M Gamma - m‖ on the line (line 8) */
        double num = 0.0, den = 0.0;
        for (int q = 0; q < 4; ++q) {
            const node_ls *l = L + s[q];
            for (int a = 0; a < 4; ++a) {
                double Nn = 0.0, Ns = 0.0;
                for (int k = 0; k < 4; ++k) {
                    Nn += l->N[4 * a + k] * nul[4 * q + k];
                    Ns += l->N[4 * a + k] * sol[4 * q + k];
                }
                den += nul[4 * q + a] * Nn;
                num += nul[4 * q + a] * (l->b[a] - Ns);
            }
        }
        const double alpha = den > 0.0 ? num / den : 0.0;
        double gs[16], diff2 = 0.0, norm2 = 0.0;
        for (int k = 0; k < 16; ++k) {
            gs[k] = sol[k] + alpha * nul[k];
            const double dk = g[4 * s[k / 4] + (size_t)(k % 4)] - gs[k];
            diff2 += dk * dk;
        }
        for (size_t k = 0; k < 4 * n; ++k)
            norm2 += g[k] * g[k];
        /* beta = min(1, ‖Gamma‖ / (‖Gamma - Gamma_s‖ K N)) (line 9) */
        const double diff = sqrt(diff2);
        const double beta = diff * o.K * (double)n <= sqrt(norm2) ? 1.0 : sqrt(norm2) / (diff * o.K * (double)n);
        for (int k = 0; k < 16; ++k) {
            double *gk = g + 4 * s[k / 4] + (size_t)(k % 4);
            *gk = beta == 1.0 ? gs[k] : *gk - beta * (*gk - gs[k]);
        }
        if (beta == 1.0) {
            rep.converged = 1;
            break;
        }
    }
    rep.iterations = it;
    if (st == TRN_OK && !trn_all_finite(g, 4 * (int)n))
        st = TRN_ERR_DEGENERATE;
    if (st == TRN_OK)
        st = trn_loop_closure_error(n, F, g, &rep.closure_final);
    rep.error_final = total_error(n, L, g);
    rep.seconds = trn_net_seconds() - t0;
    if (st == TRN_OK) {
        memcpy(gamma, g, 4 * n * sizeof(double));
        if (report)
            *report = rep;
    }
    free(L), free(Winv), free(E), free(e0), free(g);
    return st;
}
