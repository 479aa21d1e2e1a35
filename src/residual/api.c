/* The residual layer (trinocular/residual.h), the floor above the kernels: the model turned
 * into the kernels' 27 numbers (trn_model_to_params), argument checks, the
 * structure-of-arrays blocks with padded tails, and the call into the active ISA table
 * (kernels/kernel.h, the kernels' internal interface; kernels/ knows nothing of the model). */
#include "../../kernels/kernel.h"
#include "trinocular/residual.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Triplets per block: a multiple of every ISA's lanes (16 floats for AVX-512). */
#define BLK 64
#define BLK_J 16

/* All finite? Tested on the exponent bits with no early exit, so that the loop vectorises
 * (the checks run on every input and output element of the hot paths). */
static int finite_n(const double *v, size_t n)
{
    uint64_t bad = 0;
    for (size_t i = 0; i < n; ++i) {
        uint64_t b;
        memcpy(&b, v + i, sizeof b);
        bad |= (~b & 0x7ff0000000000000ULL) == 0;
    }
    return bad == 0;
}

static int finite_f(const float *v, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

int trn_residual_count(const trn_model *model, int error)
{
    if (!model || (error != TRN_ERROR_TRI_EPI && error != TRN_ERROR_EPI && error != TRN_ERROR_SAMPSON))
        return -1;
    if (error == TRN_ERROR_EPI)
        return 6;
    if (error == TRN_ERROR_SAMPSON)
        return 3;
    return model->collinear ? 12 : 9;
}

/* Image (0..2) that residual t measures in (the order of res_order). */
static int residual_image(int collinear, int t)
{
    static const int nc[9] = {0, 0, 1, 1, 2, 2, 0, 1, 2};
    static const int co[12] = {0, 0, 1, 1, 2, 2, 0, 0, 1, 1, 2, 2};
    return collinear ? co[t] : nc[t];
}

/* The kernels' arguments for the model and error; present: the call's other pointers are
 * all given (TRN_ERR_NULL_POINTER otherwise, as for a NULL model). */
static trn_status make_args(const trn_model *model, int error, int present, trn_kernel_args *a)
{
    if (!model || !present)
        return TRN_ERR_NULL_POINTER;
    const int k = trn_residual_count(model, error);
    if (k < 0)
        return model ? TRN_ERR_INVALID_ARGUMENT : TRN_ERR_NULL_POINTER;
    if (!finite_n(&model->pi[0][0], 36))
        return TRN_ERR_NONFINITE;
    memset(a, 0, sizeof *a);
    const trn_status st = trn_model_to_params(model, TRN_PARAMS_FULL, NULL, a->prm);
    if (st != TRN_OK)
        return st;
    a->collinear = model->collinear;
    a->nres = k;
    a->sampson = error == TRN_ERROR_SAMPSON;
    return TRN_OK;
}

static trn_status check_rows(size_t n, const double *triplets, size_t stride)
{
    if (!triplets)
        return TRN_ERR_NULL_POINTER;
    if (stride < 6)
        return TRN_ERR_BAD_STRIDE;
    if (stride == 6)
        return finite_n(triplets, 6 * n) ? TRN_OK : TRN_ERR_NONFINITE;
    for (size_t k = 0; k < n; ++k)
        if (!finite_n(triplets + k * stride, 6))
            return TRN_ERR_NONFINITE;
    return TRN_OK;
}

/* Rows [k0, k0 + m) into a padded block (the last row repeated up to a multiple of `mult`);
 * returns the padded count. */
static size_t fill_block(const double *triplets, size_t stride, size_t k0, size_t m, size_t mult, double *soa,
                         size_t ld)
{
    const size_t padded = (m + mult - 1) / mult * mult;
    for (size_t k = 0; k < padded; ++k) {
        const double *row = triplets + (k0 + (k < m ? k : m - 1)) * stride;
        for (int c = 0; c < 6; ++c)
            soa[c * ld + k] = row[c];
    }
    return padded;
}

static const trn_kernel_table *table_or_null(void)
{
    return trn_kernel_active();
}

trn_status trn_triplets_to_soa(size_t n, const double *triplets, size_t stride, double *soa, size_t ld)
{
    if (!triplets || !soa)
        return TRN_ERR_NULL_POINTER;
    if (stride < 6 || ld < n)
        return TRN_ERR_BAD_STRIDE;
    for (size_t k = 0; k < n; ++k)
        for (int c = 0; c < 6; ++c)
            soa[c * ld + k] = triplets[k * stride + c];
    return TRN_OK;
}

/* The checks of a call on interleaved rows, in their documented order: the model and
 * error (make_args), the output stride (at least out_min, or the residual count when 0),
 * the rows, the ISA table. */
static trn_status rows_setup(const trn_model *model, int error, size_t n, const double *triplets, size_t stride,
                             size_t out_stride, size_t out_min, trn_kernel_args *a, const trn_kernel_table **t)
{
    trn_status st = make_args(model, error, 1, a);
    if (st != TRN_OK)
        return st;
    if (out_stride < (out_min ? out_min : (size_t)a->nres))
        return TRN_ERR_BAD_STRIDE;
    if ((st = check_rows(n, triplets, stride)) != TRN_OK)
        return st;
    *t = table_or_null();
    return *t ? TRN_OK : TRN_ERR_UNSUPPORTED;
}

trn_status trn_residuals(const trn_model *model, int error, size_t n, const double *triplets, size_t stride,
                         double *r, size_t r_stride)
{
    if (!model || !triplets || !r)
        return TRN_ERR_NULL_POINTER;
    trn_kernel_args a;
    const trn_kernel_table *t;
    const trn_status st = rows_setup(model, error, n, triplets, stride, r_stride, 0, &a, &t);
    if (st != TRN_OK)
        return st;
    double soa[6 * BLK], rb[TRN_K_MAXRES * BLK];
    const size_t k = (size_t)a.nres;
    for (size_t k0 = 0; k0 < n; k0 += BLK) {
        const size_t m = n - k0 < BLK ? n - k0 : BLK;
        const size_t padded = fill_block(triplets, stride, k0, m, (size_t)t->lanes, soa, BLK);
        t->residuals(&a, padded, soa, BLK, rb);
        for (size_t q = 0; q < k; ++q) {
            const double *src = rb + q * BLK;
            if (!finite_n(src, m))
                return TRN_ERR_DEGENERATE;
            double *dst = r + k0 * r_stride + q;
            for (size_t l = 0; l < m; ++l)
                dst[l * r_stride] = src[l];
        }
    }
    return TRN_OK;
}

trn_status trn_sampson_correct(const trn_model *model, size_t n, const double *triplets, size_t stride,
                               double *out, size_t out_stride)
{
    if (!model || !triplets || !out)
        return TRN_ERR_NULL_POINTER;
    trn_kernel_args a;
    const trn_kernel_table *t;
    const trn_status st = rows_setup(model, TRN_ERROR_SAMPSON, n, triplets, stride, out_stride, 6, &a, &t);
    if (st != TRN_OK)
        return st;
    double soa[6 * BLK], rb[3 * BLK], ob[6 * BLK];
    for (size_t k0 = 0; k0 < n; k0 += BLK) {
        const size_t m = n - k0 < BLK ? n - k0 : BLK;
        const size_t padded = fill_block(triplets, stride, k0, m, (size_t)t->lanes, soa, BLK);
        t->sampson_correct(&a, padded, soa, BLK, rb, ob);
        for (int c = 0; c < 6; ++c)
            if (!finite_n(ob + c * BLK, m))
                return TRN_ERR_DEGENERATE;
        for (size_t l = 0; l < m; ++l)
            for (int c = 0; c < 6; ++c)
                out[(k0 + l) * out_stride + (size_t)c] = ob[c * BLK + l];
    }
    return TRN_OK;
}

trn_status trn_residuals_soa(const trn_model *model, int error, size_t n, const double *soa_in, size_t ld,
                             double *r, size_t ldr)
{
    trn_kernel_args a;
    trn_status st = make_args(model, error, soa_in && r, &a);
    if (st != TRN_OK)
        return st;
    if (ld < n || ldr < n)
        return TRN_ERR_BAD_STRIDE;
    for (int c = 0; c < 6; ++c)
        if (!finite_n(soa_in + c * ld, n))
            return TRN_ERR_NONFINITE;
    const trn_kernel_table *t = table_or_null();
    if (!t)
        return TRN_ERR_UNSUPPORTED;
    const size_t lanes = (size_t)t->lanes, body = n / lanes * lanes;
    /* Whole vectors through L1-resident blocks: the caller's arrays, ld apart, would
     * alias in the cache for power-of-two ld. */
    if (body) {
        for (size_t k0 = 0; k0 < body; k0 += BLK) {
            const size_t m = body - k0 < BLK ? body - k0 : BLK;
            double soa[6 * BLK], rb[TRN_K_MAXRES * BLK];
            for (int c = 0; c < 6; ++c)
                memcpy(soa + c * BLK, soa_in + c * ld + k0, m * sizeof(double));
            t->residuals(&a, m, soa, BLK, rb);
            for (int q = 0; q < a.nres; ++q) {
                if (!finite_n(rb + q * BLK, m))
                    return TRN_ERR_DEGENERATE;
                memcpy(r + (size_t)q * ldr + k0, rb + q * BLK, m * sizeof(double));
            }
        }
    }
    /* ... and the tail through a padded copy, never reading past the arrays. */
    if (body < n) {
        double soa[6 * BLK], rb[TRN_K_MAXRES * BLK];
        const size_t m = n - body;
        for (int c = 0; c < 6; ++c)
            for (size_t k = 0; k < lanes; ++k)
                soa[c * BLK + k] = soa_in[c * ld + body + (k < m ? k : m - 1)];
        t->residuals(&a, lanes, soa, BLK, rb);
        for (int q = 0; q < a.nres; ++q) {
            if (!finite_n(rb + q * BLK, m))
                return TRN_ERR_DEGENERATE;
            memcpy(r + (size_t)q * ldr + body, rb + q * BLK, m * sizeof(double));
        }
    }
    return TRN_OK;
}

trn_status trn_residuals_jacobian(const trn_model *model, int error, int params, const int chart[3], size_t n,
                                  const double *triplets, size_t stride, double *r, double *J)
{
    trn_kernel_args a;
    trn_status st = make_args(model, error, triplets && r && J, &a);
    if (st != TRN_OK)
        return st;
    int map[TRN_K_NPARAM];
    const int p = trn_param_map(params, model->collinear, chart, map);
    if (p < 0)
        return params == TRN_PARAMS_MINIMAL && !chart ? TRN_ERR_NULL_POINTER : TRN_ERR_INVALID_ARGUMENT;
    if ((st = check_rows(n, triplets, stride)) != TRN_OK)
        return st;
    const trn_kernel_table *t = table_or_null();
    if (!t)
        return TRN_ERR_UNSUPPORTED;
    double soa[6 * BLK_J], rb[TRN_K_MAXRES * BLK_J], Jb[TRN_K_MAXRES * TRN_K_NPARAM * BLK_J];
    const size_t k = (size_t)a.nres;
    for (size_t k0 = 0; k0 < n; k0 += BLK_J) {
        const size_t m = n - k0 < BLK_J ? n - k0 : BLK_J;
        const size_t padded = fill_block(triplets, stride, k0, m, (size_t)t->lanes, soa, BLK_J);
        t->jacobian(&a, padded, soa, BLK_J, rb, Jb);
        for (size_t l = 0; l < m; ++l)
            for (size_t q = 0; q < k; ++q) {
                const size_t row = (k0 + l) * k + q;
                const double v = rb[q * BLK_J + l];
                if (!isfinite(v))
                    return TRN_ERR_DEGENERATE;
                r[row] = v;
                for (int c = 0; c < p; ++c) {
                    const double d = Jb[(q * TRN_K_NPARAM + (size_t)map[c]) * BLK_J + l];
                    if (!isfinite(d))
                        return TRN_ERR_DEGENERATE;
                    J[row * (size_t)p + (size_t)c] = d;
                }
            }
    }
    return TRN_OK;
}

void trn_normal_options_init(trn_normal_options *o)
{
    if (!o)
        return;
    o->error = TRN_ERROR_TRI_EPI;
    o->params = TRN_PARAMS_FULL;
    o->chart[0] = o->chart[1] = o->chart[2] = 2;
    o->loss = TRN_LOSS_NONE;
    o->loss_scale = 1.0;
    o->sampson_subset = NULL;
    o->sampson_hysteresis = 4.0;
}

/* The checks and kernel arguments shared by trn_normal_equations and trn_normal_cost. */
static trn_status normal_setup(const trn_model *model, const trn_normal_options **opt, trn_normal_options *defaults,
                               size_t n, const double *triplets, size_t stride, trn_kernel_args *a, int *map, int *p,
                               const trn_kernel_table **t)
{
    if (!*opt) {
        trn_normal_options_init(defaults);
        *opt = defaults;
    }
    const trn_normal_options *o = *opt;
    trn_status st = make_args(model, o->error, 1, a);
    if (st != TRN_OK)
        return st;
    if (o->loss < TRN_LOSS_NONE || o->loss > TRN_LOSS_CAUCHY ||
        (o->loss != TRN_LOSS_NONE && !(o->loss_scale > 0.0 && isfinite(o->loss_scale))))
        return TRN_ERR_INVALID_ARGUMENT;
    if (a->sampson && o->sampson_subset && !(o->sampson_hysteresis >= 1.0)) /* INFINITY passes */
        return TRN_ERR_INVALID_ARGUMENT;
    *p = trn_param_map(o->params, model->collinear, o->chart, map);
    if (*p < 0)
        return TRN_ERR_INVALID_ARGUMENT;
    if ((st = check_rows(n, triplets, stride)) != TRN_OK)
        return st;
    *t = table_or_null();
    if (!*t)
        return TRN_ERR_UNSUPPORTED;
    a->loss = o->loss;
    a->loss_scale = o->loss_scale;
    a->samp_hyst = o->sampson_hysteresis;
    return TRN_OK;
}

/* The held Sampson subsets of rows [k0, k0 + m) into a padded block of doubles (none
 * held: -1), and back. */
static void subset_in(const unsigned char *sub, size_t k0, size_t m, size_t padded, double *keep)
{
    for (size_t k = 0; k < padded; ++k) {
        const unsigned char e = sub[k0 + (k < m ? k : m - 1)];
        keep[k] = e <= 3 ? (double)e : -1.0;
    }
}

static void subset_out(unsigned char *sub, size_t k0, size_t m, const double *chosen)
{
    for (size_t k = 0; k < m; ++k)
        sub[k0 + k] = (unsigned char)(chosen[k] + 0.5);
}

/* sum[e] = the kernel's lanes of accumulator e added in lane order (acc: e-major, `lanes`
 * each); the common widths unrolled, the same additions in the same order. */
static void lane_sums(const double *acc, size_t lanes, double *sum)
{
    if (lanes == 4) {
        for (int e = 0; e < TRN_K_NACC; ++e) {
            const double *a = acc + 4 * e;
            sum[e] = (((0.0 + a[0]) + a[1]) + a[2]) + a[3];
        }
        return;
    }
    if (lanes == 8) {
        for (int e = 0; e < TRN_K_NACC; ++e) {
            const double *a = acc + 8 * e;
            sum[e] = (((((((0.0 + a[0]) + a[1]) + a[2]) + a[3]) + a[4]) + a[5]) + a[6]) + a[7];
        }
        return;
    }
    for (int e = 0; e < TRN_K_NACC; ++e) {
        double s = 0.0;
        for (size_t l = 0; l < lanes; ++l)
            s += acc[(size_t)e * lanes + l];
        sum[e] = s;
    }
}

trn_status trn_normal_equations(const trn_model *model, size_t n, const double *triplets,
                                size_t stride, const trn_normal_options *options, double *cost, double *JtJ,
                                double *Jtr)
{
    if (!model || !triplets || !cost || !JtJ || !Jtr)
        return TRN_ERR_NULL_POINTER;
    trn_normal_options defaults;
    const trn_normal_options *o = options;
    trn_kernel_args a;
    int map[TRN_K_NPARAM], p;
    const trn_kernel_table *t;
    trn_status st = normal_setup(model, &o, &defaults, n, triplets, stride, &a, map, &p, &t);
    if (st != TRN_OK)
        return st;
    unsigned char *const sub = a.sampson ? o->sampson_subset : NULL;
    const size_t lanes = (size_t)t->lanes;
    double acc[TRN_K_NACC * 8], soa[6 * BLK], mask[BLK], keep[BLK], chosen[BLK];
    memset(acc, 0, TRN_K_NACC * lanes * sizeof acc[0]); /* the lanes the kernel uses */
    for (size_t k0 = 0; k0 < n; k0 += BLK) {
        const size_t m = n - k0 < BLK ? n - k0 : BLK;
        const size_t padded = fill_block(triplets, stride, k0, m, lanes, soa, BLK);
        for (size_t k = 0; k < padded; ++k)
            mask[k] = k < m ? 1.0 : 0.0;
        if (sub) {
            subset_in(sub, k0, m, padded, keep);
            a.samp_keep = keep, a.samp_out = chosen;
        }
        t->normal(&a, padded, soa, BLK, mask, acc);
        if (sub)
            subset_out(sub, k0, m, chosen);
    }
    double sum[TRN_K_NACC];
    lane_sums(acc, lanes, sum);
    if (!finite_n(sum, TRN_K_NACC))
        return TRN_ERR_DEGENERATE;
    int identity = p == TRN_K_NPARAM;
    for (int i = 0; i < p && identity; ++i)
        identity = map[i] == i;
    for (int i = 0; i < p; ++i) {
        Jtr[i] = sum[TRN_K_NPACK + map[i]];
        if (identity) { /* FULL: row i of the packed upper triangle, contiguous */
            const double *row = sum + i * (2 * TRN_K_NPARAM - i - 1) / 2;
            for (int j = i; j < p; ++j)
                JtJ[i * p + j] = JtJ[j * p + i] = row[j];
            continue;
        }
        for (int j = i; j < p; ++j) {
            const int a0 = map[i] < map[j] ? map[i] : map[j], b0 = map[i] < map[j] ? map[j] : map[i];
            const double v = sum[a0 * (2 * TRN_K_NPARAM - a0 - 1) / 2 + b0];
            JtJ[i * p + j] = JtJ[j * p + i] = v;
        }
    }
    *cost = sum[TRN_K_NPACK + TRN_K_NPARAM];
    return TRN_OK;
}

/* rho(s) of the kernels' losses (residual_body.h KF(loss)), s = r^2. */
static double loss_rho(int loss, double scale, double s)
{
    if (loss == TRN_LOSS_HUBER) {
        const double ex = fmax(sqrt(s) - scale, 0.0);
        return s - ex * ex;
    }
    if (loss == TRN_LOSS_CAUCHY)
        return scale * scale * log1p(s / (scale * scale));
    return s;
}

trn_status trn_normal_cost(const trn_model *model, size_t n, const double *triplets,
                           size_t stride, const trn_normal_options *options, double *cost)
{
    if (!model || !triplets || !cost)
        return TRN_ERR_NULL_POINTER;
    trn_normal_options defaults;
    const trn_normal_options *o = options;
    trn_kernel_args a;
    int map[TRN_K_NPARAM], p;
    const trn_kernel_table *t;
    trn_status st = normal_setup(model, &o, &defaults, n, triplets, stride, &a, map, &p, &t);
    if (st != TRN_OK)
        return st;
    unsigned char *const sub = a.sampson ? o->sampson_subset : NULL;
    const size_t nres = (size_t)a.nres;
    double soa[6 * BLK], rb[TRN_K_MAXRES * BLK], keep[BLK], chosen[BLK], sum = 0.0;
    for (size_t k0 = 0; k0 < n; k0 += BLK) {
        const size_t m = n - k0 < BLK ? n - k0 : BLK;
        const size_t padded = fill_block(triplets, stride, k0, m, (size_t)t->lanes, soa, BLK);
        if (sub) {
            subset_in(sub, k0, m, padded, keep);
            a.samp_keep = keep, a.samp_out = chosen;
        }
        t->residuals(&a, padded, soa, BLK, rb);
        if (sub)
            subset_out(sub, k0, m, chosen);
        for (size_t l = 0; l < m; ++l) {
            if (a.sampson) { /* the loss on the triplet's |r| */
                const double s2 = rb[l] * rb[l] + rb[BLK + l] * rb[BLK + l] + rb[2 * BLK + l] * rb[2 * BLK + l];
                sum += loss_rho(a.loss, a.loss_scale, s2);
            } else {
                for (size_t q = 0; q < nres; ++q)
                    sum += loss_rho(a.loss, a.loss_scale, rb[q * BLK + l] * rb[q * BLK + l]);
            }
        }
    }
    if (!isfinite(sum))
        return TRN_ERR_DEGENERATE;
    *cost = 0.5 * sum;
    return TRN_OK;
}

trn_status trn_residuals_f32(const trn_model *model, int error, size_t n, const float *triplets, size_t stride,
                             float *r, size_t r_stride)
{
    trn_kernel_args a;
    trn_status st = make_args(model, error, triplets && r, &a);
    if (st != TRN_OK)
        return st;
    if (a.sampson) /* a ranking error: the point-line distances are what RANSAC scores */
        return TRN_ERR_INVALID_ARGUMENT;
    if (stride < 6 || r_stride < (size_t)a.nres)
        return TRN_ERR_BAD_STRIDE;
    for (size_t k = 0; k < n; ++k)
        if (!finite_f(triplets + k * stride, 6))
            return TRN_ERR_NONFINITE;
    const trn_kernel_table *t = table_or_null();
    if (!t)
        return TRN_ERR_UNSUPPORTED;
    /* per-image similarity: centroid and RMS distance (double) */
    double cx[3] = {0, 0, 0}, cy[3] = {0, 0, 0}, sc[3] = {1, 1, 1};
    if (n) {
        for (size_t k = 0; k < n; ++k)
            for (int j = 0; j < 3; ++j) {
                cx[j] += triplets[k * stride + 2 * j];
                cy[j] += triplets[k * stride + 2 * j + 1];
            }
        for (int j = 0; j < 3; ++j) {
            cx[j] /= (double)n;
            cy[j] /= (double)n;
            double s2 = 0.0;
            for (size_t k = 0; k < n; ++k) {
                const double dx = triplets[k * stride + 2 * j] - cx[j], dy = triplets[k * stride + 2 * j + 1] - cy[j];
                s2 += dx * dx + dy * dy;
            }
            sc[j] = s2 > 0.0 ? sqrt(s2 / (double)n) : 1.0;
        }
    }
    /* rows follow: rho . u = rho' . u' with u' = ((x - cx) / s, (y - cy) / s, 1) */
    double prm[TRN_K_NPARAM];
    for (int q = 0; q < TRN_K_ROWS; ++q) {
        const int j = q / 3;
        const double *rho = a.prm + 3 * q;
        prm[3 * q] = sc[j] * rho[0];
        prm[3 * q + 1] = sc[j] * rho[1];
        prm[3 * q + 2] = cx[j] * rho[0] + cy[j] * rho[1] + rho[2];
    }
    for (int j = 0; j < 3; ++j) { /* each camera block to unit max: no distance changes */
        double mx = 0.0;
        for (int i = 0; i < 9; ++i)
            mx = fmax(mx, fabs(prm[9 * j + i]));
        for (int i = 0; i < 9; ++i)
            a.prmf[9 * j + i] = (float)(mx > 0.0 ? prm[9 * j + i] / mx : prm[9 * j + i]);
    }
    float soa[6 * BLK], rb[TRN_K_MAXRES * BLK];
    const size_t flanes = (size_t)t->flanes;
    for (size_t k0 = 0; k0 < n; k0 += BLK) {
        const size_t m = n - k0 < BLK ? n - k0 : BLK;
        const size_t padded = (m + flanes - 1) / flanes * flanes;
        for (size_t k = 0; k < padded; ++k) {
            const float *row = triplets + (k0 + (k < m ? k : m - 1)) * stride;
            for (int j = 0; j < 3; ++j) {
                soa[(2 * j) * BLK + k] = (float)((row[2 * j] - cx[j]) / sc[j]);
                soa[(2 * j + 1) * BLK + k] = (float)((row[2 * j + 1] - cy[j]) / sc[j]);
            }
        }
        t->residuals_f32(&a, padded, soa, BLK, rb);
        for (size_t k = 0; k < m; ++k)
            for (int q = 0; q < a.nres; ++q) {
                const float v = (float)(rb[q * BLK + k] * sc[residual_image(a.collinear, q)]);
                if (!isfinite(v))
                    return TRN_ERR_DEGENERATE;
                r[(k0 + k) * r_stride + q] = v;
            }
    }
    return TRN_OK;
}
