/* A large ring by overlapping segments (docs/network.md, "At scale"). The ring pipeline as
 * one (sequence.c) stops scaling past a hundred-odd views: Algorithm 1's iterations grow like
 * the square of the views, its four-node systems become degenerate on a turntable's coplanar
 * centres, and registration drifts around the ring further than the final bundle adjustment
 * undoes in its iterations. Here the ring is cut into K segments of L consecutive views, each
 * sharing L - s with the next (s = L / 2, the last wrapping onto the first); each segment is
 * an open sequence, calibrated by sequence.c and bundle adjusted to its minimum, all in
 * parallel; consecutive segments are related by the change of frame their shared cameras
 * give (Eq. 15-16 on cameras), the K frames registered around the ring by Prop. 2 / Eq. 14
 * (the loop's error spread over its links); each view's camera is Eq. 18 over the segments
 * that hold it; then the pipeline's finish (wrong matches, the bundle adjustment of the
 * whole ring). */
#include "network/internal.h"
#include "common/linalg.h"
#include "common/parallel.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct segs {
    const trn_network_options *o;
    size_t m, n, K, L, step;
    size_t d, M;        /* the segments' stride: views 0, d, 2d, ..., (M - 1) d of the ring */
    const double *tracks;
    double *C;          /* K x L x 12: each segment's pixel cameras, then normalised and whitened */
    double *sigma;      /* K: each segment's RMSE after its BA (px) */
    int *iterations;    /* K: its BA's iterations */
    trn_status *status; /* K */
} segs;

static size_t seg_view(const segs *g, size_t k, size_t i)
{
    return g->d * ((k * g->step + i) % g->M);
}

/* 1 when segment k sees track t twice or more */
static int seen_twice(const segs *g, size_t k, size_t t)
{
    int seen = 0;
    for (size_t i = 0; i < g->L && seen < 2; ++i)
        seen += trn_net_seen(g->tracks + 2 * (t * g->m + seg_view(g, k, i)));
    return seen >= 2;
}

/* Segment k: its tracks (seen by two or more of its views) as an open sequence. */
static void calibrate_segment(void *ctx, size_t k)
{
    segs *g = (segs *)ctx;
    const size_t m = g->m, n = g->n, L = g->L;
    size_t ns = 0;
    for (size_t t = 0; t < n; ++t)
        ns += (size_t)seen_twice(g, k, t);
    double *sub = malloc((2 * ns * L + 1) * sizeof(double));
    if (!sub) {
        g->status[k] = TRN_ERR_NO_MEMORY;
        return;
    }
    size_t r = 0;
    for (size_t t = 0; t < n && r < ns; ++t) {
        if (!seen_twice(g, k, t))
            continue;
        for (size_t i = 0; i < L; ++i)
            memcpy(sub + 2 * (r * L + i), g->tracks + 2 * (t * m + seg_view(g, k, i)), 2 * sizeof(double));
        ++r;
    }
    trn_network_options oo = *g->o;
    oo.closed = 0;
    oo.final_ba = oo.final_ba > TRN_NETWORK_SEGMENT_BA_ITERATIONS ? oo.final_ba : TRN_NETWORK_SEGMENT_BA_ITERATIONS;
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    g->status[k] = trn_net_calibrate_ordered(oo, L, ns, sub, g->C + 12 * L * k, &rep);
    g->sigma[k] = rep.rmse_ba;
    g->iterations[k] = rep.ba_iterations;
    free(sub);
}

/* calibrate_segment on segment 1 + k (segment 0 is calibrated first, choosing the stride) */
static void calibrate_later_segment(void *ctx, size_t k)
{
    calibrate_segment(ctx, k + 1);
}

/* Segment k's cameras in the views' normalised coordinates (S), each of unit norm, then its
 * frame whitened (C W with W = V diag(1/s) from the SVD of the stacked 3L x 4 cameras) so that
 * the changes of frame are measured in a frame of balanced scale. */
static trn_status normalise_segment(segs *g, size_t k, const double *S)
{
    const size_t L = g->L;
    double *C = g->C + 12 * L * k, Pn[12];
    for (size_t i = 0; i < L; ++i) {
        trn_la_matmul(3, 3, 4, S + 9 * seg_view(g, k, i), C + 12 * i, Pn);
        if (!(trn_normalize(Pn, 12, C + 12 * i) > 0.0))
            return TRN_ERR_DEGENERATE;
    }
    double *A = malloc(12 * L * sizeof(double)), s[4], vt[16], superb[3];
    if (!A)
        return TRN_ERR_NO_MEMORY;
    memcpy(A, C, 12 * L * sizeof(double));
    const lapack_int info = LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', (lapack_int)(3 * L), 4, A, 4, s, NULL, 1, vt,
                                           4, superb);
    free(A);
    if (info != 0)
        return TRN_ERR_LAPACK;
    if (!(s[3] > 1e-12 * s[0]))
        return TRN_ERR_DEGENERATE;
    double W[16];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            W[4 * r + c] = vt[4 * c + r] / s[c];
    for (size_t i = 0; i < L; ++i) {
        trn_la_matmul(3, 4, 4, C + 12 * i, W, Pn);
        trn_normalize(Pn, 12, C + 12 * i);
    }
    return TRN_OK;
}

/* The change of frame H_k with C_k H_k ~ C_{k+1} on the views segments k and k + 1 (mod K)
 * share (Eq. 15-16 on cameras). */
static trn_status link_segments(const segs *g, size_t k, double H[16])
{
    const size_t L = g->L, K = g->K, b = (k + 1) % K;
    const size_t offset = k + 1 < K ? g->step : g->M - (K - 1) * g->step; /* b's first view in k */
    const size_t shared = L - offset;
    double *XA = malloc((24 * shared + 1) * sizeof(double)), *XB = XA + 12 * shared, w[1000];
    if (!XA)
        return TRN_ERR_NO_MEMORY;
    for (size_t j = 0; j < shared; ++j) {
        memcpy(XA + 12 * j, g->C + 12 * (L * b + j), 12 * sizeof(double));
        memcpy(XB + 12 * j, g->C + 12 * (L * k + offset + j), 12 * sizeof(double));
        w[j] = 1.0;
    }
    const trn_status st = trn_net_register_pair(shared, 3, XA, XB, w, H);
    free(XA);
    return st;
}

/* Eq. 18 for every view of the stride over the segments that hold it, in the registered
 * frames X; the views between get zero cameras. */
static trn_status view_cameras(const segs *g, const double *X, double *Pn)
{
    const size_t m = g->m, L = g->L, E = L / g->step + 2;
    double *Q = malloc(12 * E * m * sizeof(double)), *w = malloc(E * m * sizeof(double));
    int *count = calloc(m, sizeof(int));
    trn_status st = TRN_OK;
    if (!Q || !w || !count)
        st = TRN_ERR_NO_MEMORY;
    for (size_t k = 0; k < g->K && st == TRN_OK; ++k)
        for (size_t i = 0; i < L && st == TRN_OK; ++i) {
            const size_t v = seg_view(g, k, i), e = E * v + (size_t)count[v];
            if ((size_t)count[v] >= E)
                continue;
            trn_la_matmul(3, 4, 4, g->C + 12 * (L * k + i), X + 16 * k, Q + 12 * e);
            if (!(trn_normalize(Q + 12 * e, 12, Q + 12 * e) > 0.0))
                st = TRN_ERR_DEGENERATE;
            w[e] = 1.0 / g->sigma[k];
            ++count[v];
        }
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        if (v % g->d)
            memset(Pn + 12 * v, 0, 12 * sizeof(double)); /* between the stride's views: resected later */
        else
            st = count[v] ? trn_net_camera_from_estimates(count[v], Q + 12 * E * v, w + E * v, Pn + 12 * v)
                          : TRN_ERR_DEGENERATE;
    }
    free(Q), free(w), free(count);
    return st;
}

/* The views between the stride's (d > 1): each resected from the points the stride's cameras
 * triangulate (DLT on the normalised coordinates u: 2 rows per point, the null vector of the
 * 12 x 12 normal matrix), refitted once on the points within 3 times the median residual
 * (wrong matches). TRN_ERR_TOO_FEW_POINTS for a view with fewer than 6 such points. */
static trn_status resect_between(const segs *g, const double *u, double *Pn)
{
    const size_t m = g->m, n = g->n;
    double *X = calloc(4 * n + 1, sizeof(double)), *A = malloc(8 * m * sizeof(double));
    double *res = malloc((n + 1) * sizeof(double)), *sorted = malloc((n + 1) * sizeof(double));
    char *ok = calloc(n + 1, 1);
    trn_status st = X && A && res && sorted && ok ? TRN_OK : TRN_ERR_NO_MEMORY;
    for (size_t t = 0; t < n && st == TRN_OK; ++t) /* Pn is zero between the stride's views */
        ok[t] = trn_net_triangulate(m, u + 2 * t * m, Pn, A, X + 4 * t) >= 2;
    for (size_t v = 0; v < m && st == TRN_OK; ++v) {
        if (v % g->d == 0)
            continue;
        double limit = INFINITY, P[12];
        for (int pass = 0; pass < 2 && st == TRN_OK; ++pass) {
            double N[144] = {0};
            size_t count = 0;
            for (size_t t = 0; t < n; ++t) {
                const double *x = u + 2 * (t * m + v), *Xt = X + 4 * t;
                if (!ok[t] || !trn_net_seen(x) || (pass > 0 && !(res[t] <= limit)))
                    continue;
                double r[2][12] = {{0}};
                for (int k = 0; k < 4; ++k) {
                    r[0][k] = Xt[k], r[0][8 + k] = -x[0] * Xt[k];
                    r[1][4 + k] = Xt[k], r[1][8 + k] = -x[1] * Xt[k];
                }
                for (int e = 0; e < 2; ++e)
                    for (int i = 0; i < 12; ++i)
                        for (int j = 0; j < 12; ++j)
                            N[12 * i + j] += r[e][i] * r[e][j];
                ++count;
            }
            double ratio;
            if (count < 6) {
                st = TRN_ERR_TOO_FEW_POINTS;
                break;
            }
            if (trn_la_null_vector(12, 12, N, P, &ratio) != 0) {
                st = TRN_ERR_LAPACK;
                break;
            }
            size_t k = 0; /* residuals (normalised image units) of the view's points */
            for (size_t t = 0; t < n; ++t) {
                const double *x = u + 2 * (t * m + v), *Xt = X + 4 * t;
                res[t] = INFINITY;
                if (!ok[t] || !trn_net_seen(x))
                    continue;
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
    free(X), free(A), free(res), free(sorted), free(ok);
    return st;
}

/* The segments, once calibrated: normalised, linked, registered around the ring, the views'
 * cameras (normalised Pn, pixels P), then the finish. */
static trn_status register_and_finish(segs *g, trn_network_report *rep, double *Pout)
{
    const size_t m = g->m, n = g->n, K = g->K;
    double *S = malloc(9 * m * sizeof(double)), *u = malloc((2 * n * m + 1) * sizeof(double));
    double *H = malloc(16 * K * sizeof(double)), *X = malloc(16 * K * sizeof(double));
    double *Pn = malloc(12 * m * sizeof(double));
    trn_status st = S && u && H && X && Pn ? TRN_OK : TRN_ERR_NO_MEMORY;
    const double t0 = trn_net_seconds();
    if (st == TRN_OK)
        st = trn_net_normalise_views(m, n, g->tracks, S, u, 0);
    for (size_t k = 0; k < K && st == TRN_OK; ++k)
        st = normalise_segment(g, k, S);
    for (size_t k = 0; k < K && st == TRN_OK; ++k)
        st = link_segments(g, k, H + 16 * k);
    if (st == TRN_OK)
        st = trn_net_register_loop(K, H, g->sigma, 1, X);
    if (st == TRN_OK)
        st = view_cameras(g, X, Pn);
    if (st == TRN_OK && g->d > 1)
        st = resect_between(g, u, Pn);
    if (st == TRN_OK) {
        for (size_t v = 0; v < m; ++v)
            trn_net_camera_to_pixels(S + 9 * v, Pn + 12 * v, Pout + 12 * v);
        if (!trn_all_finite(Pout, 12 * (int)m))
            st = TRN_ERR_DEGENERATE;
    }
    rep->seconds_registration = trn_net_seconds() - t0;
    if (st == TRN_OK)
        st = trn_net_finish(m, n, g->tracks, u, S, Pn, Pout, g->o->final_ba, g->o->outlier_threshold, rep);
    free(S), free(u), free(H), free(X), free(Pn);
    return st;
}

/* The stride's layout: M views 0, d, ..., (M - 1) d; K segments of L of them, a new one
 * every L / 2. 0 when the ring is too short for three segments. */
static int layout(segs *g, size_t d)
{
    g->d = d, g->M = (g->m + d - 1) / d;
    g->L = (size_t)g->o->segment_views < g->M / 2 ? (size_t)g->o->segment_views : g->M / 2;
    g->step = g->L / 2;
    g->K = g->step ? (g->M + g->step - 1) / g->step : 0;
    return g->L >= 4 && g->K >= 3;
}

trn_status trn_net_calibrate_segments(const trn_network_options *o, size_t m, size_t n, const double *tracks,
                                      double *P, trn_network_report *report)
{
    segs g;
    memset(&g, 0, sizeof g);
    g.o = o, g.m = m, g.n = n, g.tracks = tracks;
    if (!layout(&g, 1))
        return trn_net_calibrate_ordered(*o, m, n, tracks, P, report);
    size_t K1 = g.K, L1 = g.L; /* the most of both over the strides */
    for (size_t d = 2; d <= TRN_NETWORK_MAX_STRIDE; ++d)
        if (layout(&g, d))
            K1 = g.K > K1 ? g.K : K1, L1 = g.L > L1 ? g.L : L1;
    layout(&g, 1);
    g.C = malloc(12 * L1 * K1 * sizeof(double));
    g.sigma = malloc(K1 * sizeof(double));
    g.iterations = calloc(K1, sizeof(int));
    g.status = malloc(K1 * sizeof(trn_status));
    double *Pout = malloc(12 * m * sizeof(double));
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    trn_status st = g.C && g.sigma && g.iterations && g.status && Pout ? TRN_OK : TRN_ERR_NO_MEMORY;
    const double t0 = trn_net_seconds();
    /* the stride: the first that calibrates segment 0 (views too close together make its
     * triplets degenerate: a 1000-view turntable needs 2) */
    size_t d = 1;
    for (; st == TRN_OK && d <= TRN_NETWORK_MAX_STRIDE && layout(&g, d); ++d) {
        calibrate_segment(&g, 0);
        rep.segment_ba_iterations += g.iterations[0];
        if (g.status[0] == TRN_ERR_NO_MEMORY)
            st = TRN_ERR_NO_MEMORY;
        if (g.status[0] == TRN_OK)
            break;
    }
    if (st == TRN_OK && (d > TRN_NETWORK_MAX_STRIDE || !layout(&g, d)))
        rep.segments_failed = 1;
    if (st == TRN_OK && !rep.segments_failed) {
        g.iterations[0] = 0; /* counted */
        trn_parallel_for(g.K - 1, o->threads, calibrate_later_segment, &g);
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
        st = register_and_finish(&g, &rep, Pout);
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
    free(g.C), free(g.sigma), free(g.iterations), free(g.status), free(Pout);
    return st;
}
