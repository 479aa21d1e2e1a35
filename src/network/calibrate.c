/* The network's entry points. trn_network_calibrate (CDKS §3): the options, the argument checks,
 * and which pipeline a sequence goes through: the ring or sequence as one (sequence.c), a large
 * ring by overlapping segments (segments.c), or a ring that does not close as its longest chain.
 * trn_network_calibrate_graph: a large graph by overlapping clusters (segments.c), else as one
 * graph (calibrate_graph.c). */
#include "network/internal.h"
#include "common/blas_threads.h"
#include "common/vec.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void trn_network_options_init(trn_network_options *o)
{
    if (!o)
        return;
    o->approach = TRN_NETWORK_ALTERNATING;
    o->closed = 1;
    o->max_correspondences = 50;
    o->lp_epsilon = 1e-6;
    o->lp_max_iterations = 20;
    o->lp_step_bound = 0.0;
    o->weighted = 1;
    o->final_ba = TRN_NETWORK_FINAL_BA;
    o->fundamental_threshold = 1.5;
    o->registration = TRN_REGISTRATION_SVD;
    trn_loop_alternating_options ao;
    trn_loop_alternating_options_init(&ao);
    o->alt_k = ao.K;
    o->alt_max_iterations = ao.max_iterations;
    o->gamma_ransac_threshold = 2.0;
    o->outlier_threshold = 4.0;
    o->segment_views = TRN_NETWORK_SEGMENT_VIEWS;
    o->segment_threshold = TRN_NETWORK_SEGMENT_THRESHOLD;
    o->threads = 0;
}

/* For every view v of the ring, the tracks seen by v and v + 1 (pairs[v]) and by v, v + 1 and
 * v + 2 (triples[v]), indices mod m; one pass over the tracks in memory order. */
static void consecutive_counts(size_t m, size_t n, const double *tracks, size_t *pairs, size_t *triples)
{
    memset(pairs, 0, m * sizeof *pairs);
    memset(triples, 0, m * sizeof *triples);
    for (size_t t = 0; t < n; ++t) {
        const double *row = tracks + 2 * t * m;
        for (size_t v = 0; v < m; ++v) {
            if (!trn_net_seen(row + 2 * v) || !trn_net_seen(row + 2 * ((v + 1) % m)))
                continue;
            ++pairs[v];
            triples[v] += (size_t)trn_net_seen(row + 2 * ((v + 2) % m));
        }
    }
}

/* A ring whose consecutive triplets do not all share TRN_RING_MIN_TRACKS tracks (or whose
 * consecutive pairs do not share 8) does not close: the longest chain of triplets that do
 * is calibrated as an open sequence, its views rotated to the front; the others get zero
 * cameras. The report says which triplets lacked data and which chain was calibrated. */
static trn_status calibrate_ring_or_chain(const trn_network_options *o, size_t m, size_t n, const double *tracks,
                                          double *P, trn_network_report *report)
{
    int *ok = malloc(m * sizeof *ok);
    size_t *pairs = malloc(2 * m * sizeof *pairs), *triples = pairs + m;
    if (!ok || !pairs) {
        free(ok), free(pairs);
        return TRN_ERR_NO_MEMORY;
    }
    consecutive_counts(m, n, tracks, pairs, triples);
    int weak = 0;
    size_t first_weak = m, weakest = (size_t)-1;
    for (size_t v = 0; v < m; ++v) {
        const size_t c3 = triples[v], p01 = pairs[v], p12 = pairs[(v + 1) % m];
        ok[v] = c3 >= TRN_RING_MIN_TRACKS && p01 >= 8 && p12 >= 8;
        if (!ok[v]) {
            ++weak;
            if (first_weak == m)
                first_weak = v;
            if (c3 < weakest)
                weakest = c3;
        }
    }
    free(pairs);
    if (!weak) {
        free(ok);
        if (o->segment_threshold > 0 && m > (size_t)o->segment_threshold)
            return trn_net_calibrate_segments(o, m, n, tracks, P, report);
        return trn_net_calibrate_ordered(*o, m, n, tracks, P, report);
    }
    /* the longest run of good triplets around the ring, starting after a weak one */
    size_t best_len = 0, best_start = 0;
    for (size_t k = 0; k < m; ++k) {
        const size_t v = (first_weak + 1 + k) % m;
        if (!ok[v])
            continue;
        if (k && ok[(v + m - 1) % m])
            continue; /* not the start of a run */
        size_t len = 0;
        while (len < m && ok[(v + len) % m])
            ++len;
        if (len > best_len)
            best_len = len, best_start = v;
    }
    free(ok);
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    rep.ring_open = 1;
    rep.weak_triplets = weak;
    rep.first_weak_triplet = (int)first_weak;
    rep.weakest_tracks = (int)weakest;
    const size_t views = best_len + 2; /* triplets t .. t+len-1 cover views t .. t+len+1 */
    rep.chain_first = (int)best_start;
    rep.chain_views = best_len ? (int)views : 0;
    if (best_len < 1 || views < 3) {
        if (report)
            *report = rep;
        return TRN_ERR_TOO_FEW_POINTS;
    }
    double *sub = malloc(2 * n * views * sizeof *sub + 1), *Ps = malloc(12 * views * sizeof *Ps);
    if (!sub || !Ps) {
        free(sub), free(Ps);
        return TRN_ERR_NO_MEMORY;
    }
    for (size_t t = 0; t < n; ++t)
        for (size_t k = 0; k < views; ++k)
            memcpy(sub + 2 * (t * views + k), tracks + 2 * (t * m + (best_start + k) % m), 2 * sizeof(double));
    trn_network_options oo = *o;
    oo.closed = 0;
    trn_network_report cr;
    const trn_status st = trn_net_calibrate_ordered(oo, views, n, sub, Ps, &cr);
    if (st == TRN_OK || st == TRN_ERR_NO_CONSENSUS) { /* the chain's report, with the ring's facts */
        cr.ring_open = rep.ring_open, cr.weak_triplets = rep.weak_triplets;
        cr.first_weak_triplet = rep.first_weak_triplet, cr.weakest_tracks = rep.weakest_tracks;
        cr.chain_first = rep.chain_first, cr.chain_views = rep.chain_views;
        if (cr.worst_view >= 0) /* back to the ring's view indices */
            cr.worst_view = (int)(((size_t)cr.worst_view + best_start) % m);
        rep = cr;
    }
    if (st == TRN_OK) {
        memset(P, 0, 12 * m * sizeof(double));
        for (size_t k = 0; k < views; ++k)
            memcpy(P + 12 * ((best_start + k) % m), Ps + 12 * k, 12 * sizeof(double));
    }
    if (report && (st == TRN_OK || st == TRN_ERR_TOO_FEW_POINTS || st == TRN_ERR_NO_CONSENSUS))
        *report = rep;
    free(sub), free(Ps);
    /* the chain leaves views out: a partial result (written), said so by the status */
    return st == TRN_OK && views < m ? TRN_ERR_DISCONNECTED : st;
}

trn_status trn_network_calibrate(size_t m, size_t n, const double *tracks,
                                 const trn_network_options *options, double *P, trn_network_report *report)
{
    if (!tracks || !P)
        return TRN_ERR_NULL_POINTER;
    trn_network_options o;
    if (options)
        o = *options;
    else
        trn_network_options_init(&o);
    if ((o.approach != TRN_NETWORK_NONE && o.approach != TRN_NETWORK_LP && o.approach != TRN_NETWORK_ALTERNATING) ||
        (o.closed != 0 && o.closed != 1) || !(o.alt_k > 1.0) || !(o.alt_k < 20.0) || o.alt_max_iterations < 0 ||
        !(o.gamma_ransac_threshold >= 0.0) || !isfinite(o.gamma_ransac_threshold) ||
        !(o.outlier_threshold >= 0.0) || !isfinite(o.outlier_threshold) ||
        o.max_correspondences < 0 || o.lp_max_iterations < 0 || !(o.lp_epsilon > 0.0) ||
        !(o.lp_epsilon < 1.0) || !(o.lp_step_bound >= 0.0) || !isfinite(o.lp_step_bound) ||
        (o.weighted != 0 && o.weighted != 1) || o.final_ba < 0 ||
        !(o.fundamental_threshold > 0.0) || !isfinite(o.fundamental_threshold) ||
        (o.registration != TRN_REGISTRATION_SVD && o.registration != TRN_REGISTRATION_CHAIN) ||
        o.segment_views < 4 || o.segment_views > 1000 || o.segment_threshold < 0 || o.threads < 0)
        return TRN_ERR_INVALID_ARGUMENT;
    if (m < (o.closed ? 4u : 3u) || m > 100000)
        return TRN_ERR_INVALID_ARGUMENT;
    if (n > SIZE_MAX / (2 * m * sizeof(double)))
        return TRN_ERR_INVALID_ARGUMENT;
    trn_status st = trn_net_check_tracks(m, n, tracks);
    if (st != TRN_OK)
        return st;
    if (o.approach == TRN_NETWORK_LP && o.closed && !trn_net_lp_available())
        return TRN_ERR_UNSUPPORTED;
    const int blas = trn_blas_single_begin(); /* small LAPACK calls: no OpenBLAS threads (blas_threads.h) */
    st = o.closed ? calibrate_ring_or_chain(&o, m, n, tracks, P, report)
                  : trn_net_calibrate_ordered(o, m, n, tracks, P, report);
    trn_blas_single_end(blas);
    return st;
}

/* Any view graph: above cluster_threshold views as a ring when its views form a closed band
 * (order.c), else by overlapping clusters (segments.c); else, or when a cluster refuses, as one
 * graph (calibrate_graph.c). */
trn_status trn_network_calibrate_graph(size_t m, size_t n, const double *tracks,
                                       const trn_triplet_graph_options *graph_options, int final_ba, double *P,
                                       trn_network_report *report,
                                       int *view_component)
{
    trn_triplet_graph_options go = trn_net_graph_options(graph_options);
    if (go.cluster_views < 6 || go.cluster_views > 1000 || go.cluster_threshold < 0 || go.threads < 0 ||
        (go.ring_order != 0 && go.ring_order != 1))
        return TRN_ERR_INVALID_ARGUMENT;
    const int blas = trn_blas_single_begin(); /* small LAPACK calls: no OpenBLAS threads (blas_threads.h) */
    trn_status st = TRN_ERR_DISCONNECTED;
    const int large = tracks && P && final_ba >= 0 && go.cluster_threshold > 0 && m > (size_t)go.cluster_threshold &&
                      m <= 4096 && n <= SIZE_MAX / (2 * m * sizeof(double)) && trn_net_check_tracks(m, n, tracks) == TRN_OK;
    trn_network_report lr; /* the large graph's paths': a band as a ring, else the clusters */
    memset(&lr, 0, sizeof lr);
    if (large && go.ring_order)
        st = trn_net_calibrate_graph_ring(&go, final_ba, m, n, tracks, P, &lr);
    if (large && st != TRN_OK && st != TRN_ERR_NO_MEMORY) {
        memset(&lr, 0, sizeof lr);
        st = trn_net_calibrate_graph_clusters(&go, final_ba, m, n, tracks, P, &lr);
    }
    if (st == TRN_OK && report)
        *report = lr;
    if (st == TRN_OK && view_component)
        for (size_t v = 0; v < m; ++v)
            view_component[v] = trn_max_abs(P + 12 * v, 12) > 0.0 ? 0 : -1;
    if (st != TRN_OK && st != TRN_ERR_NO_MEMORY) /* small, or a cluster refused: the graph as one */
        st = trn_net_calibrate_graph_whole(&go, final_ba, m, n, tracks, P, report, view_component);
    trn_blas_single_end(blas);
    return st;
}
