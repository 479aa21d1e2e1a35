/* Calibrating any view graph through its graph of triplets: gamma per triplet, the frames
 * chained along a breadth-first spanning tree of the graph of triplets, the cameras of
 * CDKS Eq. 18 over every triplet that sees a view, then the projective bundle adjustment. */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* gamma and sigma of triplet (base, j, k) over its correspondences with the smallest
 * Sampson distances (normalised coordinates u). */
static trn_status triplet_fit(size_t m, size_t n, const double *u, const int v[3], const double *Fij,
                              const double *Fik, int max_corr, double gamma[4], double *sigma)
{
    const size_t views[3] = {(size_t)v[0], (size_t)v[1], (size_t)v[2]};
    double *c = NULL;
    size_t K = 0;
    if (trn_net_triplet_correspondences(m, n, u, views, Fij, Fik, max_corr, &c, &K) != TRN_OK)
        return TRN_ERR_NO_MEMORY;
    double rms = 0.0;
    const trn_status st = K < 4 ? TRN_ERR_TOO_FEW_POINTS : trn_triplet_gamma_transfer(Fij, Fik, K, c, 6, gamma, &rms);
    *sigma = fmax(rms, 1e-6);
    free(c);
    return st;
}

trn_status trn_network_calibrate_graph(const trn_triplet_graph_options *graph_options, int final_ba, size_t m,
                                       size_t n, const double *tracks, double *P, trn_network_report *report,
                                       int *view_component)
{
    if (!tracks || !P)
        return TRN_ERR_NULL_POINTER;
    if (final_ba < 0)
        return TRN_ERR_INVALID_ARGUMENT;
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    const double t0 = trn_net_seconds();
    trn_triplet_graph *g = NULL;
    trn_status st = trn_triplet_graph_build(graph_options, m, n, tracks, &g);
    if (st != TRN_OK)
        return st;
    size_t T = 0, E = 0, C = 0, L = 0;
    trn_triplet_graph_counts(g, NULL, &T, &E, &C, &L);
    rep.triplets = (int)T;
    rep.loops = (int)L;
    double *S = malloc(9 * m * sizeof(double)), *u = malloc((2 * n * m + 1) * sizeof(double));
    int *views = malloc((3 * T + 1) * sizeof(int)), *comp = malloc((T + 1) * sizeof(int));
    double *Fs = malloc((18 * T + 1) * sizeof(double)), *gam = malloc((4 * T + 1) * sizeof(double));
    double *sig = malloc((T + 1) * sizeof(double)), *X = malloc((16 * T + 1) * sizeof(double));
    unsigned char *done = calloc(T + 1, 1);
    int *queue = malloc((T + 1) * sizeof(int)), *ends = malloc((2 * E + 2) * sizeof(int));
    size_t *first = calloc(T + 1, sizeof(size_t)), *adj = malloc((2 * E + 1) * sizeof(size_t));
    double *Pn = calloc(12 * m, sizeof(double)), *Q = NULL, *W = NULL;
    if (!S || !u || !views || !comp || !Fs || !gam || !sig || !X || !done || !queue || !ends || !first || !adj ||
        !Pn) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    if (T == 0) {
        st = TRN_ERR_TOO_FEW_POINTS;
        goto done;
    }
    st = trn_net_normalise_views(m, n, tracks, S, u);
    if (st != TRN_OK)
        goto done;
    /* per triplet: F's in normalised coordinates, gamma */
    for (size_t t = 0; t < T && st == TRN_OK; ++t) {
        trn_triplet_graph_triplet(g, t, views + 3 * t, NULL, comp + t);
        for (int r = 1; r < 3 && st == TRN_OK; ++r) {
            double F[9];
            const int a = views[3 * t], b = views[3 * t + r];
            trn_triplet_graph_fundamental(g, a, b, F);
            trn_net_fundamental_to_normalised(S + 9 * a, S + 9 * b, F, Fs + 18 * t + 9 * (r - 1));
        }
        if (st == TRN_OK)
            st = triplet_fit(m, n, u, views + 3 * t, Fs + 18 * t, Fs + 18 * t + 9, 50, gam + 4 * t, sig + t);
    }
    const double t1 = trn_net_seconds();
    rep.seconds_fundamental = t1 - t0;
    if (st != TRN_OK)
        goto done;
    /* the component with the most triplets, from its triplet with the smallest sigma */
    size_t *size = calloc(C + 1, sizeof(size_t));
    if (!size) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    for (size_t t = 0; t < T; ++t)
        ++size[comp[t]];
    int best = 0;
    for (size_t c = 1; c < C; ++c)
        if (size[c] > size[best])
            best = (int)c;
    free(size);
    int root = -1;
    for (size_t t = 0; t < T; ++t)
        if (comp[t] == best && (root < 0 || sig[t] < sig[root]))
            root = (int)t;
    /* adjacency */
    for (size_t e = 0; e < E; ++e) {
        trn_triplet_graph_edge(g, e, ends + 2 * e);
        ++first[ends[2 * e]];
        ++first[ends[2 * e + 1]];
    }
    {
        size_t acc = 0;
        for (size_t t = 0; t <= T; ++t) {
            const size_t c = t < T ? first[t] : 0;
            first[t] = acc;
            acc += c;
        }
        size_t *fill = malloc((T + 1) * sizeof(size_t));
        if (!fill) {
            st = TRN_ERR_NO_MEMORY;
            goto done;
        }
        memcpy(fill, first, (T + 1) * sizeof(size_t));
        for (size_t e = 0; e < E; ++e) {
            adj[fill[ends[2 * e]]++] = (size_t)ends[2 * e + 1];
            adj[fill[ends[2 * e + 1]]++] = (size_t)ends[2 * e];
        }
        free(fill);
    }
    /* frames along the BFS tree: X_B = G X_A with P_B G ≅ P_A on the two shared views */
    {
        static const double eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        memcpy(X + 16 * (size_t)root, eye, sizeof eye);
        done[root] = 1;
        size_t head = 0, tail = 0;
        queue[tail++] = root;
        while (head < tail && st == TRN_OK) {
            const size_t a = (size_t)queue[head++];
            double PA[36];
            st = trn_triplet_cameras(Fs + 18 * a, Fs + 18 * a + 9, gam + 4 * a, PA);
            for (size_t k = first[a]; k < first[a + 1] && st == TRN_OK; ++k) {
                const size_t b = adj[k];
                if (done[b])
                    continue;
                double PB[36], G[16];
                st = trn_triplet_cameras(Fs + 18 * b, Fs + 18 * b + 9, gam + 4 * b, PB);
                if (st != TRN_OK)
                    break;
                /* the two views they share */
                int sh[2][2], ns = 0;
                for (int p = 0; p < 3 && ns < 2; ++p)
                    for (int q = 0; q < 3; ++q)
                        if (views[3 * a + p] == views[3 * b + q] && ns < 2) {
                            sh[ns][0] = p, sh[ns][1] = q;
                            ++ns;
                        }
                if (ns < 2)
                    continue; /* cannot happen for adjacent triplets */
                st = trn_net_frame_change(PB + 12 * sh[0][1], PB + 12 * sh[1][1], PA + 12 * sh[0][0],
                                          PA + 12 * sh[1][0], G);
                if (st == TRN_ERR_DEGENERATE) {
                    st = TRN_OK; /* reach b through another neighbour */
                    continue;
                }
                if (st != TRN_OK)
                    break;
                trn_la_matmul(4, 4, 4, G, X + 16 * a, X + 16 * b);
                trn_normalize(X + 16 * b, 16, X + 16 * b);
                done[b] = 1;
                queue[tail++] = (int)b;
            }
        }
    }
    const double t2 = trn_net_seconds();
    rep.seconds_gamma = t2 - t1;
    if (st != TRN_OK)
        goto done;
    /* Eq. 18 per view over the registered triplets that contain it */
    Q = malloc((12 * T + 12) * sizeof(double));
    W = malloc((T + 1) * sizeof(double));
    if (!Q || !W) {
        st = TRN_ERR_NO_MEMORY;
        goto done;
    }
    int covered = 0;
    for (size_t c = 0; c < m && st == TRN_OK; ++c) {
        int Sn = 0;
        for (size_t t = 0; t < T && st == TRN_OK; ++t) {
            if (!done[t])
                continue;
            for (int r = 0; r < 3; ++r) {
                if ((size_t)views[3 * t + r] != c)
                    continue;
                double Pt[36];
                st = trn_triplet_cameras(Fs + 18 * t, Fs + 18 * t + 9, gam + 4 * t, Pt);
                if (st != TRN_OK)
                    break;
                trn_la_matmul(3, 4, 4, Pt + 12 * r, X + 16 * t, Q + 12 * (size_t)Sn);
                if (trn_normalize(Q + 12 * (size_t)Sn, 12, Q + 12 * (size_t)Sn) == 0.0)
                    continue;
                W[Sn++] = 1.0 / sig[t];
            }
        }
        if (st != TRN_OK)
            break;
        if (view_component)
            view_component[c] = Sn ? best : -1;
        if (Sn == 0)
            continue;
        st = trn_net_camera_from_estimates(Sn, Q, W, Pn + 12 * c);
        ++covered;
    }
    if (st != TRN_OK)
        goto done;
    /* back to pixels; views outside the calibrated component stay zero */
    memset(P, 0, 12 * m * sizeof(double));
    for (size_t c = 0; c < m; ++c)
        if (trn_max_abs(Pn + 12 * c, 12) != 0.0)
            trn_net_camera_to_pixels(S + 9 * c, Pn + 12 * c, P + 12 * c);
    rep.rmse = rep.rmse_ba = trn_net_rmse(m, n, tracks, u, Pn, P, NULL);
    rep.seconds_registration = trn_net_seconds() - t2;
    if (final_ba > 0 && covered == (int)m) {
        const double t3 = trn_net_seconds();
        trn_network_ba_report br;
        st = trn_network_bundle_adjust(m, n, tracks, P, NULL, final_ba, &br);
        if (st == TRN_OK) {
            rep.rmse_ba = br.rmse_final;
            rep.ba_iterations = br.iterations;
        }
        rep.seconds_ba = trn_net_seconds() - t3;
    }
    if (st == TRN_OK && report)
        *report = rep;
done:
    trn_triplet_graph_free(g);
    free(S), free(u), free(views), free(comp), free(Fs), free(gam), free(sig), free(X), free(done), free(queue);
    free(ends), free(first), free(adj), free(Pn), free(Q), free(W);
    return st;
}
