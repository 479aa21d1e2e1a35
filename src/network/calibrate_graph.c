/* Calibrating any view graph through its graph of triplets: gamma per triplet, several
 * loops registered (CDKS Prop. 2 per loop, Eq. 15-16 between loops), the other triplets
 * chained along a breadth-first forest from them, the cameras of CDKS Eq. 17-18 over every
 * triplet (and loop) that sees a view, then the projective bundle adjustment. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* G with P_b G ~ P_a on the two views triplets a and b share (X_b = G X_a); PT holds every
 * triplet's three cameras. TRN_ERR_DEGENERATE when they do not share two views or G is not
 * unique. */
static trn_status pair_change(const int *views, const double *PT, size_t a, size_t b, double G[16])
{
    int sh[2][2], ns = 0;
    for (int p = 0; p < 3 && ns < 2; ++p)
        for (int q = 0; q < 3; ++q)
            if (views[3 * a + p] == views[3 * b + q] && ns < 2) {
                sh[ns][0] = p, sh[ns][1] = q;
                ++ns;
            }
    if (ns < 2)
        return TRN_ERR_DEGENERATE;
    const double *PA = PT + 36 * a, *PB = PT + 36 * b;
    return trn_net_frame_change(PB + 12 * sh[0][1], PB + 12 * sh[1][1], PA + 12 * sh[0][0], PA + 12 * sh[1][0], G);
}

/* The loops registered (CDKS §3.3.2): their triplets and, per triplet, its homography in
 * the loop's registration (brought into the root loop's frame by Eq. 15-16). */
typedef struct loop_reg {
    size_t count;   /* loops kept */
    size_t *at;     /* count + 1 offsets into node and X */
    int *node;      /* triplets */
    double *X;      /* 16 per (loop, triplet) */
} loop_reg;

static void loop_reg_free(loop_reg *r)
{
    free(r->at), free(r->node), free(r->X);
    memset(r, 0, sizeof *r);
}

/* The loops of the graph and what the cover has taken of them. */
typedef struct loop_pool {
    const trn_triplet_graph *g;
    size_t L, longest;
    size_t *len, *order;            /* L: lengths; longest first, ties by index */
    unsigned char *tried, *covered; /* L; T */
    unsigned char *started;         /* C + 1: a component with a kept loop */
    int *nodes;                     /* longest + 1: the loop being read */
} loop_pool;

/* Greedy cover: the untried loop adding the most triplets not yet in a kept loop while meeting
 * them (or a component's first), all its triplets fitted; L when none is left. */
static size_t pick_loop(loop_pool *lp, const int *comp, const unsigned char *usable)
{
    size_t pick = lp->L, gain = 0;
    for (size_t i = 0; i < lp->L; ++i) {
        const size_t l = lp->order[i];
        size_t k = lp->len[l];
        if (lp->tried[l] || k < 3)
            continue;
        trn_triplet_graph_loop(lp->g, l, lp->nodes, lp->longest, &k);
        size_t fresh = 0;
        int meets = !lp->started[comp[lp->nodes[0]]], fitted = 1; /* a component's first loop, or one meeting */
        for (size_t v = 0; v < k; ++v) {
            fresh += !lp->covered[lp->nodes[v]];
            meets |= lp->covered[lp->nodes[v]];
            fitted &= usable[lp->nodes[v]];
        }
        if (meets && fitted && fresh > gain)
            pick = l, gain = fresh;
    }
    return pick;
}

/* Up to max_loops loops chosen by the greedy cover, each registered by Prop. 2 (Eq. 14) on the
 * changes of frame of its consecutive triplets; a loop with a link lacking a unique change of
 * frame is passed over. */
static trn_status cover_loops(loop_pool *lp, const int *comp, const unsigned char *usable, const int *views,
                              const double *PT, const double *sig, int max_loops, loop_reg *out)
{
    double *H = malloc((16 * lp->longest + 1) * sizeof(double)), *sg = malloc((lp->longest + 1) * sizeof(double));
    trn_status st = H && sg ? TRN_OK : TRN_ERR_NO_MEMORY;
    out->at[0] = 0;
    while (st == TRN_OK && out->count < (size_t)max_loops) {
        const size_t pick = pick_loop(lp, comp, usable);
        if (pick == lp->L)
            break;
        lp->tried[pick] = 1;
        size_t k = lp->len[pick];
        const int *nodes = lp->nodes;
        trn_triplet_graph_loop(lp->g, pick, lp->nodes, lp->longest, &k);
        /* X_{t_v} = H_v X_{t_{v+1}}: P_{t_v} H_v ~ P_{t_{v+1}} */
        trn_status sl = TRN_OK;
        for (size_t v = 0; v < k && sl == TRN_OK; ++v) {
            sl = pair_change(views, PT, (size_t)nodes[(v + 1) % k], (size_t)nodes[v], H + 16 * v);
            sg[v] = sig[nodes[v]];
        }
        const size_t base = out->at[out->count];
        if (sl == TRN_OK)
            sl = trn_net_register_loop(k, H, sg, 1, out->X + 16 * base);
        if (sl == TRN_ERR_DEGENERATE)
            continue; /* a link without a unique change of frame: another loop */
        if (sl != TRN_OK) {
            st = sl;
            break;
        }
        memcpy(out->node + base, nodes, k * sizeof(int));
        lp->started[comp[nodes[0]]] = 1;
        for (size_t v = 0; v < k; ++v)
            lp->covered[nodes[v]] = 1;
        out->at[++out->count] = base + k;
    }
    free(H), free(sg);
    return st;
}

/* Breadth-first over the kept loops' intersection graph meet (nl x nl) from r: depth per loop
 * (-1 unreached), the visit order in queue; returns the eccentricity of r. */
static int loops_bfs(const unsigned char *meet, size_t nl, size_t r, int *queue, int *depth)
{
    for (size_t a = 0; a < nl; ++a)
        depth[a] = -1;
    size_t head = 0, tail = 0;
    depth[r] = 0;
    queue[tail++] = (int)r;
    int ecc = 0;
    while (head < tail) {
        const size_t a = (size_t)queue[head++];
        ecc = depth[a] > ecc ? depth[a] : ecc;
        for (size_t b = 0; b < nl; ++b)
            if (meet[a * nl + b] && depth[b] < 0) {
                depth[b] = depth[a] + 1;
                queue[tail++] = (int)b;
            }
    }
    return ecc;
}

/* Loop b brought into loop a's frame (Eq. 15-16): X_v <- X_v G over b's triplets, G from the
 * triplets the two share (X_b G ~ X_a there, weighted by 1 / sigma). */
static trn_status join_loop(loop_reg *out, size_t a, size_t b, const double *sig)
{
    size_t k = 0;
    for (size_t j = out->at[b]; j < out->at[b + 1]; ++j)
        for (size_t i = out->at[a]; i < out->at[a + 1]; ++i)
            if (out->node[i] == out->node[j]) {
                ++k;
                break;
            }
    double *XA = malloc((16 * k + 1) * sizeof(double)), *XB = malloc((16 * k + 1) * sizeof(double));
    double *w = malloc((k + 1) * sizeof(double)), G[16], tmp[16];
    trn_status st = XA && XB && w ? TRN_OK : TRN_ERR_NO_MEMORY;
    k = 0;
    for (size_t j = out->at[b]; j < out->at[b + 1] && st == TRN_OK; ++j)
        for (size_t i = out->at[a]; i < out->at[a + 1]; ++i)
            if (out->node[i] == out->node[j]) {
                memcpy(XA + 16 * k, out->X + 16 * i, 16 * sizeof(double));
                memcpy(XB + 16 * k, out->X + 16 * j, 16 * sizeof(double));
                w[k++] = 1.0 / sig[out->node[j]];
                break;
            }
    if (st == TRN_OK)
        st = trn_net_register_pair(k, 4, XA, XB, w, G);
    free(XA), free(XB), free(w);
    for (size_t j = out->at[b]; j < out->at[b + 1] && st == TRN_OK; ++j) {
        trn_la_matmul(4, 4, 4, out->X + 16 * j, G, tmp);
        trn_normalize(tmp, 16, out->X + 16 * j);
    }
    return st;
}

/* The kept loops in one frame per connected part of their intersection graph (one part per
 * component): from the root of least eccentricity, Eq. 15-16 down its breadth-first tree. */
static trn_status join_loops(loop_reg *out, const double *sig)
{
    const size_t nl = out->count;
    if (nl < 2)
        return TRN_OK;
    unsigned char *meet = calloc(nl * nl, 1);
    int *queue = malloc(nl * sizeof(int)), *depth = malloc(nl * sizeof(int)), *part = malloc(nl * sizeof(int));
    trn_status st = meet && queue && depth && part ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t a = 0; a < nl && st == TRN_OK; ++a)
        for (size_t b = a + 1; b < nl; ++b)
            for (size_t i = out->at[a]; i < out->at[a + 1] && !meet[a * nl + b]; ++i)
                for (size_t j = out->at[b]; j < out->at[b + 1]; ++j)
                    if (out->node[i] == out->node[j]) {
                        meet[a * nl + b] = meet[b * nl + a] = 1;
                        break;
                    }
    for (size_t a = 0; a < nl && st == TRN_OK; ++a)
        part[a] = -1;
    for (size_t seed = 0; seed < nl && st == TRN_OK; ++seed) {
        if (part[seed] >= 0)
            continue;
        loops_bfs(meet, nl, seed, queue, depth); /* the part of seed */
        for (size_t a = 0; a < nl; ++a)
            if (depth[a] >= 0)
                part[a] = (int)seed;
        size_t root = seed;
        int best_ecc = -1;
        for (size_t r = 0; r < nl; ++r) { /* BFS from each member: the loops are few */
            if (part[r] != (int)seed)
                continue;
            const int ecc = loops_bfs(meet, nl, r, queue, depth);
            if (best_ecc < 0 || ecc < best_ecc)
                best_ecc = ecc, root = r;
        }
        loops_bfs(meet, nl, root, queue, depth);
        size_t reached = 0;
        for (size_t a = 0; a < nl; ++a)
            reached += depth[a] >= 0;
        /* in BFS order every loop after the root has its parent (one level up, meeting it)
         * joined before it: the first such loop in BFS order, as the search found it */
        for (size_t q = 1; q < reached && st == TRN_OK; ++q) {
            const size_t b = (size_t)queue[q];
            size_t a = 0;
            for (size_t p = 0; p < q; ++p)
                if (meet[(size_t)queue[p] * nl + b] && depth[queue[p]] == depth[b] - 1) {
                    a = (size_t)queue[p];
                    break;
                }
            st = join_loop(out, a, b, sig);
        }
    }
    free(meet), free(queue), free(depth), free(part);
    return st;
}

/* Choose up to max_loops loops of the component (greedy cover: each time the loop adding
 * the most triplets not yet in a kept loop while sharing one with them; ties to the
 * longest), register each by Prop. 2, and bring them into
 * one frame along a minimal-depth spanning tree of their intersection graph (Eq. 15-16). */
static trn_status register_loops(const trn_triplet_graph *g, size_t T, size_t L, const int *comp, size_t C,
                                 const unsigned char *usable, const int *views, const double *PT, const double *sig,
                                 int max_loops, loop_reg *out)
{
    memset(out, 0, sizeof *out);
    if (max_loops <= 0 || L == 0)
        return TRN_OK;
    loop_pool lp;
    memset(&lp, 0, sizeof lp);
    lp.g = g, lp.L = L;
    size_t total = 0;
    lp.len = malloc(L * sizeof(size_t)), lp.order = malloc(L * sizeof(size_t));
    lp.covered = calloc(T, 1), lp.started = calloc(C + 1, 1), lp.tried = calloc(L, 1);
    trn_status st = lp.len && lp.order && lp.covered && lp.started && lp.tried ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t l = 0; l < L && st == TRN_OK; ++l) {
        trn_triplet_graph_loop(g, l, NULL, 0, lp.len + l);
        total += lp.len[l];
        lp.longest = lp.len[l] > lp.longest ? lp.len[l] : lp.longest;
        lp.order[l] = l;
    }
    if (st == TRN_OK) {
        out->at = malloc(((size_t)max_loops + 1) * sizeof(size_t));
        out->node = malloc((total + 1) * sizeof(int));
        out->X = malloc((16 * total + 1) * sizeof(double));
        lp.nodes = malloc((lp.longest + 1) * sizeof(int));
        if (!out->at || !out->node || !out->X || !lp.nodes)
            st = TRN_ERR_NO_MEMORY;
    }
    /* longest first, ties by index: a counting sort on the lengths (a ball of a grid of views
       has tens of thousands of loops; the insertion sort this replaces was 12% of its time) */
    size_t *at = st == TRN_OK ? calloc(lp.longest + 2, sizeof(size_t)) : NULL;
    if (st == TRN_OK && !at)
        st = TRN_ERR_NO_MEMORY;
    if (st == TRN_OK) {
        for (size_t l = 0; l < L; ++l) /* at[longest - len + 1]: the loops of each length */
            ++at[lp.longest - lp.len[l] + 1];
        for (size_t k = 1; k <= lp.longest + 1; ++k) /* at[longest - len]: where they start */
            at[k] += at[k - 1];
        for (size_t l = 0; l < L; ++l)
            lp.order[at[lp.longest - lp.len[l]]++] = l;
    }
    free(at);
    if (st == TRN_OK)
        st = cover_loops(&lp, comp, usable, views, PT, sig, max_loops, out);
    if (st == TRN_OK)
        st = join_loops(out, sig);
    free(lp.len), free(lp.order), free(lp.covered), free(lp.started), free(lp.tried), free(lp.nodes);
    if (st != TRN_OK)
        loop_reg_free(out);
    return st;
}

/* trn_net_finish on each component's views apart (each in its own projective frame; a
 * track's observations in other components are not used there); the report's RMSEs are
 * over all of them (weighted by their observations), its counts summed. */
static trn_status finish_components(size_t m, size_t n, const double *tracks, const double *u, const double *S,
                                    const double *Pn, double *P, const int *vcomp, size_t C, int final_ba,
                                    double outlier_threshold, trn_network_report *rep)
{
    size_t *sel = malloc((m + 1) * sizeof(size_t));
    double *buf = malloc((4 * n * m + 33 * m + 1) * sizeof(double));
    if (!sel || !buf) {
        free(sel), free(buf);
        return TRN_ERR_NO_MEMORY;
    }
    double ss = 0.0, ss_ba = 0.0, obs = 0.0;
    int outliers = 0, iterations = 0, parts = 0;
    rep->worst_view = -1, rep->worst_view_rejected = 0.0, rep->inconsistent_views = 0, rep->rejected_share = 0.0;
    double seconds = 0.0;
    trn_status st = TRN_OK;
    for (size_t c = 0; c < C && st == TRN_OK; ++c) {
        size_t k = 0;
        for (size_t v = 0; v < m; ++v)
            if (vcomp[v] == (int)c)
                sel[k++] = v;
        if (k < 2)
            continue; /* one view alone has nothing to adjust */
        double *tr = buf, *uu = tr + 2 * n * k, *Sk = uu + 2 * n * k, *Pnk = Sk + 9 * k, *Pk = Pnk + 12 * k;
        size_t seen = 0;
        for (size_t t = 0; t < n; ++t)
            for (size_t q = 0; q < k; ++q) {
                memcpy(tr + 2 * (t * k + q), tracks + 2 * (t * m + sel[q]), 2 * sizeof(double));
                memcpy(uu + 2 * (t * k + q), u + 2 * (t * m + sel[q]), 2 * sizeof(double));
                seen += trn_net_seen(tr + 2 * (t * k + q));
            }
        for (size_t q = 0; q < k; ++q) {
            memcpy(Sk + 9 * q, S + 9 * sel[q], 9 * sizeof(double));
            memcpy(Pnk + 12 * q, Pn + 12 * sel[q], 12 * sizeof(double));
            memcpy(Pk + 12 * q, P + 12 * sel[q], 12 * sizeof(double));
        }
        trn_network_report r;
        memset(&r, 0, sizeof r);
        st = trn_net_finish(k, n, tr, uu, Sk, Pnk, Pk, final_ba, outlier_threshold, &r);
        /* the consensus check, per component (a refusal names the view in the input's indices) */
        if (r.worst_view >= 0 && r.worst_view_rejected > rep->worst_view_rejected)
            rep->worst_view_rejected = r.worst_view_rejected, rep->worst_view = (int)sel[r.worst_view];
        rep->inconsistent_views += r.inconsistent_views;
        rep->rejected_share = fmax(rep->rejected_share, r.rejected_share);
        if (st != TRN_OK)
            break;
        for (size_t q = 0; q < k; ++q)
            memcpy(P + 12 * sel[q], Pk + 12 * q, 12 * sizeof(double));
        const double w = (double)seen - (double)r.outliers;
        if (isfinite(r.rmse) && isfinite(r.rmse_ba) && w > 0.0) {
            ss += w * r.rmse * r.rmse;
            ss_ba += w * r.rmse_ba * r.rmse_ba;
            obs += w;
        }
        outliers += r.outliers;
        iterations = r.ba_iterations > iterations ? r.ba_iterations : iterations;
        seconds += r.seconds_ba;
        ++parts;
    }
    free(sel), free(buf);
    rep->rmse = obs > 0.0 ? sqrt(ss / obs) : NAN;
    rep->rmse_ba = obs > 0.0 ? sqrt(ss_ba / obs) : NAN;
    rep->outliers = outliers;
    rep->ba_iterations = iterations;
    rep->seconds_ba = seconds;
    rep->components_calibrated = parts;
    return st;
}


/* The working set of one whole-graph calibration: the graph of triplets and, per triplet, its
 * views, component, F's in normalised coordinates, gamma and its fit, cameras and frame. */
typedef struct gwork {
    trn_triplet_graph *g;
    size_t m, n, T, E, C, L;
    double *S, *u;                   /* per view: normalisation (9 m); normalised tracks (2 n m) */
    int *views, *comp;               /* 3 T; T */
    double *Fs, *gam, *sig, *X, *PT; /* 18 T; 4 T; T; the frames, 16 T; the cameras, 36 T */
    unsigned char *done, *usable;    /* T: framed; fitted */
    trn_net_adjacency adj;           /* triplets sharing a pair of views */
    double *Pn;                      /* 12 m: the cameras in normalised coordinates */
    loop_reg lr;
} gwork;

static void gwork_free(gwork *w)
{
    loop_reg_free(&w->lr);
    trn_net_adjacency_free(&w->adj);
    trn_triplet_graph_free(w->g);
    free(w->S), free(w->u), free(w->views), free(w->comp), free(w->Fs), free(w->gam), free(w->sig), free(w->X);
    free(w->PT), free(w->done), free(w->usable), free(w->Pn);
    memset(w, 0, sizeof *w);
}

static trn_status gwork_alloc(gwork *w)
{
    const size_t m = w->m, n = w->n, T = w->T;
    w->S = malloc(9 * m * sizeof(double)), w->u = malloc((2 * n * m + 1) * sizeof(double));
    w->views = malloc((3 * T + 1) * sizeof(int)), w->comp = malloc((T + 1) * sizeof(int));
    w->Fs = malloc((18 * T + 1) * sizeof(double)), w->gam = malloc((4 * T + 1) * sizeof(double));
    w->sig = malloc((T + 1) * sizeof(double)), w->X = malloc((16 * T + 1) * sizeof(double));
    w->PT = malloc((36 * T + 1) * sizeof(double));
    w->done = calloc(T + 1, 1), w->usable = calloc(T + 1, 1);
    w->Pn = calloc(12 * m, sizeof(double));
    return w->S && w->u && w->views && w->comp && w->Fs && w->gam && w->sig && w->X && w->PT && w->done &&
                   w->usable && w->Pn
               ? TRN_OK
               : TRN_ERR_NO_MEMORY;
}

/* The graph of triplets: of strong triplets (strong_triplet_tracks common tracks) first,
 * min_triplet_tracks only where the strong ones leave the views in more components. */
static trn_status build_graph(const trn_triplet_graph_options *go, const double *tracks, gwork *w)
{
    const int strong = go->strong_triplet_tracks > go->min_triplet_tracks;
    trn_triplet_graph_options gs = *go;
    if (strong)
        gs.min_triplet_tracks = go->strong_triplet_tracks;
    trn_status st = trn_triplet_graph_build(w->m, w->n, tracks, &gs, &w->g);
    if (st == TRN_OK)
        trn_triplet_graph_counts(w->g, NULL, &w->T, &w->E, &w->C, &w->L);
    if (strong && (st != TRN_OK || w->T == 0 || w->C > 1)) {
        trn_triplet_graph *gw = NULL;
        size_t T = 0, E = 0, C = 0, L = 0;
        const trn_status sw = trn_triplet_graph_build(w->m, w->n, tracks, go, &gw);
        if (sw == TRN_OK)
            trn_triplet_graph_counts(gw, NULL, &T, &E, &C, &L);
        if (sw == TRN_OK && T > 0 && (st != TRN_OK || w->T == 0 || C < w->C)) {
            trn_triplet_graph_free(w->g);
            w->g = gw, w->T = T, w->E = E, w->C = C, w->L = L, st = TRN_OK;
        } else {
            trn_triplet_graph_free(gw);
        }
    }
    return st;
}

/* Per triplet: its F's in normalised coordinates, gamma (trn_net_triplet_fit) and its three
 * cameras; a triplet that cannot be fitted is left out (usable 0, sigma infinite). */
static trn_status fit_triplets(const trn_triplet_graph_options *go, gwork *w)
{
    trn_status st = TRN_OK;
    for (size_t t = 0; t < w->T && st == TRN_OK; ++t) {
        int *tv = w->views + 3 * t;
        double *Ft = w->Fs + 18 * t;
        trn_triplet_graph_triplet(w->g, t, tv, NULL, w->comp + t);
        for (int r = 1; r < 3; ++r) {
            double F[9];
            trn_triplet_graph_fundamental(w->g, tv[0], tv[r], F);
            trn_net_fundamental_to_normalised(w->S + 9 * tv[0], w->S + 9 * tv[r], F, Ft + 9 * (r - 1));
        }
        const size_t v3[3] = {(size_t)tv[0], (size_t)tv[1], (size_t)tv[2]};
        st = trn_net_triplet_fit(w->m, w->n, w->u, v3, Ft, Ft + 9, 50, go->gamma_ransac_threshold * w->S[9 * v3[1]],
                                 (uint64_t)t, w->gam + 4 * t, w->sig + t, NULL, NULL);
        w->usable[t] = st == TRN_OK;
        if (st == TRN_ERR_TOO_FEW_POINTS || st == TRN_ERR_DEGENERATE) { /* left out, not fatal */
            st = TRN_OK;
            w->sig[t] = INFINITY;
            memset(w->PT + 36 * t, 0, 36 * sizeof(double));
            continue;
        }
        if (st == TRN_OK)
            st = trn_triplet_cameras(Ft, Ft + 9, w->gam + 4 * t, w->PT + 36 * t);
    }
    return st;
}

/* The triplets adjacent in the graph (sharing a pair of views). */
static trn_status triplet_adjacency(gwork *w)
{
    int *ends = malloc((2 * w->E + 2) * sizeof(int));
    if (!ends)
        return TRN_ERR_NO_MEMORY;
    for (size_t e = 0; e < w->E; ++e)
        trn_triplet_graph_edge(w->g, e, ends + 2 * e);
    const trn_status st = trn_net_adjacency_make(w->T, w->E, ends, &w->adj);
    free(ends);
    return st;
}

/* Every triplet's frame X: the registered loops' first (CDKS §3.3.2), then every other triplet
 * along a breadth-first forest from them, or from its component's best-fitting triplet when no
 * loop of it is registered: X_b = G X_a with P_b G ~ P_a on the two shared views. */
static trn_status chain_frames(gwork *w)
{
    const size_t T = w->T, C = w->C;
    int *croot = malloc((C + 1) * sizeof(int)), *queue = malloc((T + 1) * sizeof(int));
    unsigned char *seeded = calloc(C + 1, 1);
    if (!croot || !queue || !seeded) {
        free(croot), free(queue), free(seeded);
        return TRN_ERR_NO_MEMORY;
    }
    for (size_t c = 0; c < C; ++c)
        croot[c] = -1;
    for (size_t t = 0; t < T; ++t)
        if (w->usable[t] && (croot[w->comp[t]] < 0 || w->sig[t] < w->sig[croot[w->comp[t]]]))
            croot[w->comp[t]] = (int)t;
    const loop_reg *lr = &w->lr;
    for (size_t i = lr->count ? lr->at[lr->count] : 0; i-- > 0;) { /* the first occurrence wins */
        memcpy(w->X + 16 * (size_t)lr->node[i], lr->X + 16 * i, 16 * sizeof(double));
        w->done[lr->node[i]] = 1;
    }
    size_t head = 0, tail = 0;
    for (size_t t = 0; t < T; ++t)
        if (w->done[t])
            queue[tail++] = (int)t, seeded[w->comp[t]] = 1;
    for (size_t c = 0; c < C; ++c) /* components without a registered loop: from their root */
        if (!seeded[c] && croot[c] >= 0) {
            static const double eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
            memcpy(w->X + 16 * (size_t)croot[c], eye, sizeof eye);
            w->done[croot[c]] = 1;
            queue[tail++] = croot[c];
        }
    trn_status st = TRN_OK;
    while (head < tail && st == TRN_OK) {
        const size_t a = (size_t)queue[head++];
        for (size_t k = w->adj.start[a]; k < w->adj.start[a + 1] && st == TRN_OK; ++k) {
            const size_t b = (size_t)w->adj.to[k];
            if (w->done[b] || !w->usable[b])
                continue;
            double G[16];
            st = pair_change(w->views, w->PT, a, b, G);
            if (st == TRN_ERR_DEGENERATE) {
                st = TRN_OK; /* reach b through another neighbour */
                continue;
            }
            if (st != TRN_OK)
                break;
            trn_la_matmul(4, 4, 4, G, w->X + 16 * a, w->X + 16 * b);
            trn_normalize(w->X + 16 * b, 16, w->X + 16 * b);
            w->done[b] = 1;
            queue[tail++] = (int)b;
        }
    }
    free(croot), free(queue), free(seeded);
    return st;
}

/* One view's camera, Eq. 18 over its estimates from every framed triplet of component vc that
 * holds it, once per loop the triplet lies in (Eq. 17); Q, W hold them. 0 when it has none. */
static trn_status view_camera(const gwork *w, size_t c, int vc, const unsigned char *in_loop, double *Q, double *W,
                              int *count)
{
    const loop_reg *lr = &w->lr;
    const size_t T = w->T, n_loop_est = lr->count ? lr->at[lr->count] : 0;
    int Sn = 0;
    for (size_t e = 0; e < T + n_loop_est; ++e) {
        const size_t t = e < T ? e : (size_t)lr->node[e - T];
        if (!w->done[t] || (e < T && in_loop[t]) || w->comp[t] != vc)
            continue;
        const double *Xt = e < T ? w->X + 16 * t : lr->X + 16 * (e - T);
        for (int r = 0; r < 3; ++r) {
            if ((size_t)w->views[3 * t + r] != c)
                continue;
            trn_la_matmul(3, 4, 4, w->PT + 36 * t + 12 * r, Xt, Q + 12 * (size_t)Sn);
            if (trn_normalize(Q + 12 * (size_t)Sn, 12, Q + 12 * (size_t)Sn) == 0.0)
                continue;
            W[Sn++] = 1.0 / w->sig[t];
        }
    }
    *count = Sn;
    return Sn ? trn_net_camera_from_estimates(Sn, Q, W, w->Pn + 12 * c) : TRN_OK;
}

/* Every view's camera (Pn) and component (vcomp: the largest component with a framed triplet
 * holding it, -1 if none). */
static trn_status view_cameras(gwork *w, int *vcomp)
{
    const size_t T = w->T, n_est = T + (w->lr.count ? w->lr.at[w->lr.count] : 0);
    double *Q = malloc((12 * n_est + 12) * sizeof(double)), *W = malloc((n_est + 1) * sizeof(double));
    unsigned char *in_loop = calloc(T + 1, 1);
    size_t *votes = calloc(w->C + 1, sizeof(size_t));
    trn_status st = Q && W && in_loop && votes ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t i = 0; st == TRN_OK && w->lr.count && i < w->lr.at[w->lr.count]; ++i)
        in_loop[w->lr.node[i]] = 1;
    for (size_t t = 0; t < T && st == TRN_OK; ++t) /* the framed triplets per component */
        votes[w->comp[t]] += w->done[t];
    for (size_t c = 0; c < w->m && st == TRN_OK; ++c) {
        /* a view in triplets of several components is calibrated in the largest of them */
        int vc = -1, count = 0;
        for (size_t t = 0; t < T; ++t) {
            const int *tv = w->views + 3 * t, k = w->comp[t];
            if (w->done[t] && (tv[0] == (int)c || tv[1] == (int)c || tv[2] == (int)c) &&
                (vc < 0 || votes[k] > votes[vc] || (votes[k] == votes[vc] && k < vc)))
                vc = k;
        }
        if (vc >= 0)
            st = view_camera(w, c, vc, in_loop, Q, W, &count);
        vcomp[c] = count ? vc : -1;
    }
    free(Q), free(W), free(in_loop), free(votes);
    return st;
}

/* The graph's frames, cameras and finish from the fitted triplets of w, with up to `loops`
 * loops registered: register_loops, chain_frames, view_cameras (vcomp: m), back to pixels,
 * the wrong-match removal and BA per component. A second call (fewer loops) starts from the
 * same fitted triplets. */
static trn_status register_and_finish(gwork *w, const trn_triplet_graph_options *go, int loops, int final_ba,
                                      const double *tracks, double *P, int *vcomp, trn_network_report *rep,
                                      int *view_component)
{
    const size_t m = w->m, n = w->n;
    loop_reg_free(&w->lr);
    memset(w->done, 0, w->T + 1);
    memset(w->Pn, 0, 12 * m * sizeof(double));
    const double t1 = trn_net_seconds();
    trn_status st = register_loops(w->g, w->T, w->L, w->comp, w->C, w->usable, w->views, w->PT, w->sig, loops, &w->lr);
    rep->loops_registered = (int)w->lr.count;
    if (st == TRN_OK)
        st = chain_frames(w);
    const double t2 = trn_net_seconds();
    rep->seconds_gamma += t2 - t1;
    if (st == TRN_OK)
        st = view_cameras(w, vcomp);
    int calibrated = 0;
    for (size_t c = 0; c < m && st == TRN_OK; ++c)
        calibrated += vcomp[c] >= 0;
    if (st == TRN_OK && calibrated == 0) /* no triplet could be fitted */
        st = TRN_ERR_TOO_FEW_POINTS;
    if (st != TRN_OK)
        return st;
    if (view_component)
        memcpy(view_component, vcomp, m * sizeof(int));
    /* back to pixels; views outside the calibrated component stay zero */
    memset(P, 0, 12 * m * sizeof(double));
    for (size_t c = 0; c < m; ++c)
        if (trn_max_abs(w->Pn + 12 * c, 12) != 0.0)
            trn_net_camera_to_pixels(w->S + 9 * c, w->Pn + 12 * c, P + 12 * c);
    rep->seconds_registration = trn_net_seconds() - t2;
    st = finish_components(m, n, tracks, w->u, w->S, w->Pn, P, vcomp, w->C, final_ba, go->outlier_threshold, rep);
    /* views in several components, or in none: the partial result is written (each component
     * in its own frame), said so by the status */
    int apart = 0;
    for (size_t v = 0; v < m && !apart; ++v)
        apart = vcomp[v] < 0 || vcomp[v] != vcomp[0];
    return st == TRN_OK && apart ? TRN_ERR_DISCONNECTED : st;
}

/* The graph as one. A refusal of the consensus check after loop registration is tried again
 * on the spanning forest alone (registration_loops 0), from the same fitted triplets: nearly
 * degenerate loops can place one view wrong where the tree's chain of pairs does not
 * (measured on 20-view windows of a 1000-view ring, views 0.36 deg apart: 6 of 100 refused
 * with loops, one view losing 70-92% of its observations; all 6 at the optimum on the tree). */
trn_status trn_net_calibrate_graph_whole(const trn_triplet_graph_options *graph_options, int final_ba, size_t m,
                                         size_t n, const double *tracks, double *P, trn_network_report *report,
                                         int *view_component)
{
    if (!tracks || !P)
        return TRN_ERR_NULL_POINTER;
    if (final_ba < 0)
        return TRN_ERR_INVALID_ARGUMENT;
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    trn_triplet_graph_options go = trn_net_graph_options(graph_options);
    const double t0 = trn_net_seconds();
    gwork w;
    memset(&w, 0, sizeof w);
    w.m = m, w.n = n;
    trn_status st = build_graph(&go, tracks, &w);
    if (st != TRN_OK) {
        gwork_free(&w);
        return st;
    }
    rep.triplets = (int)w.T, rep.loops = (int)w.L;
    int *vcomp = malloc((m + 1) * sizeof(int));
    st = vcomp ? gwork_alloc(&w) : TRN_ERR_NO_MEMORY;
    if (st == TRN_OK && w.T == 0)
        st = TRN_ERR_TOO_FEW_POINTS;
    if (st == TRN_OK)
        st = trn_net_normalise_views(m, n, tracks, w.S, w.u, 1);
    if (st == TRN_OK)
        st = fit_triplets(&go, &w);
    rep.seconds_fundamental = trn_net_seconds() - t0;
    if (st == TRN_OK)
        st = triplet_adjacency(&w);
    if (st == TRN_OK) {
        trn_network_report first = rep;
        st = register_and_finish(&w, &go, go.registration_loops, final_ba, tracks, P, vcomp, &first,
                                 view_component);
        if (st == TRN_ERR_NO_CONSENSUS && go.registration_loops > 0) {
            trn_network_report tree = rep;
            const trn_status again =
                register_and_finish(&w, &go, 0, final_ba, tracks, P, vcomp, &tree, view_component);
            if (again == TRN_OK || again == TRN_ERR_DISCONNECTED)
                st = again, first = tree; /* else the first refusal and its report */
        }
        if ((st == TRN_OK || st == TRN_ERR_DISCONNECTED || st == TRN_ERR_NO_CONSENSUS) && report)
            *report = first; /* a refusal says why */
    }
    free(vcomp);
    gwork_free(&w);
    return st;
}
