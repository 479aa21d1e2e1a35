/* Loop constraints of a loop of triplets (CDKS Eq. 7-8) and their gradients. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void mul4(const double *a, const double *b, double *c)
{
    trn_la_matmul(4, 4, 4, a, b, c);
}

/* The 15 entries of a 16-vector kept as constraints: off-diagonal row by row, then the
 * diagonal entries 0, 1, 2. */
static void pick15(const double *q, double *f)
{
    int k = 0;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (r != c)
                f[k++] = q[4 * r + c];
    for (int d = 0; d < 3; ++d)
        f[k++] = q[5 * d];
}

typedef struct loop_work {
    double *H;      /* n x 16, scaled to unit Frobenius norm */
    double *dH;     /* n x 64, scaled likewise */
    double *prefix; /* (n+1) x 16: prefix[v] = H_0 .. H_{v-1} */
    double *suffix; /* (n+1) x 16: suffix[v] = H_v .. H_{n-1} */
} loop_work;

static trn_status loop_products(size_t n, const double *F, const double *gamma, int with_grad, loop_work *w)
{
    for (size_t v = 0; v < n; ++v) {
        const size_t next = (v + 1) % n;
        const trn_status st = trn_triplet_homography(F + 9 * v, gamma + 4 * next, w->H + 16 * v,
                                                     with_grad ? w->dH + 64 * v : NULL);
        if (st != TRN_OK)
            return st;
        const double s = trn_norm(w->H + 16 * v, 16);
        if (!(s > 0.0))
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 16; ++i)
            w->H[16 * v + i] /= s;
        if (with_grad)
            for (int i = 0; i < 64; ++i)
                w->dH[64 * v + i] /= s;
    }
    static const double I[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    memcpy(w->prefix, I, sizeof I);
    for (size_t v = 0; v < n; ++v)
        mul4(w->prefix + 16 * v, w->H + 16 * v, w->prefix + 16 * (v + 1));
    memcpy(w->suffix + 16 * n, I, sizeof I);
    for (size_t v = n; v-- > 0;)
        mul4(w->H + 16 * v, w->suffix + 16 * (v + 1), w->suffix + 16 * v);
    return TRN_OK;
}

static trn_status loop_evaluate(size_t n, const double *F, const double *gamma, double f[15], double *grad,
                                double *closure)
{
    if (!F || !gamma)
        return TRN_ERR_NULL_POINTER;
    if (n < 2)
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_all_finite(F, 9 * n) || !trn_all_finite(gamma, 4 * n))
        return TRN_ERR_NONFINITE;
    loop_work w;
    double *buf = malloc((16 * n + 64 * n + 32 * (n + 1)) * sizeof(double));
    if (!buf)
        return TRN_ERR_NO_MEMORY;
    w.H = buf;
    w.dH = buf + 16 * n;
    w.prefix = w.dH + 64 * n;
    w.suffix = w.prefix + 16 * (n + 1);
    trn_status st = loop_products(n, F, gamma, grad != NULL, &w);
    if (st != TRN_OK) {
        free(buf);
        return st;
    }
    const double *P = w.prefix + 16 * n;
    const double tau = 0.25 * (P[0] + P[5] + P[10] + P[15]);
    if (!(fabs(tau) > 1e-12 * trn_norm(P, 16))) {
        free(buf);
        return TRN_ERR_DEGENERATE;
    }
    double q[16];
    for (int i = 0; i < 16; ++i)
        q[i] = P[i] / tau - ((i % 5) == 0 ? 1.0 : 0.0);
    if (f)
        pick15(q, f);
    if (closure)
        *closure = trn_norm(q, 16);
    if (grad) {
        /* d(P/tau) = dP / tau - P dtau / tau², dtau = tr(dP) / 4; gamma of node v+1 enters H_v */
        const size_t cols = 4 * n;
        for (size_t v = 0; v < n; ++v) {
            const size_t node = (v + 1) % n;
            for (int a = 0; a < 4; ++a) {
                double t1[16], dP[16], dq[16], g15[15];
                mul4(w.prefix + 16 * v, w.dH + 64 * v + 16 * a, t1);
                mul4(t1, w.suffix + 16 * (v + 1), dP);
                const double dtau = 0.25 * (dP[0] + dP[5] + dP[10] + dP[15]);
                for (int i = 0; i < 16; ++i)
                    dq[i] = dP[i] / tau - P[i] * dtau / (tau * tau);
                pick15(dq, g15);
                for (int r = 0; r < 15; ++r)
                    grad[r * cols + 4 * node + (size_t)a] = g15[r];
            }
        }
    }
    free(buf);
    return TRN_OK;
}

trn_status trn_loop_constraints(size_t n, const double *F, const double *gamma, double f[15], double *grad)
{
    if (!f)
        return TRN_ERR_NULL_POINTER;
    return loop_evaluate(n, F, gamma, f, grad, NULL);
}

trn_status trn_loop_closure_error(size_t n, const double *F, const double *gamma, double *error)
{
    if (!error)
        return TRN_ERR_NULL_POINTER;
    return loop_evaluate(n, F, gamma, NULL, NULL, error);
}
