/* The CDKS pipeline on one ordered sequence or ring of views (§3): F per consecutive pair,
 * gamma per triplet, the loop constraints (sequential LP or alternating minimisation),
 * homography registration (Prop. 2, Eq. 14), the cameras of Eq. 18 and the pipeline's finish. */
#include "network/internal.h"
#include "common/blas_threads.h"
#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Everything the pipeline keeps, freed by net_free. */
typedef struct net {
    size_t m, n, T, R;
    int closed;
    double *S;     /* m x 9: normalising similarity of each view */
    double *u;     /* n x m x 2: normalised tracks (NaN where missing) */
    double *Fpair; /* m x 9: F^{v,v+1} (normalised coordinates) */
    double *Fij, *Fik; /* T x 9 per triplet */
    double *gamma; /* 4T */
    double *sigma; /* T */
    double *M, *mm, *w; /* R x 4, R, R */
    int *node;     /* R */
    double *X;     /* 4T x 4: absolute homographies */
} net;

static void net_free(net *s)
{
    free(s->S);
    free(s->u);
    free(s->Fpair);
    free(s->Fij);
    free(s->Fik);
    free(s->gamma);
    free(s->sigma);
    free(s->M);
    free(s->mm);
    free(s->w);
    free(s->node);
    free(s->X);
}


/* F of each consecutive pair, robustly in pixels (trn_fundamental_estimate), then in the
 * normalised coordinates: F_n = S_a^{-T} F S_b^{-1}. */
static trn_status pair_fundamentals(net *s, const double *tracks, const trn_network_options *o)
{
    const size_t pairs = s->closed ? s->m : s->m - 1;
    double *a = malloc(4 * s->n * sizeof(double) + 1);
    if (!a)
        return TRN_ERR_NO_MEMORY;
    double *b = a + 2 * s->n;
    trn_fundamental_options fo;
    trn_fundamental_options_init(&fo);
    fo.threshold = o->fundamental_threshold;
    trn_status st = TRN_OK;
    for (size_t v = 0; v < pairs && st == TRN_OK; ++v) {
        const size_t w = (v + 1) % s->m;
        size_t k = 0;
        for (size_t t = 0; t < s->n; ++t) {
            const double *p = tracks + 2 * (t * s->m + v), *q = tracks + 2 * (t * s->m + w);
            if (trn_net_seen(p) && trn_net_seen(q)) {
                memcpy(a + 2 * k, p, 2 * sizeof(double));
                memcpy(b + 2 * k, q, 2 * sizeof(double));
                ++k;
            }
        }
        double F[9];
        fo.seed = (uint64_t)v;
        st = trn_fundamental_estimate(k, a, 2, b, 2, &fo, F, NULL, NULL, NULL);
        if (st != TRN_OK)
            break;
        trn_net_fundamental_to_normalised(s->S + 9 * v, s->S + 9 * w, F, s->Fpair + 9 * v);
    }
    free(a);
    return st;
}

/* The correspondences of node v and its gamma; fills the node's rows of M, m. */
static trn_status node_gamma(net *s, size_t v, int max_corr, double ransac_px, double **rows_M, double **rows_m,
                             size_t *rows)
{
    const size_t m = s->m, views[3] = {(v + 1) % m, v, (v + 2) % m};
    const double *Fij = s->Fij + 9 * v, *Fik = s->Fik + 9 * v;
    double *c = NULL;
    size_t K = 0;
    /* the RANSAC threshold in view j's normalised coordinates (scale S[0]) */
    trn_status st = trn_net_triplet_fit(m, s->n, s->u, views, Fij, Fik, max_corr, ransac_px * s->S[9 * views[1]],
                                        (uint64_t)v, s->gamma + 4 * v, s->sigma + v, &c, &K);
    if (st == TRN_ERR_TOO_FEW_POINTS && ransac_px > 0.0) /* RANSAC unconfirmed: a ring needs every link */
        st = trn_net_triplet_fit(m, s->n, s->u, views, Fij, Fik, max_corr, 0.0, (uint64_t)v, s->gamma + 4 * v,
                                 s->sigma + v, &c, &K);
    if (st != TRN_OK)
        return st;
    double *M = malloc(K * 5 * sizeof(double));
    if (!M) {
        free(c);
        return TRN_ERR_NO_MEMORY;
    }
    /* rows weighted at the fitted gamma: residuals are transfer distances */
    st = trn_triplet_transfer_system(Fij, Fik, K, c, 6, s->gamma + 4 * v, M, M + 4 * K);
    *rows_M = M;
    *rows_m = M + 4 * K;
    *rows = K;
    free(c);
    return st;
}

static void transpose_into(const double *a, double *t)
{
    trn_net_transpose3(a, t);
}

static trn_status triplet_gammas(net *s, int max_corr, double ransac_px, int weighted)
{
    const size_t T = s->T;
    double **Ms = calloc(T, sizeof(double *)), **ms = calloc(T, sizeof(double *));
    size_t *rows = calloc(T, sizeof(size_t));
    if (!Ms || !ms || !rows) {
        free(Ms), free(ms), free(rows);
        return TRN_ERR_NO_MEMORY;
    }
    trn_status st = TRN_OK;
    for (size_t v = 0; v < T && st == TRN_OK; ++v) {
        transpose_into(s->Fpair + 9 * v, s->Fij + 9 * v);               /* F^{v+1,v} */
        memcpy(s->Fik + 9 * v, s->Fpair + 9 * ((v + 1) % s->m), 9 * sizeof(double)); /* F^{v+1,v+2} */
        st = node_gamma(s, v, max_corr, ransac_px, &Ms[v], &ms[v], &rows[v]);
    }
    if (st == TRN_OK) {
        size_t R = 0;
        for (size_t v = 0; v < T; ++v)
            R += rows[v];
        s->R = R;
        s->M = malloc(4 * R * sizeof(double));
        s->mm = malloc(R * sizeof(double));
        s->w = malloc(R * sizeof(double));
        s->node = malloc(R * sizeof(int));
        if (!s->M || !s->mm || !s->w || !s->node) {
            st = TRN_ERR_NO_MEMORY;
        } else {
            /* 1/sigma_v scaled by the mean sigma: the same optimum, an LP of moderate magnitudes */
            double mean_sigma = 0.0;
            for (size_t v = 0; v < T; ++v)
                mean_sigma += s->sigma[v] / (double)T;
            size_t r0 = 0;
            for (size_t v = 0; v < T; ++v) {
                memcpy(s->M + 4 * r0, Ms[v], 4 * rows[v] * sizeof(double));
                memcpy(s->mm + r0, ms[v], rows[v] * sizeof(double));
                for (size_t r = 0; r < rows[v]; ++r) {
                    s->w[r0 + r] = weighted ? mean_sigma / s->sigma[v] : 1.0;
                    s->node[r0 + r] = (int)v;
                }
                r0 += rows[v];
            }
        }
    }
    for (size_t v = 0; v < T; ++v)
        free(Ms[v]);
    free(Ms), free(ms), free(rows);
    return st;
}

static double algebraic_error(const net *s, const double *gamma)
{
    double e = 0.0;
    for (size_t r = 0; r < s->R; ++r)
        e += s->w[r] * fabs(trn_dot4(s->M + 4 * r, gamma + 4 * s->node[r]) - s->mm[r]);
    return s->R ? e / (double)s->R : 0.0;
}

/* The loop's shared F's: node v shares F^{ik}_v with node v+1. Iterates Eq. 11; a step
 * that does not reduce the closure error is retried with half the step bound. */
static trn_status sequential_lp(net *s, const trn_network_options *o, trn_network_report *rep)
{
    const size_t T = s->T, ng = 4 * T;
    double *G = malloc(15 * ng * sizeof(double)), *next = malloc(ng * sizeof(double));
    trn_net_lp *lp = trn_net_lp_create(T, s->R, s->node, s->M, s->mm, s->w, 15);
    if (!G || !next || !lp) {
        free(G), free(next);
        trn_net_lp_free(lp);
        return TRN_ERR_NO_MEMORY;
    }
    double eps = o->lp_epsilon, f[15], closure = 0.0;
    trn_status st = trn_loop_closure_error(T, s->Fik, s->gamma, &closure);
    int it = 0;
    for (; st == TRN_OK && it < o->lp_max_iterations; ++it) {
        st = trn_loop_constraints(T, s->Fik, s->gamma, f, G);
        if (st != TRN_OK)
            break;
        double worst = 0.0;
        for (int c = 0; c < 15; ++c)
            worst = fmax(worst, fabs(f[c]));
        if (worst <= 2.0 * eps) /* the loop constraints hold (to the LP's own slack): converged */
            break;
        double size = 0.0;
        for (size_t c = 0; c < ng; ++c)
            size = fmax(size, fabs(s->gamma[c]));
        double bound = o->lp_step_bound > 0.0 ? o->lp_step_bound : 0.25 * (1.0 + size);
        double trial = closure;
        for (int shrink = 0; shrink < 30; ++shrink) {
            st = trn_net_lp_solve(lp, f, G, s->gamma, eps, bound, next);
            while (st == TRN_ERR_DEGENERATE && eps < 1e-1) {
                eps *= 10.0;
                st = trn_net_lp_solve(lp, f, G, s->gamma, eps, bound, next);
            }
            if (st != TRN_OK)
                break;
            if (trn_loop_closure_error(T, s->Fik, next, &trial) == TRN_OK && trial <= closure + 1e-12)
                break;
            bound *= 0.5;
        }
        if (st != TRN_OK)
            break;
        double step = 0.0;
        for (size_t c = 0; c < ng; ++c)
            step = fmax(step, fabs(next[c] - s->gamma[c]));
        memcpy(s->gamma, next, ng * sizeof(double));
        closure = trial;
        if (step <= 1e-10 * (1.0 + size)) {
            ++it;
            break;
        }
    }
    rep->lp_iterations = it;
    rep->lp_epsilon = eps;
    free(G), free(next);
    trn_net_lp_free(lp);
    return st;
}

/* Prop. 2 / Eq. 14 for a ring (trn_net_register_loop), or the chain propagated from the last
 * node when open or asked for. */
static trn_status register_homographies(net *s, int chain)
{
    const size_t T = s->T, links = s->closed ? T : T - 1;
    double *H = malloc(16 * T * sizeof(double));
    s->X = malloc(16 * T * sizeof(double));
    if (!H || !s->X) {
        free(H);
        return TRN_ERR_NO_MEMORY;
    }
    trn_status st = TRN_OK;
    for (size_t v = 0; v < links && st == TRN_OK; ++v)
        st = trn_triplet_homography(s->Fik + 9 * v, s->gamma + 4 * ((v + 1) % T), H + 16 * v, NULL);
    if (st == TRN_OK)
        st = trn_net_register_loop(T, H, s->sigma, s->closed && !chain, s->X);
    free(H);
    return st;
}

/* Eq. 18 for view c: unit-norm least squares over its estimates P_role X_v / ‖.‖. */
static trn_status view_camera(const net *s, size_t c, double P[12])
{
    const size_t m = s->m, T = s->T;
    double Q[3][12], wt[3];
    int S = 0;
    for (size_t v = 0; v < T; ++v) {
        const size_t views[3] = {(v + 1) % m, v, (v + 2) % m}; /* roles i, j, k */
        for (int role = 0; role < 3; ++role) {
            if (views[role] != c)
                continue;
            double Pt[36];
            const trn_status st = trn_triplet_cameras(s->Fij + 9 * v, s->Fik + 9 * v, s->gamma + 4 * v, Pt);
            if (st != TRN_OK)
                return st;
            trn_la_matmul(3, 4, 4, Pt + 12 * role, s->X + 16 * v, Q[S]);
            const double nq = trn_norm(Q[S], 12);
            if (!(nq > 0.0))
                return TRN_ERR_DEGENERATE;
            for (int i = 0; i < 12; ++i)
                Q[S][i] /= nq;
            wt[S] = 1.0 / s->sigma[v];
            ++S;
        }
    }
    if (S == 0)
        return TRN_ERR_TOO_FEW_POINTS;
    return trn_net_camera_from_estimates(S, Q[0], wt, P);
}


/* trn_network_calibrate once the arguments are checked: the ring (o.closed) or the
 * sequence as given. */
trn_status trn_net_calibrate_ordered(trn_network_options o, size_t m, size_t n, const double *tracks, double *P,
                                     trn_network_report *report)
{
    trn_status st = TRN_OK;
    trn_network_report rep;
    memset(&rep, 0, sizeof rep);
    net s;
    memset(&s, 0, sizeof s);
    s.m = m, s.n = n, s.closed = o.closed;
    s.T = o.closed ? m : m - 2;
    s.S = malloc(9 * m * sizeof(double));
    s.u = malloc(2 * n * m * sizeof(double) + 1);
    s.Fpair = malloc(9 * m * sizeof(double));
    s.Fij = malloc(9 * s.T * sizeof(double));
    s.Fik = malloc(9 * s.T * sizeof(double));
    s.gamma = malloc(4 * s.T * sizeof(double));
    s.sigma = malloc(s.T * sizeof(double));
    if (!s.S || !s.u || !s.Fpair || !s.Fij || !s.Fik || !s.gamma || !s.sigma) {
        net_free(&s);
        return TRN_ERR_NO_MEMORY;
    }
    rep.triplets = (int)s.T;
    rep.loops = o.closed;
    double t0 = trn_net_seconds();
    st = trn_net_normalise_views(m, n, tracks, s.S, s.u, 0);
    if (st == TRN_OK)
        st = pair_fundamentals(&s, tracks, &o);
    double t1 = trn_net_seconds();
    rep.seconds_fundamental = t1 - t0;
    if (st == TRN_OK)
        st = triplet_gammas(&s, o.max_correspondences, o.gamma_ransac_threshold, o.weighted);
    double t2 = trn_net_seconds();
    rep.seconds_gamma = t2 - t1;
    if (st == TRN_OK) {
        rep.algebraic_initial = rep.algebraic_final = algebraic_error(&s, s.gamma);
        if (o.closed) {
            st = trn_loop_closure_error(s.T, s.Fik, s.gamma, &rep.closure_initial);
            rep.closure_final = rep.closure_initial;
        }
    }
    if (st == TRN_OK && o.closed && o.approach == TRN_NETWORK_LP) {
        st = sequential_lp(&s, &o, &rep);
        if (st == TRN_OK)
            st = trn_loop_closure_error(s.T, s.Fik, s.gamma, &rep.closure_final);
        rep.algebraic_final = algebraic_error(&s, s.gamma);
    }
    if (st == TRN_OK && o.closed && o.approach == TRN_NETWORK_ALTERNATING) {
        trn_loop_alternating_options ao = {o.alt_k, o.alt_max_iterations};
        trn_loop_alternating_report ar;
        st = trn_loop_alternating(s.T, s.Fik, s.R, s.node, s.M, s.mm, s.w, &ao, s.gamma, &ar);
        if (st == TRN_OK) {
            rep.alt_iterations = ar.iterations;
            rep.alt_converged = ar.converged;
            rep.closure_final = ar.closure_final;
        }
        rep.algebraic_final = algebraic_error(&s, s.gamma);
    }
    double t3 = trn_net_seconds();
    rep.seconds_loop = t3 - t2;
    double *Pn = malloc(12 * m * sizeof(double)), *Pout = malloc(12 * m * sizeof(double));
    if (!Pn || !Pout)
        st = st == TRN_OK ? TRN_ERR_NO_MEMORY : st;
    if (st == TRN_OK)
        st = register_homographies(&s, o.registration == TRN_REGISTRATION_CHAIN);
    for (size_t c = 0; c < m && st == TRN_OK; ++c)
        st = view_camera(&s, c, Pn + 12 * c);
    if (st == TRN_OK) {
        for (size_t c = 0; c < m; ++c)
            trn_net_camera_to_pixels(s.S + 9 * c, Pn + 12 * c, Pout + 12 * c);
        if (!trn_all_finite(Pout, 12 * (int)m))
            st = TRN_ERR_DEGENERATE;
    }
    rep.seconds_registration = trn_net_seconds() - t3;
    if (st == TRN_OK)
        st = trn_net_finish(m, n, tracks, s.u, s.S, Pn, Pout, o.final_ba, o.outlier_threshold, &rep);
    if (st == TRN_OK)
        memcpy(P, Pout, 12 * m * sizeof(double));
    if (report && (st == TRN_OK || st == TRN_ERR_NO_CONSENSUS)) /* a refusal says why */
        *report = rep;
    free(Pn), free(Pout);
    net_free(&s);
    return st;
}
