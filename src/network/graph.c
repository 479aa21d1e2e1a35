/* Graphs of the network layer: components and a cycle basis of any undirected graph, and
 * the graph of triplets of a set of views (CDKS §2.2; automatic loop detection, which the
 * paper left as future work). */
#include "network/internal.h"
#include "common/vec.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- cycle basis */

trn_status trn_net_adjacency_make(size_t n, size_t e, const int *edges, trn_net_adjacency *a)
{
    memset(a, 0, sizeof *a);
    a->start = calloc(n + 1, sizeof(size_t));
    a->to = malloc((2 * e + 1) * sizeof(int));
    a->edge = malloc((2 * e + 1) * sizeof(int));
    size_t *fill = malloc((n + 1) * sizeof(size_t));
    if (!a->start || !a->to || !a->edge || !fill) {
        free(fill);
        trn_net_adjacency_free(a);
        return TRN_ERR_NO_MEMORY;
    }
    for (size_t k = 0; k < e; ++k) {
        ++a->start[edges[2 * k] + 1];
        ++a->start[edges[2 * k + 1] + 1];
    }
    for (size_t v = 0; v < n; ++v)
        a->start[v + 1] += a->start[v];
    memcpy(fill, a->start, (n + 1) * sizeof(size_t));
    for (size_t k = 0; k < e; ++k)
        for (int s = 0; s < 2; ++s) {
            const int u = edges[2 * k + s], w = edges[2 * k + 1 - s];
            a->to[fill[u]] = w;
            a->edge[fill[u]++] = (int)k;
        }
    free(fill);
    return TRN_OK;
}

void trn_net_adjacency_free(trn_net_adjacency *a)
{
    free(a->start), free(a->to), free(a->edge);
    memset(a, 0, sizeof *a);
}

trn_status trn_graph_cycle_basis(size_t n_nodes, size_t n_edges, const int *edges, int *component,
                                 size_t *n_components, int *cycles, size_t capacity, size_t *length,
                                 size_t *n_cycles)
{
    if (!length || (n_edges > 0 && !edges))
        return TRN_ERR_NULL_POINTER;
    if (n_nodes > (size_t)INT_MAX || n_edges > (size_t)INT_MAX / 2)
        return TRN_ERR_INVALID_ARGUMENT;
    for (size_t k = 0; k < 2 * n_edges; ++k)
        if (edges[k] < 0 || (size_t)edges[k] >= n_nodes)
            return TRN_ERR_INVALID_ARGUMENT;
    trn_net_adjacency a = {NULL, NULL, NULL};
    int *comp = malloc((n_nodes + 1) * sizeof(int)), *parent = malloc((n_nodes + 1) * sizeof(int));
    int *parent_edge = malloc((n_nodes + 1) * sizeof(int)), *depth = malloc((n_nodes + 1) * sizeof(int));
    int *queue = malloc((n_nodes + 1) * sizeof(int));
    unsigned char *in_tree = calloc(n_edges + 1, 1);
    trn_status st = TRN_OK;
    if (!comp || !parent || !parent_edge || !depth || !queue || !in_tree ||
        trn_net_adjacency_make(n_nodes, n_edges, edges, &a) != TRN_OK) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    for (size_t v = 0; v < n_nodes; ++v)
        comp[v] = -1;
    int nc = 0;
    for (size_t root = 0; root < n_nodes; ++root) {
        if (comp[root] >= 0)
            continue;
        size_t head = 0, tail = 0;
        queue[tail++] = (int)root;
        comp[root] = nc, parent[root] = -1, parent_edge[root] = -1, depth[root] = 0;
        while (head < tail) {
            const int u = queue[head++];
            for (size_t k = a.start[u]; k < a.start[u + 1]; ++k) {
                const int w = a.to[k];
                if (comp[w] >= 0)
                    continue;
                comp[w] = nc, parent[w] = u, parent_edge[w] = a.edge[k], depth[w] = depth[u] + 1;
                in_tree[a.edge[k]] = 1;
                queue[tail++] = w;
            }
        }
        ++nc;
    }
    /* one cycle per non-tree edge: u .. lca .. v, written from u up, then down to v */
    size_t need = 0, count = 0;
    for (int pass = 0; pass < 2; ++pass) {
        size_t pos = 0;
        for (size_t k = 0; k < n_edges; ++k) {
            if (in_tree[k])
                continue;
            int u = edges[2 * k], v = edges[2 * k + 1];
            /* path lengths to the lowest common ancestor */
            int x = u, y = v, up = 0, down = 0;
            while (depth[x] > depth[y])
                x = parent[x], ++up;
            while (depth[y] > depth[x])
                y = parent[y], ++down;
            while (x != y)
                x = parent[x], y = parent[y], ++up, ++down;
            const size_t len = (size_t)up + (size_t)down + 2; /* up + down + 1 nodes (1 for a self-loop), the -1 */
            if (pass == 0) {
                need += len;
                ++count;
                continue;
            }
            /* u, parent(u), ..., lca, ..., parent(v), v, -1 (a self-loop is the one node) */
            int *out = cycles + pos;
            int p = 0;
            x = u;
            for (int s = 0; s < up; ++s)
                out[p++] = x, x = parent[x];
            const int lca = x;
            out[p++] = lca;
            int q = p + down;
            y = v;
            for (int s = 0; s < down; ++s)
                out[--q] = y, y = parent[y];
            p += down;
            if (u == v)
                p = 1;
            out[p++] = -1;
            pos += (size_t)p;
        }
        if (pass == 0) {
            *length = need;
            if (n_cycles)
                *n_cycles = count;
            if (!cycles)
                break;
            if (capacity < need) {
                st = TRN_ERR_RANGE;
                goto done;
            }
        }
    }
    if (component)
        memcpy(component, comp, n_nodes * sizeof(int));
    if (n_components)
        *n_components = (size_t)nc;
done:
    trn_net_adjacency_free(&a);
    free(comp), free(parent), free(parent_edge), free(depth), free(queue), free(in_tree);
    return st;
}

/* ---------------------------------------------------------------- the graph of triplets */

struct trn_triplet_graph {
    size_t m, pairs, T, E, C, L;
    double *F;        /* m x m x 9: F^{ab} for known pairs */
    unsigned char *known;
    int *views;       /* T x 3: base, j, k */
    size_t *corr;     /* T */
    int *component;   /* T */
    int *edges;       /* E x 2 triplet indices */
    int *cycles;      /* loops, -1 separated */
    size_t *loop_at;  /* L + 1 offsets into cycles */
};

void trn_triplet_graph_options_init(trn_triplet_graph_options *o)
{
    if (!o)
        return;
    o->min_pair_tracks = 16;
    o->min_pair_inliers = 16;
    o->min_triplet_tracks = 8;
    o->noise = 0.5;
    o->registration_loops = 8;
    o->gamma_ransac_threshold = 2.0;
    o->outlier_threshold = 4.0;
    trn_fundamental_options_init(&o->fundamental);
    o->strong_triplet_tracks = 30;
    o->cluster_views = 20;
    o->cluster_threshold = 120;
    o->threads = 0;
    o->ring_order = 1;
}

void trn_triplet_graph_free(trn_triplet_graph *g)
{
    if (!g)
        return;
    free(g->F), free(g->known), free(g->views), free(g->corr), free(g->component), free(g->cycles),
        free(g->loop_at), free(g->edges);
    free(g);
}

/* The points of views a and b on the k tracks `list` (m views) into buf, x_a y_a x_b y_b
 * per track. */
static void gather_pair(const double *tracks, size_t m, const size_t *list, size_t k, size_t a, size_t b,
                        double *buf)
{
    for (size_t i = 0; i < k; ++i) {
        memcpy(buf + 4 * i, tracks + 2 * (list[i] * m + a), 2 * sizeof(double));
        memcpy(buf + 4 * i + 2, tracks + 2 * (list[i] * m + b), 2 * sizeof(double));
    }
}

/* GRIC of F^{ab} on the k tracks `list` (ascending) seen by a, b and c. */
static double triplet_gric(const trn_triplet_graph *g, const double *tracks, const size_t *list, size_t k, int a,
                           int b, double sigma, double *buf)
{
    const size_t m = g->m;
    gather_pair(tracks, m, list, k, (size_t)a, (size_t)b, buf);
    double gric = INFINITY;
    if (k == 0 || trn_fundamental_gric(g->F + 9 * ((size_t)a * m + (size_t)b), k, buf, 4, buf + 2, 4, sigma, &gric) != TRN_OK)
        return INFINITY;
    return gric;
}

/* The tracks in both ascending lists x (nx) and y (ny), ascending, into out; their number. */
static size_t intersect(const size_t *x, size_t nx, const size_t *y, size_t ny, size_t *out)
{
    size_t i = 0, j = 0, k = 0;
    while (i < nx && j < ny) {
        if (x[i] < y[j])
            ++i;
        else if (y[j] < x[i])
            ++j;
        else
            out[k++] = x[i], ++i, ++j;
    }
    return k;
}

/* The tracks each view sees, ascending: vt[vs[v] .. vs[v + 1]) (pairs and triplets of views
 * are counted by intersecting these, not by a pass over every track); l2, l3 (n) and buf
 * (4 n) the scratch of the intersections and of the pairs' points. */
typedef struct view_tracks {
    size_t *vs, *vt, *l2, *l3;
    double *buf;
} view_tracks;

static void view_tracks_free(view_tracks *w)
{
    free(w->vs), free(w->vt), free(w->l2), free(w->l3), free(w->buf);
}

static trn_status view_tracks_make(size_t m, size_t n, const double *tracks, view_tracks *w)
{
    memset(w, 0, sizeof *w);
    w->buf = malloc((4 * n + 4) * sizeof(double));
    w->vs = calloc(m + 1, sizeof(size_t)), w->l2 = malloc((n + 1) * sizeof(size_t));
    w->l3 = malloc((n + 1) * sizeof(size_t));
    if (!w->buf || !w->vs || !w->l2 || !w->l3)
        return TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < n; ++t)
        for (size_t v = 0; v < m; ++v)
            w->vs[v + 1] += trn_net_seen(tracks + 2 * (t * m + v));
    for (size_t v = 0; v < m; ++v)
        w->vs[v + 1] += w->vs[v];
    w->vt = malloc((w->vs[m] + 1) * sizeof(size_t));
    size_t *fill = malloc((m + 1) * sizeof(size_t));
    if (!w->vt || !fill) {
        free(fill);
        return TRN_ERR_NO_MEMORY;
    }
    memcpy(fill, w->vs, (m + 1) * sizeof(size_t));
    for (size_t t = 0; t < n; ++t)
        for (size_t v = 0; v < m; ++v)
            if (trn_net_seen(tracks + 2 * (t * m + v)))
                w->vt[fill[v]++] = t;
    free(fill);
    return TRN_OK;
}

/* The tracks views a and b both see, into w->l2; their number. */
static size_t pair_tracks(const view_tracks *w, size_t a, size_t b)
{
    const size_t *vs = w->vs, *vt = w->vt;
    return intersect(vt + vs[a], vs[a + 1] - vs[a], vt + vs[b], vs[b + 1] - vs[b], w->l2);
}

/* The known pairs: min_pair_tracks common tracks and an F (RANSAC, then refined) with
 * min_pair_inliers inliers among them. */
static void known_pairs(trn_triplet_graph_options o, const double *tracks, const view_tracks *w,
                        trn_triplet_graph *g)
{
    const size_t m = g->m;
    for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b) {
            const size_t k = pair_tracks(w, a, b);
            if (k < (size_t)o.min_pair_tracks)
                continue;
            gather_pair(tracks, m, w->l2, k, a, b, w->buf);
            double F[9];
            size_t inl = 0;
            o.fundamental.seed = (uint64_t)(a * m + b);
            if (trn_fundamental_estimate(k, w->buf, 4, w->buf + 2, 4, &o.fundamental, F, NULL, &inl, NULL) != TRN_OK ||
                inl < (size_t)o.min_pair_inliers)
                continue;
            memcpy(g->F + 9 * (a * m + b), F, sizeof F);
            trn_net_transpose3(F, g->F + 9 * (b * m + a));
            g->known[a * m + b] = g->known[b * m + a] = 1;
            ++g->pairs;
        }
}

/* The triplet (a, b, c) with k common tracks (w->l3) and at least two known pairs: its base,
 * the view of both pairs kept (of three known pairs, the one with the worst GRIC on the
 * common tracks is dropped), then the other two, into tv. */
static void triplet_views(const trn_triplet_graph *g, const double *tracks, const view_tracks *w, size_t k,
                          double noise, const int all[3], int tv[3])
{
    const size_t m = g->m, a = (size_t)all[0], b = (size_t)all[1], c = (size_t)all[2];
    const int kab = g->known[a * m + b], kac = g->known[a * m + c], kbc = g->known[b * m + c];
    int drop; /* 0: ab, 1: ac, 2: bc */
    if (kab + kac + kbc == 3) {
        const double gab = triplet_gric(g, tracks, w->l3, k, all[0], all[1], noise, w->buf);
        const double gac = triplet_gric(g, tracks, w->l3, k, all[0], all[2], noise, w->buf);
        const double gbc = triplet_gric(g, tracks, w->l3, k, all[1], all[2], noise, w->buf);
        drop = gab >= gac && gab >= gbc ? 0 : (gac >= gbc ? 1 : 2);
    } else {
        drop = !kab ? 0 : (!kac ? 1 : 2);
    }
    /* the base is the view opposite the dropped pair */
    tv[0] = drop == 0 ? all[2] : (drop == 1 ? all[1] : all[0]);
    int q = 1;
    for (int i = 0; i < 3; ++i)
        if (all[i] != tv[0])
            tv[q++] = all[i];
}

/* The valid triplets: two or three known pairs and min_triplet_tracks common tracks. */
static trn_status valid_triplets(const trn_triplet_graph_options *o, const double *tracks, const view_tracks *w,
                                 trn_triplet_graph *g)
{
    const size_t m = g->m, *vs = w->vs, *vt = w->vt;
    size_t cap = 64;
    g->views = malloc(3 * cap * sizeof(int)), g->corr = malloc(cap * sizeof(size_t));
    if (!g->views || !g->corr)
        return TRN_ERR_NO_MEMORY;
    for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b)
            for (size_t c = b + 1; c < m; ++c) {
                if (g->known[a * m + b] + g->known[a * m + c] + g->known[b * m + c] < 2)
                    continue;
                const size_t k = intersect(w->l2, pair_tracks(w, a, b), vt + vs[c], vs[c + 1] - vs[c], w->l3);
                if (k < (size_t)o->min_triplet_tracks)
                    continue;
                if (g->T == cap) {
                    cap *= 2;
                    int *v = realloc(g->views, 3 * cap * sizeof(int));
                    size_t *cr = v ? realloc(g->corr, cap * sizeof(size_t)) : NULL;
                    if (v)
                        g->views = v;
                    if (cr)
                        g->corr = cr;
                    if (!v || !cr)
                        return TRN_ERR_NO_MEMORY;
                }
                const int all[3] = {(int)a, (int)b, (int)c};
                triplet_views(g, tracks, w, k, o->noise, all, g->views + 3 * g->T);
                g->corr[g->T++] = k;
            }
    return TRN_OK;
}

/* The edges: triplets keeping the same pair (pairs (base, j) and (base, k) of each). */
static trn_status triplet_edges(trn_triplet_graph *g)
{
    size_t ecap = 64, E = 0;
    int *edges = malloc(2 * ecap * sizeof(int));
    if (!edges)
        return TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < g->T; ++t)
        for (size_t u = t + 1; u < g->T; ++u) {
            const int *x = g->views + 3 * t, *y = g->views + 3 * u;
            int shared = 0;
            for (int p = 1; p < 3; ++p)
                for (int q = 1; q < 3; ++q) {
                    const int xa = x[0] < x[p] ? x[0] : x[p], xb = x[0] < x[p] ? x[p] : x[0];
                    const int ya = y[0] < y[q] ? y[0] : y[q], yb = y[0] < y[q] ? y[q] : y[0];
                    shared |= xa == ya && xb == yb;
                }
            if (!shared)
                continue;
            if (E == ecap) {
                ecap *= 2;
                int *ne = realloc(edges, 2 * ecap * sizeof(int));
                if (!ne) {
                    g->edges = edges, g->E = E;
                    return TRN_ERR_NO_MEMORY;
                }
                edges = ne;
            }
            edges[2 * E] = (int)t, edges[2 * E + 1] = (int)u;
            ++E;
        }
    g->edges = edges, g->E = E;
    return TRN_OK;
}

/* The components and loops of the graph of triplets (a cycle basis, CDKS §2.2.2). */
static trn_status graph_loops(trn_triplet_graph *g)
{
    const size_t T = g->T;
    size_t len = 0, L = 0;
    g->component = malloc((T + 1) * sizeof(int));
    if (!g->component)
        return TRN_ERR_NO_MEMORY;
    trn_status st = trn_graph_cycle_basis(T, g->E, g->edges, g->component, &g->C, NULL, 0, &len, &L);
    if (st == TRN_OK) {
        g->cycles = malloc((len + 1) * sizeof(int));
        g->loop_at = malloc((L + 1) * sizeof(size_t));
        if (!g->cycles || !g->loop_at)
            st = TRN_ERR_NO_MEMORY;
    }
    if (st == TRN_OK)
        st = trn_graph_cycle_basis(T, g->E, g->edges, NULL, NULL, g->cycles, len, &len, &L);
    if (st == TRN_OK) {
        g->L = L;
        size_t l = 0;
        g->loop_at[0] = 0;
        for (size_t i = 0; i < len; ++i)
            if (g->cycles[i] == -1)
                g->loop_at[++l] = i + 1;
    }
    return st;
}

trn_status trn_triplet_graph_build(size_t m, size_t n, const double *tracks,
                                   const trn_triplet_graph_options *options, trn_triplet_graph **out)
{
    if (!tracks || !out)
        return TRN_ERR_NULL_POINTER;
    *out = NULL;
    trn_triplet_graph_options o = trn_net_graph_options(options);
    if (m < 3 || m > 4096 || o.min_pair_tracks < 8 || o.min_pair_inliers < 8 || o.min_triplet_tracks < 4 ||
        !(o.noise > 0.0) || !isfinite(o.noise) || o.registration_loops < 0 ||
        !(o.gamma_ransac_threshold >= 0.0) || !isfinite(o.gamma_ransac_threshold) ||
        !(o.outlier_threshold >= 0.0) || !isfinite(o.outlier_threshold))
        return TRN_ERR_INVALID_ARGUMENT;
    if (n > SIZE_MAX / (2 * m * sizeof(double)))
        return TRN_ERR_INVALID_ARGUMENT;
    trn_status st = trn_net_check_tracks(m, n, tracks);
    if (st != TRN_OK)
        return st;
    view_tracks w;
    st = view_tracks_make(m, n, tracks, &w);
    trn_triplet_graph *g = st == TRN_OK ? calloc(1, sizeof *g) : NULL;
    if (st == TRN_OK && g) {
        g->m = m;
        g->F = calloc(m * m * 9, sizeof(double));
        g->known = calloc(m * m, 1);
    }
    if (st == TRN_OK && (!g || !g->F || !g->known))
        st = TRN_ERR_NO_MEMORY;
    if (st == TRN_OK) {
        known_pairs(o, tracks, &w, g);
        st = valid_triplets(&o, tracks, &w, g);
    }
    if (st == TRN_OK)
        st = triplet_edges(g);
    if (st == TRN_OK)
        st = graph_loops(g);
    view_tracks_free(&w);
    if (st != TRN_OK) {
        trn_triplet_graph_free(g);
        return st;
    }
    *out = g;
    return TRN_OK;
}

trn_status trn_triplet_graph_counts(const trn_triplet_graph *g, size_t *known_pairs, size_t *triplets,
                                    size_t *edges, size_t *components, size_t *loops)
{
    if (!g)
        return TRN_ERR_NULL_POINTER;
    if (known_pairs)
        *known_pairs = g->pairs;
    if (triplets)
        *triplets = g->T;
    if (edges)
        *edges = g->E;
    if (components)
        *components = g->C;
    if (loops)
        *loops = g->L;
    return TRN_OK;
}

trn_status trn_triplet_graph_triplet(const trn_triplet_graph *g, size_t t, int views[3], size_t *correspondences,
                                     int *component)
{
    if (!g || !views)
        return TRN_ERR_NULL_POINTER;
    if (t >= g->T)
        return TRN_ERR_INVALID_ARGUMENT;
    memcpy(views, g->views + 3 * t, 3 * sizeof(int));
    if (correspondences)
        *correspondences = g->corr[t];
    if (component)
        *component = g->component[t];
    return TRN_OK;
}

trn_status trn_triplet_graph_loop(const trn_triplet_graph *g, size_t l, int *nodes, size_t capacity, size_t *length)
{
    if (!g || !length)
        return TRN_ERR_NULL_POINTER;
    if (l >= g->L)
        return TRN_ERR_INVALID_ARGUMENT;
    const size_t len = g->loop_at[l + 1] - g->loop_at[l] - 1;
    *length = len;
    if (!nodes)
        return TRN_OK;
    if (capacity < len)
        return TRN_ERR_RANGE;
    memcpy(nodes, g->cycles + g->loop_at[l], len * sizeof(int));
    return TRN_OK;
}

trn_status trn_triplet_graph_fundamental(const trn_triplet_graph *g, int a, int b, double F[9])
{
    if (!g || !F)
        return TRN_ERR_NULL_POINTER;
    if (a < 0 || b < 0 || (size_t)a >= g->m || (size_t)b >= g->m || a == b || !g->known[(size_t)a * g->m + (size_t)b])
        return TRN_ERR_INVALID_ARGUMENT;
    memcpy(F, g->F + 9 * ((size_t)a * g->m + (size_t)b), 9 * sizeof(double));
    return TRN_OK;
}

trn_status trn_triplet_graph_edge(const trn_triplet_graph *g, size_t e, int ends[2])
{
    if (!g || !ends)
        return TRN_ERR_NULL_POINTER;
    if (e >= g->E)
        return TRN_ERR_INVALID_ARGUMENT;
    ends[0] = g->edges[2 * e];
    ends[1] = g->edges[2 * e + 1];
    return TRN_OK;
}
