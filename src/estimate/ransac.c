/* RANSAC over the six-point solver (estimate.h), the sampling stage of the robust default:
 * MSAC on the first-order geometric distance of each triplet (robust_score.c), the
 * threshold following the noise of the best model so far, degenerate samples refused
 * (robust_sample.c), each new best model refined by the linear cameras of its inliers. */
#include "trinocular/estimate.h"
#include "robust.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* hypotheses are scored on at most this many triplets (a random subset); the final mask on all */
#define SCORE_SUBSET 1000
/* the five-of-six plane check of a sample: within 1.5 min(threshold, this) px; dropped
 * while no model has come after SAMPLE_PLANE_GIVE_UP samples (a scene in a slab around the
 * trifocal plane at 1 px noise had every sample refused at 4.5 px) */
#define SAMPLE_PLANE_PX 1.0
#define SAMPLE_PLANE_GIVE_UP 100

void trn_ransac_options_init(trn_ransac_options *o)
{
    if (!o)
        return;
    o->threshold = 0.0;
    o->confidence = 0.999;
    o->max_iterations = 2000;
    o->seed = 0;
    o->max_threshold = 10.0;
    o->min_inlier_ratio = 0.1;
}

int trn_ransac_options_ok(const trn_ransac_options *o)
{
    return o->threshold >= 0.0 && isfinite(o->threshold) && o->max_threshold > 0.0 && isfinite(o->max_threshold) &&
           o->confidence > 0.0 && o->confidence < 1.0 && o->max_iterations >= 1 && o->min_inlier_ratio >= 0.0 &&
           o->min_inlier_ratio <= 1.0;
}

typedef struct scorer {
    size_t m;        /* subset size */
    double *sub;     /* its rows, stride 6 */
    double *s;       /* squared distances, m */
    unsigned char *mask;
    double *work;
} scorer;

/* MSAC cost of C on the subset at thr2 (mask set); -1 when C gives no model */
static double score(scorer *sc, const double C[36], double thr2, size_t *good)
{
    *good = 0;
    if (trn_est_sampson_sq(C, sc->m, sc->sub, 6, sc->s) != TRN_OK)
        return -1.0;
    double cost;
    *good = trn_est_msac(sc->m, sc->s, thr2, sc->mask, &cost);
    return cost;
}

/* One model of the pool: its cameras, MSAC cost and inliers on the subset. */
typedef struct model {
    double C[36], cost;
    size_t good;
    unsigned char *mask; /* subset */
} model;

/* Local optimisation: the linear cameras of m's inliers, rescored, kept while the cost
 * falls (at most three times). Leaves sc->mask as m's. Returns the refits made. */
static int local_opt(scorer *sc, double thr2, model *m)
{
    int refits = 0;
    for (int lo = 0; lo < 3 && m->good >= 7; ++lo) {
        size_t q = 0;
        for (size_t k = 0; k < sc->m; ++k)
            if (m->mask[k])
                memcpy(sc->work + 6 * q++, sc->sub + 6 * k, 6 * sizeof(double));
        double L[36];
        size_t good;
        if (trn_linear_cameras(q, sc->work, 6, L) != TRN_OK)
            break;
        const double c2 = score(sc, L, thr2, &good);
        if (!(c2 >= 0.0 && c2 < m->cost))
            break;
        memcpy(m->C, L, sizeof L);
        memcpy(m->mask, sc->mask, sc->m);
        m->cost = c2, m->good = good, ++refits;
    }
    return refits;
}

/* two consensus sets are the same when they differ in at most a tenth of the smaller */
static int same_set(const unsigned char *a, size_t ga, const unsigned char *b, size_t gb, size_t m)
{
    size_t diff = 0;
    for (size_t k = 0; k < m; ++k)
        diff += a[k] != b[k];
    return 10 * diff <= (ga < gb ? ga : gb);
}

static void rescore(scorer *sc, double thr2, model *m)
{
    size_t good;
    const double c = score(sc, m->C, thr2, &good);
    m->cost = c >= 0.0 ? c : INFINITY, m->good = good;
    memcpy(m->mask, sc->mask, sc->m);
}

static void sort_pool(model *pool, int count)
{
    for (int a = 1; a < count; ++a)
        for (int b = a; b > 0 && pool[b].cost < pool[b - 1].cost; --b) {
            const model t = pool[b];
            pool[b] = pool[b - 1], pool[b - 1] = t;
        }
}

/* One run's state: the scoring subset, the pool of models (sorted by cost; the last entry is
 * the candidate), the threshold (following the noise unless fixed) and the samples needed. */
typedef struct ransac_run {
    const trn_ransac_options *o;
    int keep, fixed, count_pool;
    scorer sc;
    unsigned char *masks;
    model pool[TRN_EST_POOL + 1];
    double thr, sigma, needed;
    trn_ransac_report rep;
} ransac_run;

static void ransac_free(ransac_run *r)
{
    free(r->sc.sub), free(r->sc.s), free(r->sc.mask), free(r->sc.work), free(r->masks);
}

/* The scorer on a seeded subset of at most SCORE_SUBSET triplets, and the empty pool. */
static trn_status ransac_make(size_t n, const double *triplets, size_t stride, ransac_run *r)
{
    scorer *sc = &r->sc;
    sc->m = n < SCORE_SUBSET ? n : SCORE_SUBSET;
    const size_t big = n > sc->m ? n : sc->m;
    sc->sub = malloc(6 * sc->m * sizeof *sc->sub);
    sc->s = malloc(big * sizeof *sc->s);
    sc->mask = malloc(big);
    sc->work = malloc(6 * sc->m * sizeof *sc->work);
    r->masks = malloc((TRN_EST_POOL + 1) * sc->m);
    size_t *idx = malloc(sc->m * sizeof *idx);
    if (!sc->sub || !sc->s || !sc->mask || !sc->work || !r->masks || !idx) {
        free(idx);
        return TRN_ERR_NO_MEMORY;
    }
    for (int q = 0; q <= TRN_EST_POOL; ++q)
        r->pool[q].mask = r->masks + q * sc->m, r->pool[q].cost = INFINITY, r->pool[q].good = 0;
    trn_est_subset(n, sc->m, r->o->seed, idx);
    for (size_t k = 0; k < sc->m; ++k)
        memcpy(sc->sub + 6 * k, triplets + idx[k] * stride, 6 * sizeof(double));
    free(idx);
    return TRN_OK;
}

/* A new best model: the threshold follows the noise of its inliers (it only shrinks; a
 * least-squares refit of at least twice the sample, not the sample's exact fit, whose own six
 * residuals vanish), the pool scored again at it so that the comparison stays fair. */
static void follow_noise(ransac_run *r)
{
    scorer *sc = &r->sc;
    rescore(sc, r->thr * r->thr, &r->pool[0]);
    const double sg = trn_est_noise(sc->m, sc->s, r->pool[0].mask, 18);
    if (!(sg > 0.0))
        return;
    r->sigma = sg;
    const double t2 = trn_est_threshold(sg, r->o->max_threshold);
    if (t2 < r->thr) {
        r->thr = t2;
        for (int q = 0; q < r->count_pool; ++q)
            rescore(sc, r->thr * r->thr, &r->pool[q]);
        sort_pool(r->pool, r->count_pool);
    }
}

/* A hypothesis C scored, locally optimised and entered into the pool: the best model, and
 * (keep > 1) the next distinct consensus sets within TRN_EST_AMBIGUOUS of its cost. */
static void offer(ransac_run *r, const double C[36])
{
    scorer *sc = &r->sc;
    model *pool = r->pool, *cand = &pool[TRN_EST_POOL];
    const int keep = r->keep;
    cand->cost = score(sc, C, r->thr * r->thr, &cand->good);
    if (cand->cost < 0.0)
        return;
    ++r->rep.models;
    const double best_cost = r->count_pool ? pool[0].cost : INFINITY;
    const int full = r->count_pool == keep;
    if (!(cand->cost < best_cost) &&
        (keep == 1 || !(cand->cost < TRN_EST_AMBIGUOUS * best_cost) || (full && !(cand->cost < pool[keep - 1].cost))))
        return;
    memcpy(cand->C, C, sizeof cand->C);
    memcpy(cand->mask, sc->mask, sc->m);
    const int refit = local_opt(sc, r->thr * r->thr, cand);
    r->rep.local_optimisations += refit;
    int slot = full ? keep - 1 : r->count_pool; /* where it goes: the worst, or a new entry */
    for (int q = 0; q < r->count_pool; ++q)
        if (same_set(cand->mask, cand->good, pool[q].mask, pool[q].good, sc->m)) {
            slot = q;
            break;
        }
    if (!(cand->cost < pool[slot].cost) && slot < r->count_pool)
        return;
    const int new_best = cand->cost < best_cost;
    if (slot == r->count_pool)
        ++r->count_pool;
    unsigned char *keep_mask = pool[slot].mask;
    pool[slot] = *cand;
    cand->mask = keep_mask;
    sort_pool(pool, r->count_pool);
    if (!new_best)
        return;
    if (!r->fixed && refit && pool[0].good >= 12)
        follow_noise(r);
    r->needed = fmin((double)r->o->max_iterations,
                     trn_ransac_samples_needed((double)pool[0].good / (double)sc->m, 6, r->o->confidence));
}

trn_status trn_est_ransac(size_t n, const double *triplets, size_t stride, const trn_ransac_options *o, int keep,
                          double *cameras, int *kept, unsigned char *inliers, trn_ransac_report *report)
{
    if (!triplets || !cameras || !kept || keep < 1 || keep > TRN_EST_POOL)
        return !triplets || !cameras || !kept ? TRN_ERR_NULL_POINTER : TRN_ERR_INVALID_ARGUMENT;
    if (!trn_ransac_options_ok(o))
        return TRN_ERR_INVALID_ARGUMENT;
    const trn_status checked = trn_check_triplets(triplets, n, stride);
    if (checked != TRN_OK)
        return checked;
    if (n < 6)
        return TRN_ERR_TOO_FEW_POINTS;
    ransac_run r;
    memset(&r, 0, sizeof r);
    r.o = o, r.keep = keep;
    if (ransac_make(n, triplets, stride, &r) != TRN_OK) {
        ransac_free(&r);
        return TRN_ERR_NO_MEMORY;
    }
    scorer *sc = &r.sc;
    trn_rng rng;
    trn_rng_seed(&rng, o->seed);
    const double min_dist = 1e-3 * trn_est_extent(n, triplets, stride, sc->s);
    r.fixed = o->threshold > 0.0;
    r.thr = r.fixed ? o->threshold : o->max_threshold, r.sigma = -1.0;
    r.needed = (double)o->max_iterations;
    for (int it = 0; it < o->max_iterations && (double)it < r.needed; ++it) {
        ++r.rep.iterations;
        size_t pick[6];
        double sample[36], C[108];
        trn_rng_distinct(&rng, n, 6, pick);
        for (int a = 0; a < 6; ++a)
            memcpy(sample + 6 * a, triplets + pick[a] * stride, 6 * sizeof(double));
        int count = 0;
        const double plane_px = r.count_pool || it < SAMPLE_PLANE_GIVE_UP ? 1.5 * fmin(r.thr, SAMPLE_PLANE_PX) : 0.0;
        if (!trn_est_sample_ok(sample, min_dist, plane_px) || trn_six_point(sample, 6, C, NULL, &count) != TRN_OK) {
            ++r.rep.degenerate;
            continue;
        }
        for (int h = 0; h < count; ++h)
            offer(&r, C + 36 * h);
    }
    trn_status st = TRN_OK;
    size_t all = 0;
    if (!r.count_pool || !(r.pool[0].cost < INFINITY) ||
        trn_est_sampson_sq(r.pool[0].C, n, triplets, stride, sc->s) != TRN_OK) {
        st = TRN_ERR_DEGENERATE;
    } else {
        all = trn_est_msac(n, sc->s, r.thr * r.thr, sc->mask, NULL);
        if (all < 6)
            st = TRN_ERR_DEGENERATE;
    }
    r.rep.inliers = all;
    r.rep.sampled_inliers = all;
    r.rep.threshold = r.thr;
    r.rep.noise = r.sigma;
    *kept = 0;
    if (st == TRN_OK) {
        for (int q = 0; q < r.count_pool; ++q)
            if (r.pool[q].cost < INFINITY && (q == 0 || r.pool[q].cost <= TRN_EST_AMBIGUOUS * r.pool[0].cost))
                memcpy(cameras + 36 * (*kept)++, r.pool[q].C, sizeof r.pool[q].C);
        if (inliers)
            memcpy(inliers, sc->mask, n);
    }
    if (report)
        *report = r.rep;
    ransac_free(&r);
    return st;
}

trn_status trn_ransac_six_point(size_t n, const double *triplets, size_t stride, const trn_ransac_options *options,
                                double cameras[36], unsigned char *inliers, trn_ransac_report *report)
{
    if (!triplets || !cameras)
        return TRN_ERR_NULL_POINTER;
    trn_ransac_options defaults;
    trn_ransac_options_init(&defaults);
    int kept;
    return trn_est_ransac(n, triplets, stride, options ? options : &defaults, 1, cameras, &kept, inliers, report);
}
