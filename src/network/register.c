/* Homography registration (CDKS §3.3): one loop by Prop. 2 / Eq. 14, two loops' frames
 * by Eq. 15-16. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* H scaled to |det| = 1 (out may be H); TRN_ERR_DEGENERATE for a singular or non-finite H. */
static trn_status unit_det(const double H[16], double out[16])
{
    const double d = trn_la_det4(H);
    if (!(fabs(d) > 0.0) || !isfinite(d))
        return TRN_ERR_DEGENERATE;
    const double sc = pow(fabs(d), -0.25);
    for (int i = 0; i < 16; ++i)
        out[i] = H[i] * sc;
    return TRN_OK;
}

/* Adds wt ‖alpha X_a - H X_b‖² to the 4K x 4K quadratic form A (N = 4K, row-major): D = [alpha I
 * at a, -H at b]; D^T D blocks (a,a) alpha² I, (a,b) -alpha H, (b,a) -alpha H^T, (b,b) H^T H. */
static void add_link(double *A, size_t N, size_t a, size_t b, const double H[16], double wt, double alpha)
{
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            double hth = 0.0;
            for (int k = 0; k < 4; ++k)
                hth += H[4 * k + r] * H[4 * k + c];
            A[(4 * a + r) * N + 4 * a + c] += wt * (r == c ? alpha * alpha : 0.0);
            A[(4 * a + r) * N + 4 * b + c] += -wt * alpha * H[4 * r + c];
            A[(4 * b + r) * N + 4 * a + c] += -wt * alpha * H[4 * c + r];
            A[(4 * b + r) * N + 4 * b + c] += wt * hth;
        }
}

/* The K frames X (K x 16) of the quadratic form A (4K x 4K, overwritten): the four eigenvectors
 * of its smallest eigenvalues, frame v's rows 4v .. 4v + 3. */
static trn_status smallest_frames(double *A, size_t K, double *X)
{
    const size_t N = 4 * K;
    double *wv = malloc(N * sizeof(double)), *Z = malloc(N * 4 * sizeof(double));
    lapack_int *isuppz = malloc(2 * N * sizeof(lapack_int)), found = 0;
    trn_status st = wv && Z && isuppz ? TRN_OK : TRN_ERR_NO_MEMORY;
    if (st == TRN_OK &&
        (LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', (lapack_int)N, A, (lapack_int)N, 0.0, 0.0, 1, 4, 0.0, &found,
                        wv, Z, 4, isuppz) != 0 ||
         found != 4))
        st = TRN_ERR_LAPACK;
    for (size_t v = 0; v < K && st == TRN_OK; ++v)
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                X[16 * v + 4 * r + c] = Z[(4 * v + r) * 4 + c];
    free(wv), free(Z), free(isuppz);
    return st;
}

trn_status trn_net_register_loop(size_t T, const double *Hin, const double *sigma, int closed, double *X)
{
    const size_t links = closed ? T : T - 1, N = 4 * T;
    double *H = malloc(16 * T * sizeof(double));
    if (!H)
        return TRN_ERR_NO_MEMORY;
    for (size_t v = 0; v < links; ++v) /* |det| = 1: the loop's product is then about +-I */
        if (unit_det(Hin + 16 * v, H + 16 * v) != TRN_OK) {
            free(H);
            return TRN_ERR_DEGENERATE;
        }
    if (!closed) { /* the chain from the last node */
        static const double eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        memcpy(X + 16 * (T - 1), eye, sizeof eye);
        for (size_t v = T - 1; v-- > 0;)
            trn_la_matmul(4, 4, 4, H + 16 * v, X + 16 * (v + 1), X + 16 * v);
        free(H);
        return TRN_OK;
    }
    /* alpha = tr(prod H) / 4 */
    double Pr[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, tmp[16];
    for (size_t v = 0; v < T; ++v) {
        trn_la_matmul(4, 4, 4, Pr, H + 16 * v, tmp);
        memcpy(Pr, tmp, sizeof tmp);
    }
    const double alpha = 0.25 * (Pr[0] + Pr[5] + Pr[10] + Pr[15]);
    double *A = calloc(N * N, sizeof(double));
    trn_status st = A ? TRN_OK : TRN_ERR_NO_MEMORY;
    /* term v: ‖a X_v - H_v X_{v+1}‖² / max(sigma_v², sigma_{v+1}²), a = 1 except the last (alpha) */
    for (size_t v = 0; v < T && st == TRN_OK; ++v) {
        const size_t b = (v + 1) % T;
        add_link(A, N, v, b, H + 16 * v, 1.0 / fmax(sigma[v] * sigma[v], sigma[b] * sigma[b]),
                 v == T - 1 ? alpha : 1.0);
    }
    if (st == TRN_OK)
        st = smallest_frames(A, T, X);
    free(A), free(H);
    return st;
}

trn_status trn_net_register_pair(size_t k, size_t rows, const double *XA, const double *XB, const double *w,
                                double G[16])
{
    if (k == 0)
        return TRN_ERR_TOO_FEW_POINTS;
    if (rows < 1 || rows > 4)
        return TRN_ERR_INVALID_ARGUMENT;
    /* unknowns (vec G row-major, alpha_1..alpha_k); block v: w_v (alpha_v XA_v - XB_v G), 4 rows rows */
    const size_t e = 4 * rows, nr = e * k, cols = 16 + k;
    double *A = calloc((nr > cols ? nr : cols) * cols, sizeof(double)), *sv = malloc(cols * sizeof(double));
    double *vt = malloc(cols * cols * sizeof(double)), *superb = malloc(cols * sizeof(double));
    trn_status st = TRN_OK;
    if (!A || !sv || !vt || !superb) {
        st = TRN_ERR_NO_MEMORY;
        goto out;
    }
    for (size_t v = 0; v < k; ++v) {
        const double *a = XA + e * v, *b = XB + e * v;
        const double na = trn_norm(a, (int)e), nb = trn_norm(b, (int)e);
        if (!(na > 0.0) || !(nb > 0.0)) {
            st = TRN_ERR_DEGENERATE;
            goto out;
        }
        for (size_t r = 0; r < rows; ++r)
            for (int c = 0; c < 4; ++c) {
                double *row = A + (e * v + 4 * r + (size_t)c) * cols;
                row[16 + v] = w[v] * a[4 * r + (size_t)c] / na;
                for (int q = 0; q < 4; ++q)
                    row[4 * q + c] = -w[v] * b[4 * r + (size_t)q] / nb;
            }
    }
    /* (zero rows pad a system shorter than wide: the same null space) */
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', (lapack_int)(nr > cols ? nr : cols), (lapack_int)cols, A,
                       (lapack_int)cols, sv, NULL,
                       1, vt, (lapack_int)cols, superb) != 0) {
        st = TRN_ERR_LAPACK;
        goto out;
    }
    /* unique up to scale unless the shared frames do not pin G (a single node pins it) */
    if (!(sv[cols - 2] > 1e-9 * sv[0])) {
        st = TRN_ERR_DEGENERATE;
        goto out;
    }
    memcpy(G, vt + (cols - 1) * cols, 16 * sizeof(double));
    st = trn_normalize(G, 16, G) > 0.0 ? TRN_OK : TRN_ERR_DEGENERATE;
out:
    free(A), free(sv), free(vt), free(superb);
    return st;
}

trn_status trn_net_register_graph(size_t K, size_t E, const int *ends, const double *Hin, const double *w, double *X)
{
    const size_t N = 4 * K;
    double *H = malloc((16 * E + 1) * sizeof(double)), *Xc = calloc(16 * K + 1, sizeof(double));
    size_t *queue = malloc((K + 1) * sizeof(size_t));
    unsigned char *seen = calloc(K + 1, 1);
    double *A = calloc(N * N, sizeof(double));
    trn_status st = H && Xc && queue && seen && A ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t e = 0; e < E && st == TRN_OK; ++e) /* |det| = 1 */
        st = ends[2 * e] < 0 || ends[2 * e + 1] < 0 || (size_t)ends[2 * e] >= K || (size_t)ends[2 * e + 1] >= K
                 ? TRN_ERR_DEGENERATE
                 : unit_det(Hin + 16 * e, H + 16 * e);
    /* the frames chained along a breadth-first tree from frame 0: X_a ~ H X_b */
    size_t head = 0, tail = 0;
    if (st == TRN_OK && K > 0) {
        static const double eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        memcpy(Xc, eye, sizeof eye);
        seen[0] = 1, queue[tail++] = 0;
    }
    while (st == TRN_OK && head < tail) {
        const size_t f = queue[head++];
        for (size_t e = 0; e < E && st == TRN_OK; ++e) {
            const size_t a = (size_t)ends[2 * e], b = (size_t)ends[2 * e + 1];
            if ((a == f && !seen[b]) || (b == f && !seen[a])) {
                double Hi[16], *to = Xc + 16 * (a == f ? b : a);
                if (a == f) { /* X_b = H^-1 X_a */
                    if (trn_la_inverse(4, H + 16 * e, Hi) != 0) {
                        st = TRN_ERR_DEGENERATE;
                        break;
                    }
                    trn_la_matmul(4, 4, 4, Hi, Xc + 16 * a, to);
                } else {
                    trn_la_matmul(4, 4, 4, H + 16 * e, Xc + 16 * b, to);
                }
                trn_normalize(to, 16, to);
                const size_t nxt = a == f ? b : a;
                seen[nxt] = 1, queue[tail++] = nxt;
            }
        }
    }
    if (st == TRN_OK && tail < K)
        st = TRN_ERR_DISCONNECTED;
    /* each link signed to agree with the chained frames, then sum_e w_e ‖X_a - s_e H_e X_b‖² */
    for (size_t e = 0; e < E && st == TRN_OK; ++e) {
        const size_t a = (size_t)ends[2 * e], b = (size_t)ends[2 * e + 1];
        double *He = H + 16 * e, HX[16];
        trn_la_matmul(4, 4, 4, He, Xc + 16 * b, HX);
        double ip = 0.0;
        for (int i = 0; i < 16; ++i)
            ip += Xc[16 * a + (size_t)i] * HX[i];
        add_link(A, N, a, b, He, w[e], ip < 0.0 ? -1.0 : 1.0); /* ‖X_a - s H X_b‖ = ‖s X_a - H X_b‖ */
    }
    if (st == TRN_OK)
        st = smallest_frames(A, K, X);
    free(H), free(Xc), free(queue), free(seen), free(A);
    return st;
}
