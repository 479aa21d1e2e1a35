/* The trinocular model (PHT §3, §4, App. III). Oracles: the textbook fundamental
 * matrix [e]x P_i P_j^+, cofactor null vectors, projections of known scene points. */
#include "test_util.h"
#include "trinocular.h"

#include <check.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>

#define NPTS 20
#define SENTINEL 12345.0

typedef struct scene {
    double P[36], X[4 * NPTS], t[6 * NPTS];
} scene;

static void make_scene(int collinear, uint64_t seed, scene *s)
{
    trn_scene_options o;
    trn_scene_options_init(&o);
    o.collinear = collinear;
    ck_assert_int_eq(trn_scene_generate(&o, seed, NPTS, s->P, s->X, s->t), TRN_OK);
}

static void make_model(const scene *s, trn_model *m)
{
    ck_assert_int_eq(trn_model_from_cameras(s->P, NULL, m), TRN_OK);
}

/* Pixel projection of X by P. */
static void project(const double *P, const double X[4], double uv[2])
{
    double y[3];
    for (int r = 0; r < 3; ++r)
        y[r] = P[4 * r] * X[0] + P[4 * r + 1] * X[1] + P[4 * r + 2] * X[2] + P[4 * r + 3] * X[3];
    uv[0] = y[0] / y[2];
    uv[1] = y[1] / y[2];
}

/* Null vector of a 3x4 camera by cofactors. */
static void pinhole(const double *P, double c[4])
{
    for (int k = 0; k < 4; ++k) {
        double sub[9];
        for (int r = 0; r < 3; ++r)
            for (int q = 0, col = 0; q < 4; ++q)
                if (q != k)
                    sub[3 * r + col++] = P[4 * r + q];
        c[k] = ((k % 2) ? -1.0 : 1.0) * tu_det3(sub);
    }
}

static double max_abs(const double *v, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; ++i)
        m = fmax(m, fabs(v[i]));
    return m;
}

/* |cos| between two matrices seen as vectors: 1 when equal up to scale. */
static double same_up_to_scale(const double *a, const double *b, int n)
{
    return tu_abs_cos(a, b, n);
}

/* ---------------------------------------------------------------- noiseless scenes */

START_TEST(test_noiseless_distances_vanish)
{
    const int collinear = _i;
    double worst_epi = 0.0, worst_tri = 0.0;
    for (uint64_t seed = 0; seed < 100; ++seed) {
        scene s;
        trn_model m;
        make_scene(collinear, seed, &s);
        make_model(&s, &m);
        ck_assert_int_eq(m.collinear, collinear);
        double epi[6 * NPTS], tri[6 * NPTS];
        const int ntri = trn_model_trinocular_count(&m);
        ck_assert_int_eq(ntri, collinear ? 6 : 3);
        ck_assert_int_eq(trn_model_distances(&m, NPTS, s.t, 6, epi, 6, tri, (size_t)ntri), TRN_OK);
        worst_epi = fmax(worst_epi, max_abs(epi, 6 * NPTS));
        worst_tri = fmax(worst_tri, max_abs(tri, (size_t)(ntri * NPTS)));
        for (int k = 0; k < NPTS; ++k) {
            const double *t = s.t + 6 * k;
            const double u[9] = {t[0], t[1], 1, t[2], t[3], 1, t[4], t[5], 1};
            trn_convergence c = (trn_convergence)-1;
            ck_assert_int_eq(trn_model_converges(&m, u, 1e-9, &c), TRN_OK);
            ck_assert_int_eq(c, TRN_CONVERGENT);
        }
    }
    /* pixel-scale images (500 px): every distance below 1e-9 px (2e-12 relative; 1.5e-10
     * was seen when LAPACK runs other kernels, as under valgrind) */
    ck_assert_double_lt(worst_epi, 1e-9);
    ck_assert_double_lt(worst_tri, 1e-9);
}
END_TEST

START_TEST(test_cameras_round_trip)
{
    const int collinear = _i;
    for (uint64_t seed = 0; seed < 50; ++seed) {
        scene s;
        trn_model m;
        double P[36];
        make_scene(collinear, seed, &s);
        make_model(&s, &m);
        ck_assert_int_eq(trn_model_cameras(&m, P), TRN_OK);
        for (int j = 0; j < 3; ++j) {
            double a[12], b[12];
            memcpy(a, s.P + 12 * j, sizeof a);
            memcpy(b, P + 12 * j, sizeof b);
            const double na = tu_norm(a, 12), d = (a[0] * b[0] >= 0 ? 1.0 : -1.0);
            for (int i = 0; i < 12; ++i)
                ck_assert_double_eq_tol(d * b[i], a[i] / na, 1e-12);
        }
    }
}
END_TEST

/* Textbook F_ij with u_i^T F u_j = 0: [e_i]x P_i P_j^+, e_i = P_i c_j. */
static void textbook_F(const double *Pi, const double *Pj, double F[9])
{
    double c[4], e[3], PPt[9], inv[9], pinv[12], M[9];
    pinhole(Pj, c);
    for (int r = 0; r < 3; ++r)
        e[r] = Pi[4 * r] * c[0] + Pi[4 * r + 1] * c[1] + Pi[4 * r + 2] * c[2] + Pi[4 * r + 3] * c[3];
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) {
            PPt[3 * r + q] = 0.0;
            for (int k = 0; k < 4; ++k)
                PPt[3 * r + q] += Pj[4 * r + k] * Pj[4 * q + k];
        }
    const double det = tu_det3(PPt);
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) {
            const int r1 = (q + 1) % 3, r2 = (q + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
            inv[3 * r + q] = (PPt[3 * r1 + c1] * PPt[3 * r2 + c2] - PPt[3 * r1 + c2] * PPt[3 * r2 + c1]) / det;
        }
    for (int k = 0; k < 4; ++k) /* P_j^+ = P_j^T (P_j P_j^T)^-1, 4x3 */
        for (int q = 0; q < 3; ++q) {
            pinv[3 * k + q] = 0.0;
            for (int r = 0; r < 3; ++r)
                pinv[3 * k + q] += Pj[4 * r + k] * inv[3 * r + q];
        }
    for (int r = 0; r < 3; ++r) /* M = P_i P_j^+ */
        for (int q = 0; q < 3; ++q) {
            M[3 * r + q] = 0.0;
            for (int k = 0; k < 4; ++k)
                M[3 * r + q] += Pi[4 * r + k] * pinv[3 * k + q];
        }
    const double ex[9] = {0, -e[2], e[1], e[2], 0, -e[0], -e[1], e[0], 0};
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
            F[3 * r + q] = ex[3 * r] * M[q] + ex[3 * r + 1] * M[3 + q] + ex[3 * r + 2] * M[6 + q];
}

START_TEST(test_fundamental_matches_textbook)
{
    const int collinear = _i;
    for (uint64_t seed = 0; seed < 30; ++seed) {
        scene s;
        trn_model m;
        make_scene(collinear, seed, &s);
        make_model(&s, &m);
        for (int i = 1; i <= 3; ++i)
            for (int j = 1; j <= 3; ++j) {
                if (i == j)
                    continue;
                double F[9], G[9];
                ck_assert_int_eq(trn_model_fundamental(&m, i, j, F), TRN_OK);
                textbook_F(s.P + 12 * (i - 1), s.P + 12 * (j - 1), G);
                ck_assert_double_ge(same_up_to_scale(F, G, 9), 1.0 - 1e-12);
                /* and u_i^T F u_j = 0 on the data, relative to |F| |u_i| |u_j| */
                const double ui[3] = {s.t[2 * (i - 1)], s.t[2 * (i - 1) + 1], 1};
                const double uj[3] = {s.t[2 * (j - 1)], s.t[2 * (j - 1) + 1], 1};
                double l[3];
                ck_assert_int_eq(trn_model_epipolar_line(&m, i, j, uj, l), TRN_OK);
                ck_assert_double_le(fabs(tu_dot(l, ui, 3)), 1e-12 * tu_norm(F, 9) * tu_norm(ui, 3) * tu_norm(uj, 3));
            }
    }
}
END_TEST

/* ---------------------------------------------------------------- degenerate matches */

START_TEST(test_trifocal_plane_wrong_matches)
{
    for (uint64_t seed = 0; seed < 30; ++seed) {
        scene s;
        trn_model m;
        make_scene(0, seed, &s);
        make_model(&s, &m);
        /* the trifocal plane through the Euclidean centres: n . X = d */
        double C[3][3], e1[3], e2[3], nrm[3];
        for (int j = 0; j < 3; ++j) {
            double c[4];
            pinhole(s.P + 12 * j, c);
            for (int i = 0; i < 3; ++i)
                C[j][i] = c[i] / c[3];
        }
        for (int i = 0; i < 3; ++i)
            e1[i] = C[1][i] - C[0][i], e2[i] = C[2][i] - C[0][i];
        nrm[0] = e1[1] * e2[2] - e1[2] * e2[1];
        nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
        nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
        const double dd = tu_dot(nrm, C[0], 3), nn = tu_dot(nrm, nrm, 3);
        /* three scene points moved onto the trifocal plane */
        double X[3][4], u[9], row[6];
        for (int k = 0; k < 3; ++k) {
            const double *Y = s.X + 4 * k;
            const double h = (tu_dot(nrm, Y, 3) - dd) / nn;
            for (int i = 0; i < 3; ++i)
                X[k][i] = Y[i] - h * nrm[i];
            X[k][3] = 1.0;
        }
        for (int j = 0; j < 3; ++j) {
            project(s.P + 12 * j, X[j], row + 2 * j); /* image j sees point j: a wrong match */
            u[3 * j] = row[2 * j], u[3 * j + 1] = row[2 * j + 1], u[3 * j + 2] = 1.0;
        }
        double epi[6], tri[3];
        ck_assert_int_eq(trn_model_distances(&m, 1, row, 6, epi, 6, tri, 3), TRN_OK);
        /* Exact in theory; the rounding of the pixel coordinates (~3e-14 px) is amplified by
         * the ratio of the points' distances to the epipoles, which lie far out along the
         * trifocal lines: up to ~3e-8 px over these seeds, far below the trinocular one. */
        ck_assert_double_lt(max_abs(epi, 6), 1e-7);
        ck_assert_double_gt(max_abs(tri, 3), 1.0);
        trn_convergence r;
        ck_assert_int_eq(trn_model_converges(&m, u, 1e-9, &r), TRN_OK);
        ck_assert_int_eq(r, TRN_NOT_CONVERGENT_TRIFOCAL_PLANE);
        /* a true match of a point on the trifocal plane does converge (x0 is off the plane) */
        for (int j = 0; j < 3; ++j) {
            project(s.P + 12 * j, X[0], row + 2 * j);
            u[3 * j] = row[2 * j], u[3 * j + 1] = row[2 * j + 1];
        }
        ck_assert_int_eq(trn_model_converges(&m, u, 1e-9, &r), TRN_OK);
        ck_assert_int_eq(r, TRN_CONVERGENT);
        ck_assert_int_eq(trn_model_distances(&m, 1, row, 6, epi, 6, tri, 3), TRN_OK);
        ck_assert_double_lt(max_abs(tri, 3), 1e-7);
    }
}
END_TEST

START_TEST(test_baseline_plane_wrong_matches)
{
    trn_rng rng;
    trn_rng_seed(&rng, 77);
    for (uint64_t seed = 0; seed < 30; ++seed) {
        scene s;
        trn_model m;
        make_scene(1, seed, &s);
        make_model(&s, &m);
        double c1[4], c2[4];
        pinhole(s.P, c1);
        pinhole(s.P + 12, c2);
        const double *Y = s.X; /* the plane through the baseline and a scene point */
        double X[3][4], u[9], row[6];
        for (int k = 0; k < 3; ++k) {
            const double a = 0.3 * trn_rng_normal(&rng), b = 0.3 * trn_rng_normal(&rng);
            const double s1 = 1.0 / c1[3], s2 = 1.0 / c2[3];
            for (int i = 0; i < 4; ++i)
                X[k][i] = Y[i] + a * (c1[i] * s1 - Y[i]) + b * (c2[i] * s2 - Y[i]);
        }
        for (int j = 0; j < 3; ++j) {
            project(s.P + 12 * j, X[j], row + 2 * j);
            u[3 * j] = row[2 * j], u[3 * j + 1] = row[2 * j + 1], u[3 * j + 2] = 1.0;
        }
        double epi[6], tri[6];
        ck_assert_int_eq(trn_model_distances(&m, 1, row, 6, epi, 6, tri, 6), TRN_OK);
        ck_assert_double_lt(max_abs(epi, 6), 1e-8);
        ck_assert_double_gt(max_abs(tri, 6), 1e-3); /* not both trinocular constraints */
        trn_convergence r;
        ck_assert_int_eq(trn_model_converges(&m, u, 1e-9, &r), TRN_OK);
        ck_assert_int_eq(r, TRN_NOT_CONVERGENT_BASELINE_PLANE);
        /* and a skew triple violates the epipolar constraints */
        row[0] += 5.0;
        u[0] += 5.0;
        ck_assert_int_eq(trn_model_converges(&m, u, 1e-9, &r), TRN_OK);
        ck_assert_int_eq(r, TRN_NOT_CONVERGENT_EPIPOLAR);
    }
}
END_TEST

/* ---------------------------------------------------------------- gauge invariance */

START_TEST(test_gauge_and_scale_invariance)
{
    const int collinear = _i;
    trn_rng rng;
    trn_rng_seed(&rng, 1000 + (uint64_t)collinear);
    for (uint64_t seed = 0; seed < 20; ++seed) {
        scene s;
        trn_model m, g;
        make_scene(collinear, seed, &s);
        make_model(&s, &m);
        for (int k = 0; k < 6 * NPTS; ++k)
            s.t[k] += trn_rng_normal(&rng); /* noisy data: non-zero distances */
        const int ntri = trn_model_trinocular_count(&m);
        double e0[6 * NPTS], t0[6 * NPTS], e1[6 * NPTS], t1[6 * NPTS];
        ck_assert_int_eq(trn_model_distances(&m, NPTS, s.t, 6, e0, 6, t0, (size_t)ntri), TRN_OK);
        for (int sign = 0; sign < 2; ++sign) {
            double D[4];
            for (int i = 0; i < 4; ++i)
                D[i] = (sign && i == 2 ? -1.0 : 1.0) * (0.1 + 3.0 * trn_rng_uniform(&rng));
            if (collinear)
                D[1] = D[0]; /* diag(a, a, c, d) keeps x1 + x2 */
            g = m;
            for (int j = 0; j < 3; ++j) {
                const double scale = (sign ? -1.0 : 1.0) * (0.01 + 10.0 * trn_rng_uniform(&rng));
                for (int r = 0; r < 4; ++r)
                    for (int k = 0; k < 3; ++k)
                        g.pi[j][3 * r + k] *= D[r] * scale;
            }
            ck_assert_int_eq(trn_model_distances(&g, NPTS, s.t, 6, e1, 6, t1, (size_t)ntri), TRN_OK);
            for (int k = 0; k < 6 * NPTS; ++k)
                ck_assert_double_eq_tol(fabs(e1[k]), fabs(e0[k]), 1e-9 * (1.0 + fabs(e0[k])));
            for (int k = 0; k < ntri * NPTS; ++k)
                ck_assert_double_eq_tol(fabs(t1[k]), fabs(t0[k]), 1e-9 * (1.0 + fabs(t0[k])));
            if (!sign) /* positive factors keep the signs too */
                for (int k = 0; k < 6 * NPTS; ++k)
                    ck_assert_double_eq_tol(e1[k], e0[k], 1e-9 * (1.0 + fabs(e0[k])));
        }
    }
}
END_TEST

/* ---------------------------------------------------------------- minimal form */

START_TEST(test_minimal_form)
{
    const int collinear = _i;
    trn_rng rng;
    trn_rng_seed(&rng, 2000 + (uint64_t)collinear);
    for (uint64_t seed = 0; seed < 30; ++seed) {
        scene s;
        trn_model m, n, back, rebuilt;
        make_scene(collinear, seed, &s);
        make_model(&s, &m);
        int chart[3];
        double q;
        ck_assert_int_eq(trn_model_best_chart(&m, chart, &q), TRN_OK);
        ck_assert_double_ge(q, TRN_CHART_MIN_QUALITY);
        ck_assert_int_eq(trn_model_normal_form(&m, chart, &n), TRN_OK);
        /* Eq. 8 / Eq. 14 hold exactly in the chart column */
        const double *p1 = n.pi[0], *p2 = n.pi[1], *p3 = n.pi[2];
        const int c1 = chart[0], c2 = chart[1], c3 = chart[2];
        if (!collinear) {
            ck_assert_double_eq(p1[3 + c1], 0.0);                  /* pi21 = 0 */
            ck_assert_double_eq(p2[6 + c2], 0.0);                  /* pi32 = 0 */
            ck_assert_double_eq(p3[c3], 0.0);                      /* pi13 = 0 */
            ck_assert_double_eq(p1[6 + c1], p1[9 + c1]);           /* pi31 = pi41 */
            ck_assert_double_eq(p2[c2], p2[9 + c2]);               /* pi12 = pi42 */
            ck_assert_double_eq(p3[3 + c3], p3[9 + c3]);           /* pi23 = pi43 */
        } else {
            ck_assert_double_eq(p1[3 + c1], 0.0);                  /* pi21 = 0 */
            ck_assert_double_eq(p1[6 + c1], 0.0);                  /* pi31 = 0 */
            ck_assert_double_eq(p2[c2], 0.0);                      /* pi12 = 0 */
            ck_assert_double_eq(p2[9 + c2], 0.0);                  /* pi42 = 0 */
            for (int k = 0; k < 3; ++k)                            /* omega3 = pi33 = pi43 */
                ck_assert_double_eq(p3[3 + k] - p3[k], p3[6 + c3]);
            ck_assert_double_eq(p3[6 + c3], p3[9 + c3]);
        }
        /* the camera geometry is unchanged */
        double Pm[36], Pn[36];
        ck_assert_int_eq(trn_model_cameras(&m, Pm), TRN_OK);
        ck_assert_int_eq(trn_model_cameras(&n, Pn), TRN_OK);
        for (int j = 0; j < 3; ++j)
            ck_assert_double_ge(same_up_to_scale(Pm + 12 * j, Pn + 12 * j, 12), 1.0 - 1e-12);
        double noisy[6 * NPTS];
        for (int k = 0; k < 6 * NPTS; ++k)
            noisy[k] = s.t[k] + trn_rng_normal(&rng);
        const int ntri = trn_model_trinocular_count(&m);
        double e0[6 * NPTS], e1[6 * NPTS], t1[6 * NPTS], t2[6 * NPTS];
        ck_assert_int_eq(trn_model_distances(&m, NPTS, noisy, 6, e0, 6, NULL, 0), TRN_OK);
        ck_assert_int_eq(trn_model_distances(&n, NPTS, noisy, 6, e1, 6, t1, (size_t)ntri), TRN_OK);
        for (int k = 0; k < 6 * NPTS; ++k)
            ck_assert_double_eq_tol(fabs(e1[k]), fabs(e0[k]), 1e-9);
        /* round trip through the parameter vector is exact */
        double params[27];
        ck_assert_int_eq(trn_param_count(TRN_PARAMS_MINIMAL, collinear), collinear ? 16 : 18);
        ck_assert_int_eq(trn_model_to_params(&m, TRN_PARAMS_MINIMAL, chart, params), TRN_OK);
        ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_MINIMAL, collinear, chart, params, n.H, &back), TRN_OK);
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 12; ++i)
                ck_assert_double_eq(back.pi[j][i], n.pi[j][i]);
        /* the normal form moved x0 (and x3): its trinocular distances are those of a
         * model built with x0 (x3) at the place it implies */
        double x0[4], x3[4];
        ck_assert_int_eq(trn_model_x0(&n, x0, x3), TRN_OK);
        trn_model_options o;
        trn_model_options_init(&o);
        o.x0 = x0;
        o.x3 = collinear ? x3 : NULL;
        o.collinear = collinear;
        ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &rebuilt), TRN_OK);
        ck_assert_int_eq(trn_model_distances(&rebuilt, NPTS, noisy, 6, NULL, 0, t2, (size_t)ntri), TRN_OK);
        for (int k = 0; k < ntri * NPTS; ++k)
            ck_assert_double_eq_tol(fabs(t2[k]), fabs(t1[k]), 1e-8 * (1.0 + fabs(t1[k])));
        /* full parameters: exact round trip too */
        ck_assert_int_eq(trn_param_count(TRN_PARAMS_FULL, collinear), 27);
        ck_assert_int_eq(trn_model_to_params(&m, TRN_PARAMS_FULL, NULL, params), TRN_OK);
        ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_FULL, collinear, NULL, params, m.H, &back), TRN_OK);
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 12; ++i)
                ck_assert_double_eq(back.pi[j][i], m.pi[j][i]);
    }
}
END_TEST

START_TEST(test_chart_block_balance)
{
    /* The quality includes the balance of the normal form's blocks: shrinking camera 1's
     * free entries by eps leaves the model in normal form for the same chart (the systems
     * of Eq. 35 are untouched) but its block tends to rank 1, the balance like eps^2
     * (det ~ eps^2, the Frobenius norm held by the chart column). */
    const int collinear = _i;
    scene s;
    trn_model m, n, shrunk, out;
    make_scene(collinear, 3, &s);
    /* in a frame of unit image scale (pixels make every block badly balanced) */
    double Pn[36];
    for (int i = 0; i < 36; ++i)
        Pn[i] = (i % 12) < 8 ? s.P[i] / 500.0 : s.P[i];
    trn_model_options mo;
    trn_model_options_init(&mo);
    mo.collinear = collinear;
    ck_assert_int_eq(trn_model_from_cameras(Pn, &mo, &m), TRN_OK);
    int chart[3];
    double q, qs, params[18];
    ck_assert_int_eq(trn_model_best_chart(&m, chart, &q), TRN_OK);
    ck_assert_int_eq(trn_model_normal_form(&m, chart, &n), TRN_OK);
    ck_assert_int_eq(trn_model_chart_quality(&n, chart, &q), TRN_OK);
    ck_assert_double_gt(q, 1e-2); /* measured 0.07 / 0.29 */
    const double eps[2] = {1e-3, 1e-6};
    for (int e = 0; e < 2; ++e) {
        ck_assert_int_eq(trn_model_to_params(&n, TRN_PARAMS_MINIMAL, chart, params), TRN_OK);
        for (int k = 0; k < 6; ++k) /* camera 1's free entries */
            params[k] *= eps[e];
        ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_MINIMAL, collinear, chart, params, n.H, &shrunk), TRN_OK);
        ck_assert_int_eq(trn_model_chart_quality(&shrunk, chart, &qs), TRN_OK);
        ck_assert_msg(qs < 10.0 * eps[e] * eps[e], "eps %g: quality %g (unshrunk %g)", eps[e], qs, q);
        /* eps = 1e-3: still a normal form (quality ~1e-6 >= 1e-9); eps = 1e-6: refused */
        ck_assert_int_eq(trn_model_normal_form(&shrunk, chart, &out), (e == 0 ? TRN_OK : TRN_ERR_DEGENERATE));
    }
}
END_TEST

START_TEST(test_chart_degeneracies)
{
    scene s;
    trn_model m, bad, out;
    make_scene(0, 5, &s);
    make_model(&s, &m);
    /* a chart whose column has pi41 = 0 cannot carry the normal form */
    bad = m;
    bad.pi[0][9 + 1] = 0.0; /* pi41^2 */
    const int chart[3] = {1, 2, 2};
    double q = -1.0;
    ck_assert_int_eq(trn_model_chart_quality(&bad, chart, &q), TRN_OK);
    ck_assert_double_eq(q, 0.0);
    out.pi[0][0] = SENTINEL;
    ck_assert_int_eq(trn_model_normal_form(&bad, chart, &out), TRN_ERR_DEGENERATE);
    ck_assert_double_eq(out.pi[0][0], SENTINEL);
    int best[3];
    ck_assert_int_eq(trn_model_best_chart(&bad, best, &q), TRN_OK);
    ck_assert_int_ne(best[0], 1);
    /* pi12 = 2 pi42 and pi13 = 2 pi43: the first system of Eq. 35 is singular in every chart */
    bad = m;
    for (int k = 0; k < 3; ++k) {
        bad.pi[1][k] = 2.0 * bad.pi[1][9 + k];
        bad.pi[2][k] = 2.0 * bad.pi[2][9 + k];
    }
    ck_assert_int_eq(trn_model_best_chart(&bad, best, &q), TRN_ERR_DEGENERATE);
    ck_assert_double_lt(q, 1e-12);
    double params[18];
    ck_assert_int_eq(trn_model_to_params(&bad, TRN_PARAMS_MINIMAL, best, params), TRN_ERR_DEGENERATE);
    const int badchart[3] = {0, 3, 0};
    ck_assert_int_eq(trn_model_chart_quality(&m, badchart, &q), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_model_normal_form(&m, badchart, &out), TRN_ERR_INVALID_ARGUMENT);
}
END_TEST

START_TEST(test_general_configuration)
{
    scene s;
    trn_model m;
    make_scene(0, 3, &s);
    make_model(&s, &m);
    int general = -1;
    double margin = -1.0;
    ck_assert_int_eq(trn_model_general_configuration(&m, 1e-9, &general, &margin), TRN_OK);
    ck_assert_int_eq(general, 1);
    ck_assert_double_gt(margin, 1e-9);
    /* make basis point 1 of camera 2 correspond to basis point 1 of camera 1:
     * Pi_2 e_1 = x1 + 0.7 Pi_1 e_1 + g x2 with its x2-coordinate zero (row 2 of Pi_2 unused) */
    double y[4];
    for (int i = 0; i < 4; ++i)
        y[i] = 0.7 * m.pi[0][3 * i];
    y[0] += 1.0;
    y[1] = 0.0;
    for (int i = 0; i < 4; ++i)
        m.pi[1][3 * i] = y[i];
    ck_assert_int_eq(trn_model_general_configuration(&m, 1e-9, &general, &margin), TRN_OK);
    ck_assert_int_eq(general, 0);
    ck_assert_double_lt(margin, 1e-12);
}
END_TEST

/* ---------------------------------------------------------------- bad input */

START_TEST(test_bad_cameras)
{
    scene s;
    trn_model m;
    make_scene(0, 1, &s);
    trn_model_options o;
    trn_model_options_init(&o);
    m.collinear = -7;
    double P[36];
    /* NULL, NaN, Inf */
    ck_assert_int_eq(trn_model_from_cameras(NULL, NULL, &m), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_model_from_cameras(s.P, NULL, NULL), TRN_ERR_NULL_POINTER);
    memcpy(P, s.P, sizeof P);
    P[17] = NAN;
    ck_assert_int_eq(trn_model_from_cameras(P, NULL, &m), TRN_ERR_NONFINITE);
    P[17] = INFINITY;
    ck_assert_int_eq(trn_model_from_cameras(P, NULL, &m), TRN_ERR_NONFINITE);
    /* coincident pinholes: camera 2 = 3 x camera 1 rotated in the image */
    memcpy(P, s.P, sizeof P);
    for (int i = 0; i < 12; ++i)
        P[12 + i] = 3.0 * s.P[i] + (i < 4 ? s.P[8 + i] : 0.0);
    ck_assert_int_eq(trn_model_from_cameras(P, NULL, &m), TRN_ERR_DEGENERATE);
    /* a rank-2 camera: third row = first + second */
    memcpy(P, s.P, sizeof P);
    for (int k = 0; k < 4; ++k)
        P[24 + 8 + k] = P[24 + k] + P[24 + 4 + k];
    ck_assert_int_eq(trn_model_from_cameras(P, NULL, &m), TRN_ERR_DEGENERATE);
    /* a zero camera */
    memcpy(P, s.P, sizeof P);
    memset(P + 12, 0, 12 * sizeof(double));
    ck_assert_int_eq(trn_model_from_cameras(P, NULL, &m), TRN_ERR_DEGENERATE);
    /* collinear pinholes declared non-collinear */
    scene sc;
    make_scene(1, 1, &sc);
    o.collinear = 0;
    ck_assert_int_eq(trn_model_from_cameras(sc.P, &o, &m), TRN_ERR_DEGENERATE);
    /* bad options */
    trn_model_options_init(&o);
    o.collinear = 2;
    ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &m), TRN_ERR_INVALID_ARGUMENT);
    trn_model_options_init(&o);
    o.collinear_tol = -1.0;
    ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &m), TRN_ERR_INVALID_ARGUMENT);
    const double zero4[4] = {0, 0, 0, 0}, nan4[4] = {NAN, 0, 0, 1};
    trn_model_options_init(&o);
    o.x0 = zero4;
    ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &m), TRN_ERR_INVALID_ARGUMENT);
    o.x0 = nan4;
    ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &m), TRN_ERR_NONFINITE);
    /* x0 on the trifocal plane: a pinhole */
    double c1[4];
    pinhole(s.P, c1);
    o.x0 = c1;
    ck_assert_int_eq(trn_model_from_cameras(s.P, &o, &m), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(m.collinear, -7); /* nothing written */
}
END_TEST

START_TEST(test_bad_queries)
{
    scene s;
    trn_model m;
    make_scene(0, 2, &s);
    make_model(&s, &m);
    double F[9], l[3], out[36], d = SENTINEL;
    const double u3[3] = {1, 2, 1};
    ck_assert_int_eq(trn_model_fundamental(&m, 1, 1, F), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_model_fundamental(&m, 0, 2, F), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_model_fundamental(&m, 1, 4, F), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_model_fundamental(NULL, 1, 2, F), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_model_epipolar_line(&m, 2, 2, u3, l), TRN_ERR_INVALID_ARGUMENT);
    const double unan[3] = {NAN, 1, 1};
    ck_assert_int_eq(trn_model_epipolar_line(&m, 1, 2, unan, l), TRN_ERR_NONFINITE);
    /* distances: strides, NaN, NULL */
    double epi[6], tri[3];
    ck_assert_int_eq(trn_model_distances(&m, 1, s.t, 5, epi, 6, tri, 3), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_model_distances(&m, 1, s.t, 6, epi, 5, tri, 3), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_model_distances(&m, 1, s.t, 6, epi, 6, tri, 2), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_model_distances(&m, 1, NULL, 6, epi, 6, tri, 3), TRN_ERR_NULL_POINTER);
    double t[6];
    memcpy(t, s.t, sizeof t);
    t[3] = INFINITY;
    epi[0] = SENTINEL;
    ck_assert_int_eq(trn_model_distances(&m, 1, t, 6, epi, 6, tri, 3), TRN_ERR_NONFINITE);
    ck_assert_double_eq(epi[0], SENTINEL);
    /* finite input that overflows: RANGE, not NONFINITE */
    for (int i = 0; i < 6; ++i)
        t[i] = 1e300;
    ck_assert_int_eq(trn_model_distances(&m, 1, t, 6, epi, 6, NULL, 3), TRN_ERR_RANGE);
    ck_assert_int_eq(trn_model_distances(&m, 1, t, 6, NULL, 6, tri, 3), TRN_ERR_RANGE);
    ck_assert_int_eq(trn_model_distances(&m, 0, s.t, 6, epi, 6, tri, 3), TRN_OK);
    /* point-line distance: a point at infinity, a line at infinity */
    const double pinf[3] = {1, 2, 0}, linf[3] = {0, 0, 1}, line[3] = {1, 1, 1};
    ck_assert_int_eq(trn_point_line_distance(pinf, line, &d), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_point_line_distance(u3, linf, &d), TRN_ERR_DEGENERATE);
    ck_assert_double_eq(d, SENTINEL);
    ck_assert_int_eq(trn_point_line_distance(u3, line, &d), TRN_OK);
    ck_assert_double_eq_tol(d, 4.0 / sqrt(2.0), 1e-15);
    /* convergence */
    trn_convergence c;
    const double u9[9] = {1, 2, 1, 3, 4, 1, NAN, 6, 1};
    ck_assert_int_eq(trn_model_converges(&m, u9, 1e-9, &c), TRN_ERR_NONFINITE);
    const double z9[9] = {0, 0, 0, 3, 4, 1, 5, 6, 1};
    ck_assert_int_eq(trn_model_converges(&m, z9, 1e-9, &c), TRN_ERR_DEGENERATE);
    ck_assert_int_eq(trn_model_converges(&m, z9 + 0, -1.0, &c), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_model_converges(&m, z9, 1e-9, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_str_eq(trn_convergence_string(9), "unknown");
    /* parameters */
    double params[27];
    ck_assert_int_eq(trn_param_count(5, 0), -1);
    ck_assert_int_eq(trn_model_to_params(&m, 5, NULL, params), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_model_to_params(&m, TRN_PARAMS_MINIMAL, NULL, params), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_FULL, 2, NULL, params, NULL, &m), TRN_ERR_INVALID_ARGUMENT);
    params[0] = NAN;
    ck_assert_int_eq(trn_model_from_params(TRN_PARAMS_FULL, 0, NULL, params, NULL, &m), TRN_ERR_NONFINITE);
    /* a model holding NaN */
    trn_model nanm = m;
    nanm.pi[1][4] = NAN;
    ck_assert_int_eq(trn_model_cameras(&nanm, out), TRN_ERR_NONFINITE);
    int chart[3];
    double q;
    ck_assert_int_eq(trn_model_best_chart(&nanm, chart, &q), TRN_ERR_NONFINITE);
}
END_TEST

/* ---------------------------------------------------------------- synthetic scenes */

START_TEST(test_scene_generator)
{
    scene a, b;
    make_scene(0, 42, &a);
    make_scene(0, 42, &b);
    ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0);
    /* projections are the triplets, inside a 500 px image */
    for (int k = 0; k < NPTS; ++k)
        for (int j = 0; j < 3; ++j) {
            double uv[2];
            project(a.P + 12 * j, a.X + 4 * k, uv);
            ck_assert_double_eq_tol(uv[0], a.t[6 * k + 2 * j], 1e-9);
            ck_assert_double_eq_tol(uv[1], a.t[6 * k + 2 * j + 1], 1e-9);
            ck_assert(uv[0] > 0 && uv[0] < 500 && uv[1] > 0 && uv[1] < 500);
        }
    /* a slab keeps the points near the trifocal plane */
    trn_scene_options o;
    trn_scene_options_init(&o);
    o.slab = 0.01;
    ck_assert_int_eq(trn_scene_generate(&o, 3, NPTS, a.P, a.X, a.t), TRN_OK);
    double c[3][4], tau[4];
    for (int j = 0; j < 3; ++j)
        pinhole(a.P + 12 * j, c[j]);
    tu_plane3(c[0], c[1], c[2], tau);
    const double nn = sqrt(tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2]);
    for (int k = 0; k < NPTS; ++k)
        ck_assert_double_le(fabs(tu_dot(tau, a.X + 4 * k, 4)) / nn, 0.01 + 1e-9);
    /* noise: same cameras and points, perturbed images */
    trn_scene_options_init(&o);
    o.noise = 1.0;
    ck_assert_int_eq(trn_scene_generate(&o, 42, NPTS, b.P, b.X, b.t), TRN_OK);
    make_scene(0, 42, &a);
    ck_assert_int_eq(memcmp(a.P, b.P, sizeof a.P), 0);
    double rms = 0.0;
    for (int k = 0; k < 6 * NPTS; ++k)
        rms += (a.t[k] - b.t[k]) * (a.t[k] - b.t[k]);
    rms = sqrt(rms / (6 * NPTS));
    ck_assert_double_gt(rms, 0.5);
    ck_assert_double_lt(rms, 1.5);
    /* bad options */
    trn_scene_options_init(&o);
    o.radius = 20.0;
    ck_assert_int_eq(trn_scene_generate(&o, 1, NPTS, a.P, a.X, a.t), TRN_ERR_INVALID_ARGUMENT);
    trn_scene_options_init(&o);
    o.collinear = 1;
    o.slab = 0.1;
    ck_assert_int_eq(trn_scene_generate(&o, 1, NPTS, a.P, a.X, a.t), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_scene_generate(NULL, 1, 0, a.P, a.X, a.t), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_scene_generate(NULL, 1, 1, NULL, a.X, a.t), TRN_ERR_NULL_POINTER);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("model");
    TCase *t = tcase_create("model");
    tcase_set_timeout(t, 60);
    tcase_add_loop_test(t, test_noiseless_distances_vanish, 0, 2);
    tcase_add_loop_test(t, test_cameras_round_trip, 0, 2);
    tcase_add_loop_test(t, test_fundamental_matches_textbook, 0, 2);
    tcase_add_test(t, test_trifocal_plane_wrong_matches);
    tcase_add_test(t, test_baseline_plane_wrong_matches);
    tcase_add_loop_test(t, test_gauge_and_scale_invariance, 0, 2);
    tcase_add_loop_test(t, test_minimal_form, 0, 2);
    tcase_add_loop_test(t, test_chart_block_balance, 0, 2);
    tcase_add_test(t, test_chart_degeneracies);
    tcase_add_test(t, test_general_configuration);
    tcase_add_test(t, test_bad_cameras);
    tcase_add_test(t, test_bad_queries);
    tcase_add_test(t, test_scene_generator);
    suite_add_tcase(s, t);
    return tu_run(s);
}
