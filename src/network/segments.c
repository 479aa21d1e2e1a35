/* Large problems by overlapping clusters of views (docs/network.md, "At scale"). The ring
 * pipeline as one (sequence.c) stops scaling past a hundred-odd views: Algorithm 1's
 * iterations grow like the square of the views, its four-node systems become degenerate on a
 * turntable's coplanar centres, and registration drifts further than the final bundle
 * adjustment undoes; the graph pipeline's registration along a spanning tree drifts the same
 * way. Here the views are cut into K clusters that overlap: for a ring, segments of L
 * consecutive views (a new one every L / 2, the last wrapping onto the first; on every d-th
 * view when consecutive views are too close); for a graph, balls of L views around seeds
 * taken in breadth-first order. Each cluster is calibrated alone (a ring's segment as an open
 * sequence by sequence.c, a graph's ball by the graph pipeline) and bundle adjusted to its
 * minimum, all in parallel; two clusters sharing cameras are related by the change of frame
 * those cameras give (Eq. 15-16 on cameras); the K frames are registered all at once (Prop. 2 /
 * Eq. 14 around a ring, its generalisation to the graph of clusters otherwise: the loops'
 * errors spread over their links); each view's camera is Eq. 18 over the clusters that hold
 * it, a view in none resected; then the pipeline's finish (wrong matches, the bundle
 * adjustment of everything). */
#include "network/internal.h"
#include "common/blas_threads.h"
#include "common/linalg.h"
#include "common/parallel.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct segs segs;
/* Calibrates cluster k from its tracks sub (ns x size x 2, its views in order) into C
 * (size x 12 pixel cameras; zero for a view it leaves out); rep for sigma and iterations. */
typedef trn_status (*cluster_fn)(const segs *g, size_t k, size_t ns, const double *sub, double *C,
                                 trn_network_report *rep);

struct segs {
    size_t m, n, K;
    size_t capK, capN;     /* room for so many clusters and entries */
    const double *tracks;
    size_t *first, *views; /* K + 1; cluster k's views: views[first[k] .. first[k + 1]) */
    double *C;             /* first[K] x 12: each cluster's pixel cameras, then normalised and whitened */
    double *sigma;         /* K: each cluster's RMSE after its BA (px) */
    int *iterations;       /* K: its BA's iterations */
    trn_status *status;    /* K */
    unsigned char *inner;  /* first[K] (NULL: all): 1 where the view is in the inner half of its cluster;
                              a view's camera comes from those entries when it has any */
    cluster_fn calibrate;
    const void *options;   /* the calibrate function's */
    int final_ba;          /* its bundle adjustments' iterations at most */
    int finish_ba;         /* the final bundle adjustment's (the caller's final_ba) */
};

static size_t cluster_size(const segs *g, size_t k)
{
    return g->first[k + 1] - g->first[k];
}

/* The tracks two or more of the L views vk see (one pass over the tracks): their indices
 * into keep (NULL: counted only), their count returned. */
static size_t cluster_rows(size_t m, size_t n, const double *tracks, const size_t *vk, size_t L, size_t *keep)
{
    size_t ns = 0;
    for (size_t t = 0; t < n; ++t) {
        int seen = 0;
        for (size_t i = 0; i < L && seen < 2; ++i)
            seen += trn_net_seen(tracks + 2 * (t * m + vk[i]));
        if (seen >= 2 && keep)
            keep[ns] = t;
        ns += seen >= 2;
    }
    return ns;
}

/* Rows keep[0 .. ns) of the tracks, restricted to the L views vk, into sub (ns x L x 2). */
static void cluster_copy(size_t m, const double *tracks, const size_t *vk, size_t L, const size_t *keep, size_t ns,
                         double *sub)
{
    for (size_t r = 0; r < ns; ++r)
        for (size_t i = 0; i < L; ++i)
            memcpy(sub + 2 * (r * L + i), tracks + 2 * (keep[r] * m + vk[i]), 2 * sizeof(double));
}

/* Cluster k: its tracks (seen by two or more of its views), calibrated by g->calibrate. */
static void calibrate_cluster(void *ctx, size_t k)
{
    segs *g = (segs *)ctx;
    const size_t m = g->m, n = g->n, L = cluster_size(g, k), *vk = g->views + g->first[k];
    size_t *keep = malloc((n + 1) * sizeof(size_t)), ns = 0;
    if (keep)
        ns = cluster_rows(m, n, g->tracks, vk, L, keep);
    double *sub = keep ? malloc((2 * ns * L + 1) * sizeof(double)) : NULL;
    if (!sub) {
        free(keep);
        g->status[k] = TRN_ERR_NO_MEMORY;
        return;
    }
    cluster_copy(m, g->tracks, vk, L, keep, ns, sub);
    free(keep);
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    g->status[k] = g->calibrate(g, k, ns, sub, g->C + 12 * g->first[k], &rep);
    g->sigma[k] = rep.rmse_ba > 0.0 ? rep.rmse_ba : 1.0;
    g->iterations[k] = rep.ba_iterations;
    free(sub);
}

/* calibrate_cluster on cluster 1 + k (cluster 0 is calibrated first: a ring's stride) */
static void calibrate_later_cluster(void *ctx, size_t k)
{
    calibrate_cluster(ctx, k + 1);
}

/* Cluster k's cameras in the views' normalised coordinates (S), each of unit norm (zero ones
 * left out), then its frame whitened (C W with W = V diag(1/s) from the SVD of the stacked
 * cameras) so that the changes of frame are measured in a frame of balanced scale. */
static trn_status normalise_cluster(segs *g, size_t k, const double *S)
{
    const size_t L = cluster_size(g, k), *vk = g->views + g->first[k];
    double *C = g->C + 12 * g->first[k], Pn[12];
    double *A = malloc((12 * L + 16) * sizeof(double)), s[4], vt[16], superb[3];
    if (!A)
        return TRN_ERR_NO_MEMORY;
    size_t used = 0;
    for (size_t i = 0; i < L; ++i) {
        if (!(trn_max_abs(C + 12 * i, 12) > 0.0))
            continue;
        trn_la_matmul(3, 3, 4, S + 9 * vk[i], C + 12 * i, Pn);
        if (!(trn_normalize(Pn, 12, C + 12 * i) > 0.0)) {
            free(A);
            return TRN_ERR_DEGENERATE;
        }
        memcpy(A + 12 * used++, C + 12 * i, 12 * sizeof(double));
    }
    const lapack_int info = used < 2 ? -1 : LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', (lapack_int)(3 * used), 4, A,
                                                           4, s, NULL, 1, vt, 4, superb);
    free(A);
    if (used < 2)
        return TRN_ERR_DEGENERATE;
    if (info != 0)
        return TRN_ERR_LAPACK;
    if (!(s[3] > 1e-12 * s[0]))
        return TRN_ERR_DEGENERATE;
    double W[16];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            W[4 * r + c] = vt[4 * c + r] / s[c];
    for (size_t i = 0; i < L; ++i) {
        if (!(trn_max_abs(C + 12 * i, 12) > 0.0))
            continue;
        trn_la_matmul(3, 4, 4, C + 12 * i, W, Pn);
        trn_normalize(Pn, 12, C + 12 * i);
    }
    return TRN_OK;
}

/* The views clusters a and b both calibrated: *count of them, their entries in ia, ib. */
static size_t shared_views(const segs *g, size_t a, size_t b, size_t *ia, size_t *ib)
{
    size_t k = 0;
    for (size_t i = g->first[a]; i < g->first[a + 1]; ++i) {
        if (!(trn_max_abs(g->C + 12 * i, 12) > 0.0))
            continue;
        for (size_t j = g->first[b]; j < g->first[b + 1]; ++j)
            if (g->views[j] == g->views[i] && trn_max_abs(g->C + 12 * j, 12) > 0.0) {
                ia[k] = i, ib[k] = j, ++k;
                break;
            }
    }
    return k;
}

/* The change of frame H with C_a H ~ C_b on the views clusters a and b share (Eq. 15-16 on
 * cameras; *shared of them, when not NULL); TRN_ERR_TOO_FEW_POINTS below `least` shared cameras. */
static trn_status link_clusters(const segs *g, size_t a, size_t b, size_t least, double H[16], size_t *shared)
{
    const size_t L = cluster_size(g, a);
    size_t *ia = malloc(2 * (L + 1) * sizeof(size_t)), *ib = ia ? ia + L + 1 : NULL;
    double *XA = malloc((24 * L + 1) * sizeof(double)), *XB = XA ? XA + 12 * L : NULL;
    double *w = malloc((L + 1) * sizeof(double));
    trn_status st = ia && XA && w ? TRN_OK : TRN_ERR_NO_MEMORY;
    const size_t k = st == TRN_OK ? shared_views(g, a, b, ia, ib) : 0;
    if (shared)
        *shared = k;
    if (st == TRN_OK && (k < least || k < 2))
        st = TRN_ERR_TOO_FEW_POINTS;
    for (size_t j = 0; j < k && st == TRN_OK; ++j) {
        memcpy(XA + 12 * j, g->C + 12 * ib[j], 12 * sizeof(double));
        memcpy(XB + 12 * j, g->C + 12 * ia[j], 12 * sizeof(double));
        w[j] = 1.0;
    }
    if (st == TRN_OK)
        st = trn_net_register_pair(k, 3, XA, XB, w, H);
    free(ia), free(XA), free(w);
    return st;
}

/* Eq. 18 for every view over the clusters that hold it, in the registered frames X; the views
 * in none get zero cameras. */
static trn_status view_cameras(const segs *g, const double *X, double *Pn)
{
    const size_t m = g->m, N = g->first[g->K];
    size_t *count = calloc(m + 1, sizeof(size_t)), *at = malloc((m + 1) * sizeof(size_t));
    unsigned char *has_inner = calloc(m + 1, 1);
    double *Q = malloc((12 * N + 1) * sizeof(double)), *w = malloc((N + 1) * sizeof(double));
    trn_status st = count && at && has_inner && Q && w ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t i = 0; i < N && st == TRN_OK; ++i)
        if (trn_max_abs(g->C + 12 * i, 12) > 0.0)
            has_inner[g->views[i]] |= !g->inner || g->inner[i];
    for (size_t i = 0; i < N && st == TRN_OK; ++i)
        count[g->views[i]] += trn_max_abs(g->C + 12 * i, 12) > 0.0;
    for (size_t v = 0, acc = 0; v < m && st == TRN_OK; ++v)
        at[v] = acc, acc += count[v], count[v] = 0;
    for (size_t k = 0; k < g->K && st == TRN_OK; ++k)
        for (size_t i = g->first[k]; i < g->first[k + 1] && st == TRN_OK; ++i) {
            const size_t v = g->views[i];
            if (!(trn_max_abs(g->C + 12 * i, 12) > 0.0) || (has_inner[v] && g->inner && !g->inner[i]))
                continue; /* a view's estimates from the clusters it is inner to, when there are */
            const size_t e = at[v] + count[v]++;
            trn_la_matmul(3, 4, 4, g->C + 12 * i, X + 16 * k, Q + 12 * e);
            if (!(trn_normalize(Q + 12 * e, 12, Q + 12 * e) > 0.0))
                st = TRN_ERR_DEGENERATE;
            w[e] = 1.0 / g->sigma[k];
        }
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        if (count[v])
            st = trn_net_camera_from_estimates((int)count[v], Q + 12 * at[v], w + at[v], Pn + 12 * v);
        else
            memset(Pn + 12 * v, 0, 12 * sizeof(double)); /* resected later */
    }
    free(count), free(at), free(has_inner), free(Q), free(w);
    return st;
}

static size_t group_root(size_t *root, size_t a)
{
    while (root[a] != a) {
        root[a] = root[root[a]]; /* halving */
        a = root[a];
    }
    return a;
}

/* 1 when the links of `least` shared cameras or more (ends, shared: E) join all K clusters. */
static int links_join(size_t K, size_t E, const int *ends, const size_t *shared, size_t least)
{
    size_t *root = malloc((K + 1) * sizeof(size_t)), groups = K;
    if (!root)
        return 0;
    for (size_t c = 0; c < K; ++c)
        root[c] = c;
    for (size_t e = 0; e < E; ++e) {
        if (shared[e] < least)
            continue;
        const size_t a = group_root(root, (size_t)ends[2 * e]), b = group_root(root, (size_t)ends[2 * e + 1]);
        if (a != b)
            root[a] = b, --groups;
    }
    free(root);
    return groups == 1;
}

/* Link e (its ends, change of frame and weight) moved to place k <= e of the arrays. */
static void move_link(int *ends, double *H, double *w, size_t k, size_t e)
{
    memmove(ends + 2 * k, ends + 2 * e, 2 * sizeof(int));
    memmove(H + 16 * k, H + 16 * e, 16 * sizeof(double));
    w[k] = w[e];
}

/* The registration of the clusters' frames X (K x 16). A ring (ring = 1: cluster k overlaps
 * k + 1 mod K): Prop. 2 / Eq. 14 on the K links. Otherwise every pair of clusters sharing at
 * least 3 cameras is a link (2, when those of 3 do not join every cluster), and the frames are
 * trn_net_register_graph's. */
static trn_status register_clusters(const segs *g, int ring, double *X)
{
    const size_t K = g->K;
    if (ring) {
        double *H = malloc(16 * K * sizeof(double));
        trn_status st = H ? TRN_OK : TRN_ERR_NO_MEMORY;
        for (size_t k = 0; k < K && st == TRN_OK; ++k)
            st = link_clusters(g, k, (k + 1) % K, 2, H + 16 * k, NULL);
        if (st == TRN_OK)
            st = trn_net_register_loop(K, H, g->sigma, 1, X);
        free(H);
        return st;
    }
    size_t cap = 4 * K, E = 0;
    int *ends = malloc(2 * cap * sizeof(int));
    double *H = malloc(16 * cap * sizeof(double)), *w = malloc(cap * sizeof(double));
    size_t *shared = malloc(cap * sizeof(size_t));
    trn_status st = ends && H && w && shared ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t a = 0; a < K && st == TRN_OK; ++a)
        for (size_t b = a + 1; b < K && st == TRN_OK; ++b) {
            if (E == cap) {
                cap *= 2;
                int *e2 = realloc(ends, 2 * cap * sizeof(int));
                double *h2 = e2 ? realloc(H, 16 * cap * sizeof(double)) : NULL;
                double *w2 = h2 ? realloc(w, cap * sizeof(double)) : NULL;
                size_t *s2 = w2 ? realloc(shared, cap * sizeof(size_t)) : NULL;
                if (e2)
                    ends = e2;
                if (h2)
                    H = h2;
                if (w2)
                    w = w2;
                if (s2)
                    shared = s2;
                if (!s2) {
                    st = TRN_ERR_NO_MEMORY;
                    break;
                }
            }
            const trn_status sl = link_clusters(g, a, b, 2, H + 16 * E, shared + E);
            if (sl == TRN_ERR_TOO_FEW_POINTS || sl == TRN_ERR_DEGENERATE)
                continue;
            st = sl;
            if (st == TRN_OK) {
                ends[2 * E] = (int)a, ends[2 * E + 1] = (int)b;
                w[E] = 1.0 / fmax(g->sigma[a] * g->sigma[a], g->sigma[b] * g->sigma[b]);
                ++E;
            }
        }
    /* links of 3 shared cameras or more; those of 2 only when the others do not join every
     * cluster (balls of a grid of 500 views: 13 clusters shared 2 calibrated views at most with
     * the other 164, and the graph went whole, in more than 400 s) */
    if (st == TRN_OK && links_join(K, E, ends, shared, 3)) {
        size_t kept = 0;
        for (size_t e = 0; e < E; ++e)
            if (shared[e] >= 3)
                move_link(ends, H, w, kept++, e);
        E = kept;
    }
    free(shared);
    if (st == TRN_OK)
        st = trn_net_register_graph(K, E, ends, H, w, X);
    /* a link that disagrees with the registration (a cluster at a wrong minimum for some of its
     * cameras: measured at 500 views, 35 px before BA) is dropped, and the rest registered
     * again: twice at most, each time the links off by more than 5x the median */
    double *r = st == TRN_OK ? malloc((E + 1) * sizeof(double)) : NULL, *sorted = r ? malloc((E + 1) * sizeof(double)) : NULL;
    for (int round = 0; round < 2 && st == TRN_OK && r && sorted && E > 0; ++round) {
        for (size_t e = 0; e < E; ++e) {
            double HX[16], xa[16] = {0};
            trn_la_matmul(4, 4, 4, H + 16 * e, X + 16 * (size_t)ends[2 * e + 1], HX);
            trn_normalize(HX, 16, HX);
            trn_normalize(X + 16 * (size_t)ends[2 * e], 16, xa);
            double dp = 0.0, dm = 0.0;
            for (int i = 0; i < 16; ++i)
                dp += (xa[i] - HX[i]) * (xa[i] - HX[i]), dm += (xa[i] + HX[i]) * (xa[i] + HX[i]);
            sorted[e] = r[e] = sqrt(fmin(dp, dm));
        }
        const double limit = fmax(5.0 * trn_median(sorted, E), 1e-6);
        size_t kept = 0;
        for (size_t e = 0; e < E; ++e)
            if (r[e] <= limit)
                move_link(ends, H, w, kept++, e);
        if (kept == E)
            break;
        double *X2 = malloc(16 * K * sizeof(double));
        const trn_status s2 = X2 ? trn_net_register_graph(K, kept, ends, H, w, X2) : TRN_ERR_NO_MEMORY;
        if (s2 == TRN_OK)
            memcpy(X, X2, 16 * K * sizeof(double)), E = kept;
        free(X2);
        if (s2 != TRN_OK) /* the rest does not join every cluster: keep what all of them gave */
            break;
    }
    free(r), free(sorted);
    free(ends), free(H), free(w);
    return st;
}

/* The views without a camera (between a ring's stride, or in no cluster of a graph) that see
 * points: each resected from the points the other cameras triangulate (DLT on the normalised coordinates u: 2 rows per point, the null vector of the
 * 12 x 12 triangle of its rows folded by Givens: the normal matrix squared their condition,
 * s_min / s_max down to 7e-14 on a ring of close views), refitted once on the points within 3 times the median residual
 * (wrong matches). TRN_ERR_TOO_FEW_POINTS for a view with fewer than 6 such points. */
static trn_status resect_between(const segs *g, const double *u, double *Pn)
{
    const size_t m = g->m, n = g->n;
    double *X = calloc(4 * n + 1, sizeof(double));
    double *res = malloc((n + 1) * sizeof(double)), *sorted = malloc((n + 1) * sizeof(double));
    char *ok = calloc(n + 1, 1);
    trn_status st = X && res && sorted && ok ? TRN_OK : TRN_ERR_NO_MEMORY;
    unsigned char *todo = calloc(m + 1, 1);
    if (!todo)
        st = TRN_ERR_NO_MEMORY;
    for (size_t v = 0; v < m && st == TRN_OK; ++v)
        todo[v] = !(trn_max_abs(Pn + 12 * v, 12) > 0.0);
    for (size_t t = 0; t < n && st == TRN_OK; ++t) /* the views to resect have zero cameras: not used */
        ok[t] = trn_net_triangulate(m, u + 2 * t * m, Pn, X + 4 * t) >= 2;
    /* each view to resect, its triangulated tracks (one pass over the tracks in memory order:
       a pass per view strode n x m x 2 doubles, 1.2 of the 1.9 s of a 1000-view ring's registration) */
    size_t *first = calloc(m + 2, sizeof(size_t)), *seen = NULL;
    if (st == TRN_OK && !first)
        st = TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < n && st == TRN_OK; ++t)
        for (size_t v = 0; v < m && ok[t]; ++v)
            first[v + 2] += todo[v] && trn_net_seen(u + 2 * (t * m + v));
    for (size_t v = 0; v < m && st == TRN_OK; ++v)
        first[v + 2] += first[v + 1];
    if (st == TRN_OK && !(seen = malloc((first[m + 1] + 1) * sizeof(size_t))))
        st = TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < n && st == TRN_OK; ++t)
        for (size_t v = 0; v < m && ok[t]; ++v)
            if (todo[v] && trn_net_seen(u + 2 * (t * m + v)))
                seen[first[v + 1]++] = t; /* first[v] .. first[v + 1]: view v's, ascending */
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        if (!todo[v])
            continue;
        double limit = INFINITY, P[12];
        for (int pass = 0; pass < 2 && st == TRN_OK; ++pass) {
            double R[144] = {0}; /* the DLT rows folded by Givens (trn_la_qr_add_row) */
            size_t count = 0;
            for (size_t i = first[v]; i < first[v + 1]; ++i) {
                const size_t t = seen[i];
                const double *x = u + 2 * (t * m + v), *Xt = X + 4 * t;
                if (pass > 0 && !(res[t] <= limit))
                    continue;
                double r[2][12] = {{0}};
                for (int k = 0; k < 4; ++k) {
                    r[0][k] = Xt[k], r[0][8 + k] = -x[0] * Xt[k];
                    r[1][4 + k] = Xt[k], r[1][8 + k] = -x[1] * Xt[k];
                }
                trn_la_qr_add_row(12, R, r[0]);
                trn_la_qr_add_row(12, R, r[1]);
                ++count;
            }
            double ratio;
            if (count < 6) {
                st = TRN_ERR_TOO_FEW_POINTS;
                break;
            }
            if (trn_la_null_vector(12, 12, R, P, &ratio) != 0) {
                st = TRN_ERR_LAPACK;
                break;
            }
            size_t k = 0; /* residuals (normalised image units) of the view's points */
            for (size_t i = first[v]; i < first[v + 1]; ++i) {
                const size_t t = seen[i];
                const double *x = u + 2 * (t * m + v), *Xt = X + 4 * t;
                res[t] = INFINITY;
                double p[3];
                trn_la_matmul(3, 4, 1, P, Xt, p);
                if (p[2] != 0.0)
                    res[t] = hypot(p[0] / p[2] - x[0], p[1] / p[2] - x[1]);
                sorted[k++] = res[t];
            }
            limit = 3.0 * trn_median(sorted, k);
        }
        memcpy(Pn + 12 * v, P, sizeof P);
    }
    free(X), free(res), free(sorted), free(ok), free(todo), free(first), free(seen);
    return st;
}

/* The clusters, once calibrated: normalised, linked, registered, the views' cameras
 * (normalised Pn, pixels P; the views in no cluster resected), then the finish. */
static trn_status register_and_finish(segs *g, int ring, double outlier_threshold, trn_network_report *rep,
                                      double *Pout)
{
    const size_t m = g->m, n = g->n, K = g->K;
    double *S = malloc(9 * m * sizeof(double)), *u = malloc((2 * n * m + 1) * sizeof(double));
    double *X = malloc(16 * K * sizeof(double)), *Pn = malloc(12 * m * sizeof(double));
    trn_status st = S && u && X && Pn ? TRN_OK : TRN_ERR_NO_MEMORY;
    const double t0 = trn_net_seconds();
    if (st == TRN_OK)
        st = trn_net_normalise_views(m, n, g->tracks, S, u, !ring);
    for (size_t k = 0; k < K && st == TRN_OK; ++k)
        st = normalise_cluster(g, k, S);
    if (st == TRN_OK)
        st = register_clusters(g, ring, X);
    if (st == TRN_OK)
        st = view_cameras(g, X, Pn);
    int missing = 0;
    for (size_t v = 0; v < m && st == TRN_OK; ++v)
        missing |= !(trn_max_abs(Pn + 12 * v, 12) > 0.0);
    if (st == TRN_OK && missing)
        st = resect_between(g, u, Pn);
    if (st == TRN_OK) {
        for (size_t v = 0; v < m; ++v)
            trn_net_camera_to_pixels(S + 9 * v, Pn + 12 * v, Pout + 12 * v);
        if (!trn_all_finite(Pout, 12 * (int)m))
            st = TRN_ERR_DEGENERATE;
    }
    rep->seconds_registration = trn_net_seconds() - t0;
    /* a graph's clusters register some views a few px off (measured at 500 views: 2.6 px RMSE,
     * a view 92% beyond the removal's 4 px): adjusted on every observation first, the removal
     * then made from the adjusted cameras */
    if (st == TRN_OK && !ring && g->finish_ba > 0 && outlier_threshold > 0.0) {
        trn_network_ba_report br;
        st = trn_network_bundle_adjust(m, n, g->tracks, Pout, NULL, g->finish_ba, &br);
        for (size_t v = 0; v < m && st == TRN_OK; ++v)
            trn_la_matmul(3, 3, 4, S + 9 * v, Pout + 12 * v, Pn + 12 * v);
        if (st == TRN_OK)
            rep->adjusted_first = 1, rep->ba_iterations = br.iterations;
    }
    if (st == TRN_OK)
        st = trn_net_finish(m, n, g->tracks, u, S, Pn, Pout, g->finish_ba, outlier_threshold, rep);
    free(S), free(u), free(X), free(Pn);
    return st;
}

static void segs_free(segs *g)
{
    free(g->first), free(g->views), free(g->C), free(g->sigma), free(g->iterations), free(g->status), free(g->inner);
}

/* Room for K clusters of N views in all. */
static trn_status segs_alloc(segs *g, size_t K, size_t N)
{
    g->K = K, g->capK = K, g->capN = N;
    g->first = calloc(K + 1, sizeof(size_t));
    g->views = malloc((N + 1) * sizeof(size_t));
    g->C = calloc(12 * N + 1, sizeof(double));
    g->sigma = malloc((K + 1) * sizeof(double));
    g->iterations = calloc(K + 1, sizeof(int));
    g->status = malloc((K + 1) * sizeof(trn_status));
    return g->first && g->views && g->C && g->sigma && g->iterations && g->status ? TRN_OK : TRN_ERR_NO_MEMORY;
}

/* ------------------------------------------------------------------- a ring's segments */

/* A segment as an open sequence (sequence.c), bundle adjusted to its minimum. */
static trn_status ring_segment(const segs *g, size_t k, size_t ns, const double *sub, double *C,
                               trn_network_report *rep)
{
    trn_network_options oo = *(const trn_network_options *)g->options;
    oo.closed = 0;
    oo.final_ba = g->final_ba;
    return trn_net_calibrate_ordered(oo, cluster_size(g, k), ns, sub, C, rep);
}

/* The ring's segments on every d-th view: M views 0, d, ..., (M - 1) d; segments of L of them,
 * a new one every L / 2. 0 when the ring is too short for three segments. */
static int ring_layout(segs *g, size_t d, size_t views)
{
    const size_t M = (g->m + d - 1) / d, L = views < M / 2 ? views : M / 2, step = L / 2;
    const size_t K = step ? (M + step - 1) / step : 0;
    if (L < 4 || K < 3 || K > g->capK || K * L > g->capN)
        return 0;
    for (size_t k = 0; k < K; ++k) {
        g->first[k] = k * L;
        for (size_t i = 0; i < L; ++i)
            g->views[k * L + i] = d * ((k * step + i) % M);
    }
    g->first[K] = K * L;
    memset(g->C, 0, 12 * K * L * sizeof(double));
    g->K = K;
    return 1;
}

trn_status trn_net_calibrate_segments(const trn_network_options *o, size_t m, size_t n, const double *tracks,
                                      double *P, trn_network_report *report)
{
    segs g;
    memset(&g, 0, sizeof g);
    g.m = m, g.n = n, g.tracks = tracks, g.calibrate = ring_segment, g.options = o;
    g.final_ba = o->final_ba > TRN_NETWORK_SEGMENT_BA_ITERATIONS ? o->final_ba : TRN_NETWORK_SEGMENT_BA_ITERATIONS;
    g.finish_ba = o->final_ba;
    const size_t L = (size_t)o->segment_views, Kmax = 2 * m / (L / 2 ? L / 2 : 1) + 8;
    double *Pout = malloc(12 * m * sizeof(double));
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    trn_status st = segs_alloc(&g, Kmax, Kmax * L) == TRN_OK && Pout ? TRN_OK : TRN_ERR_NO_MEMORY;
    if (st == TRN_OK && !ring_layout(&g, 1, L)) {
        segs_free(&g), free(Pout);
        return trn_net_calibrate_ordered(*o, m, n, tracks, P, report);
    }
    const double t0 = trn_net_seconds();
    /* the stride: the first that calibrates segment 0 (views too close together make its
     * triplets degenerate: a 1000-view turntable needs 2) */
    size_t d = 1;
    int laid = st == TRN_OK;
    for (; st == TRN_OK && d <= TRN_NETWORK_MAX_STRIDE; ++d) {
        if (!(laid = ring_layout(&g, d, L)))
            break;
        calibrate_cluster(&g, 0);
        rep.segment_ba_iterations += g.iterations[0];
        if (g.status[0] == TRN_ERR_NO_MEMORY)
            st = TRN_ERR_NO_MEMORY;
        if (g.status[0] == TRN_OK)
            break;
    }
    if (st == TRN_OK && (d > TRN_NETWORK_MAX_STRIDE || !laid))
        rep.segments_failed = 1;
    if (st == TRN_OK && !rep.segments_failed) {
        g.iterations[0] = 0; /* counted */
        trn_parallel_for(g.K - 1, o->threads, calibrate_later_cluster, &g);
        for (size_t k = 1; k < g.K; ++k) {
            rep.segments_failed += g.status[k] != TRN_OK;
            rep.segment_ba_iterations += g.iterations[k];
            if (g.status[k] == TRN_ERR_NO_MEMORY)
                st = TRN_ERR_NO_MEMORY;
        }
    }
    rep.seconds_segments = trn_net_seconds() - t0;
    rep.segment_stride = (int)d;
    if (st == TRN_OK && !rep.segments_failed) {
        rep.segments = (int)g.K;
        rep.triplets = (int)m, rep.loops = 1;
        st = register_and_finish(&g, 1, o->outlier_threshold, &rep, Pout);
        if (st == TRN_OK)
            memcpy(P, Pout, 12 * m * sizeof(double));
        if (report && (st == TRN_OK || st == TRN_ERR_NO_CONSENSUS))
            *report = rep;
    } else if (st == TRN_OK) { /* a segment without a calibration: the ring as one */
        trn_network_report whole;
        st = trn_net_calibrate_ordered(*o, m, n, tracks, P, &whole);
        whole.segments_failed = rep.segments_failed, whole.seconds_segments = rep.seconds_segments;
        whole.segment_ba_iterations = rep.segment_ba_iterations, whole.segment_stride = 0;
        if (report && (st == TRN_OK || st == TRN_ERR_NO_CONSENSUS))
            *report = whole;
    }
    segs_free(&g), free(Pout);
    return st;
}

/* ------------------------------------------------------------------- a graph's clusters */

/* A ball of the graph as a graph of its own (calibrate_graph.c), bundle adjusted to its
 * minimum (at most ba iterations); its largest calibrated component kept (each component has
 * its own frame), the views outside it left zero. */
static trn_status graph_ball(const trn_triplet_graph_options *go, int ba, size_t L, size_t ns, const double *sub,
                             double *C, trn_network_report *rep)
{
    int *comp = malloc((L + 1) * sizeof(int)), *size = calloc(L + 1, sizeof(int));
    if (!comp || !size) {
        free(comp), free(size);
        return TRN_ERR_NO_MEMORY;
    }
    trn_status st = trn_net_calibrate_graph_whole(go, ba, L, ns, sub, C, rep, comp);
    if (st == TRN_ERR_DISCONNECTED) /* a partial result: the views it calibrated */
        st = TRN_OK;
    int best = -1;
    for (size_t i = 0; i < L && st == TRN_OK; ++i)
        if (comp[i] >= 0 && (size_t)comp[i] < L && ++size[comp[i]] > (best < 0 ? 0 : size[best]))
            best = comp[i];
    for (size_t i = 0; i < L && st == TRN_OK; ++i)
        if (comp[i] != best)
            memset(C + 12 * i, 0, 12 * sizeof(double));
    if (st == TRN_OK && (best < 0 || size[best] < 4))
        st = TRN_ERR_DEGENERATE;
    free(comp), free(size);
    return st;
}

/* The cluster bundle adjustments' cap: to their minimum whatever the final one's. */
static int cluster_ba(int final_ba)
{
    return final_ba > TRN_NETWORK_SEGMENT_BA_ITERATIONS ? final_ba : TRN_NETWORK_SEGMENT_BA_ITERATIONS;
}

/* segs' cluster_fn for a graph's ball (g->options: the graph options). */
static trn_status graph_cluster(const segs *g, size_t k, size_t ns, const double *sub, double *C,
                                trn_network_report *rep)
{
    return graph_ball((const trn_triplet_graph_options *)g->options, g->final_ba, cluster_size(g, k), ns, sub, C, rep);
}

/* Pairs of views (a, b, shared tracks) ordered by shared tracks, most first (ties: a, then b). */
typedef struct view_pair {
    unsigned count;
    int a, b;
} view_pair;
static int pair_stronger(const void *x, const void *y)
{
    const view_pair *p = (const view_pair *)x, *q = (const view_pair *)y;
    if (p->count != q->count)
        return p->count > q->count ? -1 : 1;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    return (p->b > q->b) - (p->b < q->b);
}

/* The views' adjacency: the pairs of views sharing at least `least` tracks (one pass over the
 * tracks, pairs counted in an m x m table), each view's neighbours by shared tracks, most first:
 * a ball grown breadth-first from a view takes its strongest neighbours, the views nearest it,
 * not those of lowest index (which on a grid of views all lay on one side of it). */
static trn_status view_adjacency(size_t m, size_t n, const double *tracks, int least, trn_net_adjacency *adj)
{
    unsigned *count = malloc(m * m * sizeof(unsigned));
    size_t e = 0;
    trn_status st0 = count ? trn_net_view_pair_counts(m, n, tracks, count) : TRN_ERR_NO_MEMORY;
    if (st0 != TRN_OK) {
        free(count);
        return st0;
    }
    for (size_t a = 0; a < m; ++a) /* the pairs a < b (the table's upper triangle) */
        for (size_t b = a + 1; b < m; ++b)
            e += count[a * m + b] >= (unsigned)least;
    int *ends = malloc((2 * e + 2) * sizeof(int));
    view_pair *pairs = malloc((e + 1) * sizeof(view_pair));
    trn_status st = ends && pairs ? TRN_OK : TRN_ERR_NO_MEMORY;
    e = 0;
    for (size_t a = 0; a < m && st == TRN_OK; ++a)
        for (size_t b = a + 1; b < m; ++b)
            if (count[a * m + b] >= (unsigned)least)
                pairs[e].count = count[a * m + b], pairs[e].a = (int)a, pairs[e].b = (int)b, ++e;
    if (st == TRN_OK) {
        qsort(pairs, e, sizeof(view_pair), pair_stronger);
        for (size_t i = 0; i < e; ++i)
            ends[2 * i] = pairs[i].a, ends[2 * i + 1] = pairs[i].b;
        st = trn_net_adjacency_make(m, e, ends, adj);
    }
    free(count), free(ends), free(pairs);
    return st;
}

/* Breadth-first from `from` over the adjacency: the first `most` views reached into out (their
 * count returned); stamp (m) marks the visited with `mark`. */
static size_t bfs_views(const trn_net_adjacency *adj, size_t from, size_t most, unsigned *stamp, unsigned mark,
                        size_t *out)
{
    size_t head = 0, tail = 0;
    out[tail++] = from, stamp[from] = mark;
    while (head < tail && tail < most) {
        const size_t v = out[head++];
        for (size_t i = adj->start[v]; i < adj->start[v + 1] && tail < most; ++i) {
            const size_t w = (size_t)adj->to[i];
            if (stamp[w] != mark)
                stamp[w] = mark, out[tail++] = w;
        }
    }
    return tail;
}

void trn_graph_clusters_free(trn_graph_clusters *c)
{
    if (!c)
        return;
    free(c->first), free(c->views), free(c->inner);
    memset(c, 0, sizeof *c);
}

/* Balls of L views over the adjacency into c (its arrays allocated for m balls of L). */
static trn_status make_balls(const trn_net_adjacency *adj, size_t m, size_t L, trn_graph_clusters *c)
{
    unsigned *stamp = calloc(m + 1, sizeof(unsigned));
    size_t *order = malloc((m + 1) * sizeof(size_t)), *ball = malloc((L + 1) * sizeof(size_t));
    unsigned char *covered = calloc(m + 1, 1);
    c->first = calloc(m + 1, sizeof(size_t));
    c->views = malloc((m * L + 1) * sizeof(size_t));
    c->inner = malloc(m * L + 1);
    trn_status st = stamp && order && ball && covered && c->first && c->views && c->inner ? TRN_OK : TRN_ERR_NO_MEMORY;
    /* one connected graph, or the caller's pipeline (components) */
    if (st == TRN_OK && bfs_views(adj, 0, m, stamp, 1, order) < m)
        st = TRN_ERR_DISCONNECTED;
    /* a ball of L views around each view not yet covered, in breadth-first order */
    size_t K = 0, N = 0;
    for (size_t i = 0; i < m && st == TRN_OK; ++i) {
        const size_t v = order[i];
        if (covered[v])
            continue;
        const size_t b = bfs_views(adj, v, L, stamp, (unsigned)(2 + i), ball);
        if (b < 6) { /* too small to calibrate alone: grown from its neighbours' side */
            covered[v] = 1;
            continue;
        }
        c->first[K] = N; /* half of it covered, its first uncovered views in breadth-first order: the
                            next balls overlap it by about half */
        size_t fresh = 0;
        for (size_t q = 0; q < b; ++q) {
            const int in = !covered[ball[q]] && fresh < (b + 1) / 2;
            fresh += (size_t)in;
            c->inner[N] = (unsigned char)in;
            c->views[N++] = ball[q], covered[ball[q]] |= in;
        }
        c->first[++K] = N;
    }
    c->count = K;
    if (st == TRN_OK && K < 2)
        st = TRN_ERR_DISCONNECTED;
    free(stamp), free(order), free(ball), free(covered);
    return st;
}

trn_status trn_graph_clusters_make(size_t m, size_t n, const double *tracks, const trn_triplet_graph_options *options,
                                   trn_graph_clusters *clusters)
{
    if (!tracks || !clusters)
        return TRN_ERR_NULL_POINTER;
    memset(clusters, 0, sizeof *clusters);
    trn_triplet_graph_options go = trn_net_graph_options(options);
    if (m < 3 || m > 4096 || go.cluster_views < 6 || go.cluster_views > 1000 || n > SIZE_MAX / (2 * m * sizeof(double)))
        return TRN_ERR_INVALID_ARGUMENT;
    trn_status st = trn_net_check_tracks(m, n, tracks);
    if (st != TRN_OK)
        return st;
    trn_net_adjacency adj = {NULL, NULL, NULL};
    st = view_adjacency(m, n, tracks, go.min_pair_tracks, &adj);
    if (st == TRN_OK)
        st = make_balls(&adj, m, (size_t)go.cluster_views, clusters);
    trn_net_adjacency_free(&adj);
    if (st != TRN_OK)
        trn_graph_clusters_free(clusters);
    return st;
}

/* 1 when c's views are all below m and its offsets ascend. */
static int clusters_ok(const trn_graph_clusters *c, size_t m)
{
    if (!c->first || !c->views || (c->count && c->first[0] != 0))
        return 0;
    for (size_t k = 0; k < c->count; ++k)
        if (c->first[k + 1] < c->first[k])
            return 0;
    for (size_t i = 0; i < (c->count ? c->first[c->count] : 0); ++i)
        if (c->views[i] >= m)
            return 0;
    return 1;
}

trn_status trn_graph_cluster_tracks(size_t m, size_t n, const double *tracks, const trn_graph_clusters *clusters,
                                    size_t k, size_t *count, double *sub)
{
    if (!tracks || !clusters || !count)
        return TRN_ERR_NULL_POINTER;
    if (k >= clusters->count || !clusters_ok(clusters, m))
        return TRN_ERR_INVALID_ARGUMENT;
    const size_t L = clusters->first[k + 1] - clusters->first[k], *vk = clusters->views + clusters->first[k];
    if (!sub) {
        *count = cluster_rows(m, n, tracks, vk, L, NULL);
        return TRN_OK;
    }
    size_t *keep = malloc((n + 1) * sizeof(size_t));
    if (!keep)
        return TRN_ERR_NO_MEMORY;
    *count = cluster_rows(m, n, tracks, vk, L, keep);
    cluster_copy(m, tracks, vk, L, keep, *count, sub);
    free(keep);
    return TRN_OK;
}

trn_status trn_graph_cluster_calibrate(size_t views, size_t n, const double *tracks,
                                       const trn_triplet_graph_options *options, int final_ba, double *P, double *rmse,
                                       int *iterations)
{
    if (!tracks || !P)
        return TRN_ERR_NULL_POINTER;
    trn_triplet_graph_options go = trn_net_graph_options(options);
    if (final_ba < 0 || views < 3)
        return TRN_ERR_INVALID_ARGUMENT;
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    const int blas = trn_blas_single_begin(); /* as trn_network_calibrate_graph: the same cameras */
    const trn_status st = graph_ball(&go, cluster_ba(final_ba), views, n, tracks, P, &rep);
    trn_blas_single_end(blas);
    if (rmse)
        *rmse = st == TRN_OK ? rep.rmse_ba : 0.0;
    if (iterations)
        *iterations = st == TRN_OK ? rep.ba_iterations : 0;
    return st;
}

trn_status trn_graph_clusters_register(size_t m, size_t n, const double *tracks, const trn_graph_clusters *clusters,
                                       const double *cameras, const double *rmse, const int *iterations,
                                       const trn_triplet_graph_options *options, int final_ba, double *P,
                                       trn_network_report *report)
{
    if (!tracks || !clusters || !cameras || !rmse || !P)
        return TRN_ERR_NULL_POINTER;
    trn_triplet_graph_options go = trn_net_graph_options(options);
    const size_t K = clusters->count;
    if (final_ba < 0 || K < 2 || m < 3 || m > 4096 || !clusters_ok(clusters, m) ||
        n > SIZE_MAX / (2 * m * sizeof(double)))
        return TRN_ERR_INVALID_ARGUMENT;
    const size_t N = clusters->first[K];
    trn_status st = trn_net_check_tracks(m, n, tracks);
    if (st == TRN_OK && (!trn_all_finite(cameras, (int)(12 * N)) || !trn_all_finite(rmse, (int)K)))
        st = TRN_ERR_NONFINITE;
    if (st != TRN_OK)
        return st;
    segs g;
    memset(&g, 0, sizeof g);
    g.m = m, g.n = n, g.tracks = tracks, g.calibrate = graph_cluster, g.options = &go;
    g.final_ba = cluster_ba(final_ba), g.finish_ba = final_ba;
    double *Pout = malloc(12 * m * sizeof(double));
    st = Pout && segs_alloc(&g, K, N) == TRN_OK && (g.inner = malloc(N + 1)) ? TRN_OK : TRN_ERR_NO_MEMORY;
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    if (st == TRN_OK) {
        memcpy(g.first, clusters->first, (K + 1) * sizeof(size_t));
        memcpy(g.views, clusters->views, N * sizeof(size_t));
        memcpy(g.C, cameras, 12 * N * sizeof(double));
        for (size_t i = 0; i < N; ++i)
            g.inner[i] = clusters->inner ? clusters->inner[i] : 1;
        for (size_t k = 0; k < K; ++k) {
            g.sigma[k] = rmse[k] > 0.0 ? rmse[k] : 1.0;
            g.iterations[k] = iterations ? iterations[k] : 0;
            g.status[k] = TRN_OK;
            rep.segment_ba_iterations += g.iterations[k];
        }
        rep.segments = (int)K, rep.segment_stride = 1, rep.components_calibrated = 1;
        const int blas = trn_blas_single_begin(); /* as trn_network_calibrate_graph: the same cameras */
        st = register_and_finish(&g, 0, go.outlier_threshold, &rep, Pout);
        trn_blas_single_end(blas);
    }
    if (st == TRN_OK) {
        memcpy(P, Pout, 12 * m * sizeof(double));
        if (report)
            *report = rep;
    }
    free(Pout);
    segs_free(&g);
    return st;
}

/* One cluster of trn_net_calibrate_graph_clusters: its tracks, calibrated alone. */
typedef struct cluster_job {
    size_t m, n;
    const double *tracks;
    const trn_graph_clusters *c;
    const trn_triplet_graph_options *go;
    int final_ba;
    double *C, *rmse;
    int *iterations;
    trn_status *status;
} cluster_job;

static void run_cluster(void *ctx, size_t k)
{
    const cluster_job *j = (const cluster_job *)ctx;
    const size_t L = j->c->first[k + 1] - j->c->first[k], *vk = j->c->views + j->c->first[k];
    size_t *keep = malloc((j->n + 1) * sizeof(size_t)), ns = 0; /* its tracks, found in one pass */
    if (keep)
        ns = cluster_rows(j->m, j->n, j->tracks, vk, L, keep);
    double *sub = keep ? malloc((2 * ns * L + 1) * sizeof(double)) : NULL;
    trn_status st = sub ? TRN_OK : TRN_ERR_NO_MEMORY;
    if (st == TRN_OK) {
        cluster_copy(j->m, j->tracks, vk, L, keep, ns, sub);
        st = trn_graph_cluster_calibrate(L, ns, sub, j->go, j->final_ba, j->C + 12 * j->c->first[k], j->rmse + k,
                                         j->iterations + k);
    }
    j->status[k] = st;
    free(keep), free(sub);
}

trn_status trn_net_calibrate_graph_clusters(const trn_triplet_graph_options *go, int final_ba, size_t m, size_t n,
                                            const double *tracks, double *P, trn_network_report *report)
{
    trn_graph_clusters c;
    trn_status st = trn_graph_clusters_make(m, n, tracks, go, &c);
    if (st != TRN_OK)
        return st;
    const size_t K = c.count, N = c.first[K];
    double *C = calloc(12 * N + 1, sizeof(double)), *rmse = calloc(K + 1, sizeof(double));
    int *iterations = calloc(K + 1, sizeof(int));
    trn_status *status = malloc((K + 1) * sizeof(trn_status));
    st = C && rmse && iterations && status ? TRN_OK : TRN_ERR_NO_MEMORY;
    double seconds = 0.0;
    if (st == TRN_OK) {
        cluster_job job = {m, n, tracks, &c, go, final_ba, C, rmse, iterations, status};
        const double t0 = trn_net_seconds();
        trn_parallel_for(K, go->threads, run_cluster, &job);
        seconds = trn_net_seconds() - t0;
        for (size_t k = 0; k < K && st == TRN_OK; ++k)
            st = status[k];
    }
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    if (st == TRN_OK)
        st = trn_graph_clusters_register(m, n, tracks, &c, C, rmse, iterations, go, final_ba, P, &rep);
    if (st == TRN_OK && report) {
        rep.seconds_segments = seconds;
        *report = rep;
    }
    free(C), free(rmse), free(iterations), free(status);
    trn_graph_clusters_free(&c);
    return st;
}
