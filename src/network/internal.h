/* Internal helpers of the network layer, shared by its source files. */
#ifndef TRN_NETWORK_INTERNAL_H
#define TRN_NETWORK_INTERNAL_H

#include "trinocular/network.h"
#include "two_view/internal.h"

#include <stdint.h>



/* What the cameras of a triplet (base i; j, k) need from F_ij and F_ik (CDKS Eq. 3). */
typedef struct trn_net_frame {
    double e_ij[3], e_ik[3];
    double Gj[9]; /* [e^{ij}]x F^{ji} */
    double Gk[9]; /* [e^{ik}]x F^{ki} */
} trn_net_frame;
/* The epipoles and G's of a triplet (status as trn_fundamental_epipoles). */
trn_status trn_net_frame_make(const double F_ij[9], const double F_ik[9], trn_net_frame *t);
/* P^i, P^j, P^k (36 doubles) of the triplet for gamma (trn_triplet_cameras without checks). */
void trn_net_frame_cameras(const trn_net_frame *t, const double g[4], double P[36]);

/* The linear programs of CDKS Eq. 11 with the weights of §3.2, one per iteration of the
 * sequential LP, sharing one problem (and its last basis, a warm start):
 *   min sum_r w_r |M_r gamma_{node_r} - m_r|
 *   s.t. |f_c + G_c (Gamma - Gamma_k)| <= eps for the nc linearised constraints,
 *        |Gamma - Gamma_k| <= bound entrywise when bound > 0,
 * over Gamma (4 T), written for GLPK as M_r gamma - p_r + q_r = m_r with p, q >= 0; each
 * linearised row is divided by its gradient's norm (and eps with it). */
typedef struct trn_net_lp trn_net_lp;
/* NULL when out of memory or without GLPK. */
trn_net_lp *trn_net_lp_create(size_t T, size_t R, const int *node, const double *M, const double *m,
                              const double *w, size_t nc);
/* TRN_OK with gamma_out; TRN_ERR_DEGENERATE when infeasible; TRN_ERR_LAPACK when GLPK fails. */
trn_status trn_net_lp_solve(trn_net_lp *lp, const double *f, const double *G, const double *gamma_k,
                            double eps, double bound, double *gamma_out);
void trn_net_lp_free(trn_net_lp *lp);

/* Monotonic time in seconds (the reports' phase times). */
double trn_net_seconds(void);

/* An undirected graph's adjacency (CSR) from its edge list (edges: 2 e node indices): node v's
 * neighbours to[start[v] .. start[v + 1]) in the order of the edges, edge[] their edge index.
 * The one adjacency of the layer: the cycle basis, the triplets' chaining, the views' balls. */
typedef struct trn_net_adjacency {
    size_t *start; /* n + 1 */
    int *to;       /* 2 e */
    int *edge;     /* 2 e */
} trn_net_adjacency;
trn_status trn_net_adjacency_make(size_t n, size_t e, const int *edges, trn_net_adjacency *a);
void trn_net_adjacency_free(trn_net_adjacency *a);

/* Tracks (n x m x 2, NaN pairs where missing). */
static inline int trn_net_seen(const double *p)
{
    return p[0] == p[0]; /* not NaN */
}
/* The graph options given, or the defaults for NULL (every entry point's first step). */
static inline trn_triplet_graph_options trn_net_graph_options(const trn_triplet_graph_options *options)
{
    trn_triplet_graph_options o;
    if (options)
        o = *options;
    else
        trn_triplet_graph_options_init(&o);
    return o;
}

/* TRN_ERR_NONFINITE for an Inf or a NaN paired with a number. */
trn_status trn_net_check_tracks(size_t m, size_t n, const double *tracks);
/* Per view v the similarity S + 9v centring its points at sqrt(2) mean distance, and the
 * normalised tracks u (n x m x 2, NaN kept). TRN_ERR_TOO_FEW_POINTS for a view with no
 * point, TRN_ERR_DEGENERATE when all its points coincide; with allow_empty such a view gets
 * S = I and no points instead. */
trn_status trn_net_normalise_views(size_t m, size_t n, const double *tracks, double *S, double *u, int allow_empty);
/* DLT point (unit 4-vector) of track t from the normalised tracks u and cameras Pn; returns
 * the number of views used (< 2: X untouched). */
int trn_net_triangulate(size_t m, const double *u_track, const double *Pn, double X[4]);
/* Reprojection RMSE (px) of every track seen twice or more, triangulated (DLT) with Pn in
 * normalised coordinates, measured with P in pixels; X (n x 4, may be NULL) receives the
 * points (zeros when not triangulated). NaN when no track is seen twice. */
double trn_net_rmse(size_t m, size_t n, const double *tracks, const double *u, const double *Pn,
                    const double *P, double *X);

/* Reprojection residual scale * (proj(Pv Xp) - u) of one observation, and when JP is
 * given its Jacobians with respect to the 12 entries of Pv (2x12) and the 4 of Xp (2x4).
 * Returns -1 for a point on the camera's focal plane. */
int trn_net_reprojection(const double Pv[12], const double Xp[4], const double u[2], double scale, double r[2],
                         double *JP, double *JX);

/* 1 when trn_network_bundle_adjust solves with CHOLMOD (built with it, m above
 * TRN_NETWORK_BA_DENSE_MAX_VIEWS), 0 for the dense Cholesky. */
int trn_net_ba_uses_sparse(size_t m);

/* CDKS Eq. 18: the unit-norm least-squares camera over S unit-norm estimates Q (S x 12)
 * with weights w (S): min sum w_s^2 ‖alpha_s Q_s - P‖^2, ‖P‖^2 + ‖alpha‖^2 = 1. */
trn_status trn_net_camera_from_estimates(int S, const double *Q, const double *w, double P[12]);

/* The change of frame G (unit norm) with P_B^a G ≅ P_A^a and P_B^b G ≅ P_A^b for the two
 * cameras two triplet frames share: TRN_ERR_DEGENERATE when it is not unique. */
trn_status trn_net_frame_change(const double *PBa, const double *PBb, const double *PAa, const double *PAb,
                                double G[16]);

/* Back from normalised to pixel coordinates with a view's similarity S (of
 * trn_net_normalise_views): P = S^{-1} Pn, unit norm, canonical sign. */
void trn_net_camera_to_pixels(const double S[9], const double Pn[12], double P[12]);

/* A pixel F^{ab} in the normalised coordinates of views a and b: Sa^{-T} F Sb^{-1}, unit
 * norm, canonical sign. */
void trn_net_fundamental_to_normalised(const double Sa[9], const double Sb[9], const double F[9], double Fn[9]);

/* The three-view correspondences (x_i, x_j, x_k) of views (base i, j, k) in the normalised
 * tracks u: at most max_corr (0: all), those with the smallest max |Sampson distance| to
 * F_ij and F_ik (the most compatible with the two F's, CDKS §2.2). *out (malloc'd, 6 K
 * doubles), *count = K. TRN_ERR_NO_MEMORY or TRN_OK. */
trn_status trn_net_triplet_correspondences(size_t m, size_t n, const double *u, const size_t views[3],
                                           const double *Fij, const double *Fik, int max_corr, double **out,
                                           size_t *count);

/* CDKS Prop. 2 / Eq. 14: absolute homographies X (T x 16) of the nodes of a loop from the
 * relative ones H (T x 16, X_v ~ H_v X_{v+1}, indices mod T), each scaled to |det| = 1,
 * the closing link weighted by alpha = tr(prod H) / 4, every link by 1 / max(sigma², sigma'²):
 * the four eigenvectors of the smallest eigenvalues of the 4T x 4T quadratic form. Not
 * closed: the chain X_v = H_v X_{v+1} from X_{T-1} = I (H_{T-1} unused). TRN_ERR_DEGENERATE
 * for a singular H. */
trn_status trn_net_register_loop(size_t T, const double *H, const double *sigma, int closed, double *X);

/* Prop. 2 / Eq. 14 generalised to a graph of K frames and E links (ends: 2 E frame indices,
 * X_a ~ H_e X_b for ends (a, b)), weights w (E): each H_e scaled to |det| = 1 and signed to
 * agree with the frames chained along a breadth-first tree from frame 0 (a frame's sign is no
 * change of projective frame, but the quadratic form sees it), then X (K x 16) the four
 * eigenvectors of the smallest eigenvalues of sum_e w_e ‖X_a - s_e H_e X_b‖² (the loops'
 * errors spread over their links). TRN_ERR_DISCONNECTED when the links do not join every
 * frame; TRN_ERR_DEGENERATE for a singular H or a bad end. */
trn_status trn_net_register_graph(size_t K, size_t E, const int *ends, const double *H, const double *w, double *X);

/* CDKS Eq. 15-16: G with alpha_v XA_v ~ XB_v G over k nodes two registrations share,
 * minimising sum_v w_v² ‖alpha_v XA_v / ‖XA_v‖ - XB_v G / ‖XB_v‖‖² subject to ‖G‖² +
 * ‖alpha‖² = 1 (each X scaled to unit norm first); G unit norm. Each X is rows x 4 (row-major,
 * 1 <= rows <= 4): 4 for the nodes' homographies, 3 for cameras two frames share.
 * TRN_ERR_DEGENERATE when G is not unique. */
trn_status trn_net_register_pair(size_t k, size_t rows, const double *XA, const double *XB, const double *w,
                                double G[16]);

/* A triplet's gamma and sigma (CDKS §2.2.1) from the normalised tracks: the max_corr
 * correspondences most compatible with its F's (trn_net_triplet_correspondences, 0: all)
 * by trn_triplet_gamma_transfer; with threshold > 0 (the F's coordinates of view j) first
 * RANSAC on four correspondences (trn_triplet_gamma_ransac) over the 4 max_corr most
 * compatible, then the fit on its inliers (most compatible first, at most max_corr);
 * TRN_ERR_TOO_FEW_POINTS when fewer than 8 inliers confirm a sample. sigma is the RMS transfer distance scaled by
 * sqrt(K / (K - 4)) (1e3 for K = 4), at least 1e-6.
 * *out (may be NULL; malloc'd, 6 *count doubles) receives the correspondences fitted.
 * TRN_ERR_TOO_FEW_POINTS below 4 of them. */
trn_status trn_net_triplet_fit(size_t m, size_t n, const double *u, const size_t views[3], const double *Fij,
                               const double *Fik, int max_corr, double threshold, uint64_t seed, double gamma[4],
                               double *sigma, double **out, size_t *count);

/* Wrong matches before the bundle adjustment: per track, a point from each pair of its
 * views at most two apart in the track (2k - 3 pairs for k views), the one
 * reprojecting the most observations within threshold px (pixel cameras P; Pn the same in
 * normalised coordinates, as u) refitted on them; the track's other observations become
 * NaN in tracks_out and u_out (copies of tracks and u), all of them when no point has two
 * inliers. *rejected counts the observations removed. */
trn_status trn_net_reject_outliers(size_t m, size_t n, const double *tracks, const double *u, const double *Pn,
                                   const double *P, double threshold, double *tracks_out, double *u_out,
                                   size_t *rejected);

/* The pipelines' last steps from the cameras Pn (normalised by the views' similarities S) and
 * P (pixels, in/out): with outlier_threshold > 0 the wrong matches removed
 * (trn_net_reject_outliers), the reprojection RMSE of what is kept (rep->rmse), then unless
 * final_ba is 0 the bundle adjustment of P on it; with removal, the removal is redone from the
 * adjusted cameras on every observation and, when the kept set changed, BA runs again
 * (rep->rmse_ba, ba_iterations (both runs), outliers (the final count), seconds_ba). */
trn_status trn_net_finish(size_t m, size_t n, const double *tracks, const double *u, const double *S,
                          const double *Pn, double *P, int final_ba, double outlier_threshold,
                          trn_network_report *rep);

/* trn_network_calibrate once the arguments are checked, on the ring (o.closed) or the
 * sequence as given, as one (sequence.c). */
trn_status trn_net_calibrate_ordered(trn_network_options o, size_t m, size_t n, const double *tracks, double *P,
                                     trn_network_report *report);

/* trn_network_calibrate on a closed ring whose consecutive triplets all have data, by
 * overlapping segments (segments.c; o->segment_views, o->threads); a segment that cannot be
 * calibrated sends the ring to trn_net_calibrate_ordered whole (report->segments_failed). */
trn_status trn_net_calibrate_segments(const trn_network_options *o, size_t m, size_t n, const double *tracks,
                                      double *P, trn_network_report *report);

/* trn_network_calibrate_graph on the whole graph at once (calibrate_graph.c). */
trn_status trn_net_calibrate_graph_whole(const trn_triplet_graph_options *graph_options, int final_ba, size_t m,
                                         size_t n, const double *tracks, double *P, trn_network_report *report,
                                         int *view_component);

/* trn_network_calibrate_graph by overlapping clusters (segments.c): balls of cluster_views
 * views around seeds in breadth-first order over the views sharing min_pair_tracks tracks,
 * each calibrated by trn_net_calibrate_graph_whole, registered by trn_net_register_graph.
 * TRN_ERR_DISCONNECTED when the views do not form one connected graph, a cluster's status
 * when one cannot be calibrated (the caller then calibrates the graph whole). */
trn_status trn_net_calibrate_graph_clusters(const trn_triplet_graph_options *go, int final_ba, size_t m, size_t n,
                                            const double *tracks, double *P, trn_network_report *report);

/* The tracks each pair of the m views shares: count (m x m, the upper triangle a < b filled,
 * the rest zero), one pass over the tracks. */
trn_status trn_net_view_pair_counts(size_t m, size_t n, const double *tracks, unsigned *count);

/* Views beyond this are not ordered (the dense eigenproblem's cost: O(m^3)). */
#define TRN_NET_RING_ORDER_MAX_VIEWS 2048
/* A band's pairs of views sharing tracks lie within m / this places of each other. */
#define TRN_NET_RING_SPAN_DIVISOR 8

/* The order of the m views along a closed band (order.c): the angles of the views in the plane
 * of the second and third eigenvectors of the view graph's Laplacian (pairs sharing `least`
 * tracks or more, weighted by their count; count as trn_net_view_pair_counts), sorted. 1 when
 * that order is a closed band (every such pair within m / TRN_NET_RING_SPAN_DIVISOR places
 * round the circle, every gap between consecutive places crossed by two pairs or more), 0 when
 * not (or m outside 8 .. TRN_NET_RING_ORDER_MAX_VIEWS), -1 out of memory. */
int trn_net_ring_order(size_t m, const unsigned *count, unsigned least, size_t *order);

/* trn_network_calibrate_graph of a graph whose views form a closed band (trn_net_ring_order):
 * trn_network_calibrate on the tracks in the band's order (the graph options' thresholds and
 * threads, final_ba), the cameras back in the views' order, report->ring_order 1.
 * TRN_ERR_DISCONNECTED when the views are not a band or the ring calibrates as a chain only
 * (the caller then takes its other paths). */
trn_status trn_net_calibrate_graph_ring(const trn_triplet_graph_options *go, int final_ba, size_t m, size_t n,
                                        const double *tracks, double *P, trn_network_report *report);

/* 1 when trn_net_lp_create has a solver (GLPK) in this build. */
int trn_net_lp_available(void);

#endif
