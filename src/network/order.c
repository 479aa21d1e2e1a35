/* A large view graph whose views form a closed band: a turntable or two interleaved orbits
 * given in any order, a video that returns to its start. Its order along the band comes from
 * the view graph alone (the Laplacian's second and third eigenvectors place a closed band's
 * views on a circle); in that order the ring pipeline (trn_network_calibrate: consecutive
 * triplets, overlapping segments, Prop. 2 around the loop) calibrates it, where the graph's
 * clusters, balls of a few degrees of arc, cannot be registered at 1000 views
 * (docs/network.md, "At scale"). */
#include "network/internal.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

trn_status trn_net_view_pair_counts(size_t m, size_t n, const double *tracks, unsigned *count)
{
    size_t *seen = malloc((m + 1) * sizeof(size_t));
    if (!seen)
        return TRN_ERR_NO_MEMORY;
    memset(count, 0, m * m * sizeof(unsigned));
    for (size_t t = 0; t < n; ++t) {
        size_t k = 0;
        for (size_t v = 0; v < m; ++v)
            if (trn_net_seen(tracks + 2 * (t * m + v)))
                seen[k++] = v;
        for (size_t a = 0; a < k; ++a)
            for (size_t b = a + 1; b < k; ++b)
                ++count[seen[a] * m + seen[b]];
    }
    free(seen);
    return TRN_OK;
}

typedef struct angle_of {
    double angle;
    size_t view;
} angle_of;

static int by_angle(const void *pa, const void *pb)
{
    const angle_of *a = (const angle_of *)pa, *b = (const angle_of *)pb;
    if (a->angle != b->angle)
        return a->angle < b->angle ? -1 : 1;
    return a->view < b->view ? -1 : a->view > b->view;
}

int trn_net_ring_order(size_t m, const unsigned *count, unsigned least, size_t *order)
{
    if (m < 8 || m > TRN_NET_RING_ORDER_MAX_VIEWS)
        return 0;
    double *L = calloc(m * m, sizeof(double)), *w = malloc(m * sizeof(double)), *Z = malloc(2 * m * sizeof(double));
    lapack_int *isuppz = malloc(4 * sizeof(lapack_int)), found = 0;
    angle_of *ang = malloc(m * sizeof(angle_of));
    size_t *pos = malloc(m * sizeof(size_t));
    int *cover = calloc(m + 1, sizeof(int));
    int ring = -1;
    if (!L || !w || !Z || !isuppz || !ang || !pos || !cover)
        goto out;
    /* L = D - W, W the shared tracks of the pairs of views sharing `least` or more */
    for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b)
            if (count[a * m + b] >= least) {
                const double c = (double)count[a * m + b];
                L[a * m + b] = L[b * m + a] = -c;
                L[a * m + a] += c, L[b * m + b] += c;
            }
    ring = 0;
    if (LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', (lapack_int)m, L, (lapack_int)m, 0.0, 0.0, 2, 3, 0.0, &found, w,
                       Z, 2, isuppz) != 0 ||
        found != 2 || !(w[0] > 0.0)) /* not connected: no band */
        goto out;
    for (size_t v = 0; v < m; ++v)
        ang[v].angle = atan2(Z[2 * v + 1], Z[2 * v]), ang[v].view = v;
    qsort(ang, m, sizeof *ang, by_angle);
    for (size_t i = 0; i < m; ++i)
        order[i] = ang[i].view, pos[ang[i].view] = i;
    /* a closed band: every pair of views sharing tracks within m / TRN_NET_RING_SPAN_DIVISOR
     * places of each other round the circle, and every gap between consecutive places crossed
     * by two such pairs or more (a path's two ends, or a graph that is not a band, fail) */
    const size_t span_max = m / TRN_NET_RING_SPAN_DIVISOR;
    for (size_t a = 0; a < m; ++a)
        for (size_t b = a + 1; b < m; ++b) {
            if (count[a * m + b] < least)
                continue;
            size_t p = pos[a], q = pos[b];
            if (p > q) {
                const size_t s = p;
                p = q, q = s;
            }
            if (q - p <= m - (q - p)) { /* the short way, p .. q */
                if (q - p > span_max)
                    goto out;
                ++cover[p], --cover[q];
            } else { /* round through place 0: q .. m, 0 .. p */
                if (m - (q - p) > span_max)
                    goto out;
                ++cover[q], --cover[m], ++cover[0], --cover[p];
            }
        }
    int crossing = 0;
    ring = 1;
    for (size_t i = 0; i < m && ring; ++i) {
        crossing += cover[i];
        ring = crossing >= 2;
    }
out:
    free(L), free(w), free(Z), free(isuppz), free(ang), free(pos), free(cover);
    return ring;
}

trn_status trn_net_calibrate_graph_ring(const trn_triplet_graph_options *go, int final_ba, size_t m, size_t n,
                                        const double *tracks, double *P, trn_network_report *report)
{
    unsigned *count = malloc(m * m * sizeof(unsigned));
    size_t *order = malloc(m * sizeof(size_t));
    trn_status st = count && order ? trn_net_view_pair_counts(m, n, tracks, count) : TRN_ERR_NO_MEMORY;
    const int ring = st == TRN_OK ? trn_net_ring_order(m, count, (unsigned)go->min_pair_tracks, order) : 0;
    free(count);
    if (st == TRN_OK && ring < 0)
        st = TRN_ERR_NO_MEMORY;
    if (st == TRN_OK && ring == 0)
        st = TRN_ERR_DISCONNECTED; /* not a band: the caller's other paths */
    double *t = st == TRN_OK ? malloc(2 * n * m * sizeof(double)) : NULL, *Pr = t ? malloc(12 * m * sizeof(double)) : NULL;
    if (st == TRN_OK && !Pr)
        st = TRN_ERR_NO_MEMORY;
    if (st == TRN_OK) {
        for (size_t r = 0; r < n; ++r) /* the tracks in the band's order */
            for (size_t i = 0; i < m; ++i)
                memcpy(t + 2 * (r * m + i), tracks + 2 * (r * m + order[i]), 2 * sizeof(double));
        trn_network_options no;
        trn_network_options_init(&no);
        no.final_ba = final_ba;
        no.gamma_ransac_threshold = go->gamma_ransac_threshold;
        no.outlier_threshold = go->outlier_threshold;
        no.threads = go->threads;
        trn_network_report rep;
        memset(&rep, 0, sizeof rep);
        st = trn_network_calibrate(m, n, t, &no, Pr, &rep);
        if (st == TRN_OK && rep.ring_open) /* a chain of it only: not the whole graph */
            st = TRN_ERR_DISCONNECTED;
        if (st == TRN_OK) {
            for (size_t i = 0; i < m; ++i)
                memcpy(P + 12 * order[i], Pr + 12 * i, 12 * sizeof(double));
            rep.ring_order = 1;
            if (report)
                *report = rep;
        }
    }
    free(order), free(t), free(Pr);
    return st;
}
