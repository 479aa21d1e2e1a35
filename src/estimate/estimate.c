/* The estimator (trinocular/estimate.h): normalisation, initial cameras, model,
 * Levenberg–Marquardt through the fused normal equations, report in pixels. */
#include "trinocular/estimate.h"
#include "common/linalg.h"
#include "common/vec.h"
#include "normalise.h"
#include "full_chart.h"
#include "atlas.h"
#include "robust.h"
#include "triangulate_internal.h"
#include "trinocular/triangulate.h"
#include "trinocular/ba.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void trn_estimate_options_init(trn_estimate_options *o)
{
    if (!o)
        return;
    /* the first-order error: within 1% of bundle adjustment where TRI_EPI is 20-130% above
     * (docs/estimate.md); TRN_ERROR_TRI_EPI is the paper's */
    o->error = TRN_ERROR_SAMPSON;
    o->params = TRN_PARAMS_FULL; /* fewer iterations than MINIMAL to convergence: docs/estimate.md */
    o->pinholes = TRN_PINHOLES_AUTO;
    o->x0 = TRN_X0_MATCHED;
    o->x0_motion = TRN_X0_MOTION_AUTO; /* free for TRI_EPI FULL, as the paper refines it */
    o->init = TRN_INIT_SIX_POINT_RANSAC;
    trn_ransac_options_init(&o->ransac);
    o->cameras = NULL;
    o->loss = TRN_LOSS_NONE;
    o->loss_scale = 1.0;
    trn_lm_options_init(&o->lm);
    o->lm.max_iterations = 200;
    /* Stop once the relative decrease falls below 1e-8: past that, fits on noisy data
     * were seen creeping at equal cost towards degenerate cameras (docs/estimate.md). */
    o->lm.function_tolerance = 1e-8;
}

static const char *const table_nc[9] = {"Epi12", "Epi13", "Tr1", "Epi23", "Epi21", "Tr2", "Epi31", "Epi32", "Tr3"};
static const char *const table_co[12] = {"Epi12", "Epi13", "Tr1A", "Tr1B", "Epi23", "Epi21",
                                         "Tr2A",  "Tr2B",  "Epi31", "Epi32", "Tr3A", "Tr3B"};
/* residual index (residual.h order) of each table column */
static const int table_index_nc[9] = {0, 1, 6, 2, 3, 7, 4, 5, 8};
static const int table_index_co[12] = {0, 1, 6, 7, 2, 3, 8, 9, 4, 5, 10, 11};

const char *trn_table_column_name(int collinear, int k)
{
    if (k < 0 || k >= (collinear ? 12 : 9))
        return "unknown";
    return collinear ? table_co[k] : table_nc[k];
}

typedef struct fit {
    trn_model frame; /* H and collinear of the parameterisation */
    int kind;
    int chart[3];
    trn_normal_options nopt;
    size_t n;
    const double *t;   /* normalised triplets, stride 6 */
    double xb[27];     /* FULL: the point at which B was computed */
    double B[27 * 27]; /* FULL: columns 0..nz-1, orthonormal: the tangent space at xb, the
                        * complement of the gauge and x0-moving directions there */
    int nz, have_B;
    int free_x0;       /* FULL: x0 moves with the parameters (its directions in the tangent) */
    double vs0[3];     /* free_x0: the start's x0_volume_sines */
    int hold_x0;       /* FULL: the error does not see x0 (EPI): step off and balance its orbits */
    const double (*Si)[9];    /* FULL SAMPSON: the pixel frame (S_j^-1): plus() refuses a step
                               * whose pixel cameras no longer give a model with the frame's x0 */
    double A[27 * 27], g[27]; /* scratch */
    double lin_cost;          /* FULL: the cost at the last linearisation */
    double chart_floor;       /* MINIMAL re-charting: leave the chart below this quality */
} fit;

/* The homographies that fix the pinholes (Eq. 33 / Eq. 42) and move x0 (and x3), as
 * one-parameter groups acting on the 27 rows (kernel order): row dst += t sign row src,
 * for each listed pair. Non-collinear kappa, lambda, mu (row i += row 4); collinear beta,
 * gamma, delta, epsilon, mu, nu. Each generator is nilpotent, so the finite action is
 * exactly this row operation. The camera geometry does not change along them; the
 * trinocular distances do (they depend on where x0 is), the epipolar ones do not. */
typedef struct x0_move {
    int count;
    int dst[3], src[3];
    double sign[3];
} x0_move;

/* rows: 0 pi21 1 pi31 2 pi41 3 pi12 4 pi32 5 pi42 6 pi13 7 pi23 8 pi43 */
static const x0_move moves_nc[3] = {
    {2, {3, 6}, {5, 8}, {1, 1}}, /* kappa: row 1 += row 4 (cameras 2, 3) */
    {2, {0, 7}, {2, 8}, {1, 1}}, /* lambda: row 2 += row 4 (cameras 1, 3) */
    {2, {1, 4}, {2, 5}, {1, 1}}, /* mu: row 3 += row 4 (cameras 1, 2) */
};
/* rows: 0 pi21 1 pi31 2 pi41 3 pi12 4 pi32 5 pi42 6 omega3 7 pi33 8 pi43 */
static const x0_move moves_co[6] = {
    {2, {3, 6}, {4, 7}, {1, -1}},         /* beta: row 1 += row 3 */
    {2, {3, 6}, {5, 8}, {1, -1}},         /* gamma: row 1 += row 4 */
    {2, {0, 6}, {1, 7}, {1, 1}},          /* delta: row 2 += row 3 */
    {2, {0, 6}, {2, 8}, {1, 1}},          /* epsilon: row 2 += row 4 */
    {3, {1, 4, 7}, {2, 5, 8}, {1, 1, 1}}, /* mu: row 3 += row 4 */
    {3, {2, 5, 8}, {1, 4, 7}, {1, 1, 1}}, /* nu: row 4 += row 3 */
};

static const x0_move *x0_moves(int collinear, int *count)
{
    *count = collinear ? 6 : 3;
    return collinear ? moves_co : moves_nc;
}

/* The tangent directions of those groups at p; returns their number. */
static int x0_directions(const double *p, int collinear, double U[12][27])
{
    memset(U, 0, 12 * 27 * sizeof(double));
    int count;
    const x0_move *mv = x0_moves(collinear, &count);
    for (int d = 0; d < count; ++d)
        for (int k = 0; k < mv[d].count; ++k)
            for (int c = 0; c < 3; ++c)
                U[d][3 * mv[d].dst[k] + c] += mv[d].sign[k] * p[3 * mv[d].src[k] + c];
    return count;
}

/* Move p along those groups to (near) the smallest |p|: exact line minimisation along
 * each group in turn (one sweep is exact non-collinear, where they act on distinct rows;
 * collinear, a few sweeps). Only for errors that do not see x0 (EPI): there the cost is
 * unchanged and the iterate cannot drift along these unbounded orbits towards a
 * degenerate camera. */
static void x0_balance(double *p, int collinear)
{
    int count;
    const x0_move *mv = x0_moves(collinear, &count);
    for (int sweep = 0; sweep < (collinear ? 4 : 1); ++sweep)
        for (int d = 0; d < count; ++d) {
            double num = 0.0, den = 0.0;
            for (int k = 0; k < mv[d].count; ++k)
                for (int c = 0; c < 3; ++c) {
                    const double ps = mv[d].sign[k] * p[3 * mv[d].src[k] + c];
                    num += p[3 * mv[d].dst[k] + c] * ps, den += ps * ps;
                }
            if (!(den > 0.0))
                continue;
            const double t = -num / den;
            for (int k = 0; k < mv[d].count; ++k)
                for (int c = 0; c < 3; ++c)
                    p[3 * mv[d].dst[k] + c] += t * mv[d].sign[k] * p[3 * mv[d].src[k] + c];
        }
}

/* The fundamental coordinate each of the 27 rows' groups of three belongs to (kernel order),
 * the group a diagonal homography scales: collinear, x1 and x2 as one (diag(a, a, c, d);
 * omega3 = pi23 - pi13 scales with a). What the gauge's directions, its balance and its
 * nearness test share. */
static const int *gauge_coordinates(int collinear)
{
    static const int nc[9] = {2, 3, 4, 1, 3, 4, 1, 2, 4};
    static const int co[9] = {1, 3, 4, 1, 3, 4, 1, 3, 4};
    return collinear ? co : nc;
}

/* The gauge: the scale of each camera block, and the diagonal homographies (collinear:
 * diag(a, a, c, d)) scaling rows of every camera. No distance changes along them. */
static int gauge_directions(const double *p, int collinear, double U[][27])
{
    int d = 0;
    for (int j = 0; j < 3; ++j, ++d) { /* block scales */
        memset(U[d], 0, sizeof U[d]);
        memcpy(U[d] + 9 * j, p + 9 * j, 9 * sizeof(double));
    }
    /* diag: the fundamental coordinate i scales the rows i of every camera */
    const int *coord = gauge_coordinates(collinear);
    for (int i = 1; i <= 4; ++i) {
        if (collinear && i == 2)
            continue; /* x1 and x2 scale together: diag(a, a, c, d) */
        memset(U[d], 0, sizeof U[d]);
        for (int q = 0; q < 9; ++q)
            if (coord[q] == i)
                for (int k = 0; k < 3; ++k)
                    U[d][3 * q + k] = p[3 * q + k];
        ++d;
    }
    return d;
}

int trn_est_full_tangent(const double x[27], int collinear, int free_x0, double B[27 * 27])
{
    double U[12][27];
    int d = free_x0 ? 0 : x0_directions(x, collinear, U);
    d += gauge_directions(x, collinear, U + d);
    int rank;
    return trn_la_row_complement(d, 27, &U[0][0], 1e-10, B, &rank);
}

/* max_i |a_i - b_i| over the 27 rows' entries. */
static double max_moved(const double *a, const double *b)
{
    double moved = 0.0;
    for (int i = 0; i < 27; ++i)
        moved = fmax(moved, fabs(a[i] - b[i]));
    return moved;
}

/* A tangent basis stays in use while the iterate is within this (max-norm, relative) of
 * the point it was computed at: still transverse to the gauge and x0 orbits there, and the
 * steps' small parts along them are what the balances remove. Its QR was a sixth of a
 * fit of 20 triplets; measured, from 0 to 1e-3: 10 bases a fit become 4-7, geometric
 * errors equal to 1e-5 relative (one collinear scene of 100, 0.2% lower). */
#define TANGENT_REUSE 1e-3

/* The tangent basis B at x (see fit.B); reused while x stays within TANGENT_REUSE of xb. */
static trn_status complement_basis(fit *f, const double *x)
{
    if (f->have_B && max_moved(x, f->xb) <= TANGENT_REUSE * trn_max_abs(x, 27))
        return TRN_OK;
    const int nz = trn_est_full_tangent(x, f->frame.collinear, f->free_x0, f->B);
    if (f->have_B && nz != f->nz)
        return TRN_ERR_DEGENERATE; /* the gauge orbit lost dimension: a degenerate camera */
    f->nz = nz;
    memcpy(f->xb, x, sizeof f->xb);
    f->have_B = 1;
    return TRN_OK;
}

/* Move p along the gauge to its balanced representative: every coordinate's group of
 * rows (the diagonal homographies, collinear x1 and x2 together) and then every camera
 * block to unit norm. No distance changes; the iterate cannot drift to rank deficiency
 * along the gauge. */
static trn_status balance_gauge(double *p, int collinear)
{
    const int *coord = gauge_coordinates(collinear);
    for (int i = 1; i <= 4; ++i) {
        double ss = 0.0;
        for (int q = 0; q < 9; ++q)
            if (coord[q] == i)
                ss += p[3 * q] * p[3 * q] + p[3 * q + 1] * p[3 * q + 1] + p[3 * q + 2] * p[3 * q + 2];
        if (collinear && i == 2)
            continue;
        if (!(ss > 0.0) || !isfinite(ss))
            return TRN_ERR_DEGENERATE;
        const double k = 1.0 / sqrt(ss);
        for (int q = 0; q < 9; ++q)
            if (coord[q] == i)
                for (int c = 0; c < 3; ++c)
                    p[3 * q + c] *= k;
    }
    for (int j = 0; j < 3; ++j) {
        const double nrm = trn_norm(p + 9 * j, 9);
        if (!(nrm > 0.0))
            return TRN_ERR_DEGENERATE;
        for (int i = 0; i < 9; ++i)
            p[9 * j + i] /= nrm;
    }
    return TRN_OK;
}

/* The gauge near its balanced representative: every coordinate's group of rows and every
 * camera block of norm within [1/2, 2] (finite). */
static int gauge_near(const double *p, int collinear)
{
    const int *coord = gauge_coordinates(collinear);
    double group[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    for (int q = 0; q < 9; ++q)
        group[coord[q]] += p[3 * q] * p[3 * q] + p[3 * q + 1] * p[3 * q + 1] + p[3 * q + 2] * p[3 * q + 2];
    for (int i = 1; i <= 4; ++i)
        if (!(collinear && i == 2) && !(group[i] >= 0.25 && group[i] <= 4.0))
            return 0;
    for (int j = 0; j < 3; ++j) {
        const double ss = trn_dot3(p + 9 * j, p + 9 * j) + trn_dot3(p + 9 * j + 3, p + 9 * j + 3) +
                          trn_dot3(p + 9 * j + 6, p + 9 * j + 6);
        if (!(ss >= 0.25 && ss <= 4.0))
            return 0;
    }
    return 1;
}

/* At most this many alternations of the x0 and gauge balances in a retraction. */
#define RETRACT_SWEEPS 32

/* x0_balance to its fixed point: one sweep non-collinear (exact), collinear its sweeps
 * until they no longer move p. */
static void x0_settle(double *p, int collinear)
{
    x0_balance(p, collinear);
    for (int k = 0; collinear && k < RETRACT_SWEEPS; ++k) {
        double before[27];
        memcpy(before, p, sizeof before);
        x0_balance(p, collinear);
        if (!(max_moved(p, before) > 1e-15))
            break;
    }
}

trn_status trn_est_full_retract(double x[27], int collinear, int hold_x0)
{
    if (!hold_x0)
        return balance_gauge(x, collinear);
    /* x0 held: its balance to its fixed point, so that retracting a retracted point
     * leaves it where it is (else LM's model and the cost part ways: SAMPSON's tail once
     * chased a drift of 1e-8 per retraction). The gauge is balanced only once it has
     * drifted from unit norms by 2x (the cost does not see it): its block scales undo
     * part of the x0 balance (they weigh a group's cameras by their norms), and the two
     * then alternate to their common fixed point (linearly, about 0.2 a sweep). */
    x0_settle(x, collinear);
    if (gauge_near(x, collinear))
        return trn_all_finite(x, 27) ? TRN_OK : TRN_ERR_DEGENERATE;
    for (int sweep = 0; sweep < RETRACT_SWEEPS; ++sweep) {
        double before[27];
        memcpy(before, x, sizeof before);
        const trn_status st = balance_gauge(x, collinear);
        if (st != TRN_OK)
            return st;
        x0_settle(x, collinear);
        if (!(max_moved(x, before) > 1e-15))
            break;
    }
    return trn_all_finite(x, 27) ? TRN_OK : TRN_ERR_DEGENERATE;
}

/* FULL's manifold step: x_new = balance(x + B(x) delta). */
static trn_status pixel_model(const double *P, const trn_model *m, trn_model *out);

/* What pixel_model_ok built last for the model `of`: the result's pixel model when the fit ends
 * there (refine_result), not built twice. */
typedef struct pixel_memo {
    trn_model of, pix;
    int valid;
} pixel_memo;

/* The pixel cameras of FULL parameters p still give a model with x0 (x3) where the frame
 * has them: else TRN_ERR_DEGENERATE (memo, when not NULL, keeps the model built). Fits were
 * seen to creep, at a falling cost, into near-degenerate cameras (rank-deficient rows,
 * near-collinear pinholes) where every error but the geometric one is unreliable, and then
 * fail when the result's model was built. */

static trn_status pixel_model_ok(const trn_model *m, const double Si[3][9], pixel_memo *memo)
{
    trn_model pm;
    double Pc[36], Pp[36];
    trn_status st = trn_model_cameras(m, Pc);
    for (int j = 0; j < 3 && st == TRN_OK; ++j) {
        trn_la_matmul(3, 3, 4, Si[j], Pc + 12 * j, Pp + 12 * j);
        trn_la_canonical_sign_unit(Pp + 12 * j, 12);
    }
    if (st == TRN_OK)
        st = pixel_model(Pp, m, &pm);
    if (memo && st == TRN_OK)
        memo->of = *m, memo->pix = pm, memo->valid = 1;
    return st == TRN_OK ? TRN_OK : TRN_ERR_DEGENERATE;
}

/* A free x0 must keep, in every camera, the volume sine of x0_volume_sines at least this
 * fraction of its start's: x0 may move but not onto the trifocal plane, where the trinocular
 * lines are not defined (PHT §3.3). Unbounded, the iterate was seen drifting along the
 * nearly flat x0 directions (the cost still falling by 1e-6 a step) to cameras of
 * sigma_3 / sigma_1 down to 1e-10 that the pixel model still accepted. Measured, 20 scenes
 * of each of the paper's settings and 12 real triplets, default and linear starts
 * (docs/estimate.md): 0.1 and 0.01 within 2% of each other on every mean, no scene
 * refused; a bound on the cameras' sigma_3 / sigma_1 instead blocked the linear start's
 * large moves (a real triplet 8.4x above BA). */
#define X0_FREE_SINE_FRACTION 0.1

/* Per camera j of FULL parameters p, the volume sine of the images of the three basis points
 * its used rows belong to (the columns of the inverse of its 3 x 3 block; homogeneous points
 * of the normalised image): non-collinear the other two pinholes and x0, 0 when x0 is on the
 * trifocal plane; collinear points of the baseline, x3 and x0, 0 when x3 and x0 are
 * coplanar with the baseline. -1 when a block is singular. */
static int x0_volume_sines(const double *p, double vs[3])
{
    for (int j = 0; j < 3; ++j) {
        double Ri[9];
        if (trn_la_inverse(3, p + 9 * j, Ri) != 0)
            return -1;
        const double det = Ri[0] * (Ri[4] * Ri[8] - Ri[5] * Ri[7]) - Ri[1] * (Ri[3] * Ri[8] - Ri[5] * Ri[6]) +
                           Ri[2] * (Ri[3] * Ri[7] - Ri[4] * Ri[6]);
        double pr = 1.0;
        for (int c = 0; c < 3; ++c)
            pr *= sqrt(Ri[c] * Ri[c] + Ri[3 + c] * Ri[3 + c] + Ri[6 + c] * Ri[6 + c]);
        vs[j] = pr > 0.0 ? fabs(det) / pr : 0.0;
    }
    return 0;
}

static trn_status pixel_cameras_ok(const fit *f, const double *p)
{
    trn_model m;
    trn_status st = trn_model_from_params(TRN_PARAMS_FULL, f->frame.collinear, NULL, p, f->frame.H, &m);
    if (st == TRN_OK && f->free_x0) {
        double vs[3];
        if (x0_volume_sines(p, vs) != 0)
            return TRN_ERR_DEGENERATE;
        for (int j = 0; j < 3; ++j)
            if (!(vs[j] >= X0_FREE_SINE_FRACTION * f->vs0[j]))
                return TRN_ERR_DEGENERATE;
    }
    return st == TRN_OK ? pixel_model_ok(&m, f->Si, NULL) : TRN_ERR_DEGENERATE;
}

static trn_status plus(void *user, const double *x, const double *delta, double *xn)
{
    fit *f = (fit *)user;
    trn_status st = complement_basis(f, x);
    if (st != TRN_OK)
        return st;
    for (int i = 0; i < 27; ++i) {
        double acc = x[i];
        for (int k = 0; k < f->nz; ++k)
            acc += f->B[27 * i + k] * delta[k];
        xn[i] = acc;
    }
    return trn_est_full_retract(xn, f->frame.collinear, f->hold_x0);
}

/* A held Sampson subset is replaced where the best-conditioned one scores this many times
 * its score (trn_normal_options.sampson_hysteresis). */
#define SAMPSON_HYSTERESIS 2.0

static trn_status fused(void *user, const double *x, double *cost, double *JtJ, double *Jtr)
{
    fit *f = (fit *)user;
    trn_model m;
    trn_status st = trn_model_from_params(f->kind, f->frame.collinear, f->kind == TRN_PARAMS_MINIMAL ? f->chart : NULL,
                                          x, f->frame.H, &m);
    if (st != TRN_OK)
        return st;
    /* SAMPSON: a trial point is judged on the subsets of the point it was linearised at
     * (held: the cost is smooth along the step); a linearisation may change them (with
     * hysteresis, trn_normal_options) */
    f->nopt.sampson_hysteresis = JtJ ? SAMPSON_HYSTERESIS : INFINITY;
    if (!JtJ) {
        st = trn_normal_cost(&m, f->n, f->t, 6, &f->nopt, cost);
        /* the guard, on the trial points LM could accept (below the cost it was linearised
         * at) only: the others are rejected whatever it says */
        if (st == TRN_OK && f->Si && f->kind == TRN_PARAMS_FULL && *cost < f->lin_cost)
            st = pixel_cameras_ok(f, x);
        return st;
    }
    if (f->kind != TRN_PARAMS_FULL)
        return trn_normal_equations(&m, f->n, f->t, 6, &f->nopt, cost, JtJ, Jtr);
    st = trn_normal_equations(&m, f->n, f->t, 6, &f->nopt, cost, f->A, f->g);
    if (st != TRN_OK)
        return st;
    f->lin_cost = *cost;
    st = complement_basis(f, x);
    if (st != TRN_OK)
        return st;
    trn_la_congruence(27, f->nz, f->A, f->B, 27, f->g, JtJ, Jtr); /* B^T A B, B^T g */
    return TRN_OK;
}

/* Mean |distance| per table column and the RMS of the error's residuals, in px. */
static trn_status tabulate(const trn_model *m, int error, size_t n, const double *t, size_t stride, double *r,
                           double *table, double *rms)
{
    const int k = trn_residual_count(m, TRN_ERROR_TRI_EPI);
    trn_status st = trn_residuals(m, TRN_ERROR_TRI_EPI, n, t, stride, r, (size_t)k);
    if (st != TRN_OK)
        return st;
    const int *idx = m->collinear ? table_index_co : table_index_nc;
    double sum[TRN_TABLE_MAX] = {0}, ss = 0.0;
    const int used = error == TRN_ERROR_EPI ? 6 : k;
    if (error == TRN_ERROR_SAMPSON) { /* RMS per image point of the first-order distances */
        double *rs = r + (size_t)k * n, s2 = 0.0;
        st = trn_residuals(m, TRN_ERROR_SAMPSON, n, t, stride, rs, 3);
        if (st != TRN_OK)
            return st;
        for (size_t i = 0; i < 3 * n; ++i)
            s2 += rs[i] * rs[i];
        ss = s2;
    }
    for (size_t i = 0; i < n; ++i)
        for (int q = 0; q < k; ++q) {
            sum[q] += fabs(r[i * (size_t)k + (size_t)q]);
            if (q < used && error != TRN_ERROR_SAMPSON)
                ss += r[i * (size_t)k + (size_t)q] * r[i * (size_t)k + (size_t)q];
        }
    for (int c = 0; c < k; ++c)
        table[c] = sum[idx[c]] / (double)n;
    *rms = sqrt(ss / ((double)n * (error == TRN_ERROR_SAMPSON ? 3.0 : (double)used)));
    return TRN_OK;
}

/* The model of pixel cameras P with x0 (x3) where `m` has them. */
static trn_status pixel_model(const double *P, const trn_model *m, trn_model *out)
{
    double x0[4], x3[4];
    trn_status st = trn_model_x0(m, x0, x3);
    if (st != TRN_OK)
        return st;
    trn_model_options mo;
    trn_model_options_init(&mo);
    mo.collinear = m->collinear;
    mo.x0 = x0;
    mo.x3 = m->collinear ? x3 : NULL;
    return trn_model_from_cameras(P, &mo, out);
}

/* A sample of at most 128 of n normalised triplets t and their Eq. 15 terms g (optimal
 * triangulation from the first-order corrected start only) at cameras Pn (m: a model of
 * them): what the first-order distances are compared with. */
typedef struct fo_sample {
    size_t m;
    double *t, *g, *r, den; /* den = sum g */
} fo_sample;

static int fo_sample_make(const double Pn[36], const trn_model *m, const double *t, size_t n, fo_sample *s)
{
    enum { NS = 128 };
    s->m = n < NS ? n : NS;
    s->t = malloc(s->m * 14 * sizeof *s->t);
    if (!s->t)
        return -1;
    double *X = s->t + 6 * s->m;
    s->g = X + 4 * s->m;
    s->r = s->g + s->m;
    for (size_t k = 0; k < s->m; ++k)
        memcpy(s->t + 6 * k, t + 6 * (k * n / s->m), 6 * sizeof(double));
    if (trn_tri_check(Pn, s->m, s->t, 6) != TRN_OK) {
        free(s->t);
        s->t = NULL; /* its callers free s->t whatever the outcome */
        return -1;
    }
    /* the mismatch is a ratio judged at 0.05: each point by Gauss-Newton steps to a relative
     * decrease of 1e-4 (trn_tri_sample: the optimal delta to 3e-8 measured, a sixth of the
     * optimal triangulation's work) */
    trn_tri_sample(Pn, m, s->m, s->t, 6, 1e-4, X, s->g);
    s->den = 0.0;
    for (size_t k = 0; k < s->m; ++k)
        s->den += s->g[k];
    return 0;
}

/* sum_k | |r_k|^2 - g_k | / sum_k g_k of the SAMPSON residuals of model mm on the sample
 * (INFINITY when they fail): how far the first-order distances are from the geometric. */
static double fo_mismatch(const trn_model *mm, const fo_sample *s)
{
    if (trn_residuals(mm, TRN_ERROR_SAMPSON, s->m, s->t, 6, s->r, 3) != TRN_OK)
        return INFINITY;
    double num = 0.0;
    for (size_t k = 0; k < s->m; ++k)
        num += fabs(s->r[3 * k] * s->r[3 * k] + s->r[3 * k + 1] * s->r[3 * k + 1] + s->r[3 * k + 2] * s->r[3 * k + 2] -
                    s->g[k]);
    return s->den > 0.0 ? num / s->den : num;
}

/* TRN_X0_MATCHED for collinear pinholes (estimate.h): x0 and x3 for normalised cameras Pn
 * and the sample smp made at them, among NPHI x (NPHI - 1) candidates; with cur0 / cur3 also
 * the mismatch of that placement (cur_score). Returns 0, or -1 when no candidate could be
 * scored. */
static int matched_x0_x3(const double Pn[36], const fo_sample *smp, const double *cur0, const double *cur3,
                         double x0[4], double x3[4], double *best_score, double *cur_score)
{
    enum { NPHI = 6 };
    double c[8], ratio, basis[16], q[2][4] = {{0}}, best = INFINITY, cur = INFINITY;
    int rank, ok = trn_la_null_vector(3, 4, Pn, c, &ratio) == 0 &&
                   trn_la_null_vector(3, 4, Pn + 24, c + 4, &ratio) == 0;
    /* the points off the baseline: the orthonormal complement of span{c1, c3} */
    if (ok)
        ok = trn_la_row_complement(2, 4, c, 1e-12, basis, &rank) == 2;
    for (int a = 0; a < 2 && ok; ++a)
        for (int i = 0; i < 4; ++i)
            q[a][i] = basis[4 * i + a];
    /* candidate -1: the current placement (when given), scored only */
    for (int i = cur0 ? -1 : 0; i < NPHI && ok; ++i)
        for (int j = 0; j < NPHI; ++j) {
            if (i == j || (i < 0 && j > 0))
                continue;
            const double pi = 3.14159265358979323846, ai = pi * i / NPHI, aj = pi * j / NPHI;
            double xa[4], xb[4];
            for (int e = 0; e < 4; ++e) {
                xa[e] = i < 0 ? cur0[e] : cos(ai) * q[0][e] + sin(ai) * q[1][e];
                xb[e] = i < 0 ? cur3[e] : cos(aj) * q[0][e] + sin(aj) * q[1][e];
            }
            trn_model_options mo;
            trn_model_options_init(&mo);
            mo.collinear = 1;
            mo.x0 = xa;
            mo.x3 = xb;
            trn_model mm;
            if (trn_model_from_cameras(Pn, &mo, &mm) != TRN_OK)
                continue;
            const double score = fo_mismatch(&mm, smp);
            if (i < 0) {
                cur = score;
            } else if (score < best) {
                best = score;
                memcpy(x0, xa, sizeof xa);
                memcpy(x3, xb, sizeof xb);
            }
        }
    if (best_score)
        *best_score = best;
    if (cur_score)
        *cur_score = cur;
    return ok && isfinite(best) ? 0 : -1;
}

/* The fit lets x0 move (trn_x0_motion): FULL, an error that sees x0, FREE or AUTO's TRI_EPI. */
static int x0_free(const trn_estimate_options *o)
{
    if (o->params != TRN_PARAMS_FULL || o->error == TRN_ERROR_EPI || o->error == TRN_ERROR_GEOMETRIC)
        return 0;
    return o->x0_motion == TRN_X0_FREE || (o->x0_motion == TRN_X0_MOTION_AUTO && o->error == TRN_ERROR_TRI_EPI);
}

static int options_ok(const trn_estimate_options *o)
{
    return (o->error == TRN_ERROR_TRI_EPI || o->error == TRN_ERROR_EPI || o->error == TRN_ERROR_SAMPSON ||
            (o->error == TRN_ERROR_GEOMETRIC && o->loss == TRN_LOSS_NONE)) &&
           (o->params == TRN_PARAMS_FULL || o->params == TRN_PARAMS_MINIMAL) &&
           (o->x0 == TRN_X0_CENTRE || o->x0 == TRN_X0_INFINITY || o->x0 == TRN_X0_MATCHED) && o->pinholes >= -1 &&
           o->pinholes <= 1 &&
           (o->init == TRN_INIT_LINEAR || o->init == TRN_INIT_SIX_POINT_RANSAC ||
            (o->init == TRN_INIT_GIVEN && o->cameras)) &&
           o->loss >= TRN_LOSS_NONE && o->loss <= TRN_LOSS_CAUCHY &&
           (o->loss == TRN_LOSS_NONE || (o->loss_scale > 0.0 && isfinite(o->loss_scale))) &&
           (o->init != TRN_INIT_SIX_POINT_RANSAC || trn_ransac_options_ok(&o->ransac)) &&
           o->x0_motion >= TRN_X0_MOTION_AUTO && o->x0_motion <= TRN_X0_FREE &&
           !(o->x0_motion == TRN_X0_FREE && o->params == TRN_PARAMS_MINIMAL);
}

/* Fits of TRN_X0_MATCHED's re-placement loop (trn_estimate). */
#define MATCHED_ROUNDS 4

/* |a ^ b| / (|a| |b|) of 4-vectors. */
static double sine_4(const double *a, const double *b)
{
    const double na = trn_norm(a, 4), nb = trn_norm(b, 4), d = trn_dot4(a, b) / (na * nb);
    return sqrt(fmax(0.0, 1.0 - d * d));
}

/* MINIMAL's chart is left when its quality (trn_model_chart_quality) falls below this
 * fraction of the quality it had when taken. */
#define CHART_LEAVE_FRACTION 0.25

/* Iteration callback of minimal_atlas: stop LM when the chart has degraded. */
static int chart_watch(void *user, int iteration, const double *x, double cost)
{
    (void)iteration, (void)cost;
    fit *f = (fit *)user;
    trn_model m;
    double q;
    if (trn_model_from_params(TRN_PARAMS_MINIMAL, f->frame.collinear, f->chart, x, f->frame.H, &m) != TRN_OK ||
        trn_model_chart_quality(&m, f->chart, &q) != TRN_OK)
        return 0; /* the solver's own checks reject such points */
    return q < f->chart_floor;
}

/* LM on MINIMAL's parameters over an atlas of normal forms (Prop. 7 / 8). The normal form
 * for one column chart covers only the models its systems can be solved for, and in the
 * normalised image frame the 27 column charts were all poorly conditioned (qualities
 * 3e-4 - 7e-2 at linear starts): LM paths ran to a chart's boundary (entries to 1e5; 1000
 * iterations at 0.2-14% above FULL's minimum on EPI). The chart is the best of the atlas
 * (trn_est_atlas_best; with keep_x0 among the charts that keep x0, non-collinear) at the
 * start and, with rechart, again whenever its quality falls below CHART_LEAVE_FRACTION of
 * what it had, the runs joined into one descent with the damping carried over (the cameras
 * do not change with the chart; x0 may, so rechart only where the error does not see it or
 * the charts keep it). m0 and f->t in the normalised frame; the start (the first chart's
 * normal form) and the fitted model back in that frame. *charts counts the charts. */
static trn_status minimal_atlas(fit *f, const trn_model *m0, const trn_lm_options *lo, int keep_x0, int rechart,
                                trn_model *start, trn_model *fitted, trn_lm_report *rep, int *charts)
{
    trn_est_atlas_chart c;
    trn_model nf, m = *m0;
    double x[27], ws[2 * 27 * 27 + 8 * 27];
    const double *t = f->t;
    double *tc = malloc(f->n * 6 * sizeof *tc);
    if (!tc)
        return TRN_ERR_NO_MEMORY;
    trn_lm_problem pr = {trn_param_count(TRN_PARAMS_MINIMAL, m0->collinear), 0, NULL, fused, rechart ? chart_watch : NULL,
                         f, NULL, 0, NULL};
    trn_lm_options o = *lo;
    trn_lm_report sum;
    memset(&sum, 0, sizeof sum);
    trn_status st = TRN_OK;
    double q = trn_est_atlas_best(&m, keep_x0, &c, &nf);
    *charts = 1;
    for (int run = 0; st == TRN_OK; ++run) {
        if (!(q >= TRN_CHART_MIN_QUALITY)) {
            st = TRN_ERR_DEGENERATE;
            break;
        }
        /* take chart c */
        memcpy(f->chart, c.chart, sizeof f->chart);
        memcpy(f->nopt.chart, c.chart, sizeof f->nopt.chart);
        f->frame = nf;
        f->chart_floor = CHART_LEAVE_FRACTION * q;
        trn_est_atlas_data(&c, f->n, t, tc);
        f->t = tc;
        st = trn_model_to_params(&nf, TRN_PARAMS_MINIMAL, c.chart, x);
        /* LM until it ends or the chart degrades */
        o.max_iterations = lo->max_iterations - sum.iterations;
        if (st == TRN_OK)
            st = trn_lm_solve(&pr, &o, x, ws, sizeof ws / sizeof ws[0], rep);
        trn_model mc; /* the iterate in the chart's frame */
        if (st == TRN_OK)
            st = trn_model_from_params(TRN_PARAMS_MINIMAL, nf.collinear, c.chart, x, nf.H, &mc);
        if (st != TRN_OK)
            break;
        m = mc;
        trn_est_atlas_unframe(&c, &m); /* back to the normalised frame */
        if (run == 0) {
            sum.initial_cost = rep->initial_cost;
            *start = nf;
            trn_est_atlas_unframe(&c, start);
        }
        sum.iterations += rep->iterations, sum.accepted_steps += rep->accepted_steps;
        sum.evaluations += rep->evaluations, sum.jacobian_evaluations += rep->jacobian_evaluations;
        sum.eigen_fallbacks += rep->eigen_fallbacks;
        rep->initial_cost = sum.initial_cost, rep->iterations = sum.iterations;
        rep->accepted_steps = sum.accepted_steps, rep->evaluations = sum.evaluations;
        rep->jacobian_evaluations = sum.jacobian_evaluations, rep->eigen_fallbacks = sum.eigen_fallbacks;
        if (rep->termination != TRN_LM_ABORTED)
            break;
        if (sum.iterations >= lo->max_iterations) {
            rep->termination = TRN_LM_MAX_ITERATIONS;
            break;
        }
        /* the best chart at the current cameras, if clearly better; else the current one
         * with a lower floor */
        trn_est_atlas_chart cn;
        trn_model nn;
        double qc;
        st = trn_model_chart_quality(&mc, c.chart, &qc);
        const double qn = trn_est_atlas_best(&m, keep_x0, &cn, &nn);
        if (st != TRN_OK)
            break;
        if (qn > 2.0 * qc) {
            c = cn, nf = nn, q = qn;
            ++*charts;
        } else {
            nf = mc, q = qc;
        }
        o.initial_damping = fmax(rep->final_damping, 1e-15);
    }
    if (st == TRN_OK)
        *fitted = m;
    f->t = t;
    free(tc);
    return st;
}

/* rep: its own costs, the counts of both runs. */
static void report_counts(trn_lm_report *rep, const trn_lm_report *other)
{
    rep->iterations += other->iterations, rep->accepted_steps += other->accepted_steps;
    rep->evaluations += other->evaluations, rep->jacobian_evaluations += other->jacobian_evaluations;
    rep->eigen_fallbacks += other->eigen_fallbacks;
}

/* rep, a run after the run `first`: the counts of both, first's initial cost. */
static void report_after(trn_lm_report *rep, const trn_lm_report *first)
{
    rep->initial_cost = first->initial_cost;
    report_counts(rep, first);
}

static trn_status fit_run(fit *fp, const trn_estimate_options *o, const trn_model *m0, trn_model *start_out,
                          trn_model *fitted, trn_lm_report *rep, int *charts);

/* The LM fit of a non-geometric error from the model m0 (normalised frame, triplets t, n,
 * image scale s, pixel frame Si): its start model (m0 or the first chart's normal form),
 * the fitted model, the report and (MINIMAL) the charts used. */
static trn_status fit_model(const trn_estimate_options *o, const trn_model *m0, size_t n, const double *t, double s,
                            const double Si[3][9], int guard_always, trn_model *start_out, trn_model *fitted,
                            trn_lm_report *rep, int *charts, int *unguarded, pixel_memo *memo)
{
    fit f;
    memset(&f, 0, sizeof f);
    const int free_x0 = x0_free(o);
    /* the guard: FULL SAMPSON's, and every fit with x0 free (always: such fits routinely
     * drift along the nearly flat x0 directions, see trn_x0_motion) */
    f.Si = o->params == TRN_PARAMS_FULL && (o->error == TRN_ERROR_SAMPSON || free_x0) ? Si : NULL;
    guard_always = guard_always || free_x0;
    f.kind = o->params;
    f.frame = *m0;
    f.free_x0 = free_x0;
    trn_normal_options_init(&f.nopt);
    f.nopt.error = o->error;
    f.nopt.params = o->params;
    f.nopt.loss = o->loss;
    f.nopt.loss_scale = o->loss_scale / s;
    f.n = n;
    f.t = t;
    *charts = 0;
    *start_out = *m0;
    if (o->error == TRN_ERROR_SAMPSON) { /* nothing held at the start */
        f.nopt.sampson_subset = malloc(n);
        if (!f.nopt.sampson_subset)
            return TRN_ERR_NO_MEMORY;
        memset(f.nopt.sampson_subset, TRN_SAMPSON_SUBSET_NONE, n);
    }
    /* The guard (FULL SAMPSON: a trial point must keep pixel cameras that give a model with
     * the frame's x0) is lazy unless guard_always: a first run without it, kept when its
     * result passes; only when it does not (or the run fails) the fit is run again from
     * the start with every trial point guarded (*unguarded then 0). Fits rarely come near
     * such cameras, and a guarded run cost a sixth of a fit of 20 triplets (a model built
     * by SVDs per accepted step). The caller reruns guarded (guard_always) where an
     * unguarded result's first-order mismatch is too large: an unguarded path through
     * such cameras was seen ending in a false minimum (29 px, where the guarded one ends
     * at 0.75 px and BA from the same start at 29 px too). */
    const double(*guard)[9] = f.Si;
    if (!guard_always)
        f.Si = NULL;
    trn_status st = fit_run(&f, o, m0, start_out, fitted, rep, charts);
    *unguarded = guard && !f.Si;
    if (guard && !f.Si && (st != TRN_OK || pixel_model_ok(fitted, guard, memo) != TRN_OK)) {
        *unguarded = 0;
        const trn_lm_report first = *rep;
        if (f.nopt.sampson_subset)
            memset(f.nopt.sampson_subset, TRN_SAMPSON_SUBSET_NONE, n);
        f.Si = guard;
        st = fit_run(&f, o, m0, start_out, fitted, rep, charts);
        report_after(rep, &first);
    }
    free(f.nopt.sampson_subset);
    return st;
}

/* fit_model's LM, on the prepared f. */
static trn_status fit_run(fit *fp, const trn_estimate_options *o, const trn_model *m0, trn_model *start_out,
                          trn_model *fitted, trn_lm_report *rep, int *charts)
{
    fit f = *fp;
    /* MINIMAL: EPI does not see x0 (any chart, re-charting); TRI_EPI does (non-collinear:
     * the charts that keep x0, re-charting; collinear: its first chart); SAMPSON sees x0
     * only through the trilinear constraints it keeps, and FULL does not hold it either
     * (hold_x0 below): the best chart, kept (measured: with x0 held at the centre, MINIMAL
     * SAMPSON ended 15% above BA at Fig. 7's 1 px instead of 0.0%) */
    if (o->params == TRN_PARAMS_MINIMAL) {
        const int tri = o->error == TRN_ERROR_TRI_EPI;
        return minimal_atlas(&f, m0, &o->lm, tri, o->error == TRN_ERROR_EPI || (tri && !m0->collinear), start_out,
                             fitted, rep, charts);
    }
    /* FULL. EPI does not see x0; SAMPSON sees it only through the trilinear constraints it
     * keeps, and with x0 free its fits were seen moving x0 to false minima (MATH.md). Both
     * balance its orbits after each step (measured for SAMPSON: without, the fits moved
     * x0 to where they ended up to 1.1% above BA on a slab of 0.3, test_sampson) */
    double x[27];
    f.hold_x0 = o->error == TRN_ERROR_EPI || (o->error == TRN_ERROR_SAMPSON && !f.free_x0);
    trn_status st = trn_model_to_params(m0, TRN_PARAMS_FULL, NULL, x);
    if (st == TRN_OK)
        st = trn_est_full_retract(x, m0->collinear, f.hold_x0);
    if (st == TRN_OK && f.free_x0 && x0_volume_sines(x, f.vs0) != 0)
        st = TRN_ERR_DEGENERATE;
    if (st == TRN_OK)
        st = complement_basis(&f, x);
    if (st == TRN_OK) {
        trn_lm_problem pr = {f.nz, 0, NULL, fused, NULL, &f, plus, 27, NULL};
        double ws[2 * 27 * 27 + 8 * 27];
        st = trn_lm_solve(&pr, &o->lm, x, ws, sizeof ws / sizeof ws[0], rep);
    }
    if (st == TRN_OK)
        st = trn_model_from_params(TRN_PARAMS_FULL, m0->collinear, NULL, x, m0->H, fitted);
    return st;
}

/* The geometric error (Eq. 15) of model m's cameras on fo_sample's sample of t; INFINITY
 * when it cannot be computed. */
static double sample_geometric(const trn_model *m, size_t n, const double *t)
{
    double P[36];
    fo_sample smp = {0, NULL, NULL, NULL, 0.0};
    const double cost = trn_model_cameras(m, P) == TRN_OK && fo_sample_make(P, m, t, n, &smp) == 0 ? smp.den : INFINITY;
    free(smp.t);
    return isfinite(cost) ? cost : INFINITY;
}

/* TRN_X0_MOTION_AUTO's TRI_EPI (trn_x0_motion): after the first fit from m0 (status
 * st_free; its start, fit, report and charts in the outputs: FULL's with x0 free, MINIMAL's
 * held), the fits with x0 held from m0 (FULL) and from mc (x0 at the scene's centre; NULL:
 * none), and for MINIMAL the one from the model a FULL fit with x0 free from m0 ends at
 * (measured: Fig. 7 1.068 -> 1.041 over BA, Corridor 1.12 -> 1.08); the outputs become the
 * one whose cameras have the lowest sample_geometric (its report's costs its own, the counts
 * every run's). Measured through the
 * default path, 20 scenes a setting and 12 real triplets (docs/estimate.md), mean geometric
 * error over bundle adjustment's in the Fig. 7, Fig. 10, slab 0.1 and slab 0.3 settings
 * and on the real triplets: free alone 1.049 / 1.056 / 1.45 / 1.46 / 1.046, held at
 * infinity alone 1.27 / 1.15 / 1.67 / 1.63 / 1.12 (4 of 80 scenes refused), the best of
 * those two 1.048 / 1.039 / 1.44 / 1.45 / 1.037, of the three 1.047 / 1.039 / 1.44 / 1.28 /
 * 1.037 (8 Model House triples 1.036 free, 1.032 held, 1.014 chosen). */
static trn_status tri_epi_x0_choice(const trn_estimate_options *o, const trn_model *m0, const trn_model *mc,
                                   size_t n, const double *t, double s, const double Si[3][9], trn_status st_free,
                                   trn_model *start, trn_model *fitted, trn_lm_report *rep, int *charts)
{
    trn_estimate_options oh = *o;
    oh.x0_motion = TRN_X0_HELD;
    trn_status st = st_free;
    double best = st == TRN_OK ? sample_geometric(fitted, n, t) : INFINITY;
    trn_model via_full;
    const int minimal = o->params == TRN_PARAMS_MINIMAL;
    const trn_model *from[3] = {minimal ? NULL : m0, mc, NULL};
    trn_lm_report rf; /* MINIMAL: from where a FULL fit with x0 free left it */
    memset(&rf, 0, sizeof rf);
    if (minimal) {
        trn_estimate_options of = *o;
        of.params = TRN_PARAMS_FULL;
        trn_model sf;
        int cf, uf;
        if (fit_model(&of, m0, n, t, s, Si, 0, &sf, &via_full, &rf, &cf, &uf, NULL) == TRN_OK)
            from[2] = &via_full;
    }
    for (int k = 0; k < 3; ++k) {
        trn_model start_h, fit_h;
        trn_lm_report rep_h;
        int charts_h, unguarded;
        /* a held fit whose pixel cameras give no model with its x0 cannot be the result (its
         * tables are not defined): seen on a Fig. 7 scene, the held fit 5% below the free one
         * on the sample, then the whole estimate refused */
        if (!from[k] || fit_model(&oh, from[k], n, t, s, Si, 0, &start_h, &fit_h, &rep_h, &charts_h, &unguarded, NULL) != TRN_OK ||
            pixel_model_ok(&fit_h, Si, NULL) != TRN_OK)
            continue;
        const double g = sample_geometric(&fit_h, n, t);
        if (st == TRN_OK && !(g < best)) {
            report_counts(rep, &rep_h);
            continue;
        }
        if (st == TRN_OK) /* the costs stay the chosen fit's own (each x0 its own function) */
            report_counts(&rep_h, rep);
        *start = start_h, *fitted = fit_h, *rep = rep_h, *charts = charts_h;
        best = g, st = TRN_OK;
    }
    report_counts(rep, &rf); /* the FULL fit's */
    return st;
}

/* One refinement's state, from the normalised triplets t (n, scale s, back to pixels by Si)
 * and the start Pn to the fitted model (and, for GEOMETRIC or SAMPSON's fallback, the adjusted
 * cameras Pb, returned as they are: their pinholes need not stay collinear; the model is built
 * for the tables only). */
typedef struct refine_state {
    const trn_estimate_options *o;
    size_t n;
    const double *t;
    double s;
    const double (*Si)[9];
    double Pn[36], Pb[36], xc[4], xm[4], x3m[4];
    trn_model_options mo;
    trn_model m0, start, fitted;
    trn_lm_report rep;
    int charts, unguarded; /* unguarded: SAMPSON's fit ran without the guard (fit_model) */
    int at_infinity, matched, geometric, fallback;
    fo_sample smp;         /* SAMPSON: the sample at the fitted cameras, NULL t when not made */
    pixel_memo memo;       /* the main fit's guard: its result's pixel model */
} refine_state;

/* The start: the linear cameras or Pstart, normalised, and its model m0 (x0 at the centre, at
 * infinity for TRN_X0_INFINITY and TRI_EPI's TRN_X0_MATCHED; SAMPSON's TRN_X0_MATCHED with
 * collinear pinholes: x0 and x3 matched to the data). */
static trn_status refine_start(refine_state *f, int init, const double *Pstart, const double S[3][9])
{
    const trn_estimate_options *o = f->o;
    trn_status st = TRN_OK;
    if (init == TRN_INIT_LINEAR)
        st = trn_linear_cameras(f->n, f->t, 6, f->Pn);
    else
        for (int j = 0; j < 3; ++j)
            trn_la_matmul(3, 3, 4, S[j], Pstart + 12 * j, f->Pn + 12 * j);
    trn_model_options_init(&f->mo);
    f->mo.collinear = o->pinholes;
    /* TRN_X0_MATCHED: TRI_EPI's x0 at infinity (the paper's, PHT §4.1) */
    f->at_infinity = o->x0 == TRN_X0_INFINITY || (o->x0 == TRN_X0_MATCHED && o->error == TRN_ERROR_TRI_EPI);
    if (st == TRN_OK && !f->at_infinity && trn_estimate_centre_x0(f->Pn, f->xc) == TRN_OK)
        f->mo.x0 = f->xc;
    if (st == TRN_OK)
        st = trn_model_from_cameras(f->Pn, &f->mo, &f->m0);
    f->matched = o->x0 == TRN_X0_MATCHED && o->error == TRN_ERROR_SAMPSON;
    if (st == TRN_OK && f->matched && f->m0.collinear) {
        fo_sample smp;
        if (fo_sample_make(f->Pn, &f->m0, f->t, f->n, &smp) == 0) {
            if (matched_x0_x3(f->Pn, &smp, NULL, NULL, f->xm, f->x3m, NULL, NULL) == 0) {
                f->mo.collinear = 1;
                f->mo.x0 = f->xm;
                f->mo.x3 = f->x3m;
                st = trn_model_from_cameras(f->Pn, &f->mo, &f->m0);
            }
            free(smp.t);
        }
    }
    return st;
}

/* The fit on the chosen error after the start's status st: bundle adjustment (ba.h) in the
 * normalised frame for GEOMETRIC, else fit_model, and for TRI_EPI with x0_motion auto the
 * choice among x0 placements (tri_epi_x0_choice, which also answers a degenerate fit). */
static trn_status refine_fit(refine_state *f, trn_status st)
{
    const trn_estimate_options *o = f->o;
    if (f->geometric) {
        if (st != TRN_OK)
            return st;
        f->start = f->m0;
        st = trn_bundle_adjust(f->Pn, f->n, f->t, 6, &o->lm, f->Pb, NULL, NULL, &f->rep);
        if (st == TRN_OK)
            st = trn_model_from_cameras(f->Pb, &f->mo, &f->fitted);
        return st;
    }
    if (st == TRN_OK)
        st = fit_model(o, &f->m0, f->n, f->t, f->s, f->Si, 0, &f->start, &f->fitted, &f->rep, &f->charts,
                       &f->unguarded, &f->memo);
    if (o->error == TRN_ERROR_TRI_EPI && o->x0_motion == TRN_X0_MOTION_AUTO &&
        (st == TRN_OK || st == TRN_ERR_DEGENERATE)) { /* trn_x0_motion: TRI_EPI's choice of x0 */
        trn_model mc;
        trn_model_options moc = f->mo;
        moc.x0 = f->xc;
        const int centre = o->x0 == TRN_X0_MATCHED && f->at_infinity && trn_estimate_centre_x0(f->Pn, f->xc) == TRN_OK &&
                           trn_model_from_cameras(f->Pn, &moc, &mc) == TRN_OK;
        st = tri_epi_x0_choice(o, &f->m0, centre ? &mc : NULL, f->n, f->t, f->s, f->Si, st, &f->start, &f->fitted,
                               &f->rep, &f->charts);
    }
    return st;
}

/* SAMPSON with collinear pinholes and TRN_X0_MATCHED: x0 and x3 held where they matched at the
 * start can end near the data's epipolar planes, where the first-order error is far from the
 * geometric one; while the held pair's mismatch at the fitted cameras is large, they are
 * placed anew there and the fit run again (at most MATCHED_ROUNDS fits). f->smp, the sample at
 * the fitted cameras, serves the final mismatch check too. */
static void refine_matched_rounds(refine_state *f)
{
    for (int round = 1; f->matched && f->m0.collinear && round < MATCHED_ROUNDS; ++round) {
        double Pc[36], xa[4], xb[4], xo[4], x3o[4], best_score, cur_score;
        trn_model mr, st_r, fit_r;
        trn_lm_report rep_r;
        int charts_r;
        free(f->smp.t);
        f->smp.t = NULL;
        if (trn_model_cameras(&f->fitted, Pc) != TRN_OK || trn_model_x0(&f->fitted, xo, x3o) != TRN_OK ||
            fo_sample_make(Pc, &f->fitted, f->t, f->n, &f->smp) != 0)
            break;
        if (matched_x0_x3(Pc, &f->smp, xo, x3o, xa, xb, &best_score, &cur_score) != 0)
            break;
        /* the held placement still matches (first-order within 1% of geometric, or within
         * twice the best candidate's mismatch), or the best is the same planes: done */
        if (cur_score <= 0.01 || cur_score <= 2.0 * best_score || (sine_4(xa, xo) < 1e-6 && sine_4(xb, x3o) < 1e-6))
            break;
        trn_model_options mr_o;
        trn_model_options_init(&mr_o);
        mr_o.collinear = 1;
        mr_o.x0 = xa;
        mr_o.x3 = xb;
        if (trn_model_from_cameras(Pc, &mr_o, &mr) != TRN_OK ||
            fit_model(f->o, &mr, f->n, f->t, f->s, f->Si, 0, &st_r, &fit_r, &rep_r, &charts_r, &f->unguarded, NULL) != TRN_OK)
            break;
        free(f->smp.t); /* made at the cameras before this fit */
        f->smp.t = NULL;
        rep_r.initial_cost = f->rep.initial_cost;
        rep_r.iterations += f->rep.iterations;
        rep_r.evaluations += f->rep.evaluations;
        rep_r.jacobian_evaluations += f->rep.jacobian_evaluations;
        rep_r.accepted_steps += f->rep.accepted_steps;
        f->rep = rep_r;
        f->fitted = fit_r;
        f->charts = charts_r;
    }
}

/* SAMPSON: how far its distances are from the geometric ones at the fit; beyond
 * TRN_SAMPSON_MISMATCH_MAX the first-order approximation has failed there (a minimum of the
 * first-order cost where it underestimates: docs/estimate.md), and the result is the bundle
 * adjustment from the same start instead. */
static void refine_sampson_check(refine_state *f, int quick, trn_estimate_result *result)
{
    double Pc[36];
    if (f->smp.t || (trn_model_cameras(&f->fitted, Pc) == TRN_OK && fo_sample_make(Pc, &f->fitted, f->t, f->n, &f->smp) == 0))
        result->first_order_mismatch = fo_mismatch(&f->fitted, &f->smp);
    free(f->smp.t);
    f->smp.t = NULL;
    /* an unguarded fit that failed the check: the guarded one instead, if it does better */
    trn_model fit_g, start_g;
    trn_lm_report rep_g;
    int charts_g;
    if (f->unguarded && !(result->first_order_mismatch <= TRN_SAMPSON_MISMATCH_MAX) &&
        fit_model(f->o, &f->m0, f->n, f->t, f->s, f->Si, 1, &start_g, &fit_g, &rep_g, &charts_g, &f->unguarded, NULL) ==
            TRN_OK &&
        trn_model_cameras(&fit_g, Pc) == TRN_OK && fo_sample_make(Pc, &fit_g, f->t, f->n, &f->smp) == 0) {
        const double mm = fo_mismatch(&fit_g, &f->smp);
        free(f->smp.t);
        f->smp.t = NULL;
        if (!(mm >= result->first_order_mismatch)) {
            report_after(&rep_g, &f->rep);
            f->rep = rep_g, f->fitted = fit_g, f->start = start_g, f->charts = charts_g;
            result->first_order_mismatch = mm;
        }
    }
    /* collinear pinholes: no fallback (the library's BA does not keep them collinear) */
    if (quick != 2 && !f->fitted.collinear && !(result->first_order_mismatch <= TRN_SAMPSON_MISMATCH_MAX)) {
        trn_lm_report rep_b;
        f->fallback = trn_bundle_adjust(f->Pn, f->n, f->t, 6, &f->o->lm, f->Pb, NULL, NULL, &rep_b) == TRN_OK &&
                      trn_model_from_cameras(f->Pb, &f->mo, &f->fitted) == TRN_OK;
        if (f->fallback) {
            rep_b.iterations += f->rep.iterations;
            f->rep = rep_b;
            result->ba_fallback = 1;
        }
    }
}

/* The result in pixels: the cameras and models at the start and the fit, their tables (r:
 * scratch) and RMS (GEOMETRIC and the fallback: the RMS of Eq. 15, the error minimised). */
static trn_status refine_result(const refine_state *f, const double *triplets, size_t stride, double *r,
                                trn_estimate_result *result)
{
    const trn_estimate_options *o = f->o;
    double Pf[36], P0[36], Pm0[36];
    trn_model pix_final, pix_initial;
    trn_status st = trn_model_cameras(&f->fitted, Pf);
    if (st == TRN_OK && (f->fallback || f->geometric))
        memcpy(Pf, f->Pb, sizeof Pf);
    if (st == TRN_OK)
        st = trn_model_cameras(&f->m0, Pm0);
    for (int j = 0; j < 3 && st == TRN_OK; ++j) { /* back to pixels */
        trn_la_matmul(3, 3, 4, f->Si[j], Pf + 12 * j, result->cameras + 12 * j);
        trn_la_matmul(3, 3, 4, f->Si[j], Pm0 + 12 * j, P0 + 12 * j);
        trn_la_canonical_sign_unit(result->cameras + 12 * j, 12);
        trn_la_canonical_sign_unit(P0 + 12 * j, 12);
    }
    const int memo = !f->fallback && !f->geometric && f->memo.valid && memcmp(&f->memo.of, &f->fitted, sizeof f->fitted) == 0;
    if (st == TRN_OK && memo) /* the same cameras, the same x0: the guard built it */
        pix_final = f->memo.pix;
    else if (st == TRN_OK)
        st = pixel_model(result->cameras, &f->fitted, &pix_final);
    if (st == TRN_OK)
        st = pixel_model(P0, &f->start, &pix_initial); /* x0 where the fit starts: comparable tables */
    if (st == TRN_OK)
        st = tabulate(&pix_final, o->error, f->n, triplets, stride, r, result->table, &result->final_rms);
    if (st == TRN_OK)
        st = tabulate(&pix_initial, o->error, f->n, triplets, stride, r, result->initial_table, &result->initial_rms);
    if (st == TRN_OK && (f->geometric || f->fallback)) { /* the RMS of the error minimised: Eq. 15 */
        st = trn_geometric_error(result->cameras, f->n, triplets, stride, &result->final_rms, NULL);
        if (st == TRN_OK)
            st = trn_geometric_error(P0, f->n, triplets, stride, &result->initial_rms, NULL);
    }
    if (st == TRN_OK) {
        memcpy(result->initial_cameras, P0, sizeof P0);
        result->model = pix_final;
        result->collinear = pix_final.collinear;
        result->table_count = pix_final.collinear ? 12 : 9;
        result->report = f->rep;
        result->scale = f->s;
    }
    return st;
}

/* The refinement of n triplets from the start `init` says (linear, or the pixel cameras
 * Pstart): normalisation, model, LM on the chosen error, report in pixels. Every field of
 * result but inliers, inlier_count and ransac. */
static trn_status refine(const trn_estimate_options *o, int init, const double *Pstart, const double *triplets,
                         size_t n, size_t stride, int quick, trn_estimate_result *result)
{
    if (n < (init == TRN_INIT_LINEAR ? 7u : 6u))
        return TRN_ERR_TOO_FEW_POINTS;
    /* per-image centring, one common scale */
    double *t = malloc(n * 6 * sizeof *t);
    double *r = malloc(n * (TRN_TABLE_MAX + 3) * sizeof *r); /* the table, then SAMPSON's residuals */
    if (!t || !r) {
        free(t), free(r);
        return TRN_ERR_NO_MEMORY;
    }
    double S[3][9], Si[3][9];
    refine_state f;
    memset(&f, 0, sizeof f);
    f.o = o, f.n = n, f.t = t, f.Si = (const double(*)[9])Si;
    f.geometric = o->error == TRN_ERROR_GEOMETRIC;
    if (trn_normalise_triplets(n, triplets, stride, t, S, Si, &f.s) != 0) {
        free(t), free(r);
        return TRN_ERR_DEGENERATE; /* every image point the same */
    }
    result->charts = 0;
    result->first_order_mismatch = -1.0;
    result->ba_fallback = 0;
    trn_status st = refine_start(&f, init, Pstart, (const double(*)[9])S);
    st = refine_fit(&f, st); /* TRI_EPI's x0 choice also after a degenerate start or fit */
    if (st == TRN_OK)
        refine_matched_rounds(&f);
    if (st == TRN_OK && o->error == TRN_ERROR_SAMPSON)
        refine_sampson_check(&f, quick, result);
    free(f.smp.t);
    result->charts = f.charts;
    if (st == TRN_OK)
        st = refine_result(&f, triplets, stride, r, result);
    free(t), free(r);
    return st;
}

/* The robust default's refinement (robust.h's trn_est_refine_fn): the triplets of the
 * mask, refined from start into the slot's result. */
#define QUICK_TOLERANCE 1e-6
#define QUICK_ITERATIONS 30
typedef struct refine_ctx {
    const trn_estimate_options *o;
    const double *triplets;
    size_t n, stride;
    double *sel; /* n x 6 */
    trn_estimate_result res[TRN_EST_SLOTS];
} refine_ctx;

static trn_status refine_slot(void *user, int slot, int quick, const unsigned char *mask, const double start[36],
                              double out[36])
{
    refine_ctx *c = user;
    size_t m = 0;
    for (size_t k = 0; k < c->n; ++k)
        if (mask[k])
            memcpy(c->sel + 6 * m++, c->triplets + k * c->stride, 6 * sizeof(double));
    trn_estimate_result r; /* the slot keeps its last successful fit */
    memset(&r, 0, sizeof r);
    /* a candidate's refit only classifies the triplets: LM stops earlier (the final fit
     * runs to the options' tolerance) */
    trn_estimate_options oq = *c->o;
    /* TRI_EPI: every refit of the robust stages (they classify the triplets) by the
     * default's first-order error, FULL, x0 as it places and holds it; trn_estimate then
     * fits the winner's inliers by TRI_EPI once, from its cameras. Measured through this
     * default, 20 scenes each (docs/estimate.md): TRI_EPI refits in the stages ended 1.11 /
     * 9.7 times above bundle adjustment on average in the Fig. 7 / Fig. 10 settings (single
     * scenes up to 72x, x0 drifting in refits of subsets), and the final re-growth's
     * rounds of TRI_EPI refits compounded the drift (a Model House triple 3.3x). */
    if (oq.error == TRN_ERROR_TRI_EPI) {
        oq.error = TRN_ERROR_SAMPSON;
        oq.params = TRN_PARAMS_FULL;
        oq.x0 = TRN_X0_MATCHED;
        oq.x0_motion = TRN_X0_MOTION_AUTO;
    }
    if (quick == 2) {
        oq.lm.function_tolerance = fmax(oq.lm.function_tolerance, QUICK_TOLERANCE);
        oq.lm.max_iterations = oq.lm.max_iterations < QUICK_ITERATIONS ? oq.lm.max_iterations : QUICK_ITERATIONS;
    }
    const trn_status st = refine(&oq, TRN_INIT_GIVEN, start, c->sel, m, 6, quick, &r);
    if (st == TRN_OK) {
        c->res[slot] = r;
        memcpy(out, r.cameras, 36 * sizeof(double));
    }
    return st;
}

trn_status trn_estimate(size_t n, const double *triplets, size_t stride, const trn_estimate_options *options,
                        trn_estimate_result *result)
{
    if (!triplets || !result)
        return TRN_ERR_NULL_POINTER;
    trn_estimate_options defaults;
    trn_estimate_options_init(&defaults);
    const trn_estimate_options *o = options ? options : &defaults;
    if (!options_ok(o))
        return TRN_ERR_INVALID_ARGUMENT;
    const trn_status checked = trn_check_triplets(triplets, n, stride);
    if (checked != TRN_OK)
        return checked;
    if (o->cameras && !trn_all_finite(o->cameras, 36))
        return TRN_ERR_NONFINITE;
    if (n < (o->init == TRN_INIT_LINEAR ? 7u : 6u))
        return TRN_ERR_TOO_FEW_POINTS;
    unsigned char *const out_mask = result->inliers;
    memset(&result->ransac, 0, sizeof result->ransac);
    if (o->init != TRN_INIT_SIX_POINT_RANSAC) {
        const trn_status st = refine(o, o->init, o->cameras, triplets, n, stride, 0, result);
        result->inliers = out_mask;
        if (st == TRN_OK) {
            result->inlier_count = n;
            if (out_mask)
                memset(out_mask, 1, n);
        }
        return st;
    }
    /* the robust default (robust.h): sampling, plane and parallax, re-growth, the linear
     * candidate, the consensus check; each candidate's last fit kept in its slot */
    refine_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    ctx.o = o, ctx.triplets = triplets, ctx.n = n, ctx.stride = stride;
    ctx.sel = malloc(6 * n * sizeof *ctx.sel);
    unsigned char *mask = malloc(n);
    trn_status st = ctx.sel && mask ? TRN_OK : TRN_ERR_NO_MEMORY;
    double C[36];
    trn_ransac_report rep;
    memset(&rep, 0, sizeof rep);
    int slot = 0;
    if (st == TRN_OK)
        st = trn_est_robust(triplets, n, stride, &o->ransac, refine_slot, &ctx, C, mask, &slot, &rep);
    if (st == TRN_OK) {
        *result = ctx.res[slot];
        if (o->error == TRN_ERROR_TRI_EPI) { /* the winner's inliers by TRI_EPI (refine_slot) */
            size_t m = 0;
            for (size_t k = 0; k < n; ++k)
                if (mask[k])
                    memcpy(ctx.sel + 6 * m++, triplets + k * stride, 6 * sizeof(double));
            st = refine(o, TRN_INIT_GIVEN, C, ctx.sel, m, 6, 0, result);
        }
    }
    if (st == TRN_OK) {
        result->inliers = out_mask;
        result->inlier_count = rep.inliers;
        if (out_mask)
            memcpy(out_mask, mask, n);
    }
    if (ctx.sel && mask)
        result->ransac = rep; /* what the stages did, also when they refused */
    free(ctx.sel), free(mask);
    return st;
}

/* The sine of x0's distance from the trifocal plane (collinear pinholes: from the
 * baseline), unit 4-vectors; -1 when the pinholes are not defined. */
static double x0_sine(const double Pn[36], const double x0[4])
{
    double c[12], ratio, s[4], vt[16];
    for (int j = 0; j < 3; ++j)
        if (trn_la_null_vector(3, 4, Pn + 12 * j, c + 4 * j, &ratio) != 0)
            return -1.0;
    const double nx = trn_norm(x0, 4);
    if (!(nx > 0.0) || trn_la_svd(3, 4, c, s, vt) != 0)
        return -1.0;
    const int span = s[2] <= 1e-8 * s[0] ? 2 : 3; /* collinear: the baseline's 2-space */
    double out = 0.0; /* the norm of x0's part off span{rows 0..span-1 of vt} */
    for (int k = span; k < 4; ++k) {
        const double d = trn_dot4(vt + 4 * k, x0) / nx;
        out += d * d;
    }
    return sqrt(out);
}

trn_status trn_estimate_centre_x0(const double Pn[36], double x0[4])
{
    /* from the raw DLT only, by Gauss-Newton (the corrected start of trn_triangulate needs a
     * model of Pn, four SVDs, and its LM ten times the work: this point only says where x0
     * is held) */
    const double zero[6] = {0, 0, 0, 0, 0, 0};
    double d;
    if (!trn_all_finite(Pn, 36))
        return TRN_ERR_NONFINITE;
    trn_tri_gauss_newton(Pn, zero, NULL, TRN_TRI_FTOL, x0, &d);
    if (!isfinite(d))
        return TRN_ERR_DEGENERATE;
    /* The centroids' rays can meet near the trifocal plane (a scene in a slab around it):
     * there x0 makes the model's frame degenerate (seen: x0 at a pinhole); refuse it. */
    const double sine = x0_sine(Pn, x0);
    return sine >= TRN_X0_CENTRE_MIN_SINE ? TRN_OK : TRN_ERR_DEGENERATE;
}
