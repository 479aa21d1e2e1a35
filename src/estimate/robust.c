/* The estimator's robust default (robust.h): sampling (ransac.c), the dominant plane and
 * plane-and-parallax completion (robust_plane.c), re-growth, the non-robust candidate,
 * the consensus check. Each stage a function of its own; trn_est_robust runs them. */
#include "robust.h"
#include "common/rng.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* a dominant plane holds at least this share of the sampled consensus */
#define PLANE_SHARE 0.5
/* plane-and-parallax samples at most */
#define PP_MAX_SAMPLES 300
/* re-growth rounds at most */
#define REGROWTH_MAX 6
/* fewer off-plane inliers than max(this, 1% of the inliers): all on one plane (the noise tail of
 * a plane's points is 0.5%; two off it fix the cameras, trn_est_plane_parallax) */
#define MIN_OFF_PLANE 2

typedef struct robust {
    const double *t;
    size_t n, stride;
    const trn_ransac_options *o;
    trn_est_refine_fn refine;
    void *user;
    double *s;           /* n squared distances */
    double *work;        /* n */
    unsigned char *next; /* n: re-growth scratch */
} robust;

/* a candidate: cameras, inliers (n bytes), threshold, MSAC cost */
typedef struct cand {
    double C[36];
    unsigned char *mask;
    size_t inliers;
    double thr, cost;
    int rounds;
} cand;

static size_t count(const unsigned char *m, size_t n)
{
    size_t c = 0;
    for (size_t k = 0; k < n; ++k)
        c += m[k];
    return c;
}

/* score: the inliers of C at thr (mask), its MSAC cost; SIZE_MAX when C gives no model */
static size_t classify(robust *R, const double C[36], double thr, unsigned char *mask, double *cost)
{
    if (trn_est_sampson_sq(C, R->n, R->t, R->stride, R->s) != TRN_OK)
        return (size_t)-1;
    return trn_est_msac(R->n, R->s, thr * thr, mask, cost);
}

/* Stage: plane-and-parallax completion. Two-triplet samples off the plane H; the best by
 * MSAC over all triplets at thr, if it beats `against` (its cost). */
static int plane_parallax(robust *R, const double H[18], double thr, double plane_thr2, cand *c, int *samples)
{
    size_t m = 0;
    size_t *off = malloc(R->n * sizeof *off);
    if (!off)
        return 0;
    for (size_t k = 0; k < R->n; ++k)
        if (trn_est_plane_error(H, R->t + k * R->stride) > plane_thr2)
            off[m++] = k;
    int won = 0;
    if (m >= 2) {
        trn_rng rng;
        trn_rng_seed(&rng, R->o->seed ^ 0x5bd1e995ull);
        double needed = PP_MAX_SAMPLES;
        for (int it = 0; it < PP_MAX_SAMPLES && (double)it < needed; ++it) {
            size_t pick[2];
            trn_rng_distinct(&rng, m, 2, pick);
            double C[36], cost;
            ++*samples;
            if (trn_est_plane_parallax(H, R->t + off[pick[0]] * R->stride, R->t + off[pick[1]] * R->stride, C) != 0)
                continue;
            const size_t good = classify(R, C, thr, R->next, &cost);
            if (good == (size_t)-1 || !(cost < c->cost))
                continue;
            memcpy(c->C, C, sizeof c->C);
            memcpy(c->mask, R->next, R->n);
            c->cost = cost, c->inliers = good, won = 1;
            /* the share of the off-plane triplets it explains */
            size_t offin = 0;
            for (size_t q = 0; q < m; ++q)
                offin += R->next[off[q]];
            needed = trn_ransac_samples_needed((double)offin / (double)m, 2, R->o->confidence);
        }
    }
    free(off);
    return won;
}

/* Stage: local optimisation and re-growth. Refine on the inliers, re-classify every
 * triplet from the refined cameras at the threshold their noise gives, until the set is
 * stable. On return c holds the last fit's cameras, the mask it was fitted on, and that
 * mask's threshold and cost. */
static trn_status regrow(robust *R, int slot, cand *c)
{
    const int fixed = R->o->threshold > 0.0;
    for (c->rounds = 0; c->rounds < REGROWTH_MAX;) {
        if (c->inliers < TRN_ROBUST_MIN_INLIERS)
            return TRN_ERR_NO_CONSENSUS;
        double Cr[36];
        const trn_status st = R->refine(R->user, slot, c->mask, c->C, Cr);
        if (st != TRN_OK)
            return st;
        ++c->rounds;
        memcpy(c->C, Cr, sizeof Cr);
        if (trn_est_sampson_sq(Cr, R->n, R->t, R->stride, R->s) != TRN_OK)
            return TRN_ERR_DEGENERATE;
        if (!fixed) {
            const double sg = trn_est_noise(R->n, R->s, c->mask, 18);
            c->thr = trn_est_threshold(sg, R->o->max_threshold);
        }
        double cost;
        const size_t good = trn_est_msac(R->n, R->s, c->thr * c->thr, R->next, &cost);
        const int stable = memcmp(R->next, c->mask, R->n) == 0;
        if (stable || good < TRN_ROBUST_MIN_INLIERS || c->rounds == REGROWTH_MAX) {
            /* the cost of the fitted set at its threshold */
            trn_est_msac(R->n, R->s, c->thr * c->thr, NULL, &c->cost);
            break;
        }
        memcpy(c->mask, R->next, R->n);
        c->inliers = good, c->cost = cost;
    }
    return TRN_OK;
}

/* Stage: the non-robust candidate, the linear cameras of every triplet, refined and
 * re-grown (slot 1) unless its start explains fewer than half the triplets the robust
 * winner does (contaminated data, where it cannot win). */
static int linear_candidate(robust *R, const cand *win, cand *lin)
{
    if (trn_linear_cameras(R->n, R->t, R->stride, lin->C) != TRN_OK)
        return 0;
    lin->thr = win->thr;
    lin->inliers = classify(R, lin->C, lin->thr, lin->mask, &lin->cost);
    if (lin->inliers == (size_t)-1 || 2 * lin->inliers < win->inliers)
        return 0;
    return regrow(R, 1, lin) == TRN_OK;
}

trn_status trn_est_robust(const double *triplets, size_t n, size_t stride, const trn_ransac_options *o,
                          trn_est_refine_fn refine, void *user, double cameras[36], unsigned char *mask,
                          trn_ransac_report *report)
{
    trn_ransac_report rep;
    memset(&rep, 0, sizeof rep);
    robust R = {triplets, n, stride, o, refine, user, NULL, NULL, NULL};
    cand c = {{0}, NULL, 0, 0.0, 0.0, 0}, lin = c;
    unsigned char *plane = NULL;
    R.s = malloc(n * sizeof *R.s);
    R.work = malloc(n * sizeof *R.work);
    R.next = malloc(n), c.mask = malloc(n), lin.mask = malloc(n), plane = malloc(n);
    trn_status st = TRN_ERR_NO_MEMORY;
    if (!R.s || !R.work || !R.next || !c.mask || !lin.mask || !plane)
        goto done;
    /* Stage: sampling (six-point RANSAC, MSAC, local optimisation) */
    st = trn_ransac_six_point(n, triplets, stride, o, c.C, c.mask, &rep);
    if (st == TRN_ERR_DEGENERATE && rep.degenerate < rep.iterations)
        st = TRN_ERR_NO_CONSENSUS; /* models, but none with six inliers */
    if (st != TRN_OK)
        goto done;
    c.thr = rep.threshold;
    c.inliers = classify(&R, c.C, c.thr, c.mask, &c.cost);
    rep.candidates = 1;
    rep.winner = TRN_CANDIDATE_SAMPLED;
    /* Stage: degeneracy of the consensus. A dominant plane: complete it by plane and parallax */
    double H[18];
    const double plane_thr2 = 2.0 * TRN_CHI2_4_Q995 / TRN_CHI2_3_Q995 * c.thr * c.thr;
    rep.plane_inliers = trn_est_dominant_plane(n, triplets, stride, c.mask, plane_thr2, o->seed, H, plane);
    if (rep.plane_inliers >= PLANE_SHARE * (double)c.inliers && rep.plane_inliers > 0) {
        if (plane_parallax(&R, H, c.thr, plane_thr2, &c, &rep.plane_parallax_samples))
            rep.winner = TRN_CANDIDATE_PLANE_PARALLAX;
        ++rep.candidates;
    }
    /* Stage: local optimisation and re-growth */
    st = regrow(&R, 0, &c);
    if (st != TRN_OK)
        goto done;
    /* Stage: the non-robust candidate; the lower MSAC cost at the larger threshold wins */
    if (linear_candidate(&R, &c, &lin)) {
        ++rep.candidates;
        const double thr = fmax(c.thr, lin.thr);
        double cc, cl;
        const size_t gc = classify(&R, c.C, thr, NULL, &cc), gl = classify(&R, lin.C, thr, NULL, &cl);
        if (gl != (size_t)-1 && (gc == (size_t)-1 || cl < cc)) {
            cand tmp = c;
            c = lin, lin = tmp;
            rep.winner = TRN_CANDIDATE_LINEAR;
        }
    }
    /* Stage: the consensus check */
    c.inliers = count(c.mask, n);
    const double need = fmax((double)TRN_ROBUST_MIN_INLIERS, o->min_inlier_ratio * (double)n);
    st = (double)c.inliers >= need ? TRN_OK : TRN_ERR_NO_CONSENSUS;
    if (st == TRN_OK && rep.plane_inliers > 0) { /* every inlier on the plane: nothing fixes the cameras */
        size_t off = 0;
        for (size_t k = 0; k < n; ++k)
            off += c.mask[k] && trn_est_plane_error(H, triplets + k * stride) > plane_thr2;
        if ((double)off < fmax(MIN_OFF_PLANE, 0.01 * (double)c.inliers))
            st = TRN_ERR_NO_CONSENSUS;
    }
    rep.inliers = c.inliers;
    rep.threshold = c.thr;
    rep.regrowth_rounds = c.rounds;
    if (trn_est_sampson_sq(c.C, n, triplets, stride, R.s) == TRN_OK)
        rep.noise = trn_est_noise(n, R.s, c.mask, 18);
    if (st == TRN_OK) {
        memcpy(cameras, c.C, sizeof c.C);
        memcpy(mask, c.mask, n);
    }
done:
    if (report)
        *report = rep;
    free(R.s), free(R.work), free(R.next), free(c.mask), free(lin.mask), free(plane);
    return st;
}
