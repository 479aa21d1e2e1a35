/* Robust fundamental matrices: the eight-point algorithm inside RANSAC, LM on the Sampson
 * error, and Torr's GRIC. */
#include "two_view/internal.h"
#include "trinocular/lm.h"
#include "common/linalg.h"
#include "common/rng.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void trn_fundamental_options_init(trn_fundamental_options *o)
{
    if (!o)
        return;
    o->threshold = 1.5;
    o->confidence = 0.999;
    o->max_iterations = 2000;
    o->refine = 1;
    o->seed = 0;
}

/* abs(Sampson distance) of one pair; INFINITY at a vanishing gradient. */
static double sampson_abs(const double F[9], const double *a2, const double *b2)
{
    double d;
    return trn_sampson_distances(F, 1, a2, 2, b2, 2, &d) == TRN_OK ? fabs(d) : INFINITY;
}

static size_t count_inliers(const double F[9], size_t n, const double *xa, size_t sa, const double *xb, size_t sb,
                            double thr, unsigned char *flags)
{
    size_t k = 0;
    for (size_t p = 0; p < n; ++p) {
        const int in = sampson_abs(F, xa + p * sa, xb + p * sb) <= thr;
        if (flags)
            flags[p] = (unsigned char)in;
        k += (size_t)in;
    }
    return k;
}

/* The k flagged pairs, contiguous: a's points (2k doubles), then b's; NULL when out of memory. */
static double *gather_pairs(size_t n, const double *xa, size_t sa, const double *xb, size_t sb,
                            const unsigned char *flags, size_t k)
{
    double *ab = malloc((4 * k + 1) * sizeof(double));
    if (!ab)
        return NULL;
    size_t q = 0;
    for (size_t p = 0; p < n; ++p)
        if (flags[p]) {
            memcpy(ab + 2 * q, xa + p * sa, 2 * sizeof(double));
            memcpy(ab + 2 * k + 2 * q, xb + p * sb, 2 * sizeof(double));
            ++q;
        }
    return ab;
}

/* Rank 2, unit norm, canonical sign. */
static int project_rank2(const double *in, double *F)
{
    double out[9];
    if (trn_la_rank2(in, out) != 0)
        return -1;
    if (trn_normalize(out, 9, out) == 0.0)
        return -1;
    trn_la_canonical_sign_unit(out, 9);
    memcpy(F, out, sizeof out);
    return 0;
}

typedef struct sampson_problem {
    size_t n;
    const double *a, *b; /* inlier pairs, contiguous (x, y) */
} sampson_problem;

static trn_status sampson_evaluate(void *user, const double *F, double *r, double *J)
{
    const sampson_problem *q = user;
    for (size_t p = 0; p < q->n; ++p) {
        const double a[3] = {q->a[2 * p], q->a[2 * p + 1], 1.0}, b[3] = {q->b[2 * p], q->b[2 * p + 1], 1.0};
        double Fb[3], Fta[3];
        for (int i = 0; i < 3; ++i) {
            Fb[i] = F[3 * i] * b[0] + F[3 * i + 1] * b[1] + F[3 * i + 2] * b[2];
            Fta[i] = F[i] * a[0] + F[3 + i] * a[1] + F[6 + i] * a[2];
        }
        const double e = trn_dot3(a, Fb);
        const double g2 = Fb[0] * Fb[0] + Fb[1] * Fb[1] + Fta[0] * Fta[0] + Fta[1] * Fta[1];
        if (!(g2 > 0.0))
            return TRN_ERR_DEGENERATE;
        const double g = sqrt(g2);
        r[p] = e / g;
        if (J)
            for (int i = 0; i < 3; ++i)
                for (int c = 0; c < 3; ++c) {
                    const double de = a[i] * b[c];
                    const double dg2 = 2.0 * ((i < 2 ? Fb[i] * b[c] : 0.0) + (c < 2 ? Fta[c] * a[i] : 0.0));
                    J[9 * p + 3 * (size_t)i + (size_t)c] = de / g - e * dg2 / (2.0 * g2 * g);
                }
    }
    return TRN_OK;
}

static trn_status rank2_plus(void *user, const double *x, const double *delta, double *x_new)
{
    (void)user;
    double y[9];
    for (int i = 0; i < 9; ++i)
        y[i] = x[i] + delta[i];
    return project_rank2(y, x_new) == 0 ? TRN_OK : TRN_ERR_DEGENERATE;
}

static trn_status refine_sampson(double F[9], size_t n, const double *xa, size_t sa, const double *xb, size_t sb,
                                 const unsigned char *flags)
{
    size_t k = 0;
    for (size_t p = 0; p < n; ++p)
        k += flags[p];
    if (k < 8)
        return TRN_OK;
    double *ab = gather_pairs(n, xa, sa, xb, sb, flags, k);
    if (!ab)
        return TRN_ERR_NO_MEMORY;
    sampson_problem prob = {k, ab, ab + 2 * k};
    trn_lm_problem lp;
    memset(&lp, 0, sizeof lp);
    lp.n_params = 9;
    lp.n_residuals = (int)k;
    lp.evaluate = sampson_evaluate;
    lp.user = &prob;
    lp.plus = rank2_plus;
    lp.n_ambient = 9;
    trn_lm_options lo;
    trn_lm_options_init(&lo);
    lo.max_iterations = 30;
    const size_t ws = trn_lm_workspace_size(&lp);
    double *work = malloc(ws * sizeof(double));
    trn_status st = work ? TRN_OK : TRN_ERR_NO_MEMORY;
    if (st == TRN_OK) {
        double x[9];
        memcpy(x, F, sizeof x);
        trn_lm_report rep;
        st = trn_lm_solve(&lp, &lo, x, work, ws, &rep);
        if (st == TRN_OK && rep.final_cost <= rep.initial_cost && project_rank2(x, x) == 0)
            memcpy(F, x, sizeof x);
        st = TRN_OK;
    }
    free(work);
    free(ab);
    return st;
}

trn_status trn_fundamental_estimate(size_t n, const double *xa, size_t stride_a,
                                    const double *xb, size_t stride_b, const trn_fundamental_options *options,
                                    double F[9],
                                    unsigned char *inliers, size_t *inlier_count, double *rms)
{
    trn_fundamental_options o;
    if (options)
        o = *options;
    else
        trn_fundamental_options_init(&o);
    if (!(o.threshold > 0.0) || !isfinite(o.threshold) || !(o.confidence > 0.0 && o.confidence < 1.0) ||
        o.max_iterations < 0 || (o.refine != 0 && o.refine != 1))
        return TRN_ERR_INVALID_ARGUMENT;
    double best[9];
    trn_status st = trn_fundamental_8point(n, xa, stride_a, xb, stride_b, best); /* all checks, and a model */
    if (st != TRN_OK && st != TRN_ERR_DEGENERATE)
        return st;
    unsigned char *flags = malloc(n);
    if (!flags)
        return TRN_ERR_NO_MEMORY;
    size_t best_count = st == TRN_OK ? count_inliers(best, n, xa, stride_a, xb, stride_b, o.threshold, NULL) : 0;
    if (o.max_iterations == 0) {
        memset(flags, 1, n);
        best_count = st == TRN_OK ? n : 0;
    } else {
        trn_rng rng;
        trn_rng_seed(&rng, o.seed);
        double sa[16], sb[16], Fs[9];
        long needed = o.max_iterations;
        /* the all-pairs fit is the first model: its inliers bound the samples already */
        if (best_count == n)
            needed = 0;
        else if (best_count > 0)
            needed = (long)ceil(fmin((double)o.max_iterations,
                                     trn_ransac_samples_needed((double)best_count / (double)n, 8, o.confidence)));
        for (long it = 0; it < needed && it < o.max_iterations; ++it) {
            size_t pick[8];
            trn_rng_distinct(&rng, n, 8, pick);
            for (int k = 0; k < 8; ++k) {
                memcpy(sa + 2 * k, xa + pick[k] * stride_a, 2 * sizeof(double));
                memcpy(sb + 2 * k, xb + pick[k] * stride_b, 2 * sizeof(double));
            }
            if (trn_fundamental_8point(8, sa, 2, sb, 2, Fs) != TRN_OK)
                continue;
            const size_t c = count_inliers(Fs, n, xa, stride_a, xb, stride_b, o.threshold, NULL);
            if (c > best_count) {
                best_count = c;
                memcpy(best, Fs, sizeof best);
                needed = c == n ? 0
                                : (long)ceil(fmin((double)o.max_iterations,
                                                  trn_ransac_samples_needed((double)c / (double)n, 8, o.confidence)));
            }
        }
        if (best_count < 8) {
            free(flags);
            return TRN_ERR_DEGENERATE;
        }
        count_inliers(best, n, xa, stride_a, xb, stride_b, o.threshold, flags);
        /* refit on the inliers */
        double *ia = gather_pairs(n, xa, stride_a, xb, stride_b, flags, best_count);
        if (!ia) {
            free(flags);
            return TRN_ERR_NO_MEMORY;
        }
        double Fr[9];
        if (trn_fundamental_8point(best_count, ia, 2, ia + 2 * best_count, 2, Fr) == TRN_OK &&
            count_inliers(Fr, n, xa, stride_a, xb, stride_b, o.threshold, NULL) >= best_count)
            memcpy(best, Fr, sizeof best);
        free(ia);
    }
    if (best_count < 8) {
        free(flags);
        return TRN_ERR_DEGENERATE;
    }
    if (o.max_iterations > 0)
        count_inliers(best, n, xa, stride_a, xb, stride_b, o.threshold, flags);
    if (o.refine) {
        st = refine_sampson(best, n, xa, stride_a, xb, stride_b, flags);
        if (st != TRN_OK) {
            free(flags);
            return st;
        }
        if (o.max_iterations > 0)
            count_inliers(best, n, xa, stride_a, xb, stride_b, o.threshold, flags);
    }
    size_t k = 0;
    double ss = 0.0;
    for (size_t p = 0; p < n; ++p)
        if (flags[p]) {
            const double d = sampson_abs(best, xa + p * stride_a, xb + p * stride_b);
            ss += d * d;
            ++k;
        }
    memcpy(F, best, sizeof best);
    if (inliers)
        memcpy(inliers, flags, n);
    if (inlier_count)
        *inlier_count = k;
    if (rms)
        *rms = k ? sqrt(ss / (double)k) : 0.0;
    free(flags);
    return TRN_OK;
}

trn_status trn_fundamental_gric(const double F[9], size_t n, const double *xa, size_t stride_a, const double *xb,
                                size_t stride_b, double sigma, double *gric)
{
    if (!F || !xa || !xb || !gric)
        return TRN_ERR_NULL_POINTER;
    if (stride_a < 2 || stride_b < 2)
        return TRN_ERR_BAD_STRIDE;
    if (!(sigma > 0.0) || !isfinite(sigma) || n == 0)
        return TRN_ERR_INVALID_ARGUMENT;
    double *d = malloc(n * sizeof(double));
    if (!d)
        return TRN_ERR_NO_MEMORY;
    const trn_status st = trn_sampson_distances(F, n, xa, stride_a, xb, stride_b, d);
    if (st == TRN_OK) {
        const double r = 4.0, dim = 3.0, k = 7.0;
        double g = 0.0;
        for (size_t p = 0; p < n; ++p)
            g += fmin(d[p] * d[p] / (sigma * sigma), 2.0 * (r - dim));
        *gric = g + (double)n * dim * log(r) + k * log(r * (double)n);
    }
    free(d);
    return st;
}
