/* Residual kernels (trinocular/residual.h). Oracles: the model layer's one-triplet
 * distances for the scalar kernel; the scalar kernel for every SIMD kernel; Richardson-
 * extrapolated central differences for the Jacobians; the materialised J for the fused
 * normal equations. Tolerances are stated next to each assertion. */
#include "test_util.h"
#include "trinocular.h"

#include <check.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXN 100000

static double *g_t, *g_r0, *g_r1, *g_ref;

typedef struct kscene {
    double P[36];
    trn_model m;
} kscene;

/* A scene and its model, n noisy triplets in g_t (noise sigma px, scale s of the images). */
static void make(int collinear, uint64_t seed, size_t n, double sigma, double width, kscene *s)
{
    trn_scene_options o;
    trn_scene_options_init(&o);
    o.collinear = collinear;
    o.width = o.height = width;
    o.focal = width;
    o.noise = sigma * width / 500.0;
    ck_assert_int_eq(trn_scene_generate(&o, seed, n ? n : 1, s->P, NULL, g_t), TRN_OK);
    ck_assert_int_eq(trn_model_from_cameras(s->P, NULL, &s->m), TRN_OK);
}


static char g_initial[16];

/* Back to the ISA the run started on (TRINOCULAR_ISA under CI). */
static void restore(void)
{
    tu_force(g_initial);
}

/* ---------------------------------------------------------------- residuals */

START_TEST(test_scalar_matches_model_layer)
{
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (uint64_t seed = 0; seed < 10; ++seed) {
            kscene s;
            const size_t n = 200;
            make(collinear, seed, n, 1.0, 500.0, &s);
            tu_force("scalar");
            const int k = trn_residual_count(&s.m, TRN_ERROR_TRI_EPI);
            ck_assert_int_eq(k, collinear ? 12 : 9);
            ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r0, (size_t)k), TRN_OK);
            const int nt = trn_model_trinocular_count(&s.m);
            ck_assert_int_eq(trn_model_distances(&s.m, n, g_t, 6, g_ref, (size_t)k, g_ref + 6, (size_t)k), TRN_OK);
            double worst = 0.0; /* two formulas for the same lines: 1e-9 relative */
            for (size_t i = 0; i < n * (size_t)k; ++i)
                worst = fmax(worst, fabs(g_r0[i] - g_ref[i]) / (1.0 + fabs(g_ref[i])));
            ck_assert_double_le(worst, 1e-9);
            (void)nt;
            /* the epipolar kind is the first six */
            ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_EPI, n, g_t, 6, g_r1, 6), TRN_OK);
            int same = 1;
            for (size_t i = 0; i < n; ++i)
                for (int q = 0; q < 6; ++q)
                    same &= g_r1[6 * i + q] == g_r0[(size_t)k * i + q];
            ck_assert_int_eq(same, 1);
        }
}
END_TEST

/* Every SIMD kernel against the scalar one, on n = 0, 1, 3, 7, 8, 9, 1000, 100000 and on
 * image scales from 1e-3 to 1e5 px. FMA rounds differently: 1e-9 relative to max(|r|, s)
 * with s the image scale (the residual's own size unit). */
START_TEST(test_isas_match_scalar)
{
    const char *names[8];
    const int ni = tu_isas(names);
    static const size_t ns[] = {0, 1, 3, 7, 8, 9, 1000, MAXN};
    static const double widths[] = {1e-3, 1.0, 500.0, 1e5};
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (size_t a = 0; a < sizeof ns / sizeof ns[0]; ++a)
            for (size_t w = 0; w < sizeof widths / sizeof widths[0]; ++w) {
                const size_t n = ns[a];
                kscene s;
                make(collinear, 100 + a * 7 + w, n, 1.0, widths[w], &s);
                const int k = trn_residual_count(&s.m, TRN_ERROR_TRI_EPI);
                tu_force("scalar");
                ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r0, (size_t)k), TRN_OK);
                for (int i = 0; i < ni; ++i) {
                    tu_force(names[i]);
                    /* a sentinel after the last row: nothing is written past it */
                    g_r1[n * (size_t)k] = 12345.0;
                    ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r1, (size_t)k), TRN_OK);
                    ck_assert_double_eq(g_r1[n * (size_t)k], 12345.0);
                    const double scale = widths[w] / 500.0;
                    size_t bad = SIZE_MAX; /* one assertion per call: Check logs every ck_assert */
                    for (size_t q = 0; q < n * (size_t)k && bad == SIZE_MAX; ++q)
                        if (!(fabs(g_r1[q] - g_r0[q]) <= 1e-9 * fmax(fabs(g_r0[q]), scale)))
                            bad = q;
                    ck_assert_msg(bad == SIZE_MAX, "%s n=%zu w=%g q=%zu: %.17g vs %.17g", names[i], n, widths[w], bad,
                                  bad == SIZE_MAX ? 0.0 : g_r1[bad], bad == SIZE_MAX ? 0.0 : g_r0[bad]);
                    /* the same call twice is bit-identical */
                    ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_ref, (size_t)k), TRN_OK);
                    ck_assert_int_eq(memcmp(g_ref, g_r1, n * (size_t)k * sizeof(double)), 0);
                }
            }
    restore();
}
END_TEST

/* Points whose first image sits near the projection of x0: the trinocular lines of image
 * 2 and 3 pass near their own image points' degenerate place; SIMD still follows scalar. */
START_TEST(test_isas_near_x0)
{
    const char *names[8];
    const int ni = tu_isas(names);
    kscene s;
    const size_t n = 64;
    make(0, 9, n, 1.0, 500.0, &s);
    /* project x0 into image 1 (it is at infinity for the default place; use a given x0 that
     * projects inside the image instead) */
    double X[4] = {0.0, 0.0, 0.0, 1.0}, x0[4];
    trn_model_options o;
    trn_model_options_init(&o);
    memcpy(x0, X, sizeof x0); /* the scene origin, inside the cloud and off the trifocal plane */
    o.x0 = x0;
    ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &s.m), TRN_OK);
    double uv[3][2];
    for (int j = 0; j < 3; ++j) {
        const double *P = s.P + 12 * j;
        double y[3];
        for (int r = 0; r < 3; ++r)
            y[r] = P[4 * r + 3];
        uv[j][0] = y[0] / y[2];
        uv[j][1] = y[1] / y[2];
    }
    trn_rng rng;
    trn_rng_seed(&rng, 5);
    for (size_t i = 0; i < n; ++i) /* within 1e-6 .. 1 px of x0's images */
        for (int j = 0; j < 3; ++j) {
            const double d = pow(10.0, -6.0 * trn_rng_uniform(&rng));
            g_t[6 * i + 2 * j] = uv[j][0] + d * trn_rng_normal(&rng);
            g_t[6 * i + 2 * j + 1] = uv[j][1] + d * trn_rng_normal(&rng);
        }
    const int k = trn_residual_count(&s.m, TRN_ERROR_TRI_EPI);
    tu_force("scalar");
    ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r0, (size_t)k), TRN_OK);
    for (int i = 0; i < ni; ++i) {
        tu_force(names[i]);
        ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r1, (size_t)k), TRN_OK);
        double worst = 0.0; /* ill-conditioned: 1e-6 relative to max(|r|, 1 px) */
        for (size_t q = 0; q < n * (size_t)k; ++q)
            worst = fmax(worst, fabs(g_r1[q] - g_r0[q]) / fmax(fabs(g_r0[q]), 1.0));
        ck_assert_msg(worst <= 1e-6, "%s: %g", names[i], worst);
    }
    restore();
}
END_TEST

START_TEST(test_soa_entry_point)
{
    const char *names[8];
    const int ni = tu_isas(names);
    for (size_t n = 0; n < 40; n += 13) {
        kscene s;
        make(1, n, n, 1.0, 500.0, &s);
        const int k = trn_residual_count(&s.m, TRN_ERROR_TRI_EPI);
        double *soa = g_ref;
        const size_t ld = n + 3;
        ck_assert_int_eq(trn_triplets_to_soa(n, g_t, 6, soa, ld), TRN_OK);
        for (int i = 0; i < ni; ++i) {
            tu_force(names[i]);
            ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r0, (size_t)k), TRN_OK);
            ck_assert_int_eq(trn_residuals_soa(&s.m, TRN_ERROR_TRI_EPI, n, soa, ld, g_r1, n + 1), TRN_OK);
            int same = 1;
            for (size_t t = 0; t < n; ++t)
                for (int q = 0; q < k; ++q)
                    same &= g_r1[(size_t)q * (n + 1) + t] == g_r0[t * (size_t)k + q];
            ck_assert_int_eq(same, 1);
        }
    }
    restore();
}
END_TEST

/* ---------------------------------------------------------------- Jacobians */

/* Residuals of the model with full parameter c moved by h. */
static void shifted(const trn_model *m, int c, double h, size_t n, double *r)
{
    double p[27];
    trn_model mm;
    ck_assert_int_eq(trn_model_to_params(m, TRN_PARAMS_FULL, NULL, p), TRN_OK);
    p[c] += h;
    ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_FULL, m->collinear, NULL, p, m->H, &mm), TRN_OK);
    ck_assert_int_eq(trn_residuals(&mm, TRN_ERROR_TRI_EPI, n, g_t, 6, r, (size_t)trn_residual_count(m, 0)), TRN_OK);
}

START_TEST(test_jacobian_finite_differences)
{
    const char *names[8];
    const int ni = tu_isas(names);
    const size_t n = 9;
    static double J[9 * 12 * 27], rp[9 * 12], rm[9 * 12], rp2[9 * 12], rm2[9 * 12];
    for (int collinear = 0; collinear <= 1; ++collinear) {
        kscene s;
        make(collinear, 3 + (uint64_t)collinear, n, 1.0, 500.0, &s);
        const int k = trn_residual_count(&s.m, TRN_ERROR_TRI_EPI);
        double p[27];
        ck_assert_int_eq(trn_model_to_params(&s.m, TRN_PARAMS_FULL, NULL, p), TRN_OK);
        for (int i = 0; i < ni; ++i) {
            tu_force(names[i]);
            ck_assert_int_eq(trn_residuals_jacobian(&s.m, TRN_ERROR_TRI_EPI, TRN_PARAMS_FULL, NULL, n, g_t, 6, g_r0, J),
                             TRN_OK);
            double colmax[27] = {0};
            for (size_t row = 0; row < n * (size_t)k; ++row)
                for (int c = 0; c < 27; ++c)
                    colmax[c] = fmax(colmax[c], fabs(J[row * 27 + c]));
            for (int c = 0; c < 27; ++c) {
                /* Richardson: (4 D(h/2) - D(h)) / 3 cancels the h^2 term of central differences */
                /* the residuals are far from linear in some entries (a relative step of 1e-4 still
                 * leaves 1e-2 errors): a relative step of 1e-6 of the entry or of the largest one */
                double pmax = 0.0;
                for (int q = 0; q < 27; ++q)
                    pmax = fmax(pmax, fabs(p[q]));
                const double h = 1e-6 * fmax(fabs(p[c]), 1e-3 * pmax);
                shifted(&s.m, c, h, n, rp);
                shifted(&s.m, c, -h, n, rm);
                shifted(&s.m, c, h / 2, n, rp2);
                shifted(&s.m, c, -h / 2, n, rm2);
                double worst = 0.0;
                size_t wrow = 0;
                for (size_t row = 0; row < n * (size_t)k; ++row) {
                    const double d1 = (rp[row] - rm[row]) / (2 * h), d2 = (rp2[row] - rm2[row]) / h;
                    const double fd = (4 * d2 - d1) / 3;
                    const double e = fabs(J[row * 27 + c] - fd) / (colmax[c] + 1e-12);
                    if (e > worst)
                        worst = e, wrow = row;
                }
                /* 1e-6 of the column's largest entry */
                ck_assert_msg(worst <= 1e-6, "%s collinear=%d row %zu col %d: off by %g of the column", names[i],
                              collinear, wrow, c, worst);
            }
            /* residuals from the Jacobian call equal those of trn_residuals */
            ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r1, (size_t)k), TRN_OK);
            ck_assert_int_eq(memcmp(g_r0, g_r1, n * (size_t)k * sizeof(double)), 0);
        }
    }
    restore();
}
END_TEST

/* The minimal Jacobian is the full one restricted to trn_param_map's columns, and the
 * derivative of r(from_params(p)) in the normal form. */
START_TEST(test_jacobian_minimal)
{
    const size_t n = 7;
    static double Jf[7 * 12 * 27], Jm[7 * 12 * 18];
    for (int collinear = 0; collinear <= 1; ++collinear) {
        kscene s;
        trn_model nf;
        make(collinear, 11, n, 1.0, 500.0, &s);
        int chart[3], map[27];
        double q;
        ck_assert_int_eq(trn_model_best_chart(&s.m, chart, &q), TRN_OK);
        ck_assert_int_eq(trn_model_normal_form(&s.m, chart, &nf), TRN_OK);
        const int p = trn_param_map(TRN_PARAMS_MINIMAL, collinear, chart, map);
        ck_assert_int_eq(p, collinear ? 16 : 18);
        const int k = trn_residual_count(&nf, TRN_ERROR_TRI_EPI);
        ck_assert_int_eq(trn_residuals_jacobian(&nf, 0, TRN_PARAMS_FULL, NULL, n, g_t, 6, g_r0, Jf), TRN_OK);
        ck_assert_int_eq(trn_residuals_jacobian(&nf, 0, TRN_PARAMS_MINIMAL, chart, n, g_t, 6, g_r1, Jm), TRN_OK);
        int same = 1;
        for (size_t row = 0; row < n * (size_t)k; ++row)
            for (int c = 0; c < p; ++c)
                same &= Jm[row * (size_t)p + c] == Jf[row * 27 + map[c]];
        ck_assert_int_eq(same, 1);
        /* finite differences through the minimal parameter vector */
        double mp[18];
        ck_assert_int_eq(trn_model_to_params(&nf, TRN_PARAMS_MINIMAL, chart, mp), TRN_OK);
        for (int c = 0; c < p; ++c) {
            double a[18], b[18];
            trn_model ma, mb;
            memcpy(a, mp, sizeof a);
            memcpy(b, mp, sizeof b);
            const double h = 1e-6 * fmax(fabs(mp[c]), 1e-3);
            a[c] += h;
            b[c] -= h;
            ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_MINIMAL, collinear, chart, a, nf.H, &ma), TRN_OK);
            ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_MINIMAL, collinear, chart, b, nf.H, &mb), TRN_OK);
            ck_assert_int_eq(trn_residuals(&ma, 0, n, g_t, 6, g_ref, (size_t)k), TRN_OK);
            ck_assert_int_eq(trn_residuals(&mb, 0, n, g_t, 6, g_r0, (size_t)k), TRN_OK);
            double cmax = 0.0;
            for (size_t row = 0; row < n * (size_t)k; ++row)
                cmax = fmax(cmax, fabs(Jm[row * (size_t)p + c]));
            double worst = 0.0;
            for (size_t row = 0; row < n * (size_t)k; ++row) {
                const double fd = (g_ref[row] - g_r0[row]) / (2 * h);
                worst = fmax(worst, fabs(Jm[row * (size_t)p + c] - fd) / (cmax + 1e-9));
            }
            ck_assert_double_le(worst, 1e-5); /* plain central differences at 1e-6: 1e-5 of the column */
        }
    }
}
END_TEST

/* ---------------------------------------------------------------- normal equations */

START_TEST(test_normal_equations_match_materialised)
{
    const char *names[8];
    const int ni = tu_isas(names);
    const size_t n = 37;
    static double J[37 * 12 * 27], JtJ[27 * 27], Jtr[27];
    static const int errors[3] = {TRN_ERROR_TRI_EPI, TRN_ERROR_EPI, TRN_ERROR_SAMPSON};
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (int ei = 0; ei < 3; ++ei)
            for (int loss = TRN_LOSS_NONE; loss <= TRN_LOSS_CAUCHY; ++loss) {
                const int error = errors[ei];
                kscene s;
                make(collinear, 21, n, 2.0, 500.0, &s);
                const int k = trn_residual_count(&s.m, error);
                trn_normal_options o;
                trn_normal_options_init(&o);
                o.error = error;
                o.loss = loss;
                o.loss_scale = 1.5;
                tu_force("scalar");
                ck_assert_int_eq(trn_residuals_jacobian(&s.m, error, TRN_PARAMS_FULL, NULL, n, g_t, 6, g_r0, J), TRN_OK);
                /* reference sums over the materialised rows, weights w = rho'(s) with s = r^2
                 * per residual, s = |r|^2 of the triplet's three for SAMPSON (its rho once) */
                double ref[27 * 27] = {0}, reft[27] = {0}, refc = 0.0, norm = 0.0;
                for (size_t row = 0; row < n * (size_t)k; ++row) {
                    const double r = g_r0[row], d = o.loss_scale;
                    double s2 = r * r;
                    if (error == TRN_ERROR_SAMPSON) {
                        const double *rt = g_r0 + row / 3 * 3;
                        s2 = rt[0] * rt[0] + rt[1] * rt[1] + rt[2] * rt[2];
                    }
                    const double ar = sqrt(s2);
                    double w = 1.0, rho = s2;
                    if (loss == TRN_LOSS_HUBER) {
                        w = ar <= d ? 1.0 : d / ar;
                        rho = ar <= d ? s2 : 2 * d * ar - d * d;
                    } else if (loss == TRN_LOSS_CAUCHY) {
                        w = 1.0 / (1.0 + s2 / (d * d));
                        rho = d * d * log1p(s2 / (d * d));
                    }
                    if (error != TRN_ERROR_SAMPSON || row % 3 == 0)
                        refc += 0.5 * rho;
                    for (int a = 0; a < 27; ++a) {
                        reft[a] += w * J[row * 27 + a] * r;
                        for (int b = 0; b < 27; ++b)
                            ref[a * 27 + b] += w * J[row * 27 + a] * J[row * 27 + b];
                    }
                }
                if (error == TRN_ERROR_SAMPSON) {
                    /* J^T W J of SAMPSON is that of the projected J (residual.h; its
                     * properties against the correction's differences: test_sampson.c), not
                     * of the rows above (whose gradient it shares): the reference is the sum
                     * of the scalar table's one-triplet calls */
                    double one[27 * 27], g1[27], c1;
                    memset(ref, 0, sizeof ref);
                    for (size_t t = 0; t < n; ++t) {
                        ck_assert_int_eq(trn_normal_equations(&s.m, 1, g_t + 6 * t, 6, &o, &c1, one, g1), TRN_OK);
                        for (int a = 0; a < 27 * 27; ++a)
                            ref[a] += one[a];
                    }
                }
                for (int a = 0; a < 27 * 27; ++a)
                    norm = fmax(norm, fabs(ref[a]));
                for (int i = 0; i < ni; ++i) {
                    tu_force(names[i]);
                    double cost = -1.0;
                    ck_assert_int_eq(trn_normal_equations(&s.m, n, g_t, 6, &o, &cost, JtJ, Jtr), TRN_OK);
                    ck_assert_double_eq_tol(cost, refc, 1e-12 * refc); /* sums in another order: 1e-12 */
                    double ej = 0.0, et = 0.0;
                    int sym = 1;
                    for (int a = 0; a < 27 * 27; ++a)
                        ej = fmax(ej, fabs(JtJ[a] - ref[a]) / norm);
                    for (int a = 0; a < 27; ++a)
                        et = fmax(et, fabs(Jtr[a] - reft[a]) / (fabs(reft[a]) + sqrt(norm * refc)));
                    for (int a = 0; a < 27; ++a)
                        for (int b = 0; b < 27; ++b)
                            sym &= JtJ[a * 27 + b] == JtJ[b * 27 + a];
                    ck_assert_msg(ej <= 1e-12 && et <= 1e-11, "%s error %d collinear %d loss %d: JtJ %g, Jtr %g",
                                  names[i], error, collinear, loss, ej, et);
                    ck_assert_int_eq(sym, 1);
                }
            }
    restore();
}
END_TEST

START_TEST(test_normal_equations_minimal_and_sparsity)
{
    kscene s;
    const size_t n = 50;
    make(0, 4, n, 1.0, 500.0, &s);
    static double JtJf[27 * 27], Jtrf[27], JtJm[18 * 18], Jtrm[18];
    double cf, cm;
    trn_normal_options o;
    trn_normal_options_init(&o);
    ck_assert_int_eq(trn_normal_equations(&s.m, n, g_t, 6, &o, &cf, JtJf, Jtrf), TRN_OK);
    int map[27];
    const int p = trn_param_map(TRN_PARAMS_MINIMAL, 0, o.chart, map);
    o.params = TRN_PARAMS_MINIMAL;
    ck_assert_int_eq(trn_normal_equations(&s.m, n, g_t, 6, &o, &cm, JtJm, Jtrm), TRN_OK);
    ck_assert_double_eq(cm, cf);
    for (int a = 0; a < p; ++a) {
        ck_assert_double_eq(Jtrm[a], Jtrf[map[a]]);
        for (int b = 0; b < p; ++b)
            ck_assert_double_eq(JtJm[a * p + b], JtJf[map[a] * 27 + map[b]]);
    }
    /* epipolar only: the rows pi21, pi12, pi13 ... enter; row 0 (pi21) and row 3 (pi12) pair
     * only through Epi13/Epi23 and the trinocular terms; with EPI the (pi21, pi32) block is 0 */
    o.params = TRN_PARAMS_FULL;
    o.error = TRN_ERROR_EPI;
    ck_assert_int_eq(trn_normal_equations(&s.m, n, g_t, 6, &o, &cf, JtJf, Jtrf), TRN_OK);
    for (int a = 0; a < 3; ++a)
        for (int b = 12; b < 15; ++b) /* row 0 (pi21) x row 4 (pi32): no epipolar residual uses both */
            ck_assert_double_eq(JtJf[a * 27 + b], 0.0);
}
END_TEST

/* ---------------------------------------------------------------- float32 */

START_TEST(test_float32_residuals)
{
    const char *names[8];
    const int ni = tu_isas(names);
    static float tf[6 * 4096], rf[12 * 4096];
    for (int collinear = 0; collinear <= 1; ++collinear) {
        kscene s;
        const size_t n = 4096;
        make(collinear, 31, n, 1.0, 500.0, &s);
        const int k = trn_residual_count(&s.m, TRN_ERROR_TRI_EPI);
        for (size_t i = 0; i < 6 * n; ++i)
            tf[i] = (float)g_t[i];
        for (size_t i = 0; i < 6 * n; ++i) /* the float64 reference on the same (rounded) data */
            g_t[i] = (double)tf[i];
        tu_force("scalar");
        ck_assert_int_eq(trn_residuals(&s.m, TRN_ERROR_TRI_EPI, n, g_t, 6, g_r0, (size_t)k), TRN_OK);
        for (int i = 0; i < ni; ++i) {
            tu_force(names[i]);
            ck_assert_int_eq(trn_residuals_f32(&s.m, TRN_ERROR_TRI_EPI, n, tf, 6, rf, (size_t)k), TRN_OK);
            double worst_epi = 0.0, worst_tri = 0.0;
            for (size_t q = 0; q < n * (size_t)k; ++q) {
                const double e = fabs((double)rf[q] - g_r0[q]) / fmax(fabs(g_r0[q]), 1.0);
                if ((int)(q % (size_t)k) < 6)
                    worst_epi = fmax(worst_epi, e);
                else
                    worst_tri = fmax(worst_tri, e);
            }
            /* Not the 1e-5 asked for. float32 rounds every dot product pi_ij . u_j to 6e-8 of
             * itself, and each line is a combination of two lines through a point (the epipole;
             * for the trinocular lines the image of x0, at infinity by default), so a point
             * d px from it costs a factor d / max(|r|, 1 px). Measured over 30 scenes of 1000
             * triplets (docs/kernels.md): median 5e-6, worst 1.7e-4 (epipolar), 8.7e-3
             * (trinocular). The bounds below leave a factor ~2-3. */
            ck_assert_msg(worst_epi <= 5e-4, "%s collinear=%d: epipolar float32 off by %g of max(|r|, 1 px)",
                          names[i], collinear, worst_epi);
            ck_assert_msg(worst_tri <= 2e-2, "%s collinear=%d: trinocular float32 off by %g of max(|r|, 1 px)",
                          names[i], collinear, worst_tri);
        }
    }
    restore();
}
END_TEST

/* ---------------------------------------------------------------- bad input */

START_TEST(test_bad_input)
{
    kscene s;
    make(0, 1, 10, 1.0, 500.0, &s);
    double r[12 * 10], J[12 * 10 * 27], JtJ[27 * 27], Jtr[27], cost;
    float tf[60], rf[120];
    ck_assert_int_eq(trn_residual_count(NULL, 0), -1);
    ck_assert_int_eq(trn_residual_count(&s.m, 7), -1);
    ck_assert_int_eq(trn_residuals(NULL, 0, 10, g_t, 6, r, 9), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, NULL, 6, r, 9), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 6, NULL, 9), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_residuals(&s.m, 5, 10, g_t, 6, r, 9), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 5, r, 9), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 6, r, 8), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 0, g_t, 6, r, 9), TRN_OK);
    const double save = g_t[33];
    g_t[33] = NAN;
    r[0] = 12345.0;
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 6, r, 9), TRN_ERR_NONFINITE);
    ck_assert_double_eq(r[0], 12345.0); /* checked before anything is written */
    ck_assert_int_eq(trn_residuals_jacobian(&s.m, 0, 0, NULL, 10, g_t, 6, r, J), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_normal_equations(&s.m, 10, g_t, 6, NULL, &cost, JtJ, Jtr), TRN_ERR_NONFINITE);
    g_t[33] = INFINITY;
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 6, r, 9), TRN_ERR_NONFINITE);
    g_t[33] = save;
    for (int i = 0; i < 60; ++i)
        tf[i] = (float)g_t[i];
    tf[5] = NAN;
    ck_assert_int_eq(trn_residuals_f32(&s.m, 0, 10, tf, 6, rf, 9), TRN_ERR_NONFINITE);
    /* a model holding NaN */
    trn_model bad = s.m;
    bad.pi[0][4] = NAN;
    ck_assert_int_eq(trn_residuals(&bad, 0, 10, g_t, 6, r, 9), TRN_ERR_NONFINITE);
    /* params and options */
    ck_assert_int_eq(trn_residuals_jacobian(&s.m, 0, 3, NULL, 10, g_t, 6, r, J), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_residuals_jacobian(&s.m, 0, TRN_PARAMS_MINIMAL, NULL, 10, g_t, 6, r, J), TRN_ERR_NULL_POINTER);
    const int badchart[3] = {0, 5, 0};
    ck_assert_int_eq(trn_residuals_jacobian(&s.m, 0, TRN_PARAMS_MINIMAL, badchart, 10, g_t, 6, r, J),
                     TRN_ERR_INVALID_ARGUMENT);
    trn_normal_options o;
    trn_normal_options_init(&o);
    o.loss = TRN_LOSS_HUBER;
    o.loss_scale = 0.0;
    ck_assert_int_eq(trn_normal_equations(&s.m, 10, g_t, 6, &o, &cost, JtJ, Jtr), TRN_ERR_INVALID_ARGUMENT);
    o.loss = 9;
    o.loss_scale = 1.0;
    ck_assert_int_eq(trn_normal_equations(&s.m, 10, g_t, 6, &o, &cost, JtJ, Jtr), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_normal_equations(&s.m, 10, g_t, 6, NULL, NULL, JtJ, Jtr), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_normal_equations(&s.m, 0, g_t, 6, NULL, &cost, JtJ, Jtr), TRN_OK);
    ck_assert_double_eq(cost, 0.0);
    /* strides of the SoA form */
    ck_assert_int_eq(trn_triplets_to_soa(10, g_t, 6, g_ref, 9), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_residuals_soa(&s.m, 0, 10, g_ref, 9, r, 10), TRN_ERR_BAD_STRIDE);
    /* ISAs */
    ck_assert_int_eq(trn_kernel_force_isa("vax"), TRN_ERR_UNSUPPORTED);
    ck_assert_int_eq(trn_kernel_force_isa(NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_kernel_isa_available("vax"), 0);
    ck_assert_int_eq(trn_kernel_isa_available("scalar"), 1);
#if defined(__x86_64__)
    ck_assert_int_eq(trn_kernel_force_isa("neon"), TRN_ERR_UNSUPPORTED);
#endif
}
END_TEST

START_TEST(test_degenerate_triplet)
{
    /* u2 at the epipole of camera 1 in image 2: the line E12(u2) = F12 u2 vanishes */
    kscene s;
    make(0, 2, 4, 1.0, 500.0, &s);
    double c1[4], Pc[3];
    /* the epipole in image 2 of camera 1's centre: P2 c1, c1 the null vector of P1 */
    for (int k = 0; k < 4; ++k) {
        double sub[9];
        for (int r = 0; r < 3; ++r)
            for (int q = 0, col = 0; q < 4; ++q)
                if (q != k)
                    sub[3 * r + col++] = s.P[4 * r + q];
        c1[k] = ((k % 2) ? -1.0 : 1.0) * tu_det3(sub);
    }
    for (int r = 0; r < 3; ++r)
        Pc[r] = tu_dot(s.P + 12 + 4 * r, c1, 4);
    g_t[2] = Pc[0] / Pc[2];
    g_t[3] = Pc[1] / Pc[2];
    double r[9 * 4];
    const trn_status st = trn_residuals(&s.m, 0, 4, g_t, 6, r, 9);
    /* at the epipole the line is (numerically) zero: either refused, or finite */
    if (st == TRN_OK)
        for (int q = 0; q < 36; ++q)
            ck_assert(isfinite(r[q]));
    else
        ck_assert_int_eq(st, TRN_ERR_DEGENERATE);
}
END_TEST

/* Run with TRINOCULAR_ISA set to something this machine cannot run (ctest does). */
START_TEST(test_env_refusal)
{
    kscene s;
    make(0, 1, 10, 1.0, 500.0, &s);
    double r[90];
    ck_assert_str_eq(trn_kernel_isa(), "none");
    ck_assert_int_gt((int)strlen(trn_kernel_isa_error()), 10);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 6, r, 9), TRN_ERR_UNSUPPORTED);
    ck_assert_int_eq(trn_kernel_force_isa("auto"), TRN_OK);
    ck_assert_int_eq(trn_residuals(&s.m, 0, 10, g_t, 6, r, 9), TRN_OK);
}
END_TEST

int main(void)
{
    g_t = malloc(6 * MAXN * sizeof(double));
    g_r0 = malloc(12 * MAXN * sizeof(double) + 8);
    g_r1 = malloc(12 * MAXN * sizeof(double) + 8);
    g_ref = malloc(12 * MAXN * sizeof(double) + 8);
    if (!g_t || !g_r0 || !g_r1 || !g_ref)
        return EXIT_FAILURE;
    Suite *s = suite_create("kernels");
    TCase *t = tcase_create("kernels");
    tcase_set_timeout(t, 300);
    if (getenv("TRN_TEST_EXPECT_ISA_REFUSED")) {
        tcase_add_test(t, test_env_refusal);
    } else {
        snprintf(g_initial, sizeof g_initial, "%s", trn_kernel_isa());
        printf("kernels: running on %s (compiled: %s)\n", g_initial, trn_kernel_isa_list());
        tcase_add_test(t, test_scalar_matches_model_layer);
        tcase_add_test(t, test_isas_match_scalar);
        tcase_add_test(t, test_isas_near_x0);
        tcase_add_test(t, test_soa_entry_point);
        tcase_add_test(t, test_jacobian_finite_differences);
        tcase_add_test(t, test_jacobian_minimal);
        tcase_add_test(t, test_normal_equations_match_materialised);
        tcase_add_test(t, test_normal_equations_minimal_and_sparsity);
        tcase_add_test(t, test_float32_residuals);
        tcase_add_test(t, test_bad_input);
        tcase_add_test(t, test_degenerate_triplet);
    }
    suite_add_tcase(s, t);
    SRunner *sr = srunner_create(s);
    srunner_set_fork_status(sr, CK_NOFORK);
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    free(g_t);
    free(g_r0);
    free(g_r1);
    free(g_ref);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
