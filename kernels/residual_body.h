/* The residual kernels, written once over the vocabulary of a simd_<isa>.h header and
 * compiled once per ISA (SLEEF's way). The including file defines KSUFFIX (the ISA
 * name) and includes its vocabulary first.
 *
 * Every residual is one constraint polynomial C of the nine dot products
 * y_q = rho_q . u_j (rho_q the 9 rows of kernel.h, u_j = (x_j, y_j, 1)), linear in the
 * rows of the image i it measures in: C = ca y_ma + cb y_mb, where ma, mb are two rows
 * of camera i and ca, cb products of the other images' dot products. Its line in image
 * i is l = ca rho_ma + cb rho_mb and the signed distance r = C / hypot(l_1, l_2).
 *
 * Jacobian (derived in docs/kernels.md): with h = hypot(l_1, l_2), g = (l_1, l_2) / h and
 * the foot point u~_i = u_i - r (g_1, g_2, 0) of u_i on the line, every derivative is
 * (1/h) times the derivative of C evaluated with u_i replaced by u~_i:
 *   d r / d rho_ma = (ca / h) u~_i,  d r / d rho_mb = (cb / h) u~_i,
 *   d r / d rho_q  = (1/h) (y~_ma d ca / d y_q + y~_mb d cb / d y_q) u_j   (q in camera j != i),
 * with y~_m = rho_m . u~_i. So each residual touches 4 rows (epipolar) or 6 rows
 * (trinocular) of the 9, i.e. 12 or 18 of the 27 parameters. */

#include "kernel.h"

#include <math.h>
#include <string.h>

#define KCAT2(a, b) a##_##b
#define KCAT(a, b) KCAT2(a, b)
#define KF(name) KCAT(name, KSUFFIX)

/* One residual's sparse gradient: its rows (ascending), their coefficients s_k (before the
 * 1/h factor) and the image point each row is multiplied by (0..2: u_1..u_3; 3: the foot
 * point u~_i). */
typedef struct KF(grad) {
    int nrows;
    int row[6];
    int pt[6];
    V s[6];
} KF(grad);

typedef struct KF(pt) {
    V x[4], y[4]; /* u_1, u_2, u_3 and the foot point */
} KF(pt);

/* Shared part of one residual: r, 1/h, and (for gradients) the foot point and y~_ma, y~_mb. */
static inline V KF(res2)(const V *p, V xi, V yi, int ma, int mb, V ca, V cb, V yma, V ymb, V *ih, V *fx, V *fy,
                         V *yta, V *ytb, int want_grad)
{
    const V l0 = V_FMA(ca, p[3 * ma], V_MUL(cb, p[3 * mb]));
    const V l1 = V_FMA(ca, p[3 * ma + 1], V_MUL(cb, p[3 * mb + 1]));
    const V inv = V_RSQRT(V_FMA(l0, l0, V_MUL(l1, l1))); /* 1 / h */
    const V r = V_MUL(V_FMA(ca, yma, V_MUL(cb, ymb)), inv);
    *ih = inv;
    if (want_grad) {
        const V rg0 = V_MUL(r, V_MUL(l0, inv)), rg1 = V_MUL(r, V_MUL(l1, inv));
        *fx = V_SUB(xi, rg0);
        *fy = V_SUB(yi, rg1);
        *yta = V_SUB(yma, V_FMA(rg0, p[3 * ma], V_MUL(rg1, p[3 * ma + 1])));
        *ytb = V_SUB(ymb, V_FMA(rg0, p[3 * mb], V_MUL(rg1, p[3 * mb + 1])));
    }
    return r;
}

static inline V KF(neg)(V a)
{
    return V_SUB(V_SET1(0.0), a);
}

#define GSET(k, q, point, value) (g->row[k] = (q), g->pt[k] = (point), g->s[k] = (value))

/* The gradient of an epipolar residual C = y_qa y_ma - y_qb y_mb (ma, mb rows of camera
 * i, qa, qb rows of camera j): rows ma, mb get (ca, cb) times the foot point, rows qa, qb
 * get (y~_ma, -y~_mb) times u_j; stored with the rows ascending. */
static inline void KF(epi_grad)(KF(grad) *g, int ma, int mb, int qa, int qb, V ca, V cb, V ya, V yb)
{
    const int j = qa / 3;
    int row[4] = {ma, mb, qa, qb}, pt[4] = {3, 3, j, j};
    V sv[4] = {ca, cb, ya, KF(neg)(yb)};
    for (int a = 1; a < 4; ++a) /* insertion sort of four rows, folded at compile time */
        for (int b = a; b > 0 && row[b - 1] > row[b]; --b) {
            const int tr = row[b], tp = pt[b];
            const V tv = sv[b];
            row[b] = row[b - 1], pt[b] = pt[b - 1], sv[b] = sv[b - 1];
            row[b - 1] = tr, pt[b - 1] = tp, sv[b - 1] = tv;
        }
    g->nrows = 4;
    for (int k = 0; k < 4; ++k)
        GSET(k, row[k], pt[k], sv[k]);
}

/* Evaluate residual t (0..nres-1, the order of model.h) at one vector of triplets.
 * y: the nine dot products; u: the points; g (may be NULL): the gradient; foot: out. */
static inline V KF(residual)(const V *p, int collinear, int t, const V *y, KF(pt) *u, KF(grad) *g)
{
    const int want = g != NULL;
    V ih, fx = V_SET1(0.0), fy = V_SET1(0.0), ya = V_SET1(0.0), yb = V_SET1(0.0), r;
    V ca, cb;
#define RES(i, ma, mb) (r = KF(res2)(p, u->x[i], u->y[i], ma, mb, ca, cb, y[ma], y[mb], &ih, &fx, &fy, &ya, &yb, want))
    if (!collinear) {
        switch (t) {
        /* epipolar: C = y_qa y_ma - y_qb y_mb, measured in image i */
#define EPI(i, ma, mb, qa, qb)                                                                     \
    ca = y[qa], cb = KF(neg)(y[qb]);                                                               \
    RES(i, ma, mb);                                                                                \
    if (want)                                                                                      \
        KF(epi_grad)(g, ma, mb, qa, qb, ca, cb, ya, yb);                                           \
    break
        case 0: EPI(0, 2, 1, 4, 5); /* Epi12: y32 y41 - y42 y31 */
        case 1: EPI(0, 2, 0, 7, 8); /* Epi13: y23 y41 - y43 y21 */
        case 2: EPI(1, 5, 3, 6, 8); /* Epi23: y13 y42 - y43 y12 */
        case 3: EPI(1, 4, 5, 2, 1); /* Epi21: y41 y32 - y31 y42 */
        case 4: EPI(2, 7, 8, 2, 0); /* Epi31: y41 y23 - y21 y43 */
        case 5: EPI(2, 6, 8, 5, 3); /* Epi32: y42 y13 - y12 y43 */
        case 6: /* Tr1: C = y21 y32 y13 - y31 y12 y23 (Eq. 7), measured in image 1 */
            ca = V_MUL(y[4], y[6]), cb = KF(neg)(V_MUL(y[3], y[7]));
            RES(0, 0, 1);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 3, ca); GSET(1, 1, 3, cb);
                GSET(2, 3, 1, KF(neg)(V_MUL(yb, y[7]))); GSET(3, 4, 1, V_MUL(ya, y[6]));
                GSET(4, 6, 2, V_MUL(ya, y[4])); GSET(5, 7, 2, KF(neg)(V_MUL(yb, y[3])));
            }
            break;
        case 7: /* Tr2, in image 2 */
            ca = V_MUL(y[0], y[6]), cb = KF(neg)(V_MUL(y[1], y[7]));
            RES(1, 4, 3);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 0, V_MUL(ya, y[6])); GSET(1, 1, 0, KF(neg)(V_MUL(yb, y[7])));
                GSET(2, 3, 3, cb); GSET(3, 4, 3, ca);
                GSET(4, 6, 2, V_MUL(ya, y[0])); GSET(5, 7, 2, KF(neg)(V_MUL(yb, y[1])));
            }
            break;
        default: /* 8: Tr3, in image 3 */
            ca = V_MUL(y[0], y[4]), cb = KF(neg)(V_MUL(y[1], y[3]));
            RES(2, 6, 7);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 0, V_MUL(ya, y[4])); GSET(1, 1, 0, KF(neg)(V_MUL(yb, y[3])));
                GSET(2, 3, 1, KF(neg)(V_MUL(yb, y[1]))); GSET(3, 4, 1, V_MUL(ya, y[0]));
                GSET(4, 6, 3, ca); GSET(5, 7, 3, cb);
            }
            break;
        }
    } else {
        /* collinear rows: 6 omega3, 7 pi33, 8 pi43; y[6] = omega3 . u3 */
        switch (t) {
        case 0: EPI(0, 2, 1, 4, 5); /* Epi12: y32 y41 - y42 y31 */
        case 1: EPI(0, 2, 1, 7, 8); /* Epi13: y33 y41 - y43 y31 */
        case 2: EPI(1, 5, 4, 7, 8); /* Epi23: y33 y42 - y43 y32 */
        case 3: EPI(1, 4, 5, 2, 1); /* Epi21: y41 y32 - y31 y42 */
        case 4: EPI(2, 7, 8, 2, 1); /* Epi31: y41 y33 - y31 y43 */
        case 5: EPI(2, 7, 8, 5, 4); /* Epi32: y42 y33 - y32 y43 */
        case 6: /* Tr1A: C_A = y31 y32 yw + y33 (y31 y12 - y21 y32) (Eq. 13), image 1 */
            ca = V_FMA(y[4], y[6], V_MUL(y[7], y[3])), cb = KF(neg)(V_MUL(y[7], y[4]));
            RES(0, 1, 0);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 3, cb); GSET(1, 1, 3, ca);
                GSET(2, 3, 1, V_MUL(ya, y[7])); GSET(3, 4, 1, V_SUB(V_MUL(ya, y[6]), V_MUL(yb, y[7])));
                GSET(4, 6, 2, V_MUL(ya, y[4])); GSET(5, 7, 2, V_SUB(V_MUL(ya, y[3]), V_MUL(yb, y[4])));
            }
            break;
        case 7: /* Tr1B: C_B = y41 y42 yw + y43 (y41 y12 - y21 y42), image 1 */
            ca = V_FMA(y[5], y[6], V_MUL(y[8], y[3])), cb = KF(neg)(V_MUL(y[8], y[5]));
            RES(0, 2, 0);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 3, cb); GSET(1, 2, 3, ca);
                GSET(2, 3, 1, V_MUL(ya, y[8])); GSET(3, 5, 1, V_SUB(V_MUL(ya, y[6]), V_MUL(yb, y[8])));
                GSET(4, 6, 2, V_MUL(ya, y[5])); GSET(5, 8, 2, V_SUB(V_MUL(ya, y[3]), V_MUL(yb, y[5])));
            }
            break;
        case 8: /* Tr2A, image 2 */
            ca = V_SUB(V_MUL(y[1], y[6]), V_MUL(y[7], y[0])), cb = V_MUL(y[7], y[1]);
            RES(1, 4, 3);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 0, KF(neg)(V_MUL(ya, y[7]))); GSET(1, 1, 0, V_FMA(ya, y[6], V_MUL(yb, y[7])));
                GSET(2, 3, 3, cb); GSET(3, 4, 3, ca);
                GSET(4, 6, 2, V_MUL(ya, y[1])); GSET(5, 7, 2, V_SUB(V_MUL(yb, y[1]), V_MUL(ya, y[0])));
            }
            break;
        case 9: /* Tr2B, image 2 */
            ca = V_SUB(V_MUL(y[2], y[6]), V_MUL(y[8], y[0])), cb = V_MUL(y[8], y[2]);
            RES(1, 5, 3);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 0, KF(neg)(V_MUL(ya, y[8]))); GSET(1, 2, 0, V_FMA(ya, y[6], V_MUL(yb, y[8])));
                GSET(2, 3, 3, cb); GSET(3, 5, 3, ca);
                GSET(4, 6, 2, V_MUL(ya, y[2])); GSET(5, 8, 2, V_SUB(V_MUL(yb, y[2]), V_MUL(ya, y[0])));
            }
            break;
        case 10: /* Tr3A, image 3 */
            ca = V_MUL(y[1], y[4]), cb = V_SUB(V_MUL(y[1], y[3]), V_MUL(y[0], y[4]));
            RES(2, 6, 7);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 0, KF(neg)(V_MUL(yb, y[4]))); GSET(1, 1, 0, V_FMA(ya, y[4], V_MUL(yb, y[3])));
                GSET(2, 3, 1, V_MUL(yb, y[1])); GSET(3, 4, 1, V_SUB(V_MUL(ya, y[1]), V_MUL(yb, y[0])));
                GSET(4, 6, 3, ca); GSET(5, 7, 3, cb);
            }
            break;
        default: /* 11: Tr3B, image 3 */
            ca = V_MUL(y[2], y[5]), cb = V_SUB(V_MUL(y[2], y[3]), V_MUL(y[0], y[5]));
            RES(2, 6, 8);
            if (want) {
                g->nrows = 6;
                GSET(0, 0, 0, KF(neg)(V_MUL(yb, y[5]))); GSET(1, 2, 0, V_FMA(ya, y[5], V_MUL(yb, y[3])));
                GSET(2, 3, 1, V_MUL(yb, y[2])); GSET(3, 5, 1, V_SUB(V_MUL(ya, y[2]), V_MUL(yb, y[0])));
                GSET(4, 6, 3, ca); GSET(5, 8, 3, cb);
            }
            break;
        }
    }
#undef EPI
#undef RES
    if (want) {
        u->x[3] = fx;
        u->y[3] = fy;
        for (int k = 0; k < g->nrows; ++k)
            g->s[k] = V_MUL(g->s[k], ih);
    }
    return r;
}
#undef GSET

/* Broadcast parameters, points and the nine dot products of one vector of triplets. */
static inline void KF(load)(const trn_kernel_args *a, const double *soa, size_t ld, size_t k, const V *p, KF(pt) *u, V *y)
{
    for (int i = 0; i < 3; ++i) {
        u->x[i] = V_LOAD(soa + (2 * i) * ld + k);
        u->y[i] = V_LOAD(soa + (2 * i + 1) * ld + k);
    }
    for (int q = 0; q < TRN_K_ROWS; ++q) {
        const int j = q / 3; /* camera of row q */
        y[q] = V_FMA(p[3 * q], u->x[j], V_FMA(p[3 * q + 1], u->y[j], p[3 * q + 2]));
    }
    (void)a;
}

static inline void KF(broadcast)(const trn_kernel_args *a, V *p)
{
    for (int i = 0; i < TRN_K_NPARAM; ++i)
        p[i] = V_SET1(a->prm[i]);
}

/* The residual loop with the residual index and the collinear flag as compile-time
 * constants, so that the switch of KF(residual) folds away: one copy per case. */
#define KRES(T) V_STORE(r + (size_t)(T) * ld + k, KF(residual)(p, COL, (T), y, &u, NULL))
#define KRES_LOOP(NAME, COL_, COUNT)                                                                  \
    static void NAME(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, const V *p) \
    {                                                                                                 \
        enum { COL = COL_ };                                                                          \
        V y[TRN_K_ROWS];                                                                              \
        for (size_t k = 0; k < n; k += VL) {                                                          \
            KF(pt) u;                                                                                 \
            KF(load)(a, soa, ld, k, p, &u, y);                                                        \
            KRES(0); KRES(1); KRES(2); KRES(3); KRES(4); KRES(5);                                     \
            if (COUNT > 6) { KRES(6); KRES(7); KRES(8); }                                             \
            if (COUNT > 9) { KRES(9); KRES(10); KRES(11); }                                           \
        }                                                                                             \
    }
KRES_LOOP(KF(res_epi), 0, 6)
KRES_LOOP(KF(res_epi_col), 1, 6)
KRES_LOOP(KF(res_tri), 0, 9)
KRES_LOOP(KF(res_tri_col), 1, 12)
#undef KRES_LOOP
#undef KRES

/* The first-order (Sampson) error's kernels, defined after the normal equations. */
static void KF(samp_residuals)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r);
static void KF(samp_jacobian)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, double *J);
static void KF(samp_normal)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, const double *mask,
                            double *acc);

static void KF(residuals)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r)
{
    V p[TRN_K_NPARAM];
    if (a->sampson) {
        KF(samp_residuals)(a, n, soa, ld, r);
        return;
    }
    KF(broadcast)(a, p);
    if (a->nres == 6)
        (a->collinear ? KF(res_epi_col) : KF(res_epi))(a, n, soa, ld, r, p);
    else
        (a->collinear ? KF(res_tri_col) : KF(res_tri))(a, n, soa, ld, r, p);
}

/* The gradient entries of one residual: entry 3k + c is s_k times coordinate c of its point. */
static inline void KF(expand)(const KF(grad) *g, const KF(pt) *u, V *e)
{
    for (int k = 0; k < g->nrows; ++k) {
        const int pt = g->pt[k];
        e[3 * k] = V_MUL(g->s[k], u->x[pt]);
        e[3 * k + 1] = V_MUL(g->s[k], u->y[pt]);
        e[3 * k + 2] = g->s[k];
    }
}

static void KF(jacobian)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, double *J)
{
    V p[TRN_K_NPARAM], y[TRN_K_ROWS], e[18];
    const V zero = V_SET1(0.0);
    if (a->sampson) {
        KF(samp_jacobian)(a, n, soa, ld, r, J);
        return;
    }
    KF(broadcast)(a, p);
    for (size_t k = 0; k < n; k += VL) {
        KF(pt) u;
        KF(grad) g;
        KF(load)(a, soa, ld, k, p, &u, y);
        for (int t = 0; t < a->nres; ++t) {
            V_STORE(r + (size_t)t * ld + k, KF(residual)(p, a->collinear, t, y, &u, &g));
            double *Jt = J + (size_t)t * TRN_K_NPARAM * ld + k;
            for (int c = 0; c < TRN_K_NPARAM; ++c)
                V_STORE(Jt + (size_t)c * ld, zero);
            KF(expand)(&g, &u, e);
            for (int m = 0; m < g.nrows; ++m)
                for (int c = 0; c < 3; ++c)
                    V_STORE(Jt + (size_t)(3 * g.row[m] + c) * ld, e[3 * m + c]);
        }
    }
}

/* Offset of (a, b), a <= b, in the packed upper triangle. */
static inline int KF(pack)(int a, int b)
{
    return a * (2 * TRN_K_NPARAM - a - 1) / 2 + b;
}

/* IRLS weight w = rho'(r^2) and rho(r^2) of the loss. */
static inline V KF(loss)(const trn_kernel_args *a, V r, V *rho)
{
    const V one = V_SET1(1.0), zero = V_SET1(0.0), delta = V_SET1(a->loss_scale);
    const V s = V_MUL(r, r);
    if (a->loss == TRN_K_LOSS_HUBER) {
        /* rho(s) = s - max(|r| - delta, 0)^2; rho'(s) = min(1, delta / |r|) */
        const V ar = V_ABS(r), ex = V_MAX(V_SUB(ar, delta), zero);
        *rho = V_SUB(s, V_MUL(ex, ex));
        return V_MIN(one, V_DIV(delta, ar));
    }
    if (a->loss == TRN_K_LOSS_CAUCHY) {
        /* rho(s) = delta^2 log(1 + s / delta^2), rho'(s) = 1 / (1 + s / delta^2) */
        const V d2 = V_SET1(a->loss_scale * a->loss_scale);
        const V q = V_FMA(s, V_DIV(one, d2), one);
        double qs[VL], ls[VL];
        V_STORE(qs, q);
        for (int l = 0; l < VL; ++l)
            ls[l] = log(qs[l]);
        *rho = V_MUL(d2, V_LOAD(ls));
        return V_DIV(one, q);
    }
    *rho = s;
    return one;
}

/* Vectors of triplets per block of the normal equations: the gradients of one residual
 * for the whole block (2 x 18 x NB vectors) stay in L1 while the 3x3 tiles of J^T W J
 * are accumulated in registers over the block. */
#define NB 8

static void KF(normal)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, const double *mask,
                       double *acc)
{
    V p[TRN_K_NPARAM], Y[NB][TRN_K_ROWS], M[NB], E[18][NB], WE[18][NB];
    KF(pt) U[NB];
    const V half = V_SET1(0.5);
    double *cost = acc + (size_t)(TRN_K_NPACK + TRN_K_NPARAM) * VL;
    if (a->sampson) {
        KF(samp_normal)(a, n, soa, ld, mask, acc);
        return;
    }
    KF(broadcast)(a, p);
    for (size_t k0 = 0; k0 < n; k0 += (size_t)NB * VL) {
        const size_t left = (n - k0) / VL;
        const int nv = left < NB ? (int)left : NB;
        for (int v = 0; v < nv; ++v) {
            KF(load)(a, soa, ld, k0 + (size_t)v * VL, p, &U[v], Y[v]);
            M[v] = V_LOAD(mask + k0 + (size_t)v * VL);
        }
        for (int t = 0; t < a->nres; ++t) {
            KF(grad) g;
            g.nrows = 0;
            V R[NB], csum = V_SET1(0.0);
            for (int v = 0; v < nv; ++v) {
                KF(pt) u = U[v];
                const V r = KF(residual)(p, a->collinear, t, Y[v], &u, &g);
                V rho;
                const V w = V_MUL(KF(loss)(a, r, &rho), M[v]);
                csum = V_FMA(M[v], rho, csum);
                R[v] = r;
                V e[18];
                KF(expand)(&g, &u, e);
                for (int i = 0; i < 3 * g.nrows; ++i) {
                    E[i][v] = e[i];
                    WE[i][v] = V_MUL(w, e[i]);
                }
            }
            V_STORE(cost, V_FMA(half, csum, V_LOAD(cost)));
            /* J^T W r, summed over the block */
            for (int i = 0; i < 3 * g.nrows; ++i) {
                V sum = V_SET1(0.0);
                for (int v = 0; v < nv; ++v)
                    sum = V_FMA(WE[i][v], R[v], sum);
                double *b = acc + (size_t)(TRN_K_NPACK + 3 * g.row[i / 3] + i % 3) * VL;
                V_STORE(b, V_ADD(sum, V_LOAD(b)));
            }
            /* J^T W J: one 3x3 tile per pair of rows (q1 <= q2), summed over the block */
            for (int ra = 0; ra < g.nrows; ++ra)
                for (int rb = ra; rb < g.nrows; ++rb) {
                    V c00 = V_SET1(0.0), c01 = c00, c02 = c00, c10 = c00, c11 = c00, c12 = c00, c20 = c00,
                      c21 = c00, c22 = c00;
                    const V *w0 = WE[3 * ra], *w1 = WE[3 * ra + 1], *w2 = WE[3 * ra + 2];
                    const V *e0 = E[3 * rb], *e1 = E[3 * rb + 1], *e2 = E[3 * rb + 2];
                    for (int v = 0; v < nv; ++v) {
                        c00 = V_FMA(w0[v], e0[v], c00), c01 = V_FMA(w0[v], e1[v], c01), c02 = V_FMA(w0[v], e2[v], c02);
                        c10 = V_FMA(w1[v], e0[v], c10), c11 = V_FMA(w1[v], e1[v], c11), c12 = V_FMA(w1[v], e2[v], c12);
                        c20 = V_FMA(w2[v], e0[v], c20), c21 = V_FMA(w2[v], e1[v], c21), c22 = V_FMA(w2[v], e2[v], c22);
                    }
                    const V c[9] = {c00, c01, c02, c10, c11, c12, c20, c21, c22};
                    const int q1 = 3 * g.row[ra], q2 = 3 * g.row[rb];
                    for (int i = 0; i < 3; ++i)
                        for (int j = (ra == rb ? i : 0); j < 3; ++j) {
                            double *q = acc + (size_t)KF(pack)(q1 + i, q2 + j) * VL;
                            V_STORE(q, V_ADD(c[3 * i + j], V_LOAD(q)));
                        }
                }
        }
    }
}
#undef NB

/* ------------------------------------------------ first-order (Sampson) error: TRN_ERROR_SAMPSON
 *
 * The constraints of one triplet, each a polynomial in the nine dot products y_q with one
 * factor per camera: the three epipolar ones and the trilinear one of Eq. 7 (collinear:
 * E12, E13 and the two of Eq. 13; E23 follows from E12 and E13 there). On consistent
 * triplets their gradients G (4 x 6, with respect to the six image coordinates) span the
 * 3-dimensional normal space of the variety of consistent triplets. Per triplet the three
 * whose gradients are best conditioned are kept (the one left out maximises the determinant
 * of the remaining rows' correlation matrix, i.e. det(M_-e) M_ee over the Gram matrix M) and
 * whitened: with M3 = G3 G3^T = L L^T, the residuals are r = L^-1 c3 and
 * |r|^2 = c3^T M3^-1 c3 is the first-order approximation of the triplet's geometric error
 * (docs/estimate.md). The exact Jacobian, with B = (L^-1 dG) Q^T and Q = L^-1 G3:
 *   dr = L^-1 dc - Phi(B + B^T) r,  Phi = lower triangle with the diagonal halved,
 * since L^-1 dL = Phi(L^-1 dM L^-T). Every constraint is linear in each image point, so
 * the derivatives with respect to row q of camera j need only D = dc/dy and the mixed
 * second derivatives in the other cameras. */

/* Monomials {constraint, sign, q0, q1, q2 (-1: bilinear)}, non-collinear then collinear. */
static const signed char KF(samp_mono)[2][10][5] = {
    {{0, 1, 4, 2, -1}, {0, -1, 5, 1, -1}, {1, 1, 7, 2, -1}, {1, -1, 8, 0, -1},
     {2, 1, 6, 5, -1}, {2, -1, 8, 3, -1}, {3, 1, 0, 4, 6}, {3, -1, 1, 3, 7},
     {-1, 0, 0, 0, 0}, {-1, 0, 0, 0, 0}},
    {{0, 1, 4, 2, -1}, {0, -1, 5, 1, -1}, {1, 1, 7, 2, -1}, {1, -1, 8, 1, -1},
     {2, 1, 1, 4, 6}, {2, 1, 1, 3, 7}, {2, -1, 0, 4, 7}, {3, 1, 2, 5, 6}, {3, 1, 2, 3, 8}, {3, -1, 0, 5, 8}}};
static const int KF(samp_nmono)[2] = {8, 10};

/* Product of the y of monomial m's members other than skip1 and skip2 (positions), times its sign. */
static inline V KF(samp_prod)(const signed char *m, const V *y, int skip1, int skip2)
{
    V v = V_SET1((double)m[1]);
    for (int k = 0; k < 3; ++k)
        if (m[2 + k] >= 0 && k != skip1 && k != skip2)
            v = V_MUL(v, y[m[2 + k]]);
    return v;
}

/* s-th kept constraint of four with g = [excluded index > s]: g x_s + (1 - g) x_{s+1}. */
static inline V KF(samp_pick)(const V *x4, int s, V g)
{
    return V_FMA(g, V_SUB(x4[s], x4[s + 1]), x4[s + 1]);
}

/* Solve L z = b for the 3x3 lower triangle L (l10, l20, l21; inverse diagonal i0..i2). */
static inline void KF(samp_fwd)(const V *L, const V *b, V *z)
{
    z[0] = V_MUL(b[0], L[0]);
    z[1] = V_MUL(V_SUB(b[1], V_MUL(L[3], z[0])), L[1]);
    z[2] = V_MUL(V_SUB(V_SUB(b[2], V_MUL(L[4], z[0])), V_MUL(L[5], z[1])), L[2]);
}

/* (Phi(B + B^T) r)_i = B_ii r_i + sum_{j<i} (B_ij + B_ji) r_j. */
static inline void KF(samp_phi)(V B[3][3], const V *r, V *o)
{
    o[0] = V_MUL(B[0][0], r[0]);
    o[1] = V_FMA(B[1][1], r[1], V_MUL(V_ADD(B[1][0], B[0][1]), r[0]));
    o[2] = V_FMA(B[2][2], r[2], V_FMA(V_ADD(B[2][0], B[0][2]), r[0], V_MUL(V_ADD(B[2][1], B[1][2]), r[1])));
}

/* Residuals r (3) and, when J is not NULL, their 3 x 27 dense Jacobian of one vector of triplets. */
typedef struct KF(samp_sel) {
    V keep, hyst, chosen;
} KF(samp_sel);

/* sel: NULL to choose the constraint left out at the model; else the held choice (keep,
 * 0-3), the hysteresis, and out the choice made (trn_kernel_args.samp_keep).
 * proj (with J): instead of dr, J = Q d(du) = L^-1 dc - B r for the first-order correction
 * du = G3^T M3^-1 c3 = Q^T r, the part of its change in the span of Q^T: the same gradient
 * r^T J (r^T Phi(B + B^T) r = r^T B r), without the rotation of r the Cholesky frame adds
 * (only |r| is defined), whose J^T J is curvature the cost does not have. */
static inline void KF(samp_eval)(const V *p, int col, const V *y, const KF(pt) *u, V *r, V J[3][TRN_K_NPARAM],
                                 V *corr, KF(samp_sel) *sel, int proj)
{
    const signed char(*mono)[5] = KF(samp_mono)[col];
    const int nm = KF(samp_nmono)[col];
    const V zero = V_SET1(0.0), one = V_SET1(1.0);
    V c4[4], D4[4][TRN_K_ROWS], G4[4][6];
    for (int a = 0; a < 4; ++a) {
        c4[a] = zero;
        for (int q = 0; q < TRN_K_ROWS; ++q)
            D4[a][q] = zero;
    }
    for (int m = 0; m < nm; ++m) {
        const signed char *mo = mono[m];
        const int a = mo[0];
        c4[a] = V_ADD(c4[a], KF(samp_prod)(mo, y, -1, -1));
        for (int k = 0; k < 3; ++k)
            if (mo[2 + k] >= 0)
                D4[a][mo[2 + k]] = V_ADD(D4[a][mo[2 + k]], KF(samp_prod)(mo, y, k, -1));
    }
    for (int a = 0; a < 4; ++a)
        for (int j = 0; j < 3; ++j)
            for (int cc = 0; cc < 2; ++cc) {
                V g = zero;
                for (int q = 3 * j; q < 3 * j + 3; ++q)
                    g = V_FMA(D4[a][q], p[3 * q + cc], g);
                G4[a][2 * j + cc] = g;
            }
    /* the constraint left out: argmax_e det(M_-e) M_ee */
    V M4[4][4];
    for (int a = 0; a < 4; ++a)
        for (int b = a; b < 4; ++b) {
            V s = zero;
            for (int i = 0; i < 6; ++i)
                s = V_FMA(G4[a][i], G4[b][i], s);
            M4[a][b] = M4[b][a] = s;
        }
    V score[4];
    for (int e = 0; e < 4; ++e) {
        int k[3], nk = 0;
        for (int a = 0; a < 4; ++a)
            if (a != e)
                k[nk++] = a;
        const V m00 = M4[k[0]][k[0]], m11 = M4[k[1]][k[1]], m22 = M4[k[2]][k[2]];
        const V m01 = M4[k[0]][k[1]], m02 = M4[k[0]][k[2]], m12 = M4[k[1]][k[2]];
        const V det = V_ADD(V_SUB(V_MUL(m00, V_SUB(V_MUL(m11, m22), V_MUL(m12, m12))),
                                  V_MUL(m01, V_SUB(V_MUL(m01, m22), V_MUL(m12, m02)))),
                            V_MUL(m02, V_SUB(V_MUL(m01, m12), V_MUL(m11, m02))));
        score[e] = V_MUL(det, M4[e][e]);
    }
    /* one-hot argmax (ties to the lower index), then g_s = [e > s] */
    V m0 = V_MUL(V_MUL(V_GE01(score[0], score[1]), V_GE01(score[0], score[2])), V_GE01(score[0], score[3]));
    V m1 = V_MUL(V_MUL(V_GT01(score[1], score[0]), V_GE01(score[1], score[2])), V_GE01(score[1], score[3]));
    V m3 = V_MUL(V_MUL(V_GT01(score[3], score[0]), V_GT01(score[3], score[1])), V_GT01(score[3], score[2]));
    if (sel) { /* a held choice: replaced only where the best scores above hyst times it */
        /* one-hot of the held index (all zero for none held, -1: then any choice replaces it) */
        const V kp = sel->keep, c05 = V_SET1(0.5), c15 = V_SET1(1.5), c25 = V_SET1(2.5);
        const V h0 = V_MUL(V_GT01(c05, kp), V_GT01(kp, V_SET1(-0.5))), h1 = V_MUL(V_GT01(kp, c05), V_GT01(c15, kp));
        const V h2 = V_MUL(V_GT01(kp, c15), V_GT01(c25, kp)), h3 = V_GT01(kp, c25);
        const V held = V_FMA(h0, score[0], V_FMA(h1, score[1], V_FMA(h2, score[2], V_MUL(h3, score[3]))));
        const V best = V_FMA(m0, score[0], V_FMA(m1, score[1], V_FMA(V_SUB(V_SUB(V_SUB(one, m0), m1), m3), score[2],
                                                                      V_MUL(m3, score[3]))));
        /* replaced where the best scores above hyst times the held one, or nothing usable is held */
        const V better = V_GT01(best, V_MUL(sel->hyst, held)), none = V_GE01(zero, held);
        const V sw = V_SUB(V_ADD(better, none), V_MUL(better, none)), stay = V_SUB(one, sw);
        m0 = V_FMA(sw, m0, V_MUL(stay, h0));
        m1 = V_FMA(sw, m1, V_MUL(stay, h1));
        m3 = V_FMA(sw, m3, V_MUL(stay, h3));
    }
    /* the choice, 0-3: m1 + 2 m2 + 3 m3 = 2 (1 - m0) - m1 + m3 */
    if (sel)
        sel->chosen = V_ADD(V_SUB(V_MUL(V_ADD(one, one), V_SUB(one, m0)), m1), m3);
    const V gs[3] = {V_SUB(one, m0), V_SUB(V_SUB(one, m0), m1), m3};
    V c[3], G[3][6];
    for (int s = 0; s < 3; ++s) {
        c[s] = KF(samp_pick)(c4, s, gs[s]);
        for (int i = 0; i < 6; ++i) {
            const V x4[4] = {G4[0][i], G4[1][i], G4[2][i], G4[3][i]};
            G[s][i] = KF(samp_pick)(x4, s, gs[s]);
        }
    }
    /* M3 = L L^T; L[0..2] the inverse diagonal, L[3..5] = l10, l20, l21 */
    V M[3][3], L[6];
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) {
            V s = zero;
            for (int i = 0; i < 6; ++i)
                s = V_FMA(G[a][i], G[b][i], s);
            M[a][b] = M[b][a] = s;
        }
    L[0] = V_RSQRT(M[0][0]);
    L[3] = V_MUL(M[1][0], L[0]);
    L[4] = V_MUL(M[2][0], L[0]);
    L[1] = V_RSQRT(V_SUB(M[1][1], V_MUL(L[3], L[3])));
    L[5] = V_MUL(V_SUB(M[2][1], V_MUL(L[4], L[3])), L[1]);
    L[2] = V_RSQRT(V_SUB(V_SUB(M[2][2], V_MUL(L[4], L[4])), V_MUL(L[5], L[5])));
    KF(samp_fwd)(L, c, r);
    if (!J && !corr)
        return;
    V Q[6][3]; /* Q^T: column i of L^-1 G */
    for (int i = 0; i < 6; ++i) {
        const V b[3] = {G[0][i], G[1][i], G[2][i]};
        KF(samp_fwd)(L, b, Q[i]);
    }
    if (corr) /* the first-order correction G3^T M3^-1 c3 = Q^T r */
        for (int i = 0; i < 6; ++i)
            corr[i] = V_FMA(Q[i][0], r[0], V_FMA(Q[i][1], r[1], V_MUL(Q[i][2], r[2])));
    if (!J)
        return;
    /* K = R Q^T (9 x 3), R[t][2 cam(t) + cc] = rho_t,cc: then dG3 Q^T = H3 K for the
     * mixed second derivatives H3 (3 x 9) of the kept constraints, sparse by monomial */
    V K[TRN_K_ROWS][3];
    for (int t = 0; t < TRN_K_ROWS; ++t) {
        const int i = 2 * (t / 3);
        for (int b = 0; b < 3; ++b)
            K[t][b] = V_FMA(p[3 * t], Q[i][b], V_MUL(p[3 * t + 1], Q[i + 1][b]));
    }
    for (int q = 0; q < TRN_K_ROWS; ++q) {
        const int j = q / 3;
        /* hk[a] = sum_t (d^2 c_a / dy_q dy_t) K[t], over the monomials holding q */
        V hk[4][3];
        for (int a = 0; a < 4; ++a)
            hk[a][0] = hk[a][1] = hk[a][2] = zero;
        for (int m = 0; m < nm; ++m) {
            const signed char *mo = mono[m];
            int kq = -1;
            for (int k = 0; k < 3; ++k)
                if (mo[2 + k] == q)
                    kq = k;
            if (kq < 0)
                continue;
            for (int k = 0; k < 3; ++k)
                if (k != kq && mo[2 + k] >= 0) {
                    const V h = KF(samp_prod)(mo, y, kq, k);
                    const V *Kt = K[mo[2 + k]];
                    V *o = hk[mo[0]];
                    o[0] = V_FMA(h, Kt[0], o[0]), o[1] = V_FMA(h, Kt[1], o[1]), o[2] = V_FMA(h, Kt[2], o[2]);
                }
        }
        V Dq[3], w[3], B[3][3], o[3];
        for (int s = 0; s < 3; ++s) {
            const V d4[4] = {D4[0][q], D4[1][q], D4[2][q], D4[3][q]};
            Dq[s] = KF(samp_pick)(d4, s, gs[s]);
        }
        KF(samp_fwd)(L, Dq, w);
        for (int b = 0; b < 3; ++b) { /* B = L^-1 (dG3 Q^T), column by column */
            V col[3], z[3];
            for (int s = 0; s < 3; ++s) {
                const V x4[4] = {hk[0][b], hk[1][b], hk[2][b], hk[3][b]};
                col[s] = KF(samp_pick)(x4, s, gs[s]);
            }
            KF(samp_fwd)(L, col, z);
            B[0][b] = z[0], B[1][b] = z[1], B[2][b] = z[2];
        }
        if (proj) /* B r */
            for (int a = 0; a < 3; ++a)
                o[a] = V_FMA(B[a][0], r[0], V_FMA(B[a][1], r[1], V_MUL(B[a][2], r[2])));
        else
            KF(samp_phi)(B, r, o);
        V j2[3];
        for (int s = 0; s < 3; ++s)
            j2[s] = V_SUB(w[s], o[s]);
        const V uc[2] = {u->x[j], u->y[j]};
        for (int cc = 0; cc < 2; ++cc) {
            /* d / d rho_q,cc = u_j,cc d / dy_q + the part through G's column 2j + cc */
            if (proj) { /* B = w Q_(2j+cc)^T: B r = w (Q_(2j+cc) . r) */
                const V qr = V_FMA(Q[2 * j + cc][0], r[0], V_FMA(Q[2 * j + cc][1], r[1], V_MUL(Q[2 * j + cc][2], r[2])));
                for (int a = 0; a < 3; ++a)
                    o[a] = V_MUL(w[a], qr);
            } else {
                for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b)
                        B[a][b] = V_MUL(w[a], Q[2 * j + cc][b]);
                KF(samp_phi)(B, r, o);
            }
            for (int s = 0; s < 3; ++s)
                J[s][3 * q + cc] = V_SUB(V_MUL(uc[cc], j2[s]), o[s]);
        }
        for (int s = 0; s < 3; ++s)
            J[s][3 * q + 2] = j2[s];
    }
}

static void KF(samp_correct)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, double *out);

/* The held choices of the vector at k (NULL when the args hold none). */
static inline KF(samp_sel) *KF(samp_sel_load)(const trn_kernel_args *a, size_t k, KF(samp_sel) *s)
{
    if (!a->samp_keep)
        return NULL;
    s->keep = V_LOAD(a->samp_keep + k);
    s->hyst = V_SET1(a->samp_hyst);
    return s;
}

static inline void KF(samp_sel_store)(const trn_kernel_args *a, size_t k, const KF(samp_sel) *s)
{
    if (s && a->samp_out)
        V_STORE(a->samp_out + k, s->chosen);
}

static void KF(samp_residuals)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r)
{
    KF(samp_correct)(a, n, soa, ld, r, NULL);
}

/* The residuals r (3 arrays of length ld) and, when out is not NULL, the first-order
 * corrections: out (6 arrays of length ld) = u - Q^T r. */
static void KF(samp_correct)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, double *out)
{
    V p[TRN_K_NPARAM], y[TRN_K_ROWS], rr[3], d[6];
    KF(broadcast)(a, p);
    for (size_t k = 0; k < n; k += VL) {
        KF(pt) u;
        KF(load)(a, soa, ld, k, p, &u, y);
        KF(samp_sel) sel, *ps = KF(samp_sel_load)(a, k, &sel);
        KF(samp_eval)(p, a->collinear, y, &u, rr, NULL, out ? d : NULL, ps, 0);
        KF(samp_sel_store)(a, k, ps);
        for (int t = 0; t < 3; ++t)
            V_STORE(r + (size_t)t * ld + k, rr[t]);
        for (int i = 0; i < 3 && out; ++i) {
            V_STORE(out + (size_t)(2 * i) * ld + k, V_SUB(u.x[i], d[2 * i]));
            V_STORE(out + (size_t)(2 * i + 1) * ld + k, V_SUB(u.y[i], d[2 * i + 1]));
        }
    }
}

static void KF(samp_jacobian)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, double *J)
{
    V p[TRN_K_NPARAM], y[TRN_K_ROWS], rr[3], Jv[3][TRN_K_NPARAM];
    KF(broadcast)(a, p);
    for (size_t k = 0; k < n; k += VL) {
        KF(pt) u;
        KF(load)(a, soa, ld, k, p, &u, y);
        KF(samp_sel) sel, *ps = KF(samp_sel_load)(a, k, &sel);
        KF(samp_eval)(p, a->collinear, y, &u, rr, Jv, NULL, ps, 0);
        KF(samp_sel_store)(a, k, ps);
        for (int t = 0; t < 3; ++t) {
            V_STORE(r + (size_t)t * ld + k, rr[t]);
            for (int c = 0; c < TRN_K_NPARAM; ++c)
                V_STORE(J + ((size_t)t * TRN_K_NPARAM + (size_t)c) * ld + k, Jv[t][c]);
        }
    }
}

/* Fused normal equations of the Sampson residuals; a robust loss acts on the triplet's
 * whitened norm |r| (rotation-invariant), with one weight for its three residuals. The
 * dense 3 x 27 gradients of SNB vectors of triplets stay in L1 while the 3x3 tiles of
 * J^T W J are accumulated in registers over them. */
#define SNB 4
static void KF(samp_normal)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, const double *mask,
                            double *acc)
{
    V p[TRN_K_NPARAM], y[TRN_K_ROWS], E[SNB][3][TRN_K_NPARAM], WE[SNB][3][TRN_K_NPARAM], R[SNB][3];
    const V half = V_SET1(0.5), zero = V_SET1(0.0);
    double *cost = acc + (size_t)(TRN_K_NPACK + TRN_K_NPARAM) * VL;
    KF(broadcast)(a, p);
    for (size_t k0 = 0; k0 < n; k0 += (size_t)SNB * VL) {
        const size_t left = (n - k0) / VL;
        const int nv = left < SNB ? (int)left : SNB;
        V csum = zero;
        for (int v = 0; v < nv; ++v) {
            const size_t k = k0 + (size_t)v * VL;
            KF(pt) u;
            KF(load)(a, soa, ld, k, p, &u, y);
            KF(samp_sel) sel, *ps = KF(samp_sel_load)(a, k, &sel);
            KF(samp_eval)(p, a->collinear, y, &u, R[v], E[v], NULL, ps, 1);
            KF(samp_sel_store)(a, k, ps);
            const V mk = V_LOAD(mask + k);
            const V s2 = V_FMA(R[v][0], R[v][0], V_FMA(R[v][1], R[v][1], V_MUL(R[v][2], R[v][2])));
            V rho;
            const V wt = V_MUL(KF(loss)(a, V_SQRT(s2), &rho), mk);
            csum = V_FMA(mk, rho, csum);
            for (int t = 0; t < 3; ++t)
                for (int c = 0; c < TRN_K_NPARAM; ++c)
                    WE[v][t][c] = V_MUL(wt, E[v][t][c]);
        }
        V_STORE(cost, V_FMA(half, csum, V_LOAD(cost)));
        for (int c = 0; c < TRN_K_NPARAM; ++c) { /* J^T W r */
            V sum = zero;
            for (int v = 0; v < nv; ++v)
                sum = V_FMA(WE[v][0][c], R[v][0], V_FMA(WE[v][1][c], R[v][1], V_FMA(WE[v][2][c], R[v][2], sum)));
            double *b = acc + (size_t)(TRN_K_NPACK + c) * VL;
            V_STORE(b, V_ADD(sum, V_LOAD(b)));
        }
        for (int qa = 0; qa < TRN_K_ROWS; ++qa) /* J^T W J by 3x3 tiles of rows (qa <= qb) */
            for (int qb = qa; qb < TRN_K_ROWS; ++qb) {
                V c00 = zero, c01 = zero, c02 = zero, c10 = zero, c11 = zero, c12 = zero, c20 = zero, c21 = zero,
                  c22 = zero;
                for (int v = 0; v < nv; ++v)
                    for (int t = 0; t < 3; ++t) {
                        const V *w = WE[v][t] + 3 * qa, *e = E[v][t] + 3 * qb;
                        c00 = V_FMA(w[0], e[0], c00), c01 = V_FMA(w[0], e[1], c01), c02 = V_FMA(w[0], e[2], c02);
                        c10 = V_FMA(w[1], e[0], c10), c11 = V_FMA(w[1], e[1], c11), c12 = V_FMA(w[1], e[2], c12);
                        c20 = V_FMA(w[2], e[0], c20), c21 = V_FMA(w[2], e[1], c21), c22 = V_FMA(w[2], e[2], c22);
                    }
                const V cm[9] = {c00, c01, c02, c10, c11, c12, c20, c21, c22};
                for (int i = 0; i < 3; ++i)
                    for (int j = (qa == qb ? i : 0); j < 3; ++j) {
                        double *q = acc + (size_t)KF(pack)(3 * qa + i, 3 * qb + j) * VL;
                        V_STORE(q, V_ADD(cm[3 * i + j], V_LOAD(q)));
                    }
            }
    }
}
#undef SNB

/* ---------------------------------------------------------------- float32 residuals */

static inline W KF(fres2)(const W *p, W xi, W yi, int ma, int mb, W ca, W cb, W yma, W ymb)
{
    const W l0 = W_FMA(ca, p[3 * ma], W_MUL(cb, p[3 * mb]));
    const W l1 = W_FMA(ca, p[3 * ma + 1], W_MUL(cb, p[3 * mb + 1]));
    (void)xi, (void)yi;
    return W_MUL(W_FMA(ca, yma, W_MUL(cb, ymb)), W_RSQRT(W_FMA(l0, l0, W_MUL(l1, l1))));
}

static void KF(residuals_f32)(const trn_kernel_args *a, size_t n, const float *soa, size_t ld, float *r)
{
    W p[TRN_K_NPARAM], y[TRN_K_ROWS], x[3], yy[3];
    const W zero = W_SET1(0.0f);
    for (int i = 0; i < TRN_K_NPARAM; ++i)
        p[i] = W_SET1(a->prmf[i]);
    for (size_t k = 0; k < n; k += WL) {
        for (int i = 0; i < 3; ++i) {
            x[i] = W_LOAD(soa + (2 * i) * ld + k);
            yy[i] = W_LOAD(soa + (2 * i + 1) * ld + k);
        }
        for (int q = 0; q < TRN_K_ROWS; ++q)
            y[q] = W_FMA(p[3 * q], x[q / 3], W_FMA(p[3 * q + 1], yy[q / 3], p[3 * q + 2]));
        W res[TRN_K_MAXRES];
#define FR(t, i, ma, mb, CA, CB) res[t] = KF(fres2)(p, x[i], yy[i], ma, mb, CA, CB, y[ma], y[mb])
        if (!a->collinear) {
            FR(0, 0, 2, 1, y[4], W_SUB(zero, y[5]));
            FR(1, 0, 2, 0, y[7], W_SUB(zero, y[8]));
            FR(2, 1, 5, 3, y[6], W_SUB(zero, y[8]));
            FR(3, 1, 4, 5, y[2], W_SUB(zero, y[1]));
            FR(4, 2, 7, 8, y[2], W_SUB(zero, y[0]));
            FR(5, 2, 6, 8, y[5], W_SUB(zero, y[3]));
            if (a->nres > 6) {
                FR(6, 0, 0, 1, W_MUL(y[4], y[6]), W_SUB(zero, W_MUL(y[3], y[7])));
                FR(7, 1, 4, 3, W_MUL(y[0], y[6]), W_SUB(zero, W_MUL(y[1], y[7])));
                FR(8, 2, 6, 7, W_MUL(y[0], y[4]), W_SUB(zero, W_MUL(y[1], y[3])));
            }
        } else {
            FR(0, 0, 2, 1, y[4], W_SUB(zero, y[5]));
            FR(1, 0, 2, 1, y[7], W_SUB(zero, y[8]));
            FR(2, 1, 5, 4, y[7], W_SUB(zero, y[8]));
            FR(3, 1, 4, 5, y[2], W_SUB(zero, y[1]));
            FR(4, 2, 7, 8, y[2], W_SUB(zero, y[1]));
            FR(5, 2, 7, 8, y[5], W_SUB(zero, y[4]));
            if (a->nres > 6) {
                FR(6, 0, 1, 0, W_FMA(y[4], y[6], W_MUL(y[7], y[3])), W_SUB(zero, W_MUL(y[7], y[4])));
                FR(7, 0, 2, 0, W_FMA(y[5], y[6], W_MUL(y[8], y[3])), W_SUB(zero, W_MUL(y[8], y[5])));
                FR(8, 1, 4, 3, W_SUB(W_MUL(y[1], y[6]), W_MUL(y[7], y[0])), W_MUL(y[7], y[1]));
                FR(9, 1, 5, 3, W_SUB(W_MUL(y[2], y[6]), W_MUL(y[8], y[0])), W_MUL(y[8], y[2]));
                FR(10, 2, 6, 7, W_MUL(y[1], y[4]), W_SUB(W_MUL(y[1], y[3]), W_MUL(y[0], y[4])));
                FR(11, 2, 6, 8, W_MUL(y[2], y[5]), W_SUB(W_MUL(y[2], y[3]), W_MUL(y[0], y[5])));
            }
        }
#undef FR
        for (int t = 0; t < a->nres; ++t)
            W_STORE(r + (size_t)t * ld + k, res[t]);
    }
}

#define KSTR2(x) #x
#define KSTR(x) KSTR2(x)

const trn_kernel_table KCAT(trn_kernels, KSUFFIX) = {
    KSTR(KSUFFIX), VL, WL, KF(residuals), KF(jacobian), KF(normal), KF(residuals_f32),
    KF(samp_correct),
};
