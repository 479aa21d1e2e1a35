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

trn_status trn_triplet_graph_build(const trn_triplet_graph_options *options, size_t m, size_t n,
                                   const double *tracks, trn_triplet_graph **out)
{
    if (!tracks || !out)
        return TRN_ERR_NULL_POINTER;
    *out = NULL;
    trn_triplet_graph_options o;
    if (options)
        o = *options;
    else
        trn_triplet_graph_options_init(&o);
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
    trn_triplet_graph *g = calloc(1, sizeof *g);
    double *buf = malloc((4 * n + 4) * sizeof(double));
    /* the tracks each view sees, ascending: vt[vs[v] .. vs[v + 1]) (pairs and triplets of
     * views are counted by intersecting these, not by a pass over every track) */
    size_t *vs = calloc(m + 1, sizeof *vs), *vt = NULL, *l2 = malloc((n + 1) * sizeof *l2),
           *l3 = malloc((n + 1) * sizeof *l3);
    if (vs)
        for (size_t t = 0; t < n; ++t)
            for (size_t v = 0; v < m; ++v)
                vs[v + 1] += trn_net_seen(tracks + 2 * (t * m + v));
    for (size_t v = 0; vs && v < m; ++v)
        vs[v + 1] += vs[v];
    if (vs)
        vt = malloc((vs[m] + 1) * sizeof *vt);
    if (!g || !buf || !vs || !vt || !l2 || !l3) {
        free(g), free(buf), free(vs), free(vt), free(l2), free(l3);
        return TRN_ERR_NO_MEMORY;
    }
    {
        size_t *fill = malloc((m + 1) * sizeof *fill);
        if (!fill) {
            free(g), free(buf), free(vs), free(vt), free(l2), free(l3);
            return TRN_ERR_NO_MEMORY;
        }
        memcpy(fill, vs, (m + 1) * sizeof *fill);
        for (size_t t = 0; t < n; ++t)
            for (size_t v = 0; v < m; ++v)
                if (trn_net_seen(tracks + 2 * (t * m + v)))
                    vt[fill[v]++] = t;
        free(fill);
    }
    g->m = m;
    g->F = calloc(m * m * 9, sizeof(double));
    g->known = calloc(m * m, 1);
    size_t cap = 64;
    g->views = malloc(3 * cap * sizeof(int));
    g->corr = malloc(cap * sizeof(size_t));
    if (!g->F || !g->known || !g->views || !g->corr) {
        st = TRN_ERR_NO_MEMORY;
        goto fail;
    }
    /* known pairs */
    for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b) {
            const size_t k = intersect(vt + vs[a], vs[a + 1] - vs[a], vt + vs[b], vs[b + 1] - vs[b], l2);
            if (k < (size_t)o.min_pair_tracks)
                continue;
            gather_pair(tracks, m, l2, k, a, b, buf);
            double F[9];
            size_t inl = 0;
            o.fundamental.seed = (uint64_t)(a * m + b);
            if (trn_fundamental_estimate(&o.fundamental, k, buf, 4, buf + 2, 4, F, NULL, &inl, NULL) != TRN_OK ||
                inl < (size_t)o.min_pair_inliers)
                continue;
            memcpy(g->F + 9 * (a * m + b), F, sizeof F);
            trn_net_transpose3(F, g->F + 9 * (b * m + a));
            g->known[a * m + b] = g->known[b * m + a] = 1;
            ++g->pairs;
        }
    /* valid triplets */
    for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b)
            for (size_t c = b + 1; c < m; ++c) {
                const int kab = g->known[a * m + b], kac = g->known[a * m + c], kbc = g->known[b * m + c];
                if (kab + kac + kbc < 2)
                    continue;
                const size_t kab2 = intersect(vt + vs[a], vs[a + 1] - vs[a], vt + vs[b], vs[b + 1] - vs[b], l2);
                const size_t k = intersect(l2, kab2, vt + vs[c], vs[c + 1] - vs[c], l3);
                if (k < (size_t)o.min_triplet_tracks)
                    continue;
                int drop = -1; /* 0: ab, 1: ac, 2: bc */
                if (kab + kac + kbc == 3) {
                    const double gab = triplet_gric(g, tracks, l3, k, (int)a, (int)b, o.noise, buf);
                    const double gac = triplet_gric(g, tracks, l3, k, (int)a, (int)c, o.noise, buf);
                    const double gbc = triplet_gric(g, tracks, l3, k, (int)b, (int)c, o.noise, buf);
                    drop = gab >= gac && gab >= gbc ? 0 : (gac >= gbc ? 1 : 2);
                } else {
                    drop = !kab ? 0 : (!kac ? 1 : 2);
                }
                /* the base is the view of both kept pairs: the one opposite the dropped pair */
                const int base = drop == 0 ? (int)c : (drop == 1 ? (int)b : (int)a);
                int others[2], q = 0;
                const int all[3] = {(int)a, (int)b, (int)c};
                for (int i = 0; i < 3; ++i)
                    if (all[i] != base)
                        others[q++] = all[i];
                if (g->T == cap) {
                    cap *= 2;
                    int *v = realloc(g->views, 3 * cap * sizeof(int));
                    size_t *cr = v ? realloc(g->corr, cap * sizeof(size_t)) : NULL;
                    if (v)
                        g->views = v;
                    if (cr)
                        g->corr = cr;
                    if (!v || !cr) {
                        st = TRN_ERR_NO_MEMORY;
                        goto fail;
                    }
                }
                g->views[3 * g->T] = base, g->views[3 * g->T + 1] = others[0], g->views[3 * g->T + 2] = others[1];
                g->corr[g->T] = k;
                ++g->T;
            }
    /* edges: triplets keeping the same pair (pairs (base, j) and (base, k) of each) */
    {
        const size_t T = g->T;
        size_t ecap = 64, E = 0;
        int *edges = malloc(2 * ecap * sizeof(int));
        if (!edges) {
            st = TRN_ERR_NO_MEMORY;
            goto fail;
        }
        for (size_t t = 0; t < T && st == TRN_OK; ++t)
            for (size_t u = t + 1; u < T && st == TRN_OK; ++u) {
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
                        st = TRN_ERR_NO_MEMORY;
                        break;
                    }
                    edges = ne;
                }
                edges[2 * E] = (int)t, edges[2 * E + 1] = (int)u;
                ++E;
            }
        g->E = E;
        g->component = malloc((T + 1) * sizeof(int));
        size_t len = 0, L = 0;
        if (st == TRN_OK && !g->component)
            st = TRN_ERR_NO_MEMORY;
        if (st == TRN_OK)
            st = trn_graph_cycle_basis(T, E, edges, g->component, &g->C, NULL, 0, &len, &L);
        if (st == TRN_OK) {
            g->cycles = malloc((len + 1) * sizeof(int));
            g->loop_at = malloc((L + 1) * sizeof(size_t));
            if (!g->cycles || !g->loop_at)
                st = TRN_ERR_NO_MEMORY;
        }
        if (st == TRN_OK)
            st = trn_graph_cycle_basis(T, E, edges, NULL, NULL, g->cycles, len, &len, &L);
        if (st == TRN_OK) {
            g->L = L;
            size_t l = 0;
            g->loop_at[0] = 0;
            for (size_t i = 0; i < len; ++i)
                if (g->cycles[i] == -1)
                    g->loop_at[++l] = i + 1;
        }
        g->edges = edges;
        if (st != TRN_OK)
            goto fail;
    }
    free(buf), free(vs), free(vt), free(l2), free(l3);
    *out = g;
    return TRN_OK;
fail:
    free(buf), free(vs), free(vt), free(l2), free(l3);
    trn_triplet_graph_free(g);
    return st;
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
