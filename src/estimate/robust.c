/* The estimator's robust default (robust.h): sampling (ransac.c), the dominant plane and
 * plane-and-parallax completion (robust_plane.c), re-growth, the non-robust candidate,
 * the choice among the candidates, the consensus check. Each stage a function of its
 * own; trn_est_robust runs them in that order. */
#include "robust.h"
#include "common/rng.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* a dominant plane holds at least this share of the sampled consensus */
#define PLANE_SHARE 0.5
/* plane-and-parallax samples at most */
#define PP_MAX_SAMPLES 300
/* plane-and-parallax hypotheses are scored on at most this many triplets (a random subset) */
#define PP_SUBSET 1000
/* re-growth rounds at most, for each candidate and for the final fit */
#define REGROWTH_MAX 6
#define FINAL_MAX 3
/* a candidate's refits use at most this many of its inliers (a random subset) */
#define REFIT_SUBSET 300
/* the linear candidate's start uses at most this many triplets (a random subset) */
#define LINEAR_SUBSET 1000
/* a candidate whose MSAC cost after a refit exceeds this times the best finished one's stops */
#define PRUNE 2.0

const char *trn_candidate_name(int candidate)
{
    static const char *const names[3] = {"sampled", "plane-and-parallax", "linear"};
    return candidate >= 0 && candidate < 3 ? names[candidate] : "unknown";
}

typedef struct robust {
    const double *t;
    size_t n, stride;
    const trn_ransac_options *o;
    trn_est_refine_fn refine;
    void *user;
    double *s;           /* n squared distances */
    unsigned char *next; /* n: re-growth scratch */
    unsigned char *prev; /* n: the set of the last fit */
    unsigned char *fit;  /* n: the thinned set a quick refit uses */
} robust;

/* a candidate: its kind (trn_candidate), cameras, inliers (n bytes), threshold, MSAC cost */
typedef struct cand {
    int kind, ok;
    double C[36];
    unsigned char *mask;
    size_t inliers;
    double thr, cost;
    double noise; /* the noise thr came from (trn_est_noise at C), or 0 when it came otherwise */
    int rounds, exact;
} cand;

static size_t count(const unsigned char *m, size_t n)
{
    size_t c = 0;
    for (size_t k = 0; k < n; ++k)
        c += m[k];
    return c;
}

/* the inliers of C at thr (mask may be NULL) and its MSAC cost; SIZE_MAX when C gives no model */
static size_t classify(robust *R, const double C[36], double thr, unsigned char *mask, double *cost)
{
    if (trn_est_sampson_sq(C, R->n, R->t, R->stride, R->s) != TRN_OK)
        return (size_t)-1;
    return trn_est_msac(R->n, R->s, thr * thr, mask, cost);
}

/* Stage: plane-and-parallax completion. Two-triplet samples off the plane H (among a
 * random subset), scored by MSAC on the subset at thr; the best, classified on all,
 * in c. Returns 1 when a model was found. */
static int plane_parallax(robust *R, const double H[18], double thr, double plane_thr2, cand *c, int *samples)
{
    const size_t ms = R->n < PP_SUBSET ? R->n : PP_SUBSET;
    size_t m = 0;
    size_t *off = malloc(ms * sizeof *off);
    double *sub = malloc(6 * ms * sizeof *sub), *s = malloc(ms * sizeof *s);
    unsigned char *in = malloc(ms);
    int won = 0;
    if (!off || !sub || !s || !in)
        goto done;
    trn_est_subset(R->n, ms, R->o->seed, off);
    for (size_t q = 0; q < ms; ++q)
        memcpy(sub + 6 * q, R->t + off[q] * R->stride, 6 * sizeof(double));
    for (size_t q = 0; q < ms; ++q) {
        const double *row = sub + 6 * q;
        memcpy(sub + 6 * q, row, 6 * sizeof(double));
        if (trn_est_plane_error(H, row) > plane_thr2)
            off[m++] = q;
    }
    if (m < 2)
        goto done;
    trn_rng rng;
    trn_rng_seed(&rng, R->o->seed ^ 0x5bd1e995ull);
    double needed = PP_MAX_SAMPLES, best = INFINITY;
    for (int it = 0; it < PP_MAX_SAMPLES && (double)it < needed; ++it) {
        size_t pick[2];
        trn_rng_distinct(&rng, m, 2, pick);
        double C[36], cost;
        ++*samples;
        if (trn_est_plane_parallax(H, sub + 6 * off[pick[0]], sub + 6 * off[pick[1]], C) != 0 ||
            trn_est_sampson_sq(C, ms, sub, 6, s) != TRN_OK)
            continue;
        trn_est_msac(ms, s, thr * thr, in, &cost);
        if (!(cost < best))
            continue;
        best = cost, won = 1;
        memcpy(c->C, C, sizeof c->C);
        size_t offin = 0; /* the share of the off-plane triplets it explains */
        for (size_t q = 0; q < m; ++q)
            offin += in[off[q]];
        needed = trn_ransac_samples_needed((double)offin / (double)m, 2, R->o->confidence);
    }
    if (won) {
        c->thr = thr, c->noise = 0.0;
        c->inliers = classify(R, c->C, thr, c->mask, &c->cost);
        won = c->inliers != (size_t)-1;
    }
done:
    free(off), free(sub), free(s), free(in);
    return won;
}

/* fitted on: all of mask, or (quick) a random REFIT_SUBSET of its triplets (into R->fit);
 * returns the mask to fit and sets *thinned */
static const unsigned char *fit_set(robust *R, const unsigned char *mask, size_t inliers, int quick, int *thinned)
{
    *thinned = quick && inliers > REFIT_SUBSET;
    if (!*thinned)
        return mask;
    size_t pick[REFIT_SUBSET], seen = 0, q = 0;
    trn_est_subset(inliers, REFIT_SUBSET, R->o->seed, pick);
    for (size_t k = 0; k < R->n; ++k) {
        R->fit[k] = 0;
        if (mask[k]) {
            if (q < REFIT_SUBSET && pick[q] == seen)
                R->fit[k] = 1, ++q;
            ++seen;
        }
    }
    return R->fit;
}

/* Stage: local optimisation and re-growth. Refine on the inliers (slot: where the caller
 * keeps the fit), re-classify every triplet from the refined cameras at the threshold
 * their noise gives, until the set changes by at most 0.5% (boundary triplets). quick (a
 * candidate): each refit on at most REFIT_SUBSET random inliers, and c keeps the fitted
 * set; otherwise (the final fit) on all of them, and once stable c->mask becomes the set
 * its cameras classify as inliers (c->exact). On return c holds the last successful
 * fit's cameras, the mask, and its threshold and cost; a refit that fails after the first
 * ends the rounds there, with the set of the last successful one. */
static trn_status regrow(robust *R, int slot, cand *c, int quick, int max_rounds, double bound)
{
    const int fixed = R->o->threshold > 0.0;
    double thr_prev = c->thr, noise_prev = c->noise;
    c->exact = 0;
    for (c->rounds = 0; c->rounds < max_rounds;) {
        if (c->inliers < TRN_ROBUST_MIN_INLIERS)
            return c->rounds ? TRN_OK : TRN_ERR_NO_CONSENSUS;
        double Cr[36];
        int thinned;
        const unsigned char *fm = fit_set(R, c->mask, c->inliers, quick, &thinned);
        const trn_status st = R->refine(R->user, slot, quick ? 1 + thinned : 0, fm, c->C, Cr);
        if (st == TRN_OK && trn_est_sampson_sq(Cr, R->n, R->t, R->stride, R->s) != TRN_OK)
            return TRN_ERR_DEGENERATE; /* cannot happen: the refined cameras gave a model */
        if (st != TRN_OK) {
            if (!c->rounds)
                return st;
            memcpy(c->mask, R->prev, R->n); /* back to the last fit's set */
            c->thr = thr_prev, c->noise = noise_prev;
            c->inliers = count(c->mask, R->n);
            classify(R, c->C, c->thr, NULL, &c->cost);
            return TRN_OK;
        }
        ++c->rounds;
        memcpy(c->C, Cr, sizeof Cr);
        thr_prev = c->thr, noise_prev = c->noise;
        /* a thinned fit: the others' residuals are not fitted, no degrees of freedom removed */
        if (!fixed) {
            c->noise = trn_est_noise(R->n, R->s, c->mask, thinned ? 0 : 18);
            c->thr = trn_est_threshold(c->noise, R->o->max_threshold);
        }
        double cost;
        const size_t good = trn_est_msac(R->n, R->s, c->thr * c->thr, R->next, &cost);
        size_t changed = 0;
        for (size_t k = 0; k < R->n; ++k)
            changed += R->next[k] != c->mask[k];
        const int stable = 200 * changed <= c->inliers;
        c->exact = !quick && stable;
        if (c->exact) { /* the final fit: its cameras' inliers (at most 0.5% off the fitted set) */
            memcpy(c->mask, R->next, R->n);
            c->inliers = good, c->cost = cost;
            break;
        }
        /* far behind the best candidate so far: it will not win, stop refitting it */
        const int behind = cost > PRUNE * bound;
        if (stable || behind || good < TRN_ROBUST_MIN_INLIERS || c->rounds == max_rounds) {
            trn_est_msac(R->n, R->s, c->thr * c->thr, NULL, &c->cost); /* of the fitted set */
            break;
        }
        memcpy(R->prev, c->mask, R->n);
        memcpy(c->mask, R->next, R->n);
        c->inliers = good, c->cost = cost;
    }
    return TRN_OK;
}

/* Stage: the non-robust candidate: the linear cameras of every triplet (a random
 * LINEAR_SUBSET of them beyond that), refined on every triplet, then re-grown like the
 * others; skipped when its start explains (within max_threshold) fewer than half the
 * triplets the best sampled model does (contaminated data, where it cannot win). */
static int linear_start(robust *R, size_t sampled_inliers, double thr, cand *lin)
{
    /* beyond LINEAR_SUBSET triplets, the linear cameras of a random LINEAR_SUBSET of them
     * (as good a start, at a fraction of the cost: 6.5k flops a triplet) */
    const size_t m = R->n < LINEAR_SUBSET ? R->n : LINEAR_SUBSET;
    trn_status st = TRN_ERR_NO_MEMORY;
    if (m == R->n) {
        st = trn_linear_cameras(R->n, R->t, R->stride, lin->C);
    } else {
        size_t *idx = malloc(m * sizeof *idx);
        double *sub = malloc(6 * m * sizeof *sub);
        if (idx && sub) {
            trn_est_subset(R->n, m, R->o->seed, idx);
            for (size_t q = 0; q < m; ++q)
                memcpy(sub + 6 * q, R->t + idx[q] * R->stride, 6 * sizeof(double));
            st = trn_linear_cameras(m, sub, 6, lin->C);
        }
        free(idx), free(sub);
    }
    if (st != TRN_OK)
        return 0;
    /* counted at max_threshold: the linear cameras are an algebraic fit, noisier than the
     * sampled model's refits (20 clean triplets at 1 px: fewer than half within the
     * sampled 3.9 px, all within 10 px) */
    lin->thr = thr, lin->noise = 0.0;
    const size_t good = classify(R, lin->C, fmax(thr, R->o->max_threshold), NULL, &lin->cost);
    if (good == (size_t)-1 || 2 * good < sampled_inliers)
        return 0;
    memset(lin->mask, 1, R->n);
    lin->inliers = R->n;
    return 1;
}

/* Stage: the threshold ladder. A near-degenerate scene (points near the trifocal plane,
 * few points) has wrong minima that explain most triplets within the noise and leave a
 * few good ones at 5-40 px; refit from the winner on every triplet within f times its
 * threshold (f = 4, 16) and re-grow, as further candidates, where that set adds at least
 * max(1, 2%) triplets to its inliers. */
static int ladder(robust *R, const cand *w, double f, cand *c)
{
    if (trn_est_sampson_sq(w->C, R->n, R->t, R->stride, R->s) != TRN_OK)
        return 0;
    const size_t good = trn_est_msac(R->n, R->s, f * f * w->thr * w->thr, c->mask, NULL);
    const size_t have = count(w->mask, R->n);
    if ((double)good < (double)have + fmax(1.0, 0.02 * (double)have))
        return 0;
    memcpy(c->C, w->C, sizeof c->C);
    c->thr = w->thr, c->noise = w->noise, c->inliers = good, c->cost = INFINITY;
    return 1;
}

/* Stage: the choice. The lowest MSAC cost over all triplets at the largest of the
 * candidates' thresholds (so that no candidate gains by a tighter threshold of its own). */
static int choose(robust *R, const cand *c, int count_c)
{
    double thr = 0.0, best = INFINITY;
    int win = -1;
    for (int q = 0; q < count_c; ++q)
        if (c[q].ok)
            thr = fmax(thr, c[q].thr);
    for (int q = 0; q < count_c; ++q) {
        double cost;
        if (!c[q].ok || classify(R, c[q].C, thr, NULL, &cost) == (size_t)-1)
            continue;
        if (cost < best)
            best = cost, win = q;
    }
    return win;
}

/* Stage: local optimisation and re-growth of every candidate, each in its own slot (bounded by
 * the best cost so far); *first the first candidate's status. */
static trn_status regrow_all(robust *R, cand *c, int count_c, trn_status *first)
{
    double bound = INFINITY;
    *first = TRN_OK;
    for (int q = 0; q < count_c; ++q) {
        const trn_status sq = regrow(R, q, &c[q], 1, REGROWTH_MAX, bound);
        if (sq == TRN_OK)
            bound = fmin(bound, c[q].cost);
        if (sq == TRN_ERR_NO_MEMORY)
            return sq;
        c[q].ok = sq == TRN_OK;
        if (!q)
            *first = sq;
    }
    return TRN_OK;
}

/* Stage: the threshold ladder from the winner so far (4 and 16 times its threshold), each rung
 * a candidate of its own, re-grown. */
static trn_status threshold_ladder(robust *R, cand *c, int *count_c)
{
    static const double rungs[2] = {4.0, 16.0};
    const int win = choose(R, c, *count_c);
    for (int q = 0; q < 2 && win >= 0 && *count_c < TRN_EST_SLOTS; ++q)
        if (ladder(R, &c[win], rungs[q], &c[*count_c])) {
            c[*count_c].kind = c[win].kind;
            const trn_status sq = regrow(R, *count_c, &c[*count_c], 1, REGROWTH_MAX, INFINITY);
            if (sq == TRN_ERR_NO_MEMORY)
                return sq;
            c[(*count_c)++].ok = sq == TRN_OK;
        }
    return TRN_OK;
}

/* Stage: the consensus check of the winner w. Too few inliers: no model. Every inlier on one
 * plane: Torr's GRIC prefers a homography pair to the cameras (a 2-manifold of 16 parameters
 * in the 6 coordinates against a 3-manifold of 18: the plane is chosen when its squared errors
 * in units of the noise exceed the cameras' by less than m ln 6, the 18 - 16 parameters' term
 * being negligible), so nothing fixes the cameras off the plane. *sigma: the noise of w's
 * inliers (-1 when unknown). */
static trn_status consensus(robust *R, const cand *w, double *sigma)
{
    const size_t n = R->n;
    const double need = fmax((double)TRN_ROBUST_MIN_INLIERS, R->o->min_inlier_ratio * (double)n);
    trn_status st = (double)w->inliers >= need ? TRN_OK : TRN_ERR_NO_CONSENSUS;
    *sigma = -1.0;
    if (trn_est_sampson_sq(w->C, n, R->t, R->stride, R->s) == TRN_OK)
        *sigma = trn_est_noise(n, R->s, w->mask, 18);
    if (st == TRN_OK && *sigma > 0.0) {
        const double m = (double)w->inliers, sp = trn_est_plane_noise(n, R->t, R->stride, w->mask);
        const double plane = sp * sp / (*sigma * *sigma) * (4.0 * m - 16.0); /* sum e' / sigma^2 */
        const double cams = TRN_CHI2_3_TRUNCATED * (3.0 * m - 18.0);         /* sum s / sigma^2 */
        /* refused only when the plane wins by two standard deviations of its own term
         * (sqrt(2 (4m - 16))): a near-planar scene fitted with a poorer error (TRI_EPI on 20
         * collinear-pinhole triplets) is not refused for the error's fault */
        if (sp >= 0.0 && plane - cams < log(6.0) * m - 2.0 * sqrt(2.0 * (4.0 * m - 16.0)))
            st = TRN_ERR_NO_CONSENSUS;
    }
    return st;
}

trn_status trn_est_robust(const double *triplets, size_t n, size_t stride, const trn_ransac_options *o,
                          trn_est_refine_fn refine, void *user, double cameras[36], unsigned char *mask,
                          int *slot, trn_ransac_report *report)
{
    trn_ransac_report rep;
    memset(&rep, 0, sizeof rep);
    robust R = {triplets, n, stride, o, refine, user, NULL, NULL, NULL, NULL};
    cand c[TRN_EST_SLOTS];
    memset(c, 0, sizeof c);
    unsigned char *masks = malloc(TRN_EST_SLOTS * n), *plane = malloc(n);
    double *starts = malloc(TRN_EST_POOL * 36 * sizeof *starts);
    R.s = malloc(n * sizeof *R.s);
    R.next = malloc(n), R.prev = malloc(n), R.fit = malloc(n);
    trn_status st = TRN_ERR_NO_MEMORY, first = TRN_OK;
    if (!masks || !plane || !starts || !R.s || !R.next || !R.prev || !R.fit)
        goto done;
    for (int q = 0; q < TRN_EST_SLOTS; ++q)
        c[q].mask = masks + (size_t)q * n;
    /* Stage: sampling (six-point RANSAC, MSAC, local optimisation): the best model and
     * the runners-up that explain other sets about as well */
    int kept = 0;
    st = trn_est_ransac(n, triplets, stride, o, TRN_EST_POOL, starts, &kept, c[0].mask, &rep);
    if (st == TRN_ERR_DEGENERATE && rep.degenerate < rep.iterations)
        st = TRN_ERR_NO_CONSENSUS; /* models, but none with six inliers */
    if (st != TRN_OK)
        goto done;
    int count_c = 0;
    for (int q = 0; q < kept && q < TRN_EST_POOL; ++q, ++count_c) {
        c[q].kind = TRN_CANDIDATE_SAMPLED, c[q].thr = rep.threshold, c[q].noise = 0.0;
        memcpy(c[q].C, starts + 36 * q, sizeof c[q].C);
        c[q].inliers = classify(&R, c[q].C, c[q].thr, c[q].mask, &c[q].cost);
    }
    const size_t sampled = c[0].inliers;
    /* Stage: degeneracy of the consensus. A dominant plane: complete it by plane and parallax */
    double H[18];
    const double plane_thr2 = 2.0 * TRN_CHI2_4_Q995 / TRN_CHI2_3_Q995 * c[0].thr * c[0].thr;
    rep.plane_inliers = trn_est_dominant_plane(n, triplets, stride, c[0].mask, plane_thr2, o->seed, H, plane);
    if (count_c < TRN_EST_SLOTS && rep.plane_inliers > 0 && rep.plane_inliers >= PLANE_SHARE * (double)sampled &&
        plane_parallax(&R, H, c[0].thr, plane_thr2, &c[count_c], &rep.plane_parallax_samples))
        c[count_c++].kind = TRN_CANDIDATE_PLANE_PARALLAX;
    /* Stage: the non-robust candidate */
    if (count_c < TRN_EST_SLOTS && linear_start(&R, sampled, c[0].thr, &c[count_c]))
        c[count_c++].kind = TRN_CANDIDATE_LINEAR;
    st = regrow_all(&R, c, count_c, &first);
    if (st == TRN_OK)
        st = threshold_ladder(&R, c, &count_c);
    if (st != TRN_OK)
        goto done;
    rep.candidates = count_c;
    const int win = choose(&R, c, count_c);
    if (win < 0) {
        st = first != TRN_OK ? first : TRN_ERR_NO_CONSENSUS;
        goto done;
    }
    cand *w = &c[win];
    rep.winner = w->kind;
    /* Stage: the final fit, on all of the winner's inliers, until they are those of its
     * cameras (nothing to do where its last refit already was) */
    if (!w->exact) {
        const int rounds = w->rounds;
        st = regrow(&R, win, w, 0, FINAL_MAX, INFINITY);
        if (st == TRN_ERR_NO_MEMORY)
            goto done;
        /* a final fit that fails from the first round (seen: TRI_EPI drifting to degenerate
         * cameras) leaves the candidate's last refit, which its slot still holds */
        w->rounds += rounds;
    }
    w->inliers = count(w->mask, n);
    double sigma;
    st = consensus(&R, w, &sigma);
    rep.inliers = w->inliers;
    rep.sampled_inliers = sampled;
    rep.threshold = w->thr;
    rep.noise = w->noise > 0.0 ? w->noise : sigma; /* the noise the threshold came from, when it did */
    rep.regrowth_rounds = w->rounds;
    if (st == TRN_OK) {
        memcpy(cameras, w->C, sizeof w->C);
        memcpy(mask, w->mask, n);
        *slot = win;
    }
done:
    if (report)
        *report = rep;
    free(masks), free(plane), free(starts), free(R.s), free(R.next), free(R.prev), free(R.fit);
    return st;
}
