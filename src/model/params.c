/* Full and minimal parameterisations, charts and the normal form (PHT Eq. 8, 14,
 * Appendix III: Lemma 4-5, Prop. 7-8; the collinear systems are re-derived in
 * docs/model.md because Eq. 44-45 are garbled in the text). */
#include "model/internal.h"
#include "common/linalg.h"
#include "common/vec.h"
#include "trinocular/geometry.h"

#include <math.h>
#include <string.h>

/* Largest relative error of the solved chart entries that the normal form accepts. */
#define NORMAL_FORM_RTOL 1e-7

int trn_param_count(int kind, int collinear)
{
    if (kind == TRN_PARAMS_FULL)
        return 27;
    if (kind == TRN_PARAMS_MINIMAL)
        return collinear ? 16 : 18;
    return -1;
}

static int chart_ok(const int *chart)
{
    if (!chart)
        return 0;
    for (int j = 0; j < 3; ++j)
        if (chart[j] < 0 || chart[j] > 2)
            return 0;
    return 1;
}

/* Entry pi_ij^k (1-based i, j; 0-based column k). */
static double E(const trn_model *m, int i, int j, int k)
{
    return m->pi[j - 1][3 * (i - 1) + k];
}

/* |x| relative to the norm of column k of the used rows of camera j. */
static double column_relative(const trn_model *m, int j, int k, double x)
{
    double col[4];
    for (int i = 1; i <= 4; ++i)
        col[i - 1] = E(m, i, j, k);
    if (m->collinear && j == 3) {
        col[0] = 0.0;
        col[1] = E(m, 2, 3, k) - E(m, 1, 3, k);
    } else {
        col[j - 1] = 0.0;
    }
    const double n = trn_norm(col, 4);
    return n > 0.0 ? fabs(x) / n : 0.0;
}

static double normal_form(const trn_model *model, const int *chart, double floor, trn_model *out);

/* Solve for the Q of Eq. 33 (non-collinear, nu = 1) or Eq. 42 (collinear, alpha = 1)
 * that puts the chart columns in normal form; returns the quality (see model.h). */
static double solve_q(const trn_model *m, const int *ch, double Q[16])
{
    const int c1 = ch[0], c2 = ch[1], c3 = ch[2];
    double q = 1.0, x[2] = {0.0, 0.0};
    memset(Q, 0, 16 * sizeof(double));
    if (!m->collinear) {
        /* Eq. 35, generalised to one chart column per camera. */
        double r[2] = {E(m, 4, 2, c2), 0.0};
        q = fmin(q, trn_la_solve2(E(m, 1, 2, c2), E(m, 4, 2, c2), E(m, 1, 3, c3), E(m, 4, 3, c3), r, x));
        Q[0] = x[0], Q[3] = x[1];
        r[0] = E(m, 4, 3, c3);
        x[0] = x[1] = 0.0;
        q = fmin(q, trn_la_solve2(E(m, 2, 3, c3), E(m, 4, 3, c3), E(m, 2, 1, c1), E(m, 4, 1, c1), r, x));
        Q[5] = x[0], Q[7] = x[1];
        r[0] = E(m, 4, 1, c1);
        x[0] = x[1] = 0.0;
        q = fmin(q, trn_la_solve2(E(m, 3, 1, c1), E(m, 4, 1, c1), E(m, 3, 2, c2), E(m, 4, 2, c2), r, x));
        Q[10] = x[0], Q[11] = x[1];
        Q[15] = 1.0;
        for (int j = 1; j <= 3; ++j)
            q = fmin(q, column_relative(m, j, ch[j - 1], E(m, 4, j, ch[j - 1])));
        return q;
    }
    /* Collinear (alpha = 1). With d = delta - beta, e = epsilon - gamma:
     *   omega3'^k = omega3^k + d pi33^k + e pi43^k equal for k = 1, 2, 3      -> (d, e)
     *   s = omega3'^1;  lambda pi31^c1 + mu pi41^c1 = 0, lambda pi33^c3 + mu pi43^c3 = s
     *                   nu pi32^c2 + tau pi42^c2 = 0,   nu pi33^c3 + tau pi43^c3 = s
     *   beta pi31^c1 + gamma pi41^c1 = -pi21^c1 - d pi31^c1 - e pi41^c1,
     *   beta pi32^c2 + gamma pi42^c2 = -pi12^c2.                                */
    double w[3];
    trn_model_omega3(m, w);
    const double *p33 = trn_model_row(m, 3, 3), *p43 = trn_model_row(m, 4, 3);
    double de[2] = {0.0, 0.0};
    double r[2] = {-(w[0] - w[1]), -(w[1] - w[2])};
    q = fmin(q, trn_la_solve2(p33[0] - p33[1], p43[0] - p43[1], p33[1] - p33[2], p43[1] - p43[2], r, de));
    const double s = w[0] + de[0] * p33[0] + de[1] * p43[0];
    double lm[2] = {0.0, 0.0}, nt[2] = {0.0, 0.0}, bg[2] = {0.0, 0.0};
    r[0] = 0.0, r[1] = s;
    q = fmin(q, trn_la_solve2(E(m, 3, 1, c1), E(m, 4, 1, c1), p33[c3], p43[c3], r, lm));
    q = fmin(q, trn_la_solve2(E(m, 3, 2, c2), E(m, 4, 2, c2), p33[c3], p43[c3], r, nt));
    r[0] = -E(m, 2, 1, c1) - de[0] * E(m, 3, 1, c1) - de[1] * E(m, 4, 1, c1);
    r[1] = -E(m, 1, 2, c2);
    q = fmin(q, trn_la_solve2(E(m, 3, 1, c1), E(m, 4, 1, c1), E(m, 3, 2, c2), E(m, 4, 2, c2), r, bg));
    /* s must not vanish and the lower 2x2 block of Q must be invertible */
    double block[9];
    for (int k = 0; k < 3; ++k) {
        block[k] = w[k];
        block[3 + k] = p33[k];
        block[6 + k] = p43[k];
    }
    const double nb = trn_norm(block, 9);
    q = fmin(q, nb > 0.0 ? fabs(s) / nb : 0.0);
    const double n1 = hypot(lm[0], lm[1]), n2 = hypot(nt[0], nt[1]);
    q = fmin(q, n1 > 0.0 && n2 > 0.0 ? fabs(lm[0] * nt[1] - lm[1] * nt[0]) / (n1 * n2) : 0.0);
    const double Qc[16] = {1.0, 0.0, bg[0], bg[1],
                           0.0, 1.0, bg[0] + de[0], bg[1] + de[1],
                           0.0, 0.0, lm[0], lm[1],
                           0.0, 0.0, nt[0], nt[1]};
    memcpy(Q, Qc, sizeof Qc);
    return q;
}

/* The checks of trn_model_chart_quality and trn_model_normal_form (out: their output). */
static trn_status chart_call_ok(const trn_model *model, const int *chart, const void *out)
{
    if (!model || !chart || !out)
        return TRN_ERR_NULL_POINTER;
    if (!chart_ok(chart))
        return TRN_ERR_INVALID_ARGUMENT;
    return trn_model_finite(model) ? TRN_OK : TRN_ERR_NONFINITE;
}

trn_status trn_model_chart_quality(const trn_model *model, const int chart[3], double *quality)
{
    const trn_status st = chart_call_ok(model, chart, quality);
    if (st != TRN_OK)
        return st;
    trn_model nf;
    *quality = normal_form(model, chart, -1.0, &nf);
    return TRN_OK;
}

double trn_model_normal_form_above(const trn_model *m, const int chart[3], double floor, trn_model *nf)
{
    return normal_form(m, chart, floor, nf);
}

double trn_model_best_chart_above(const trn_model *m, double floor, int chart[3], trn_model *nf)
{
    double best = floor;
    /* the paper's chart {2, 2, 2} first, so that it wins ties */
    for (int idx = 26; idx >= 0; --idx) {
        const int ch[3] = {idx / 9, (idx / 3) % 3, idx % 3};
        trn_model n;
        const double q = normal_form(m, ch, best, &n); /* no better than best: not built */
        if (q > best) {
            best = q;
            memcpy(chart, ch, sizeof ch);
            if (nf)
                *nf = n;
        }
    }
    return best;
}

trn_status trn_model_best_chart(const trn_model *model, int chart[3], double *quality)
{
    if (!model || !chart || !quality)
        return TRN_ERR_NULL_POINTER;
    if (!trn_model_finite(model))
        return TRN_ERR_NONFINITE;
    int best_chart[3] = {2, 2, 2};
    const double best = trn_model_best_chart_above(model, -1.0, best_chart, NULL);
    memcpy(chart, best_chart, sizeof best_chart);
    *quality = best;
    return best >= TRN_CHART_MIN_QUALITY ? TRN_OK : TRN_ERR_DEGENERATE;
}

trn_status trn_model_general_configuration(const trn_model *model, double tol, int *general, double *margin)
{
    if (!model || !general)
        return TRN_ERR_NULL_POINTER;
    if (!trn_tol_ok(tol))
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_model_finite(model))
        return TRN_ERR_NONFINITE;
    double rays[3][3][6], worst = 1.0;
    for (int j = 1; j <= 3; ++j) {
        double c[4];
        trn_model_pinhole(model, j, c);
        for (int k = 0; k < 3; ++k) {
            double y[4], xi[6];
            for (int i = 0; i < 4; ++i)
                y[i] = model->pi[j - 1][3 * i + k];
            if (trn_plucker(c, y, xi) != TRN_OK) {
                worst = 0.0; /* a basis point at the pinhole */
                memset(rays[j - 1][k], 0, sizeof rays[j - 1][k]);
                continue;
            }
            trn_normalize(xi, 6, rays[j - 1][k]);
        }
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) {
                    double v;
                    trn_bilinear(rays[a][k], rays[b][l], &v);
                    worst = fmin(worst, fabs(v));
                }
    if (model->collinear) {
        /* Lemma 5, Eq. 37: the differences of pi33 and pi43 across columns have rank 2. */
        const double *p33 = trn_model_row(model, 3, 3), *p43 = trn_model_row(model, 4, 3);
        double x[2];
        const double r[2] = {0.0, 0.0};
        worst = fmin(worst, trn_la_solve2(p33[0] - p33[1], p43[0] - p43[1], p33[1] - p33[2], p43[1] - p43[2], r, x));
    }
    *general = worst > tol;
    if (margin)
        *margin = worst;
    return TRN_OK;
}

/* Scale factor that puts camera j of a normal-form model at its "1" entry (Eq. 32 / 41). */
static double unit_entry(const trn_model *m, int j, int c)
{
    if (!m->collinear)
        return E(m, 4, j, c); /* pi41 = pi31, pi42 = pi12, pi43 = pi23 = 1 */
    if (j == 1)
        return E(m, 4, 1, c); /* pi41^c1 = 1 */
    if (j == 2)
        return E(m, 3, 2, c); /* pi32^c2 = 1 */
    return E(m, 4, 3, c);     /* omega3 = (1, 1, 1) = pi33^c3 = pi43^c3 */
}

/* Set the chart entries to their exact values (Eq. 32 / Eq. 41). */
static void set_chart_entries(trn_model *m, const int *ch)
{
    double *p1 = m->pi[0], *p2 = m->pi[1], *p3 = m->pi[2];
    const int c1 = ch[0], c2 = ch[1], c3 = ch[2];
    if (!m->collinear) {
        p1[3 + c1] = 0.0, p1[6 + c1] = 1.0, p1[9 + c1] = 1.0;
        p2[c2] = 1.0, p2[6 + c2] = 0.0, p2[9 + c2] = 1.0;
        p3[c3] = 0.0, p3[3 + c3] = 1.0, p3[9 + c3] = 1.0;
        return;
    }
    p1[3 + c1] = 0.0, p1[6 + c1] = 0.0, p1[9 + c1] = 1.0;
    p2[c2] = 0.0, p2[6 + c2] = 1.0, p2[9 + c2] = 0.0;
    for (int k = 0; k < 3; ++k)
        p3[k] = 0.0, p3[3 + k] = 1.0;
    p3[6 + c3] = 1.0, p3[9 + c3] = 1.0;
}

/* |det B| 3^(3/2) / ||B||_F^3 of a 3 x 3 block: 1 for a multiple of an orthogonal matrix,
 * 0 for a singular one (the cube of the geometric over the quadratic mean of its singular
 * values), a cheap stand-in for sigma_min / sigma_max. */
static double block_balance(const double *b)
{
    const double det = trn_det3_rows(b, b + 3, b + 6);
    const double f = trn_norm(b, 9);
    return f > 0.0 ? fmin(1.0, fabs(det) * 5.196152422706632 / (f * f * f)) : 0.0;
}

static void model_to_full(const trn_model *m, double full[27]);

/* The normal form of model for a chart in *out and its quality (model.h): the quality of
 * the systems solved (solve_q) and, once they are solvable, the balance of the three
 * blocks of the result; 0 when the result fails its check. When the systems' quality is
 * at most floor the normal form is not built and that quality (an upper bound of the
 * chart's, no better than floor) is returned. */
static double normal_form(const trn_model *model, const int *chart, double floor, trn_model *out)
{
    double Q[16];
    double q = solve_q(model, chart, Q);
    q = isfinite(q) ? q : 0.0;
    if (!(q >= TRN_CHART_MIN_QUALITY) || q <= floor)
        return q;
    trn_model m = *model;
    for (int j = 0; j < 3; ++j)
        trn_la_matmul(4, 4, 3, Q, model->pi[j], m.pi[j]);
    trn_la_matmul(4, 4, 4, Q, model->H, m.H);
    trn_model_canonicalize(&m);
    for (int j = 1; j <= 3; ++j) {
        const double s = unit_entry(&m, j, chart[j - 1]);
        if (!(fabs(s) > 0.0))
            return 0.0;
        for (int i = 0; i < 12; ++i)
            m.pi[j - 1][i] /= s;
    }
    /* Q solved the systems of Eq. 35 / the collinear ones: the chart entries are already
     * (0, 1) up to rounding. Check it before writing the exact values. */
    *out = m;
    set_chart_entries(out, chart);
    for (int j = 0; j < 3; ++j) {
        double diff[12];
        for (int i = 0; i < 12; ++i)
            diff[i] = out->pi[j][i] - m.pi[j][i];
        if (!(trn_max_abs(diff, 12) <= NORMAL_FORM_RTOL * trn_max_abs(out->pi[j], 12)))
            return 0.0;
    }
    if (!trn_model_finite(out))
        return 0.0;
    double full[27];
    model_to_full(out, full);
    for (int j = 0; j < 3; ++j)
        q = fmin(q, block_balance(full + 9 * j));
    return q;
}

trn_status trn_model_normal_form(const trn_model *model, const int chart[3], trn_model *out)
{
    const trn_status st = chart_call_ok(model, chart, out);
    if (st != TRN_OK)
        return st;
    trn_model nf;
    if (!(normal_form(model, chart, -1.0, &nf) >= TRN_CHART_MIN_QUALITY))
        return TRN_ERR_DEGENERATE;
    *out = nf;
    return TRN_OK;
}

/* The used rows of camera j, in parameter order (collinear camera 3: omega3, pi33, pi43). */
static void used_rows(const trn_model *m, int j, int rows[3])
{
    if (m->collinear && j == 3) {
        rows[0] = 2, rows[1] = 3, rows[2] = 4; /* row 2 holds omega3 once canonical */
        return;
    }
    for (int i = 1, n = 0; i <= 4; ++i)
        if (i != j)
            rows[n++] = i;
}

/* Is entry (row i, column k) of camera j a chart entry, i.e. fixed by the normal form? */
static int is_chart_entry(int collinear, int j, int i, int k, const int *ch)
{
    if (collinear && j == 3)
        return i == 2 || k == ch[2]; /* omega3 is all fixed; pi33, pi43 at the chart column */
    return k == ch[j - 1];
}

/* The 27 full parameters of a canonical model, and back (rows of the model set from them). */
static void model_to_full(const trn_model *m, double full[27])
{
    for (int j = 1; j <= 3; ++j) {
        int rows[3];
        used_rows(m, j, rows);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k)
                full[9 * (j - 1) + 3 * r + k] = E(m, rows[r], j, k);
    }
}

static void full_to_model(const double full[27], trn_model *m)
{
    for (int j = 1; j <= 3; ++j) {
        int rows[3];
        used_rows(m, j, rows);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k)
                m->pi[j - 1][3 * (rows[r] - 1) + k] = full[9 * (j - 1) + 3 * r + k];
    }
}

int trn_param_map(int kind, int collinear, const int chart[3], int *full_index)
{
    if (!full_index || (collinear != 0 && collinear != 1))
        return -1;
    if (kind == TRN_PARAMS_FULL) {
        for (int i = 0; i < 27; ++i)
            full_index[i] = i;
        return 27;
    }
    if (kind != TRN_PARAMS_MINIMAL || !chart_ok(chart))
        return -1;
    trn_model m;
    memset(&m, 0, sizeof m);
    m.collinear = collinear;
    int n = 0;
    for (int j = 1; j <= 3; ++j) {
        int rows[3];
        used_rows(&m, j, rows);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k)
                if (!is_chart_entry(collinear, j, rows[r], k, chart))
                    full_index[n++] = 9 * (j - 1) + 3 * r + k;
    }
    return n;
}

trn_status trn_model_to_params(const trn_model *model, int kind, const int chart[3], double *params)
{
    if (!model || !params)
        return TRN_ERR_NULL_POINTER;
    if (kind != TRN_PARAMS_FULL && kind != TRN_PARAMS_MINIMAL)
        return TRN_ERR_INVALID_ARGUMENT;
    if (!trn_model_finite(model))
        return TRN_ERR_NONFINITE;
    trn_model m = *model;
    if (kind == TRN_PARAMS_MINIMAL) {
        const trn_status st = trn_model_normal_form(model, chart, &m);
        if (st != TRN_OK)
            return st;
    } else {
        trn_model_canonicalize(&m);
    }
    double full[27];
    int map[27];
    model_to_full(&m, full);
    const int count = trn_param_map(kind, m.collinear, chart, map);
    for (int i = 0; i < count; ++i)
        params[i] = full[map[i]];
    return TRN_OK;
}

trn_status trn_model_from_params(int kind, int collinear, const int chart[3], const double *params,
                                 const double H[16], trn_model *model)
{
    if (!params || !model)
        return TRN_ERR_NULL_POINTER;
    if ((kind != TRN_PARAMS_FULL && kind != TRN_PARAMS_MINIMAL) || (collinear != 0 && collinear != 1))
        return TRN_ERR_INVALID_ARGUMENT;
    if (kind == TRN_PARAMS_MINIMAL && !chart)
        return TRN_ERR_NULL_POINTER;
    if (kind == TRN_PARAMS_MINIMAL && !chart_ok(chart))
        return TRN_ERR_INVALID_ARGUMENT;
    const int count = trn_param_count(kind, collinear);
    if (!trn_all_finite(params, count) || (H && !trn_all_finite(H, 16)))
        return TRN_ERR_NONFINITE;
    trn_model m;
    memset(&m, 0, sizeof m);
    m.collinear = collinear;
    if (kind == TRN_PARAMS_MINIMAL)
        set_chart_entries(&m, chart);
    double full[27];
    int map[27];
    model_to_full(&m, full); /* zeros and, for the minimal kind, the chart entries */
    trn_param_map(kind, collinear, chart, map); /* count entries, as checked above */
    for (int i = 0; i < count; ++i)
        full[map[i]] = params[i];
    full_to_model(full, &m);
    if (H)
        memcpy(m.H, H, sizeof m.H);
    else
        for (int i = 0; i < 16; ++i)
            m.H[i] = (i % 5) == 0 ? 1.0 : 0.0;
    *model = m;
    return TRN_OK;
}
