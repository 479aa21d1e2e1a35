#define _POSIX_C_SOURCE 200809L /* setenv */
/* Network calibration (CDKS): two-view geometry, the 4-vector parameterisation of a
 * triplet (Eq. 2, 3, 9), the homography between triplets (Eq. 5) and the loop
 * constraints (Eq. 7-8). Oracles: the bilinear-determinant formula of F (independent of
 * the eight-point algorithm), projections of known 3D points, finite differences. */
#include "test_util.h"
#include "trinocular.h"
#include "trn_config.h"
#include "network/internal.h"
#include "common/linalg.h"
#include "common/blas_threads.h"

#include <check.h>
#include <lapacke.h>
#undef I /* complex.h's, through lapacke.h: the tests name a matrix I */
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A ring of m cameras around the origin looking at it, f = 800 px, 720 x 576, placed in
 * a random projective frame (so that nothing depends on a Euclidean one). */
static void ring_cameras(trn_rng *rng, int m, double *P)
{
    double G[16];
    tu_random_homography(rng, G);
    for (int v = 0; v < m; ++v) {
        const double a = 6.283185307179586 * v / m;
        const double C[3] = {4.0 * cos(a), 4.0 * sin(a), 0.3 * sin(3.0 * a)};
        double z[3] = {-C[0], -C[1], -C[2]}, x[3], y[3];
        const double nz = tu_norm(z, 3);
        for (int i = 0; i < 3; ++i)
            z[i] /= nz;
        x[0] = z[1], x[1] = -z[0], x[2] = 0.0; /* up x z with up = (0, 0, 1) */
        const double nx = tu_norm(x, 3);
        for (int i = 0; i < 3; ++i)
            x[i] /= nx;
        y[0] = z[1] * x[2] - z[2] * x[1];
        y[1] = z[2] * x[0] - z[0] * x[2];
        y[2] = z[0] * x[1] - z[1] * x[0];
        const double *R[3] = {x, y, z};
        const double K[9] = {800, 0, 360, 0, 800, 288, 0, 0, 1};
        double Rt[12];
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                Rt[4 * r + c] = R[r][c];
            Rt[4 * r + 3] = -tu_dot(R[r], C, 3);
        }
        double KRt[12] = {0}, out[12] = {0};
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                for (int k = 0; k < 3; ++k)
                    KRt[4 * r + c] += K[3 * r + k] * Rt[4 * k + c];
        /* P G^{-1} in the new frame: points X' = G X; use P' = P G^{-1}. Simpler: points are
         * drawn in the Euclidean frame and mapped, cameras multiplied by the inverse. */
        double Gi[16];
        /* invert G by Gauss-Jordan (4x4) */
        double A[32];
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 8; ++c)
                A[8 * r + c] = c < 4 ? G[4 * r + c] : (c - 4 == r);
        for (int c = 0; c < 4; ++c) {
            int piv = c;
            for (int r = c + 1; r < 4; ++r)
                if (fabs(A[8 * r + c]) > fabs(A[8 * piv + c]))
                    piv = r;
            for (int k = 0; k < 8; ++k) {
                const double t = A[8 * c + k];
                A[8 * c + k] = A[8 * piv + k];
                A[8 * piv + k] = t;
            }
            const double d = A[8 * c + c];
            for (int k = 0; k < 8; ++k)
                A[8 * c + k] /= d;
            for (int r = 0; r < 4; ++r)
                if (r != c) {
                    const double f = A[8 * r + c];
                    for (int k = 0; k < 8; ++k)
                        A[8 * r + k] -= f * A[8 * c + k];
                }
        }
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                Gi[4 * r + c] = A[8 * r + 4 + c];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                for (int k = 0; k < 4; ++k)
                    out[4 * r + c] += KRt[4 * r + k] * Gi[4 * k + c];
        memcpy(P + 12 * v, out, sizeof out);
        (void)G;
    }
    /* remember G for the points: store it after the cameras */
    memcpy(P + 12 * m, G, sizeof G);
}

/* n random points in the unit ball, mapped into the cameras' frame by G. */
static void ring_points(trn_rng *rng, const double G[16], int n, double *X)
{
    for (int p = 0; p < n; ++p) {
        double e[4];
        do
            tu_random(rng, e, 3);
        while (tu_norm(e, 3) > 1.5);
        e[3] = 1.0;
        tu_apply4(G, e, X + 4 * p);
    }
}

static void project(const double *P, const double *X, double *x)
{
    double y[3];
    for (int r = 0; r < 3; ++r)
        y[r] = tu_dot(P + 4 * r, X, 4);
    x[0] = y[0] / y[2];
    x[1] = y[1] / y[2];
}

static double sine_between(const double *a, const double *b, int n)
{
    const double c = tu_abs_cos(a, b, n);
    return sqrt(fmax(0.0, 1.0 - c * c));
}

/* min over the sign of ‖a/‖a‖ -+ b/‖b‖‖: the distance of two directions, accurate to
 * rounding (the sine above bottoms out at 1e-8). */
static double direction_distance(const double *a, const double *b, int n)
{
    const double na = tu_norm(a, n), nb = tu_norm(b, n);
    double dm = 0.0, dp = 0.0;
    for (int i = 0; i < n; ++i) {
        dm += (a[i] / na - b[i] / nb) * (a[i] / na - b[i] / nb);
        dp += (a[i] / na + b[i] / nb) * (a[i] / na + b[i] / nb);
    }
    return sqrt(fmin(dm, dp));
}

static double epipolar(const double F[9], const double *xa, const double *xb)
{
    const double a[3] = {xa[0], xa[1], 1}, b[3] = {xb[0], xb[1], 1};
    double Fb[3];
    for (int r = 0; r < 3; ++r)
        Fb[r] = tu_dot(F + 3 * r, b, 3);
    return tu_dot(a, Fb, 3);
}

/* ---------------------------------------------------------------- two views */

START_TEST(test_eight_point_noiseless)
{
    trn_rng rng;
    trn_rng_seed(&rng, 201);
    enum { M = 6, N = 40 };
    double P[12 * M + 16], X[4 * N], xa[2 * N], xb[2 * N];
    ring_cameras(&rng, M, P);
    ring_points(&rng, P + 12 * M, N, X);
    for (int p = 0; p < N; ++p) {
        project(P, X + 4 * p, xa + 2 * p);
        project(P + 12, X + 4 * p, xb + 2 * p);
    }
    double F[9], Fref[9], d[N];
    ck_assert_int_eq(trn_fundamental_8point(N, xa, 2, xb, 2, F), TRN_OK);
    tu_fundamental_from_cameras(P, P + 12, Fref);
    for (int p = 0; p < N; ++p)
        ck_assert_double_le(fabs(epipolar(Fref, xa + 2 * p, xb + 2 * p)), 1e-9 * tu_norm(Fref, 9) * 1e6);
    ck_assert_double_le(sine_between(F, Fref, 9), 1e-9);
    ck_assert_double_eq_tol(tu_norm(F, 9), 1.0, 1e-14);
    ck_assert_int_eq(trn_sampson_distances(F, N, xa, 2, xb, 2, d), TRN_OK);
    for (int p = 0; p < N; ++p)
        ck_assert_double_le(fabs(d[p]), 1e-7);
    double eab[3], eba[3];
    ck_assert_int_eq(trn_fundamental_epipoles(F, eab, eba), TRN_OK);
    double Fe[3], eF[3];
    for (int r = 0; r < 3; ++r) {
        Fe[r] = tu_dot(F + 3 * r, eab, 3);
        eF[r] = F[r] * eba[0] + F[3 + r] * eba[1] + F[6 + r] * eba[2];
    }
    ck_assert_double_le(tu_norm(Fe, 3), 1e-12);
    ck_assert_double_le(tu_norm(eF, 3), 1e-12);
    /* e^{a,b} is the image in view b of the centre of camera a */
    double s[3], vt[16];
    (void)s;
    (void)vt;
    double Ca[4];
    { /* centre of P_a: the 4 signed 3x3 minors */
        for (int c = 0; c < 4; ++c) {
            double m3[9];
            int k = 0;
            for (int r = 0; r < 3; ++r)
                for (int cc = 0; cc < 4; ++cc)
                    if (cc != c)
                        m3[k++] = P[4 * r + cc];
            Ca[c] = ((c % 2) ? -1.0 : 1.0) * tu_det3(m3);
        }
    }
    double img[3];
    for (int r = 0; r < 3; ++r)
        img[r] = tu_dot(P + 12 + 4 * r, Ca, 4);
    ck_assert_double_le(sine_between(img, eab, 3), 1e-9);
}
END_TEST

/* RANSAC + Sampson LM on two views with 20% outliers and 0.5 px noise. */
START_TEST(test_fundamental_robust)
{
    trn_rng rng;
    trn_rng_seed(&rng, 216);
    enum { M = 6, N = 300 };
    double P[12 * M + 16], X[4 * N], xa[2 * N], xb[2 * N];
    unsigned char outlier[N], in[N];
    ring_cameras(&rng, M, P);
    ring_points(&rng, P + 12 * M, N, X);
    for (int p = 0; p < N; ++p) {
        project(P, X + 4 * p, xa + 2 * p);
        project(P + 12, X + 4 * p, xb + 2 * p);
        outlier[p] = p % 5 == 0;
        for (int c = 0; c < 2; ++c) {
            xa[2 * p + c] += 0.5 * trn_rng_normal(&rng);
            xb[2 * p + c] += outlier[p] ? 80.0 * trn_rng_normal(&rng) : 0.5 * trn_rng_normal(&rng);
        }
    }
    trn_fundamental_options o;
    trn_fundamental_options_init(&o);
    double F[9], F8[9], rms = -1.0, Ftrue[9];
    size_t count = 0;
    ck_assert_int_eq(trn_fundamental_estimate(N, xa, 2, xb, 2, &o, F, in, &count, &rms), TRN_OK);
    int missed = 0, kept = 0;
    for (int p = 0; p < N; ++p) {
        missed += !outlier[p] && !in[p];
        kept += outlier[p] && in[p];
    }
    ck_assert_int_le(missed, N / 50);
    ck_assert_double_le(rms, 0.6);
    tu_fundamental_from_cameras(P, P + 12, Ftrue);
    /* an outlier is kept only when it happens to lie near its true epipolar line */
    ck_assert_int_le(kept, 10);
    for (int p = 0; p < N; ++p)
        if (outlier[p] && in[p]) {
            double dt;
            ck_assert_int_eq(trn_sampson_distances(Ftrue, 1, xa + 2 * p, 2, xb + 2 * p, 2, &dt), TRN_OK);
            ck_assert_double_le(fabs(dt), 3.0);
        }
    ck_assert_double_le(sine_between(F, Ftrue, 9), 2e-2);
    /* LM lowers the inliers' Sampson error below the eight-point fit's on the same inliers */
    double ia[2 * N], ib[2 * N], d[N];
    size_t k = 0;
    for (int p = 0; p < N; ++p)
        if (in[p]) {
            memcpy(ia + 2 * k, xa + 2 * p, 2 * sizeof(double));
            memcpy(ib + 2 * k, xb + 2 * p, 2 * sizeof(double));
            ++k;
        }
    ck_assert_int_eq(trn_fundamental_8point(k, ia, 2, ib, 2, F8), TRN_OK);
    double s8 = 0.0, sl = 0.0;
    ck_assert_int_eq(trn_sampson_distances(F8, k, ia, 2, ib, 2, d), TRN_OK);
    for (size_t p = 0; p < k; ++p)
        s8 += d[p] * d[p];
    ck_assert_int_eq(trn_sampson_distances(F, k, ia, 2, ib, 2, d), TRN_OK);
    for (size_t p = 0; p < k; ++p)
        sl += d[p] * d[p];
    ck_assert_double_le(sl, s8);
    ck_assert_double_eq_tol(sqrt(sl / (double)k), rms, 1e-12);
    /* rank 2, unit norm */
    double e1[3], e2[3];
    ck_assert_int_eq(trn_fundamental_epipoles(F, e1, e2), TRN_OK);
    ck_assert_double_eq_tol(tu_norm(F, 9), 1.0, 1e-12);
    /* GRIC: the estimate scores better than a perturbed matrix, and than its outlier-blind fit */
    double g_est, g_bad, Fb[9];
    memcpy(Fb, F, sizeof Fb);
    Fb[4] += 0.01;
    ck_assert_int_eq(trn_fundamental_gric(F, N, xa, 2, xb, 2, 0.5, &g_est), TRN_OK);
    ck_assert_int_eq(trn_fundamental_gric(Fb, N, xa, 2, xb, 2, 0.5, &g_bad), TRN_OK);
    ck_assert_double_lt(g_est, g_bad);
    ck_assert_int_eq(trn_fundamental_8point(N, xa, 2, xb, 2, F8), TRN_OK);
    ck_assert_int_eq(trn_fundamental_gric(F8, N, xa, 2, xb, 2, 0.5, &g_bad), TRN_OK);
    ck_assert_double_lt(g_est, g_bad);
    /* bad input */
    trn_fundamental_options bad = o;
    bad.threshold = 0.0;
    ck_assert_int_eq(trn_fundamental_estimate(N, xa, 2, xb, 2, &bad, F, NULL, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.confidence = 1.0;
    ck_assert_int_eq(trn_fundamental_estimate(N, xa, 2, xb, 2, &bad, F, NULL, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_fundamental_estimate(7, xa, 2, xb, 2, &o, F, NULL, NULL, NULL), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_fundamental_estimate(N, xa, 1, xb, 2, &o, F, NULL, NULL, NULL), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_fundamental_gric(F, N, xa, 2, xb, 2, 0.0, &g_est), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_fundamental_gric(F, 0, xa, 2, xb, 2, 0.5, &g_est), TRN_ERR_INVALID_ARGUMENT);
    xa[7] = NAN;
    ck_assert_int_eq(trn_fundamental_estimate(N, xa, 2, xb, 2, &o, F, NULL, NULL, NULL), TRN_ERR_NONFINITE);
}
END_TEST

START_TEST(test_two_view_bad_input)
{
    double x[16] = {0}, F[9], d[8];
    ck_assert_int_eq(trn_fundamental_8point(8, NULL, 2, x, 2, F), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_fundamental_8point(8, x, 1, x, 2, F), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_fundamental_8point(7, x, 2, x, 2, F), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_fundamental_8point(8, x, 2, x, 2, F), TRN_ERR_DEGENERATE); /* all equal */
    x[3] = NAN;
    ck_assert_int_eq(trn_fundamental_8point(8, x, 2, x, 2, F), TRN_ERR_NONFINITE);
    const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double e1[3], e2[3];
    ck_assert_int_eq(trn_fundamental_epipoles(I, e1, e2), TRN_ERR_DEGENERATE);
    const double Z[9] = {0};
    ck_assert_int_eq(trn_fundamental_epipoles(Z, e1, e2), TRN_ERR_ZERO_VECTOR);
    ck_assert_int_eq(trn_fundamental_epipoles(NULL, e1, e2), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_sampson_distances(I, 8, x, 2, x, 2, d), TRN_ERR_NONFINITE);
}
END_TEST

/* ---------------------------------------------------------------- triplets */

typedef struct ring {
    int m, n;
    double *P, *X, *x; /* cameras m x 12 (+ G), points n x 4, images n x m x 2 */
} ring;

static ring ring_make(uint64_t seed, int m, int n)
{
    ring r = {m, n, malloc((12 * (size_t)m + 16) * sizeof(double)), malloc(4 * (size_t)n * sizeof(double)),
              malloc(2 * (size_t)n * (size_t)m * sizeof(double))};
    trn_rng rng;
    trn_rng_seed(&rng, seed);
    ring_cameras(&rng, m, r.P);
    ring_points(&rng, r.P + 12 * m, n, r.X);
    for (int p = 0; p < n; ++p)
        for (int v = 0; v < m; ++v)
            project(r.P + 12 * v, r.X + 4 * p, r.x + 2 * ((size_t)p * m + v));
    return r;
}

static void ring_free(ring *r)
{
    free(r->P);
    free(r->X);
    free(r->x);
}

/* F^{ab} of the ring by the eight-point algorithm on all points. */
static void ring_f(const ring *r, int a, int b, double F[9])
{
    ck_assert_int_eq(trn_fundamental_8point((size_t)r->n, r->x + 2 * a, 2 * (size_t)r->m, r->x + 2 * b,
                                            2 * (size_t)r->m, F), TRN_OK);
}

/* Correspondences (x_i, x_j, x_k) of views i, j, k. */
static double *ring_corr(const ring *r, int i, int j, int k)
{
    double *c = malloc(6 * (size_t)r->n * sizeof(double));
    for (int p = 0; p < r->n; ++p) {
        const double *row = r->x + 2 * (size_t)p * r->m;
        c[6 * p] = row[2 * i], c[6 * p + 1] = row[2 * i + 1];
        c[6 * p + 2] = row[2 * j], c[6 * p + 3] = row[2 * j + 1];
        c[6 * p + 4] = row[2 * k], c[6 * p + 5] = row[2 * k + 1];
    }
    return c;
}

START_TEST(test_triplet_cameras_keep_fundamentals)
{
    ring r = ring_make(202, 6, 30);
    double Fij[9], Fik[9];
    ring_f(&r, 1, 0, Fij);
    ring_f(&r, 1, 2, Fik);
    trn_rng rng;
    trn_rng_seed(&rng, 203);
    for (int trial = 0; trial < 20; ++trial) {
        double g[4], P[36], F1[9], F2[9];
        tu_random(&rng, g, 4);
        ck_assert_int_eq(trn_triplet_cameras(Fij, Fik, g, P), TRN_OK);
        tu_fundamental_from_cameras(P, P + 12, F1);
        tu_fundamental_from_cameras(P, P + 24, F2);
        ck_assert_double_le(sine_between(F1, Fij, 9), 1e-10);
        ck_assert_double_le(sine_between(F2, Fik, 9), 1e-10);
    }
    ring_free(&r);
}
END_TEST

/* Noiseless correspondences of the true ring give one gamma that reproduces every
 * correspondence: the cameras of Eq. 3 are the true ones up to a homography. */
START_TEST(test_triplet_gamma_noiseless)
{
    ring r = ring_make(204, 6, 30);
    double Fij[9], Fik[9], g[4], rms = -1.0, P[36], T[27];
    ring_f(&r, 1, 0, Fij);
    ring_f(&r, 1, 2, Fik);
    double *c = ring_corr(&r, 1, 0, 2);
    ck_assert_int_eq(trn_triplet_gamma(Fij, Fik, (size_t)r.n, c, 6, g, &rms), TRN_OK);
    ck_assert_double_le(rms, 1e-10);
    ck_assert_int_eq(trn_triplet_cameras(Fij, Fik, g, P), TRN_OK);
    ck_assert_int_eq(trn_triplet_trifocal(Fij, Fik, g, T), TRN_OK);
    /* Triangulate each point from views i and k of the triplet (linear, 4x4 null vector by
     * cofactors of 3 of the 4 rows) and reproject into view j. */
    double worst = 0.0;
    for (int p = 0; p < r.n; ++p) {
        const double *q = c + 6 * p;
        double A[16];
        for (int k = 0; k < 4; ++k) {
            A[k] = q[0] * P[8 + k] - P[k];
            A[4 + k] = q[1] * P[8 + k] - P[4 + k];
            A[8 + k] = q[4] * P[24 + 8 + k] - P[24 + k];
            A[12 + k] = q[5] * P[24 + 8 + k] - P[24 + 4 + k];
        }
        double Xh[4];
        tu_plane3(A, A + 4, A + 8, Xh); /* the point on three of the planes */
        double xj[2];
        project(P + 12, Xh, xj);
        worst = fmax(worst, hypot(xj[0] - q[2], xj[1] - q[3]));
        /* Eq. 1 with the vertical lines through x_j and x_k */
        const double xi[3] = {q[0], q[1], 1}, lj[3] = {1, 0, -q[2]}, lk[3] = {0, 1, -q[5]};
        double s = 0.0;
        for (int t = 0; t < 3; ++t)
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    s += xi[t] * lj[a] * T[9 * t + 3 * a + b] * lk[b];
        ck_assert_double_le(fabs(s), 1e-9 * tu_norm(T, 27) * 400 * 400 * 400);
    }
    ck_assert_double_le(worst, 1e-6);
    free(c);
    ring_free(&r);
}
END_TEST

/* Eq. 5 re-derived: P_A^i H = P_B^{i} (B's j-role) and P_A^k H ≅ [I|0] = P_B^k. */
/* RANSAC on four correspondences: a quarter of wrong matches (view j moved 30 px) are
 * rejected and gamma equals the fit on the clean correspondences. */
START_TEST(test_triplet_gamma_ransac)
{
    ring r = ring_make(223, 6, 80);
    double Fij[9], Fik[9];
    ring_f(&r, 1, 0, Fij);
    ring_f(&r, 1, 2, Fik);
    double *c = ring_corr(&r, 1, 0, 2);
    trn_rng rng;
    trn_rng_seed(&rng, 224);
    unsigned char wrong[80], in[80];
    for (int p = 0; p < r.n; ++p) {
        for (int k = 0; k < 6; ++k)
            c[6 * p + k] += 0.3 * trn_rng_normal(&rng);
        wrong[p] = p % 4 == 1;
        if (wrong[p])
            c[6 * p + 2] += 30.0, c[6 * p + 3] -= 20.0;
    }
    double g[4], gc[4], rms = -1.0;
    size_t count = 0;
    ck_assert_int_eq(trn_triplet_gamma_ransac(Fij, Fik, (size_t)r.n, c, 6, 3.0, 0.999, 500, 1, g, in, &count, &rms),
                     TRN_OK);
    int lost = 0;
    for (int p = 0; p < r.n; ++p) {
        if (wrong[p])
            ck_assert_int_eq(in[p], 0);
        lost += !wrong[p] && !in[p];
    }
    ck_assert_int_le(lost, 3); /* a transfer distance combines three views' noise */
    ck_assert_uint_eq(count, 60 - (size_t)lost);
    ck_assert_double_le(rms, 1.5);
    /* gamma is the fit on its inliers, and close to the fit on the clean correspondences */
    double kept[6 * 80], clean[6 * 60];
    int k = 0, kc = 0;
    for (int p = 0; p < r.n; ++p) {
        if (in[p])
            memcpy(kept + 6 * k++, c + 6 * p, 6 * sizeof(double));
        if (!wrong[p])
            memcpy(clean + 6 * kc++, c + 6 * p, 6 * sizeof(double));
    }
    double gk[4];
    ck_assert_int_eq(trn_triplet_gamma_transfer(Fij, Fik, (size_t)k, kept, 6, gk, NULL), TRN_OK);
    ck_assert_int_eq(trn_triplet_gamma_transfer(Fij, Fik, 60, clean, 6, gc, NULL), TRN_OK);
    for (int a = 0; a < 4; ++a) {
        ck_assert_double_eq_tol(g[a], gk[a], 1e-12 * (1.0 + fabs(gk[a])));
        ck_assert_double_eq_tol(g[a], gc[a], 1e-2 * (1.0 + fabs(gc[a])));
    }
    ck_assert_int_eq(trn_triplet_gamma_ransac(Fij, Fik, 3, c, 6, 2.0, 0.999, 500, 1, g, NULL, NULL, NULL),
                     TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_triplet_gamma_ransac(Fij, Fik, 80, c, 6, 0.0, 0.999, 500, 1, g, NULL, NULL, NULL),
                     TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_triplet_gamma_ransac(Fij, Fik, 80, c, 6, 2.0, 1.0, 500, 1, g, NULL, NULL, NULL),
                     TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_triplet_gamma_ransac(Fij, Fik, 80, c, 5, 2.0, 0.9, 500, 1, g, NULL, NULL, NULL),
                     TRN_ERR_BAD_STRIDE);
    free(c);
    ring_free(&r);
}
END_TEST

START_TEST(test_triplet_homography)
{
    ring r = ring_make(205, 6, 30);
    /* A = (1, 0, 2), B = (2, 1, 3) share F^{12} */
    double F10[9], F12[9], F21[9], F23[9], gA[4], gB[4];
    ring_f(&r, 1, 0, F10);
    ring_f(&r, 1, 2, F12);
    ring_f(&r, 2, 1, F21);
    ring_f(&r, 2, 3, F23);
    /* the library's F^{21} must be the transpose of F^{12} up to scale */
    double t[9];
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            t[3 * a + b] = F12[3 * b + a];
    ck_assert_double_le(sine_between(t, F21, 9), 1e-9);
    double *cA = ring_corr(&r, 1, 0, 2), *cB = ring_corr(&r, 2, 1, 3);
    /* use F^{21} = (F^{12})^T exactly so that the epipoles are shared bit for bit */
    ck_assert_int_eq(trn_triplet_gamma(F10, F12, (size_t)r.n, cA, 6, gA, NULL), TRN_OK);
    ck_assert_int_eq(trn_triplet_gamma(t, F23, (size_t)r.n, cB, 6, gB, NULL), TRN_OK);
    double PA[36], PB[36], H[16], dH[64];
    ck_assert_int_eq(trn_triplet_cameras(F10, F12, gA, PA), TRN_OK);
    ck_assert_int_eq(trn_triplet_cameras(t, F23, gB, PB), TRN_OK);
    ck_assert_int_eq(trn_triplet_homography(F12, gB, H, dH), TRN_OK);
    double Q1[12] = {0}, Q2[12] = {0};
    for (int rr = 0; rr < 3; ++rr)
        for (int cc = 0; cc < 4; ++cc)
            for (int k = 0; k < 4; ++k) {
                Q1[4 * rr + cc] += PA[4 * rr + k] * H[4 * k + cc];      /* view 1 */
                Q2[4 * rr + cc] += PA[24 + 4 * rr + k] * H[4 * k + cc]; /* view 2 */
            }
    /* F's from the eight-point fit of pixel data: 1.5e-8 seen with other LAPACK kernels */
    ck_assert_double_le(sine_between(Q1, PB + 12, 12), 1e-7);
    ck_assert_double_le(sine_between(Q2, PB, 12), 1e-7);
    /* affine in gamma_B: H(g) = H(0) + sum g_a dH_a */
    const double zero[4] = {0};
    double H0[16];
    ck_assert_int_eq(trn_triplet_homography(F12, zero, H0, NULL), TRN_OK);
    for (int i = 0; i < 16; ++i) {
        double h = H0[i];
        for (int a = 0; a < 4; ++a)
            h += gB[a] * dH[16 * a + i];
        ck_assert_double_eq_tol(h, H[i], 1e-13 * tu_norm(H, 16));
    }
    /* Eq. 5 as printed (last row lambda e^T, without g0) fails unless g0 = 1 */
    double Hp[16];
    memcpy(Hp, H, sizeof Hp);
    for (int c = 0; c < 3; ++c)
        Hp[12 + c] = H[12 + c] / gB[0];
    for (int i = 0; i < 12; ++i)
        Q2[i] = 0.0;
    for (int rr = 0; rr < 3; ++rr)
        for (int cc = 0; cc < 4; ++cc)
            for (int k = 0; k < 4; ++k)
                Q2[4 * rr + cc] += PA[24 + 4 * rr + k] * Hp[4 * k + cc];
    ck_assert_double_gt(sine_between(Q2, PB, 12), 1e-3 * fabs(1.0 - gB[0]));
    free(cA);
    free(cB);
    ring_free(&r);
}
END_TEST

/* The noiseless ring of m triplets (v, v+1, v+2), base v+1: Eq. 7 holds, and the
 * gradient matches central differences. */
static void ring_loop(const ring *r, double *F, double *gamma)
{
    const int m = r->m;
    for (int v = 0; v < m; ++v) {
        const int i = (v + 1) % m, j = v, k = (v + 2) % m;
        double Fij[9], Fik[9], Fki[9];
        /* one F per unordered pair: F^{ab} for a < b, transposed otherwise */
        const int a1 = i < j ? i : j, b1 = i < j ? j : i, a2 = i < k ? i : k, b2 = i < k ? k : i;
        double T1[9], T2[9];
        ring_f(r, a1, b1, T1);
        ring_f(r, a2, b2, T2);
        for (int x = 0; x < 3; ++x)
            for (int y = 0; y < 3; ++y) {
                Fij[3 * x + y] = i < j ? T1[3 * x + y] : T1[3 * y + x];
                Fik[3 * x + y] = i < k ? T2[3 * x + y] : T2[3 * y + x];
            }
        (void)Fki;
        double *c = ring_corr(r, i, j, k);
        ck_assert_int_eq(trn_triplet_gamma(Fij, Fik, (size_t)r->n, c, 6, gamma + 4 * v, NULL), TRN_OK);
        free(c);
        memcpy(F + 9 * v, Fik, sizeof Fik);
    }
}

START_TEST(test_loop_constraints_noiseless_and_gradient)
{
    ring r = ring_make(206, 8, 30);
    const int m = r.m;
    double F[9 * 8], gamma[4 * 8], f[15], grad[15 * 32], closure = -1.0;
    ring_loop(&r, F, gamma);
    ck_assert_int_eq(trn_loop_constraints((size_t)m, F, gamma, f, grad), TRN_OK);
    for (int k = 0; k < 15; ++k)
        ck_assert_double_le(fabs(f[k]), 1e-9);
    ck_assert_int_eq(trn_loop_closure_error((size_t)m, F, gamma, &closure), TRN_OK);
    ck_assert_double_le(closure, 1e-9);
    /* perturbed gamma: the loop opens, and the analytic gradient matches central differences */
    trn_rng rng;
    trn_rng_seed(&rng, 207);
    for (int i = 0; i < 4 * m; ++i)
        gamma[i] += 0.05 * trn_rng_normal(&rng);
    ck_assert_int_eq(trn_loop_constraints((size_t)m, F, gamma, f, grad), TRN_OK);
    ck_assert_double_gt(tu_norm(f, 15), 1e-3);
    for (int c = 0; c < 4 * m; ++c) {
        double gp[32], gm[32], fp[15], fm[15];
        memcpy(gp, gamma, sizeof gp);
        memcpy(gm, gamma, sizeof gm);
        const double h = 1e-6 * (1.0 + fabs(gamma[c]));
        gp[c] += h;
        gm[c] -= h;
        ck_assert_int_eq(trn_loop_constraints((size_t)m, F, gp, fp, NULL), TRN_OK);
        ck_assert_int_eq(trn_loop_constraints((size_t)m, F, gm, fm, NULL), TRN_OK);
        for (int k = 0; k < 15; ++k) {
            const double fd = (fp[k] - fm[k]) / (2 * h);
            ck_assert_double_eq_tol(grad[k * 4 * m + c], fd, 1e-6 * (1.0 + fabs(fd)));
        }
    }
    ck_assert_int_eq(trn_loop_constraints(1, F, gamma, f, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_loop_constraints((size_t)m, NULL, gamma, f, NULL), TRN_ERR_NULL_POINTER);
    gamma[3] = NAN;
    ck_assert_int_eq(trn_loop_constraints((size_t)m, F, gamma, f, NULL), TRN_ERR_NONFINITE);
    ring_free(&r);
}
END_TEST

/* Loop closure after replacing the four chosen nodes' gammas by Gamma. */
static double closure_with(size_t m, const double *F, const double *gamma, const int s[4], const double G[16])
{
    double g[4 * 16], c = -1.0;
    ck_assert_uint_le(m, 16);
    memcpy(g, gamma, 4 * m * sizeof(double));
    for (int q = 0; q < 4; ++q)
        memcpy(g + 4 * s[q], G + 4 * q, 4 * sizeof(double));
    ck_assert_int_eq(trn_loop_closure_error(m, F, g, &c), TRN_OK);
    return c;
}

/* CDKS Prop. 4-5: for any values of the held nodes, the four chosen nodes' gammas that
 * close the loop form the line of C Gamma = d: every point of it closes the loop, the
 * true gammas satisfy it, and a point off it does not close the loop. */
START_TEST(test_loop_linear_system)
{
    for (int m = 5; m <= 9; m += 4) {
        ring r = ring_make(301 + (uint64_t)m, m, 30);
        /* in K^-1-normalised coordinates, as the pipeline works: pixel F's span 1e-7..1 */
        for (size_t i = 0; i < 2 * (size_t)m * 30; ++i)
            r.x[i] = (r.x[i] - (i % 2 ? 288.0 : 360.0)) / 800.0;
        double F[9 * 9], gamma[4 * 9];
        ring_loop(&r, F, gamma);
        const int choices[4][4] = {{0, 1, 2, 3}, {4, 2, 1, 0}, {7, 1, 2, 5}, {3, 8, 4, 0}};
        for (int pass = 0; pass < 2; ++pass) {
            double held[4 * 9];
            memcpy(held, gamma, sizeof held);
            if (pass == 1) { /* every node moved: the loop is open before the solve */
                trn_rng rng;
                trn_rng_seed(&rng, 302);
                for (int i = 0; i < 4 * m; ++i)
                    held[i] += 0.03 * trn_rng_normal(&rng);
                double c0;
                ck_assert_int_eq(trn_loop_closure_error((size_t)m, F, held, &c0), TRN_OK);
                ck_assert_double_gt(c0, 1e-3);
            }
            for (int ch = 0; ch < (m == 5 ? 2 : 4); ++ch) {
                int s[4];
                memcpy(s, choices[ch], sizeof s);
                double C[240], d[15], sol[16], nul[16];
                ck_assert_int_eq(trn_loop_linear_system((size_t)m, F, held, s, C, d, sol, nul), TRN_OK);
                /* s sorted as the function uses them */
                for (int a = 1; a < 4; ++a)
                    for (int b = a; b > 0 && s[b - 1] > s[b]; --b) {
                        const int t = s[b];
                        s[b] = s[b - 1], s[b - 1] = t;
                    }
                ck_assert_double_eq_tol(tu_norm(nul, 16), 1.0, 1e-12);
                for (int i = 0; i < 15; ++i) {
                    double cn = 0.0, cs = 0.0;
                    for (int k = 0; k < 16; ++k)
                        cn += C[16 * i + k] * nul[k], cs += C[16 * i + k] * sol[k];
                    ck_assert_double_le(fabs(cn), 1e-9 * (1.0 + tu_norm(C + 16 * i, 16)));
                    ck_assert_double_le(fabs(cs - d[i]), 1e-9 * (1.0 + fabs(d[i])));
                }
                const double ts[3] = {-2.0, 0.0, 3.0};
                for (int k = 0; k < 3; ++k) {
                    double G[16];
                    for (int i = 0; i < 16; ++i)
                        G[i] = sol[i] + ts[k] * nul[i];
                    ck_assert_double_le(closure_with((size_t)m, F, held, s, G), 1e-9);
                }
                if (pass == 0) { /* the truth is on the line */
                    double G[16], res = 0.0;
                    for (int q = 0; q < 4; ++q)
                        memcpy(G + 4 * q, gamma + 4 * s[q], 4 * sizeof(double));
                    for (int i = 0; i < 15; ++i) {
                        double ci = -d[i];
                        for (int k = 0; k < 16; ++k)
                            ci += C[16 * i + k] * G[k];
                        res = fmax(res, fabs(ci));
                    }
                    ck_assert_double_le(res, 1e-9);
                }
                /* off the line (along the first row of C): the loop opens */
                double G[16];
                const double nc = tu_norm(C, 16);
                for (int i = 0; i < 16; ++i)
                    G[i] = sol[i] + 0.01 * C[i] / nc;
                ck_assert_double_gt(closure_with((size_t)m, F, held, s, G), 1e-5);
            }
        }
        ring_free(&r);
    }
    {   /* the test ring of 4 views has coplanar centres (heights 0, -h, 0, h): degenerate */
        ring r = ring_make(304, 4, 30);
        for (size_t i = 0; i < 2 * 4 * 30; ++i)
            r.x[i] = (r.x[i] - (i % 2 ? 288.0 : 360.0)) / 800.0;
        double F[36], gamma[16], C[240], d[15];
        ring_loop(&r, F, gamma);
        const int all[4] = {0, 1, 2, 3};
        ck_assert_int_eq(trn_loop_linear_system(4, F, gamma, all, C, d, NULL, NULL), TRN_ERR_DEGENERATE);
        ring_free(&r);
    }
    /* bad input */
    ring r = ring_make(303, 6, 30);
    double F[54], gamma[24], C[240], d[15];
    ring_loop(&r, F, gamma);
    const int ok[4] = {0, 1, 3, 4}, rep[4] = {0, 1, 1, 4}, out[4] = {0, 1, 3, 6};
    ck_assert_int_eq(trn_loop_linear_system(6, F, gamma, rep, C, d, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_loop_linear_system(6, F, gamma, out, C, d, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_loop_linear_system(3, F, gamma, ok, C, d, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_loop_linear_system(6, NULL, gamma, ok, C, d, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_loop_linear_system(6, F, gamma, ok, NULL, d, NULL, NULL), TRN_ERR_NULL_POINTER);
    gamma[5] = INFINITY;
    ck_assert_int_eq(trn_loop_linear_system(6, F, gamma, ok, C, d, NULL, NULL), TRN_ERR_NONFINITE);
    ring_free(&r);
}
END_TEST

/* CDKS Algorithm 1 on a noiseless ring whose gammas start off the truth: it ends on a full
 * step with the loop closed, closer to the truth's zero error than it started; the
 * documented statuses otherwise. */
START_TEST(test_loop_alternating)
{
    enum { M = 8, NP = 30 };
    ring r = ring_make(311, M, NP);
    for (size_t i = 0; i < 2 * (size_t)M * NP; ++i)
        r.x[i] = (r.x[i] - (i % 2 ? 288.0 : 360.0)) / 800.0;
    double F[9 * M], gamma[4 * M], Mr[4 * M * NP], mr[M * NP];
    int node[M * NP];
    ring_loop(&r, F, gamma);
    for (int v = 0; v < M; ++v) { /* each node's transfer rows, exact at the truth */
        double Fij[9];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                Fij[3 * a + b] = F[9 * ((v + M - 1) % M) + 3 * b + a];
        double *c = ring_corr(&r, (v + 1) % M, v, (v + 2) % M);
        ck_assert_int_eq(trn_triplet_transfer_system(Fij, F + 9 * v, NP, c, 6, gamma + 4 * v, Mr + 4 * NP * v,
                                                     mr + NP * v), TRN_OK);
        free(c);
        for (int p = 0; p < NP; ++p)
            node[NP * v + p] = v;
    }
    double g[4 * M], g0[4 * M];
    trn_rng rng;
    trn_rng_seed(&rng, 312);
    for (int i = 0; i < 4 * M; ++i)
        g0[i] = gamma[i] + 0.01 * trn_rng_normal(&rng);
    memcpy(g, g0, sizeof g);
    trn_loop_alternating_options o;
    trn_loop_alternating_options_init(&o);
    ck_assert_double_eq(o.K, 19.0);
    trn_loop_alternating_report rep;
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, NULL, &o, g, &rep), TRN_OK);
    ck_assert_int_eq(rep.converged, 1);
    ck_assert_int_ge(rep.iterations, 2);
    ck_assert_double_gt(rep.closure_initial, 1e-3);
    ck_assert_double_le(rep.closure_final, 1e-9);
    double c = -1.0;
    ck_assert_int_eq(trn_loop_closure_error(M, F, g, &c), TRN_OK);
    ck_assert_double_eq_tol(c, rep.closure_final, 1e-15);
    ck_assert_double_lt(rep.error_final, rep.error_initial);
    /* max_iterations 0: nothing moves */
    o.max_iterations = 0;
    memcpy(g, g0, sizeof g);
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, NULL, &o, g, &rep), TRN_OK);
    ck_assert_int_eq(rep.iterations, 0);
    ck_assert_int_eq(rep.converged, 0);
    ck_assert_mem_eq(g, g0, sizeof g);
    /* bad input leaves gamma as it was */
    trn_loop_alternating_options_init(&o);
    o.K = 20.0;
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, NULL, &o, g, NULL), TRN_ERR_INVALID_ARGUMENT);
    o.K = 1.0;
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, NULL, &o, g, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_loop_alternating(3, F, M * NP, node, Mr, mr, NULL, NULL, g, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, NULL, Mr, mr, NULL, NULL, g, NULL), TRN_ERR_NULL_POINTER);
    node[5] = M;
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, NULL, NULL, g, NULL), TRN_ERR_INVALID_ARGUMENT);
    node[5] = 0;
    double w[M * NP];
    for (int i = 0; i < M * NP; ++i)
        w[i] = 1.0;
    w[7] = -1.0;
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, w, NULL, g, NULL), TRN_ERR_NONFINITE);
    mr[3] = NAN;
    ck_assert_int_eq(trn_loop_alternating(M, F, M * NP, node, Mr, mr, NULL, NULL, g, NULL), TRN_ERR_NONFINITE);
    ck_assert_mem_eq(g, g0, sizeof g);
    ring_free(&r);
    /* coplanar centres (the 4-view test ring): every choice is degenerate */
    ring q = ring_make(313, 4, NP);
    for (size_t i = 0; i < 2 * 4 * (size_t)NP; ++i)
        q.x[i] = (q.x[i] - (i % 2 ? 288.0 : 360.0)) / 800.0;
    double Fq[36], gq[16], Mq[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, mq[4] = {0, 0, 0, 0};
    const int nq[4] = {0, 1, 2, 3};
    ring_loop(&q, Fq, gq);
    ck_assert_int_eq(trn_loop_alternating(4, Fq, 4, nq, Mq, mq, NULL, NULL, gq, NULL), TRN_ERR_DEGENERATE);
    ring_free(&q);
}
END_TEST

/* Prop. 2 / Eq. 14 and Eq. 15-16 on exact data: a loop's absolute homographies satisfy
 * every relative one (the closing link too) up to scale; the homography between two
 * registrations is recovered up to scale from one or three shared nodes. */
START_TEST(test_register_loop_and_pair)
{
    enum { T = 6 };
    trn_rng rng;
    trn_rng_seed(&rng, 321);
    double Xt[16 * T], H[16 * T], X[16 * T], sig[T];
    for (int v = 0; v < T; ++v) {
        tu_random_homography(&rng, Xt + 16 * v);
        sig[v] = 0.5 + trn_rng_uniform(&rng);
    }
    for (int v = 0; v < T; ++v) { /* H_v = c Xt_v Xt_{v+1}^{-1} */
        double inv[16], tmp[16];
        ck_assert_int_eq(trn_la_inverse(4, Xt + 16 * ((v + 1) % T), inv), 0);
        trn_la_matmul(4, 4, 4, Xt + 16 * v, inv, tmp);
        const double c = (v % 2 ? -1.0 : 1.0) * (0.3 + trn_rng_uniform(&rng));
        for (int i = 0; i < 16; ++i)
            H[16 * v + i] = c * tmp[i];
    }
    ck_assert_int_eq(trn_net_register_loop(T, H, sig, 1, X), TRN_OK);
    for (int v = 0; v < T; ++v) {
        double hx[16];
        trn_la_matmul(4, 4, 4, H + 16 * v, X + 16 * ((v + 1) % T), hx);
        ck_assert_double_le(direction_distance(X + 16 * v, hx, 16), 1e-10);
    }
    /* the chain (not closed) also satisfies its links */
    ck_assert_int_eq(trn_net_register_loop(T, H, sig, 0, X), TRN_OK);
    for (int v = 0; v + 1 < T; ++v) {
        double hx[16];
        trn_la_matmul(4, 4, 4, H + 16 * v, X + 16 * (v + 1), hx);
        ck_assert_double_le(direction_distance(X + 16 * v, hx, 16), 1e-10);
    }
    double Hs[16 * T];
    memcpy(Hs, H, sizeof Hs);
    memset(Hs + 32, 0, 16 * sizeof(double));
    ck_assert_int_eq(trn_net_register_loop(T, Hs, sig, 1, X), TRN_ERR_DEGENERATE);
    /* Eq. 15-16: XA_v = a_v XB_v G */
    double G[16], XA[48], XB[48], Gh[16], w[3] = {1.0, 2.0, 0.5};
    tu_random_homography(&rng, G);
    for (int v = 0; v < 3; ++v) {
        tu_random_homography(&rng, XB + 16 * v);
        double tmp[16];
        trn_la_matmul(4, 4, 4, XB + 16 * v, G, tmp);
        for (int i = 0; i < 16; ++i)
            XA[16 * v + i] = (v == 1 ? -3.0 : 0.7) * tmp[i];
    }
    for (int k = 1; k <= 3; k += 2) {
        ck_assert_int_eq(trn_net_register_pair((size_t)k, 4, XA, XB, w, Gh), TRN_OK);
        ck_assert_double_le(direction_distance(Gh, G, 16), 1e-10);
        ck_assert_double_eq_tol(tu_norm(Gh, 16), 1.0, 1e-12);
    }
    ck_assert_int_eq(trn_net_register_pair(0, 4, XA, XB, w, Gh), TRN_ERR_TOO_FEW_POINTS);
    ck_assert_int_eq(trn_net_register_pair(3, 0, XA, XB, w, Gh), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_net_register_pair(3, 5, XA, XB, w, Gh), TRN_ERR_INVALID_ARGUMENT);
    /* on cameras (3 x 4 each, the segments' links): two pin G, one does not */
    double CA[36], CB[36];
    for (int v = 0; v < 3; ++v) {
        for (int i = 0; i < 12; ++i)
            CB[12 * v + i] = trn_rng_normal(&rng);
        trn_la_matmul(3, 4, 4, CB + 12 * v, G, CA + 12 * v);
        for (int i = 0; i < 12; ++i)
            CA[12 * v + i] *= v == 2 ? -2.0 : 1.5;
    }
    for (int k = 2; k <= 3; ++k) {
        ck_assert_int_eq(trn_net_register_pair((size_t)k, 3, CA, CB, w, Gh), TRN_OK);
        ck_assert_double_le(direction_distance(Gh, G, 16), 1e-10);
    }
    ck_assert_int_eq(trn_net_register_pair(1, 3, CA, CB, w, Gh), TRN_ERR_DEGENERATE);
}
END_TEST

/* CDKS Eq. 18 (trn_net_camera_from_estimates solves it through 12 x 12 Schur complements):
 * the oracle is the last right singular vector of the dense 12 S x (12 + S) matrix of the rows
 * w_s (alpha_s Q_s - P), by LAPACK; noiseless estimates give P itself. */
static void eq18_dense(int S, const double *Q, const double *w, double P[12])
{
    const int rows = 12 * S, cols = 12 + S;
    double *B = calloc((size_t)(rows * cols + 2 * cols + cols * cols), sizeof(double));
    double *sv = B + rows * cols, *vt = sv + cols, *sup = vt + cols * cols;
    for (int q = 0; q < S; ++q)
        for (int i = 0; i < 12; ++i) {
            B[(12 * q + i) * cols + i] = -w[q];
            B[(12 * q + i) * cols + 12 + q] = w[q] * Q[12 * q + i];
        }
    /* OpenBLAS at one thread: its thread pool in Check's forked test process hung once in CI
       (TRINOCULAR_ISA=scalar pass, the test timed out) on the 3600 x 312 SVD */
    const int blas = trn_blas_single_begin();
    const lapack_int info = LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', rows, cols, B, cols, sv, NULL, 1, vt, cols, sup);
    trn_blas_single_end(blas);
    ck_assert_int_eq(info, 0);
    memcpy(P, vt + (cols - 1) * cols, 12 * sizeof(double));
    free(B);
}

START_TEST(test_camera_from_estimates)
{
    trn_rng rng;
    trn_rng_seed(&rng, 1818);
    static const int sizes[] = {1, 2, 3, 7, 40, 300};
    static const double noises[] = {0.0, 1e-6, 1e-3, 0.1, 0.5};
    double Q[300 * 12], w[300], P0[12], P[12], Pd[12];
    for (size_t a = 0; a < sizeof sizes / sizeof *sizes; ++a)
        for (size_t b = 0; b < sizeof noises / sizeof *noises; ++b) {
            const int S = sizes[a];
            for (int i = 0; i < 12; ++i)
                P0[i] = trn_rng_normal(&rng);
            for (int q = 0; q < S; ++q) { /* unit estimates of either sign, weights 0.2 .. 5 */
                const double sign = trn_rng_uniform(&rng) < 0.5 ? -1.0 : 1.0;
                for (int i = 0; i < 12; ++i)
                    Q[12 * q + i] = sign * P0[i] + noises[b] * trn_rng_normal(&rng);
                const double nq = tu_norm(Q + 12 * q, 12);
                for (int i = 0; i < 12; ++i)
                    Q[12 * q + i] /= nq;
                w[q] = exp(3.2 * (trn_rng_uniform(&rng) - 0.5));
            }
            ck_assert_int_eq(trn_net_camera_from_estimates(S, Q, w, P), TRN_OK);
            eq18_dense(S, Q, w, Pd);
            /* the same vector, scale included (|P|^2 + |alpha|^2 = 1), up to sign */
            double dm = 0.0, dp = 0.0;
            for (int i = 0; i < 12; ++i)
                dm += (P[i] - Pd[i]) * (P[i] - Pd[i]), dp += (P[i] + Pd[i]) * (P[i] + Pd[i]);
            ck_assert_double_le(sqrt(fmin(dm, dp)), 1e-12);
            if (noises[b] == 0.0)
                ck_assert_double_le(direction_distance(P, P0, 12), 1e-13);
        }
    /* bad estimates: a zero one, a non-finite weight, none */
    for (int i = 0; i < 12; ++i)
        Q[i] = 0.0;
    ck_assert_int_eq(trn_net_camera_from_estimates(1, Q, w, P), TRN_ERR_DEGENERATE);
    Q[0] = 1.0, w[0] = INFINITY;
    ck_assert_int_eq(trn_net_camera_from_estimates(1, Q, w, P), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_net_camera_from_estimates(0, Q, w, P), TRN_ERR_TOO_FEW_POINTS);
}
END_TEST

/* ---------------------------------------------------------------- the pipeline */

typedef struct scene {
    size_t m, n;
    double *P, *X, *t, *Pe;
} scene;

static scene scene_make(uint64_t seed, size_t m, size_t n, double noise, int closed)
{
    scene s = {m, n, malloc(12 * m * sizeof(double)), malloc(4 * n * sizeof(double)),
               malloc(2 * n * m * sizeof(double)), malloc(12 * m * sizeof(double))};
    trn_ring_scene_options o;
    trn_ring_scene_options_init(&o);
    o.noise = noise;
    o.closed = closed;
    ck_assert_int_eq(trn_network_ring_scene(&o, seed, m, n, s.P, s.X, s.t), TRN_OK);
    return s;
}

static void scene_free(scene *s)
{
    free(s->P), free(s->X), free(s->t), free(s->Pe);
}

START_TEST(test_transfer_gamma_noiseless)
{
    ring r = ring_make(208, 6, 30);
    double Fij[9], Fik[9], g1[4], g2[4], rms = -1.0;
    ring_f(&r, 1, 0, Fij);
    ring_f(&r, 1, 2, Fik);
    double *c = ring_corr(&r, 1, 0, 2);
    ck_assert_int_eq(trn_triplet_gamma(Fij, Fik, (size_t)r.n, c, 6, g1, NULL), TRN_OK);
    ck_assert_int_eq(trn_triplet_gamma_transfer(Fij, Fik, (size_t)r.n, c, 6, g2, &rms), TRN_OK);
    ck_assert_double_le(rms, 1e-9);
    for (int a = 0; a < 4; ++a)
        ck_assert_double_eq_tol(g1[a], g2[a], 1e-8 * (1 + fabs(g1[a])));
    double M[4 * 30], m[30];
    ck_assert_int_eq(trn_triplet_transfer_system(Fij, Fik, 3, c, 5, NULL, M, m), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(trn_triplet_gamma_transfer(Fij, Fik, 3, c, 6, g2, NULL), TRN_ERR_TOO_FEW_POINTS);
    free(c);
    ring_free(&r);
}
END_TEST

START_TEST(test_dproj_invariance)
{
    scene s = scene_make(209, 12, 10, 0.0, 1);
    trn_rng rng;
    trn_rng_seed(&rng, 210);
    double H[16];
    tu_random_homography(&rng, H);
    for (size_t v = 0; v < s.m; ++v) {
        const double a = tu_random_scale(&rng);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) {
                double q = 0.0;
                for (int k = 0; k < 4; ++k)
                    q += s.P[12 * v + 4 * r + k] * H[4 * k + c];
                s.Pe[12 * v + 4 * r + c] = a * q;
            }
    }
    double d = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_double_le(d, 1e-20);
    s.Pe[5] *= 1.01;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_double_gt(d, 1e-8);
    ck_assert_int_eq(trn_network_dproj(1, s.Pe, s.P, &d), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_dproj(s.m, NULL, s.P, &d), TRN_ERR_NULL_POINTER);
    memset(s.Pe, 0, 12 * sizeof(double));
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_ERR_ZERO_VECTOR);
    s.Pe[0] = NAN;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_ERR_NONFINITE);
    scene_free(&s);
}
END_TEST

/* Noiseless ring and chain: the cameras are recovered exactly up to a homography. */
START_TEST(test_calibrate_noiseless)
{
    for (int closed = 0; closed <= 1; ++closed)
        for (int approach = 0; approach <= (closed ? 2 : 0); ++approach) {
            if (approach == TRN_NETWORK_LP && !TRN_HAVE_GLPK)
                continue;
            scene s = scene_make(211, 12, 600, 0.0, closed);
            trn_network_options o;
            trn_network_options_init(&o);
            o.closed = closed;
            o.approach = approach;
            trn_network_report rep;
            ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
            double d = -1.0;
            ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
            ck_assert_double_le(d, 1e-18);
            ck_assert_double_le(rep.rmse, 1e-6);
            ck_assert_int_eq(rep.triplets, closed ? 12 : 10);
            if (closed)
                ck_assert_double_le(rep.closure_final, approach == TRN_NETWORK_LP ? 1e-5 : 1e-9);
            if (approach == TRN_NETWORK_ALTERNATING)
                ck_assert_int_eq(rep.alt_converged, 1);
            scene_free(&s);
        }
}
END_TEST

/* The paper's Dinosaur setting (36 views, 0.5 px): the loop closes (to epsilon by LP,
 * exactly by the alternating approach), and the cameras reproject the tracks to within
 * 0.8 px (noise 0.5 px, before bundle adjustment). */
START_TEST(test_calibrate_noisy_ring)
{
    scene s = scene_make(212, 36, 2000, 0.5, 1);
    trn_network_options o;
    trn_network_options_init(&o);
    ck_assert_int_eq(o.approach, TRN_NETWORK_ALTERNATING);
    trn_network_report rep;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_double_gt(rep.closure_initial, 1e-2);
    ck_assert_double_le(rep.closure_final, 1e-9);
    ck_assert_int_eq(rep.alt_converged, 1);
    ck_assert_int_ge(rep.alt_iterations, 2);
    ck_assert_int_eq(rep.lp_iterations, 0);
    ck_assert_double_le(rep.rmse, 0.8);
    ck_assert_double_lt(rep.rmse_ba, rep.rmse);
    double d_alt = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d_alt), TRN_OK);
    ck_assert_double_le(d_alt, 1e-4);
    o.approach = TRN_NETWORK_LP;
    const trn_status st = trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep);
#if TRN_HAVE_GLPK
    ck_assert_int_eq(st, TRN_OK);
    ck_assert_double_gt(rep.closure_initial, 1e-2);
    ck_assert_double_le(rep.closure_final, 1e-5);
    ck_assert_int_ge(rep.lp_iterations, 2);
    ck_assert_double_eq(rep.lp_epsilon, 1e-6);
    ck_assert_double_le(rep.rmse, 0.8);
    ck_assert_double_lt(rep.rmse_ba, rep.rmse);
    double d = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_double_le(d, 1e-4); /* after the final bundle adjustment */
#else
    ck_assert_int_eq(st, TRN_ERR_UNSUPPORTED);
#endif
    o.approach = TRN_NETWORK_NONE;
    o.final_ba = 0; /* the figures before BA only, from here on */
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_double_le(rep.rmse, 0.8);
    ck_assert_double_eq(rep.closure_final, rep.closure_initial);
    /* the naive chain leaves the loop's error at its end: the drift of Fig. 1 (measured
     * 1.07 px against 0.64 px before BA on this ring size) */
    const double svd_rmse = rep.rmse;
    o.registration = TRN_REGISTRATION_CHAIN;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_double_gt(rep.rmse, 1.2 * svd_rmse);
    o.registration = 2;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_ERR_INVALID_ARGUMENT);
    scene_free(&s);
}
END_TEST

/* A small ring (10 views, 0.5 px) through both loop solvers and a short final BA. */
START_TEST(test_calibrate_small_noisy_ring)
{
    scene s = scene_make(217, 10, 600, 0.5, 1);
    trn_network_options o;
    trn_network_options_init(&o);
    o.final_ba = 5;
    trn_network_report rep;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK); /* alternating */
    ck_assert_int_eq(rep.alt_converged, 1);
    ck_assert_double_le(rep.closure_final, 1e-9);
    ck_assert_double_le(rep.rmse_ba, 0.75);
    o.approach = TRN_NETWORK_LP;
    const trn_status st = trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep);
#if TRN_HAVE_GLPK
    ck_assert_int_eq(st, TRN_OK);
    ck_assert_int_ge(rep.lp_iterations, 1);
    ck_assert_double_le(rep.closure_final, 1e-5);
    ck_assert_double_le(rep.rmse_ba, 0.75);
#else
    ck_assert_int_eq(st, TRN_ERR_UNSUPPORTED);
#endif
    scene_free(&s);
}
END_TEST

/* Wrong matches (20% of the observations at uniform image points): with the defaults (gamma
 * by RANSAC, outliers removed before the final BA) the ring is calibrated to the noise level;
 * without them the adjustment is pulled off by the wrong matches. */
START_TEST(test_calibrate_outliers)
{
    const size_t m = 10, n = 500; /* small: the suite runs under valgrind too */
    scene s = {m, n, malloc(12 * m * sizeof(double)), malloc(4 * n * sizeof(double)),
               malloc(2 * n * m * sizeof(double)), malloc(12 * m * sizeof(double))};
    trn_ring_scene_options so;
    trn_ring_scene_options_init(&so);
    so.outliers = 0.2;
    ck_assert_int_eq(trn_network_ring_scene(&so, 231, m, n, s.P, s.X, s.t), TRN_OK);
    size_t seen = 0;
    for (size_t i = 0; i < n * m; ++i)
        seen += s.t[2 * i] == s.t[2 * i];
    trn_network_options o;
    trn_network_options_init(&o);
    ck_assert_double_eq(o.gamma_ransac_threshold, 2.0);
    ck_assert_double_eq(o.outlier_threshold, 4.0);
    o.final_ba = 10;
    trn_network_report rep;
    ck_assert_int_eq(trn_network_calibrate(m, n, s.t, &o, s.Pe, &rep), TRN_OK);
    double d = -1.0;
    ck_assert_int_eq(trn_network_dproj(m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_int_ge(rep.outliers, (int)(0.1 * (double)seen)); /* most of the ~20% */
    ck_assert_int_le(rep.outliers, (int)(0.3 * (double)seen));
    ck_assert_double_le(rep.rmse_ba, 0.75);
    ck_assert_double_le(rep.closure_final, 1e-9);
    ck_assert_double_le(d, 3e-4);
    o.gamma_ransac_threshold = 0.0;
    o.outlier_threshold = 0.0;
    o.final_ba = 5;
    ck_assert_int_eq(trn_network_calibrate(m, n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_int_eq(rep.outliers, 0);
    ck_assert_double_gt(rep.rmse_ba, 10.0);
    /* the same through the graph of triplets */
    trn_triplet_graph_options go;
    trn_triplet_graph_options_init(&go);
    ck_assert_int_eq(trn_network_calibrate_graph(m, n, s.t, &go, 10, s.Pe, &rep, NULL), TRN_OK);
    ck_assert_int_ge(rep.outliers, (int)(0.1 * (double)seen));
    ck_assert_int_le(rep.outliers, (int)(0.3 * (double)seen));
    ck_assert_double_le(rep.rmse_ba, 0.75);
    ck_assert_int_eq(trn_network_dproj(m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_double_le(d, 3e-4);
    so.outliers = 1.0;
    ck_assert_int_eq(trn_network_ring_scene(&so, 231, m, n, s.P, s.X, s.t), TRN_ERR_INVALID_ARGUMENT);
    scene_free(&s);
}
END_TEST

/* Reprojection RMSE per triplet and overall (trn_network_rmse): 0 for the true cameras on
 * noiseless tracks, about the noise level on noisy ones; the documented statuses. */
START_TEST(test_network_rmse)
{
    scene s = scene_make(241, 10, 500, 0.0, 1);
    double r = -1.0;
    size_t obs = 0;
    for (int v = 0; v < 10; ++v) {
        const int tri[3] = {v, (v + 1) % 10, (v + 2) % 10};
        ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 3, tri, &r, &obs), TRN_OK);
        ck_assert_double_le(r, 1e-8);
        ck_assert_uint_gt(obs, 100);
    }
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 0, NULL, &r, &obs), TRN_OK);
    ck_assert_double_le(r, 1e-8);
    scene_free(&s);
    s = scene_make(242, 10, 500, 0.5, 1);
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 0, NULL, &r, &obs), TRN_OK);
    ck_assert_double_ge(r, 0.3); /* 0.5 px per coordinate, less what the DLT point absorbs */
    ck_assert_double_le(r, 0.75);
    const int tri[3] = {2, 3, 4}, rep[3] = {2, 3, 3}, out[3] = {2, 3, 10};
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 3, tri, &r, NULL), TRN_OK);
    ck_assert_double_ge(r, 0.2);
    ck_assert_double_le(r, 0.75);
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 3, rep, &r, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 3, out, &r, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 1, tri, &r, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 3, NULL, &r, NULL), TRN_ERR_NULL_POINTER);
    const int far[2] = {0, 5}; /* tracks over 4-8 consecutive views: few or none see both */
    const trn_status st = trn_network_rmse(s.m, s.n, s.t, s.P, 2, far, &r, NULL);
    ck_assert(st == TRN_OK || st == TRN_ERR_TOO_FEW_POINTS);
    s.P[7] = NAN;
    ck_assert_int_eq(trn_network_rmse(s.m, s.n, s.t, s.P, 3, tri, &r, NULL), TRN_ERR_NONFINITE);
    scene_free(&s);
}
END_TEST

/* A ring by overlapping segments (segment_threshold below its views): noiseless, the cameras
 * up to a homography; the same cameras bitwise on one and on two threads. */
START_TEST(test_calibrate_segments_noiseless)
{
    scene s = scene_make(231, 40, 1500, 0.0, 1);
    trn_network_options o;
    trn_network_options_init(&o);
    o.segment_threshold = 20;
    o.segment_views = 10;
    o.threads = 1;
    trn_network_report rep;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_int_eq(rep.segments, 8); /* 40 views, a new segment every 5 */
    ck_assert_int_eq(rep.segments_failed, 0);
    double d = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_double_le(d, 1e-16);
    ck_assert_double_le(rep.rmse, 1e-6);
    double *P2 = malloc(12 * s.m * sizeof(double));
    o.threads = 2;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, P2, &rep), TRN_OK);
    ck_assert_int_eq(memcmp(P2, s.Pe, 12 * s.m * sizeof(double)), 0);
    free(P2);
    scene_free(&s);
}
END_TEST

/* 0.5 px: the segments' registration brings the final bundle adjustment to the minimum it
 * reaches from the true cameras (RMSE to 1e-4 relative, d_proj within 1.5x). */
START_TEST(test_calibrate_segments_noisy)
{
    scene s = scene_make(232, 60, 3000, 0.5, 1);
    trn_network_options o;
    trn_network_options_init(&o);
    o.segment_threshold = 40;
    o.segment_views = 12;
    trn_network_report rep;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_int_eq(rep.segments, 10);
    double *Po = malloc(12 * s.m * sizeof(double));
    memcpy(Po, s.P, 12 * s.m * sizeof(double));
    trn_network_ba_report br;
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Po, NULL, 200, &br), TRN_OK);
    double d = -1.0, dopt = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_int_eq(trn_network_dproj(s.m, Po, s.P, &dopt), TRN_OK);
    ck_assert_double_le(d, 1.5 * dopt);
    ck_assert_double_le(fabs(rep.rmse_ba - br.rmse_final), 1e-4 * br.rmse_final);
    free(Po);
    scene_free(&s);
}
END_TEST

START_TEST(test_calibrate_bad_input)
{
    scene s = scene_make(213, 8, 400, 0.5, 1);
    trn_network_options o;
    trn_network_options_init(&o);
    o.approach = TRN_NETWORK_NONE;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, NULL, &o, s.Pe, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, NULL, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_network_calibrate(3, s.n, s.t, &o, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_network_options bad = o;
    bad.approach = 7;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.alt_k = 20.0;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.alt_k = NAN;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.outlier_threshold = -1.0;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.gamma_ransac_threshold = NAN;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.alt_max_iterations = -1;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.lp_epsilon = 0.0;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.lp_step_bound = NAN;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.segment_views = 3;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.segment_threshold = -1;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    bad = o;
    bad.threads = -1;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &bad, s.Pe, NULL), TRN_ERR_INVALID_ARGUMENT);
    /* a NaN paired with a number, an Inf */
    double keep = s.t[1];
    for (size_t i = 0; i < 2 * s.n * s.m; i += 2)
        if (!isnan(s.t[i])) {
            keep = s.t[i + 1];
            s.t[i + 1] = NAN;
            ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, NULL), TRN_ERR_NONFINITE);
            s.t[i + 1] = INFINITY;
            ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, NULL), TRN_ERR_NONFINITE);
            s.t[i + 1] = keep;
            break;
        }
    /* too few tracks for the pairs */
    ck_assert_int_eq(trn_network_calibrate(s.m, 5, s.t, &o, s.Pe, NULL), TRN_ERR_TOO_FEW_POINTS);
    /* a view that sees nothing: an open sequence cannot skip it; a ring does not close
     * there and its longest chain (the other m - 1 views) is calibrated, said so */
    for (size_t t = 0; t < s.n; ++t)
        s.t[2 * (t * s.m + 3)] = s.t[2 * (t * s.m + 3) + 1] = NAN;
    trn_network_options oo = o;
    oo.closed = 0;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &oo, s.Pe, NULL), TRN_ERR_TOO_FEW_POINTS);
    if (o.closed) {
        trn_network_report rr;
        /* a partial result, said so: the chain's cameras and the report written */
        ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rr), TRN_ERR_DISCONNECTED);
        ck_assert_int_eq(rr.ring_open, 1);
        ck_assert_int_eq(rr.weak_triplets, 3); /* (1 2 3), (2 3 4), (3 4 5) */
        ck_assert_int_eq(rr.first_weak_triplet, 1);
        ck_assert_int_eq(rr.weakest_tracks, 0);
        ck_assert_int_eq(rr.chain_first, 4);
        ck_assert_int_eq(rr.chain_views, (int)s.m - 1);
        for (int e = 0; e < 12; ++e)
            ck_assert_double_eq(s.Pe[12 * 3 + e], 0.0);
        ck_assert_double_gt(tu_norm(s.Pe + 12 * 4, 12), 0.5);
    }
    /* random tracks over 6 views: the wrong-match removal takes most observations, the
     * calibration is refused with the report saying so (never cameras) */
    {
        enum { RM = 6, RN = 400 };
        static double rt[2 * RN * RM], rp[12 * RM];
        trn_rng rng;
        trn_rng_seed(&rng, 77);
        for (size_t i = 0; i < 2 * RN * RM; ++i)
            rt[i] = 640.0 * trn_rng_uniform(&rng);
        rp[0] = 12345.0;
        trn_network_report rr;
        trn_network_options ro = o;
        ro.closed = 0;
        ck_assert_int_eq(trn_network_calibrate(RM, RN, rt, &ro, rp, &rr), TRN_ERR_NO_CONSENSUS);
        ck_assert_double_gt(rr.rejected_share, TRN_NETWORK_MAX_REJECTED);
        ck_assert_int_gt(rr.inconsistent_views, 0);
        ck_assert(rr.worst_view >= 0 && rr.worst_view < RM);
        ck_assert_double_eq(rp[0], 12345.0);
    }
    trn_ring_scene_options so;
    trn_ring_scene_options_init(&so);
    so.min_length = 1;
    ck_assert_int_eq(trn_network_ring_scene(&so, 1, 8, 10, NULL, NULL, s.t), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_ring_scene(NULL, 1, 8, 10, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    scene_free(&s);
}
END_TEST

/* The bundle adjustment's analytic Jacobian against central differences. */
START_TEST(test_reprojection_jacobian)
{
    trn_rng rng;
    trn_rng_seed(&rng, 214);
    for (int trial = 0; trial < 50; ++trial) {
        double P[12], X[4], u[2], r[2], JP[24], JX[8];
        tu_random(&rng, P, 12);
        tu_random(&rng, X, 4);
        tu_random(&rng, u, 2);
        const double scale = 300.0;
        ck_assert_int_eq(trn_net_reprojection(P, X, u, scale, r, JP, JX), 0);
        for (int c = 0; c < 16; ++c) {
            double Pp[12], Pm[12], Xp[4], Xm[4], rp[2], rm[2];
            memcpy(Pp, P, sizeof P), memcpy(Pm, P, sizeof P), memcpy(Xp, X, sizeof X), memcpy(Xm, X, sizeof X);
            const double h = 1e-6;
            if (c < 12)
                Pp[c] += h, Pm[c] -= h;
            else
                Xp[c - 12] += h, Xm[c - 12] -= h;
            trn_net_reprojection(Pp, Xp, u, scale, rp, NULL, NULL);
            trn_net_reprojection(Pm, Xm, u, scale, rm, NULL, NULL);
            for (int a = 0; a < 2; ++a) {
                const double fd = (rp[a] - rm[a]) / (2 * h);
                const double an = c < 12 ? JP[12 * a + c] : JX[4 * a + c - 12];
                ck_assert_double_eq_tol(an, fd, 1e-5 * (1.0 + fabs(fd)));
            }
        }
    }
}
END_TEST

/* max |J^T r| of the reprojection cost in px over every camera entry and point entry
 * (trn_net_reprojection: its Jacobian is pinned by finite differences above), the cost's
 * own gradient, independent of the adjustment's reduced system. */
static double full_gradient(size_t m, size_t n, const double *t, const double *P, const double *X)
{
    double *g = calloc(12 * m + 4 * n, sizeof(double)), big = 0.0;
    for (size_t k = 0; k < n; ++k) {
        if (tu_norm(X + 4 * k, 4) < 0.5)
            continue; /* not adjusted: seen once */
        for (size_t v = 0; v < m; ++v) {
            const double *u = t + 2 * (k * m + v);
            if (u[0] != u[0])
                continue;
            double r[2], JP[24], JX[8];
            ck_assert_int_eq(trn_net_reprojection(P + 12 * v, X + 4 * k, u, 1.0, r, JP, JX), 0);
            for (int i = 0; i < 12; ++i)
                g[12 * v + (size_t)i] += JP[i] * r[0] + JP[12 + i] * r[1];
            for (int i = 0; i < 4; ++i)
                g[12 * m + 4 * k + (size_t)i] += JX[i] * r[0] + JX[4 + i] * r[1];
        }
    }
    for (size_t i = 0; i < 12 * m + 4 * n; ++i)
        big = fmax(big, fabs(g[i]));
    free(g);
    return big;
}

/* The adjustment ends at a stationary point of the cost itself (its gradient below 3e-5
 * of the start's: measured 9e-6 at the 1e-10 relative-decrease stop, under 1e-6 at 1e-12),
 * dense and sparse (CHOLMOD) solvers alike; exact data end exact. */
START_TEST(test_bundle_adjust_stationary)
{
    scene s = scene_make(216, 12, 700, 0.5, 1);
    const size_t m = s.m, n = s.n;
    double *X0 = malloc(4 * n * sizeof(double)), *X = malloc(4 * n * sizeof(double));
    double *P0 = malloc(12 * m * sizeof(double)), *P = malloc(12 * m * sizeof(double));
    for (size_t i = 0; i < 12 * m; ++i) /* the true cameras, perturbed */
        P0[i] = s.P[i] * (1.0 + 2e-3 * sin(7.0 * (double)i));
    memcpy(P, P0, 12 * m * sizeof(double));
    trn_network_ba_report r0, a, b;
    ck_assert_int_eq(trn_network_bundle_adjust(m, n, s.t, P, X0, 0, &r0), TRN_OK);
    ck_assert_int_eq(r0.termination, TRN_LM_MAX_ITERATIONS);
    const double g0 = full_gradient(m, n, s.t, P0, X0);
    ck_assert_int_eq(trn_network_bundle_adjust(m, n, s.t, P, X, 100, &a), TRN_OK);
    const double g1 = full_gradient(m, n, s.t, P, X);
    ck_assert_msg(g1 < 3e-5 * g0, "gradient %g at the start, %g at the end", g0, g1);
    ck_assert_int_le(a.termination, TRN_LM_CONVERGED_PARAMETER);
    ck_assert_int_eq(a.sparse, 0);
    ck_assert_int_eq(a.points, (int)r0.points);
    ck_assert_double_lt(a.rmse_final, 0.5 * sqrt(2.0));
    if (strstr(trn_build_features(), "cholmod")) {
        setenv("TRINOCULAR_NETWORK_BA_SOLVER", "sparse", 1);
        double *Ps = malloc(12 * m * sizeof(double)), *Xs = malloc(4 * n * sizeof(double));
        memcpy(Ps, P0, 12 * m * sizeof(double));
        ck_assert_int_eq(trn_network_bundle_adjust(m, n, s.t, Ps, Xs, 100, &b), TRN_OK);
        unsetenv("TRINOCULAR_NETWORK_BA_SOLVER");
        ck_assert_int_eq(b.sparse, 1);
        ck_assert_double_eq_tol(b.rmse_final, a.rmse_final, 1e-9 * a.rmse_final);
        ck_assert_double_lt(full_gradient(m, n, s.t, Ps, Xs), 3e-5 * g0);
        free(Ps), free(Xs);
    }
    /* exact data: to the rounding level, stopped as exact or converged */
    scene e = scene_make(217, 8, 300, 0.0, 1);
    double *Pe = malloc(12 * e.m * sizeof(double));
    for (size_t i = 0; i < 12 * e.m; ++i)
        Pe[i] = e.P[i] * (1.0 + 1e-3 * cos(5.0 * (double)i));
    ck_assert_int_eq(trn_network_bundle_adjust(e.m, e.n, e.t, Pe, NULL, 100, &a), TRN_OK);
    ck_assert_double_lt(a.rmse_final, 1e-8);
    ck_assert(a.termination == TRN_LM_ABORTED || a.termination <= TRN_LM_CONVERGED_PARAMETER);
    free(Pe);
    scene_free(&e);
    free(X0), free(X), free(P0), free(P);
    scene_free(&s);
}
END_TEST

/* From the pipeline's cameras the adjustment reaches the optimum found from the true cameras. */
START_TEST(test_bundle_adjust_reaches_truth_optimum)
{
    scene s = scene_make(215, 16, 960, 0.5, 1);
    trn_network_options o;
    trn_network_options_init(&o);
    o.approach = TRN_NETWORK_NONE;
    o.final_ba = 0;
    trn_network_report rep;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_double_eq(rep.rmse_ba, rep.rmse);
    trn_network_ba_report a, b;
    double *X = malloc(4 * s.n * sizeof(double));
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, s.Pe, X, 50, &a), TRN_OK);
    double *Pt = malloc(12 * s.m * sizeof(double));
    memcpy(Pt, s.P, 12 * s.m * sizeof(double));
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Pt, NULL, 50, &b), TRN_OK);
    ck_assert_double_lt(a.rmse_final, a.rmse_initial);
    ck_assert_double_eq_tol(a.rmse_final, b.rmse_final, 1e-6 * b.rmse_final);
    /* the 2D RMSE of a least-squares fit with 0.5 px noise: below 0.5 sqrt(2), above 0.5 */
    ck_assert_double_le(a.rmse_final, 0.5 * sqrt(2.0));
    ck_assert_double_ge(a.rmse_final, 0.5);
    double d1 = -1.0, d2 = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d1), TRN_OK);
    ck_assert_int_eq(trn_network_dproj(s.m, Pt, s.P, &d2), TRN_OK);
    ck_assert_double_eq_tol(d1, d2, 1e-3 * d2);
    /* the points reproject with the adjusted cameras */
    size_t seen_twice = 0;
    for (size_t t = 0; t < s.n; ++t)
        seen_twice += tu_norm(X + 4 * t, 4) > 0.5;
    ck_assert_uint_gt(seen_twice, s.n / 2);
    /* the pipeline with its final adjustment gives the same */
    o.final_ba = 50;
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, &o, s.Pe, &rep), TRN_OK);
    ck_assert_double_eq_tol(rep.rmse_ba, b.rmse_final, 1e-6 * b.rmse_final);
    ck_assert_int_ge(rep.ba_iterations, 1);
    /* bad input */
    ck_assert_int_eq(trn_network_bundle_adjust(1, s.n, s.t, Pt, NULL, 5, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Pt, NULL, -1, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, NULL, Pt, NULL, 5, NULL), TRN_ERR_NULL_POINTER);
    Pt[3] = NAN;
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Pt, NULL, 5, NULL), TRN_ERR_NONFINITE);
    memset(Pt, 0, 12 * sizeof(double));
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Pt, NULL, 5, NULL), TRN_ERR_DEGENERATE);
    free(X), free(Pt);
    scene_free(&s);
}
END_TEST

/* ---------------------------------------------------------------- graphs */

static int has_edge(size_t ne, const int *edges, int a, int b)
{
    for (size_t k = 0; k < ne; ++k)
        if ((edges[2 * k] == a && edges[2 * k + 1] == b) || (edges[2 * k] == b && edges[2 * k + 1] == a))
            return 1;
    return 0;
}

/* Rank over GF(2) of the cycles' edge vectors (each cycle: the set of its consecutive pairs,
 * mapped to edge indices; parallel edges are told apart by the non-tree edge itself, so
 * graphs here have none except where tested separately). */
static int gf2_rank(size_t ne, const int *edges, const int *cycles, size_t len)
{
    enum { MAXE = 64 };
    unsigned long long rows[256];
    int r = 0;
    size_t i = 0;
    while (i < len) {
        size_t j = i;
        while (cycles[j] != -1)
            ++j;
        unsigned long long v = 0;
        const size_t k = j - i;
        for (size_t q = 0; q < k; ++q) {
            const int a = cycles[i + q], b = cycles[i + (q + 1) % k];
            for (size_t e = 0; e < ne && e < MAXE; ++e)
                if ((edges[2 * e] == a && edges[2 * e + 1] == b) || (edges[2 * e] == b && edges[2 * e + 1] == a)) {
                    v ^= 1ULL << e;
                    break;
                }
        }
        for (int q = 0; q < r; ++q)
            if ((v ^ rows[q]) < v)
                v ^= rows[q];
        if (v) {
            rows[r++] = v;
            /* keep rows in a reduced form: sort by leading bit */
            for (int q = r - 1; q > 0 && rows[q] > rows[q - 1]; --q) {
                const unsigned long long t = rows[q];
                rows[q] = rows[q - 1], rows[q - 1] = t;
            }
        }
        i = j + 1;
    }
    return r;
}

START_TEST(test_cycle_basis)
{
    /* a triangle with a pendant node, and a separate edge */
    const int e1[] = {0, 1, 1, 2, 2, 0, 2, 3, 4, 5};
    int comp[6], cyc[32];
    size_t nc = 0, len = 0, ncy = 0;
    ck_assert_int_eq(trn_graph_cycle_basis(6, 5, e1, comp, &nc, cyc, 32, &len, &ncy), TRN_OK);
    ck_assert_uint_eq(nc, 2);
    ck_assert_uint_eq(ncy, 1);
    ck_assert_uint_eq(len, 4);
    ck_assert_int_eq(comp[0], 0);
    ck_assert_int_eq(comp[3], 0);
    ck_assert_int_eq(comp[4], 1);
    for (int q = 0; q < 3; ++q)
        ck_assert(has_edge(5, e1, cyc[q], cyc[(q + 1) % 3]));
    ck_assert_int_eq(cyc[3], -1);
    /* random connected graphs: E - V + 1 independent closed cycles along existing edges */
    trn_rng rng;
    trn_rng_seed(&rng, 218);
    for (int trial = 0; trial < 50; ++trial) {
        enum { V = 12 };
        int edges[2 * 60];
        size_t ne = 0;
        for (int v = 1; v < V; ++v) { /* a random tree first: connected */
            edges[2 * ne] = v, edges[2 * ne + 1] = (int)(trn_rng_uniform(&rng) * v);
            ++ne;
        }
        while (ne < 40) {
            const int a = (int)(trn_rng_uniform(&rng) * V), b = (int)(trn_rng_uniform(&rng) * V);
            if (a == b || has_edge(ne, edges, a, b))
                continue;
            edges[2 * ne] = a, edges[2 * ne + 1] = b;
            ++ne;
        }
        int cycles[2048];
        ck_assert_int_eq(trn_graph_cycle_basis(V, ne, edges, NULL, &nc, cycles, 2048, &len, &ncy), TRN_OK);
        ck_assert_uint_eq(nc, 1);
        ck_assert_uint_eq(ncy, ne - V + 1);
        size_t i = 0, seen_cycles = 0;
        while (i < len) {
            size_t j = i;
            while (cycles[j] != -1)
                ++j;
            const size_t k = j - i;
            ck_assert_uint_ge(k, 3);
            for (size_t q = 0; q < k; ++q) {
                ck_assert(has_edge(ne, edges, cycles[i + q], cycles[i + (q + 1) % k]));
                for (size_t r = q + 1; r < k; ++r)
                    ck_assert_int_ne(cycles[i + q], cycles[i + r]);
            }
            ++seen_cycles;
            i = j + 1;
        }
        ck_assert_uint_eq(seen_cycles, ncy);
        ck_assert_int_eq(gf2_rank(ne, edges, cycles, len), (int)ncy);
    }
    /* a self-loop and a repeated edge each close a cycle */
    const int e2[] = {0, 1, 1, 1, 0, 1};
    ck_assert_int_eq(trn_graph_cycle_basis(2, 3, e2, NULL, &nc, cyc, 32, &len, &ncy), TRN_OK);
    ck_assert_uint_eq(ncy, 2);
    ck_assert_uint_eq(len, 2 + 3);
    /* sizing, bad input */
    ck_assert_int_eq(trn_graph_cycle_basis(6, 5, e1, NULL, NULL, NULL, 0, &len, &ncy), TRN_OK);
    ck_assert_uint_eq(len, 4);
    ck_assert_int_eq(trn_graph_cycle_basis(6, 5, e1, NULL, NULL, cyc, 3, &len, NULL), TRN_ERR_RANGE);
    const int bad[] = {0, 7};
    ck_assert_int_eq(trn_graph_cycle_basis(6, 1, bad, NULL, NULL, NULL, 0, &len, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_graph_cycle_basis(6, 1, NULL, NULL, NULL, NULL, 0, &len, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_graph_cycle_basis(6, 0, NULL, comp, &nc, NULL, 0, &len, &ncy), TRN_OK);
    ck_assert_uint_eq(nc, 6);
    ck_assert_uint_eq(ncy, 0);
}
END_TEST

/* The graph of triplets of a 12-view turntable (tracks over 4-5 views): one component; each triplet keeps two
 * known pairs through its base view; each loop of the basis walks from triplet to
 * adjacent triplet (sharing a kept pair) back to its start. */
static int kept_pair(const int v[3], int a, int b)
{
    return (v[0] == a && (v[1] == b || v[2] == b)) || (v[0] == b && (v[1] == a || v[2] == a));
}

static int adjacent(const int x[3], const int y[3])
{
    for (int p = 1; p < 3; ++p)
        if (kept_pair(y, x[0], x[p]))
            return 1;
    return 0;
}

START_TEST(test_triplet_graph_ring)
{
    scene s = scene_make(219, 12, 1, 0.5, 1);
    free(s.X), free(s.t);
    s.n = 720;
    s.X = malloc(4 * s.n * sizeof(double));
    s.t = malloc(2 * s.n * s.m * sizeof(double));
    trn_ring_scene_options so;
    trn_ring_scene_options_init(&so);
    so.max_length = 5;
    ck_assert_int_eq(trn_network_ring_scene(&so, 219, s.m, s.n, s.P, s.X, s.t), TRN_OK);
    trn_triplet_graph *g = NULL;
    ck_assert_int_eq(trn_triplet_graph_build(s.m, s.n, s.t, NULL, &g), TRN_OK);
    size_t pairs, T, E, C, L;
    ck_assert_int_eq(trn_triplet_graph_counts(g, &pairs, &T, &E, &C, &L), TRN_OK);
    ck_assert_uint_eq(C, 1);
    ck_assert_uint_ge(pairs, s.m);        /* at least the consecutive pairs */
    ck_assert_uint_ge(T, s.m);            /* at least the consecutive triplets */
    ck_assert_uint_eq(L, E - T + C);
    for (size_t t = 0; t < T; ++t) {
        int v[3], comp = -1;
        size_t corr = 0;
        double F[9];
        ck_assert_int_eq(trn_triplet_graph_triplet(g, t, v, &corr, &comp), TRN_OK);
        ck_assert_int_eq(comp, 0);
        ck_assert_uint_ge(corr, 8);
        ck_assert_int_lt(v[1], v[2]);
        ck_assert_int_eq(trn_triplet_graph_fundamental(g, v[0], v[1], F), TRN_OK);
        ck_assert_int_eq(trn_triplet_graph_fundamental(g, v[0], v[2], F), TRN_OK);
    }
    int nodes[4096];
    for (size_t l = 0; l < L; ++l) {
        size_t len = 0;
        ck_assert_int_eq(trn_triplet_graph_loop(g, l, nodes, 4096, &len), TRN_OK);
        ck_assert_uint_ge(len, 2);
        for (size_t q = 0; q < len; ++q) {
            int x[3], y[3];
            trn_triplet_graph_triplet(g, (size_t)nodes[q], x, NULL, NULL);
            trn_triplet_graph_triplet(g, (size_t)nodes[(q + 1) % len], y, NULL, NULL);
            ck_assert(adjacent(x, y));
        }
    }
    /* accessors' bad input */
    int v[3];
    double F[9];
    size_t len;
    ck_assert_int_eq(trn_triplet_graph_triplet(g, T, v, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_triplet_graph_loop(g, L, NULL, 0, &len), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_triplet_graph_fundamental(g, 0, 0, F), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_triplet_graph_fundamental(g, 0, 6, F), TRN_ERR_INVALID_ARGUMENT); /* opposite views */
    ck_assert_int_eq(trn_triplet_graph_counts(NULL, NULL, NULL, NULL, NULL, NULL), TRN_ERR_NULL_POINTER);
    if (L > 0) {
        ck_assert_int_eq(trn_triplet_graph_loop(g, 0, NULL, 0, &len), TRN_OK);
        if (len > 1)
            ck_assert_int_eq(trn_triplet_graph_loop(g, 0, nodes, len - 1, &len), TRN_ERR_RANGE);
    }
    trn_triplet_graph_free(g);
    trn_triplet_graph_free(NULL);
    trn_triplet_graph_options o;
    trn_triplet_graph_options_init(&o);
    o.min_triplet_tracks = 3;
    ck_assert_int_eq(trn_triplet_graph_build(s.m, s.n, s.t, &o, &g), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_ptr_null(g);
    ck_assert_int_eq(trn_triplet_graph_build(2, s.n, s.t, NULL, &g), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_triplet_graph_build(s.m, s.n, NULL, NULL, &g), TRN_ERR_NULL_POINTER);
    scene_free(&s);
}
END_TEST

/* Any view graph: the ring through its graph of triplets, noiseless (exact) and noisy (the
 * bundle adjustment reaches the optimum found from the true cameras); two unrelated
 * rings side by side: each calibrated in its own frame, TRN_ERR_DISCONNECTED; a view that
 * sees nothing left at zero with component -1. */
START_TEST(test_calibrate_graph)
{
    scene s = scene_make(220, 12, 720, 0.0, 1);
    trn_network_report rep;
    int comp[24];
    ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, s.t, NULL, 50, s.Pe, &rep, comp), TRN_OK);
    double d = -1.0;
    ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
    ck_assert_double_le(d, 1e-18);
    ck_assert_double_le(rep.rmse, 1e-6);
    ck_assert_int_gt(rep.loops, 0);
    ck_assert_int_eq(rep.loops_registered, 8); /* the default: loops registered, Eq. 15-16 */
    ck_assert_int_ge(comp[0], 0);
    for (size_t v = 0; v < s.m; ++v)
        ck_assert_int_eq(comp[v], comp[0]); /* every view in the largest component */

    {   /* the spanning tree only: exact as well */
        trn_triplet_graph_options go;
        trn_triplet_graph_options_init(&go);
        go.registration_loops = 0;
        ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, s.t, &go, 0, s.Pe, &rep, NULL), TRN_OK);
        ck_assert_int_eq(rep.loops_registered, 0);
        ck_assert_int_eq(trn_network_dproj(s.m, s.Pe, s.P, &d), TRN_OK);
        ck_assert_double_le(d, 1e-18);
        go.registration_loops = -1;
        ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, s.t, &go, 0, s.Pe, &rep, NULL),
                         TRN_ERR_INVALID_ARGUMENT);
    }
    scene_free(&s);

    s = scene_make(221, 12, 720, 0.5, 1);
    ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, s.t, NULL, 50, s.Pe, &rep, NULL), TRN_OK);
    ck_assert_double_le(rep.rmse, 0.8);
    trn_network_ba_report b;
    double *Pt = malloc(12 * s.m * sizeof(double));
    memcpy(Pt, s.P, 12 * s.m * sizeof(double));
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Pt, NULL, 50, &b), TRN_OK);
    ck_assert_double_eq_tol(rep.rmse_ba, b.rmse_final, 1e-6 * b.rmse_final);
    ck_assert_double_le(rep.rmse_ba, rep.rmse);
    free(Pt);

    /* two rings: views 0..11 (720 tracks) and 12..19 (240 tracks), no track shared */
    scene r2 = scene_make(222, 8, 240, 0.5, 1);
    const size_t M = 20, N = s.n + r2.n;
    double *t = malloc(2 * N * M * sizeof(double)), *P = malloc(12 * M * sizeof(double));
    for (size_t i = 0; i < 2 * N * M; ++i)
        t[i] = NAN;
    for (size_t k = 0; k < s.n; ++k)
        memcpy(t + 2 * k * M, s.t + 2 * k * s.m, 2 * s.m * sizeof(double));
    for (size_t k = 0; k < r2.n; ++k)
        memcpy(t + 2 * ((s.n + k) * M + 12), r2.t + 2 * k * r2.m, 2 * r2.m * sizeof(double));
    /* a partial result, said so: every output written */
    ck_assert_int_eq(trn_network_calibrate_graph(M, N, t, NULL, 10, P, &rep, comp), TRN_ERR_DISCONNECTED);
    ck_assert_int_eq(rep.components_calibrated, 2); /* each ring in its own frame */
    for (size_t v = 0; v < 12; ++v)
        ck_assert_int_eq(comp[v], comp[0]);
    for (size_t v = 12; v < M; ++v)
        ck_assert_int_eq(comp[v], comp[12]);
    ck_assert_int_ne(comp[0], comp[12]);
    ck_assert_int_ge(comp[12], 0);
    ck_assert_int_gt(rep.ba_iterations, 0);
    ck_assert_double_le(rep.rmse_ba, 0.75);
    double d1 = -1.0, d2 = -1.0;
    ck_assert_int_eq(trn_network_dproj(12, P, s.P, &d1), TRN_OK);
    ck_assert_int_eq(trn_network_dproj(8, P + 12 * 12, r2.P, &d2), TRN_OK);
    ck_assert_double_le(d1, 1e-4);
    ck_assert_double_le(d2, 1e-3);
    /* one view that sees nothing: left at zero, component -1 */
    for (size_t k = 0; k < N; ++k)
        t[2 * (k * M + 19)] = t[2 * (k * M + 19) + 1] = NAN;
    ck_assert_int_eq(trn_network_calibrate_graph(M, N, t, NULL, 5, P, &rep, comp), TRN_ERR_DISCONNECTED);
    ck_assert_int_eq(comp[19], -1);
    for (int i = 0; i < 12; ++i)
        ck_assert_double_eq(P[12 * 19 + (size_t)i], 0.0);
    ck_assert_int_ge(comp[12], 0);
    ck_assert_int_eq(trn_network_calibrate_graph(M, N, t, NULL, -1, P, &rep, comp), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_network_calibrate_graph(M, N, NULL, NULL, 5, P, &rep, comp), TRN_ERR_NULL_POINTER);
    free(t), free(P);
    scene_free(&r2);
    scene_free(&s);
}
END_TEST

/* A graph whose views form a closed band, given in a scrambled order (a 48-view ring, views
 * v -> 7 v + 3 mod 48; cluster_threshold lowered to 30): calibrated as a ring in the order the
 * view graph's Laplacian gives (report ring_order 1), at the minimum trn_network_calibrate
 * reaches on the ordered ring (BA RMSE to 1e-6 relative). An open sequence is no band: the
 * clusters take it (ring_order 0). A ring_order other than 0 or 1: TRN_ERR_INVALID_ARGUMENT. */
START_TEST(test_graph_band_as_a_ring)
{
    scene s = scene_make(233, 48, 1500, 0.5, 1);
    double *t = malloc(2 * s.n * s.m * sizeof(double));
    for (size_t r = 0; r < s.n; ++r)
        for (size_t v = 0; v < s.m; ++v)
            memcpy(t + 2 * (r * s.m + (7 * v + 3) % s.m), s.t + 2 * (r * s.m + v), 2 * sizeof(double));
    trn_triplet_graph_options lo;
    trn_triplet_graph_options_init(&lo);
    lo.cluster_threshold = 30;
    trn_network_report rep, ring;
    int comp[48];
    ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, t, &lo, 50, s.Pe, &rep, comp), TRN_OK);
    ck_assert_int_eq(rep.ring_order, 1);
    for (size_t v = 0; v < s.m; ++v) {
        ck_assert_int_eq(comp[v], 0);
        ck_assert_double_gt(fabs(s.Pe[12 * v]) + fabs(s.Pe[12 * v + 5]) + fabs(s.Pe[12 * v + 10]), 0.0);
    }
    double *Pr = malloc(12 * s.m * sizeof(double));
    ck_assert_int_eq(trn_network_calibrate(s.m, s.n, s.t, NULL, Pr, &ring), TRN_OK);
    ck_assert_double_le(fabs(rep.rmse_ba - ring.rmse_ba), 1e-6 * ring.rmse_ba);
    lo.ring_order = 2;
    ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, t, &lo, 50, s.Pe, &rep, comp), TRN_ERR_INVALID_ARGUMENT);
    lo.ring_order = 1;
    scene o = scene_make(234, 48, 1500, 0.5, 0);
    ck_assert_int_eq(trn_network_calibrate_graph(o.m, o.n, o.t, &lo, 50, o.Pe, &rep, comp), TRN_OK);
    ck_assert_int_eq(rep.ring_order, 0);
    free(t), free(Pr);
    scene_free(&s), scene_free(&o);
}
END_TEST

/* Clusters that share two cameras only (48-view ring; A = views 0-19, B = 18-37, C = 36-47 and
 * 0-1, each the true cameras in a frame of its own): the links of two shared cameras join them
 * (three or more would leave every cluster alone: TRN_ERR_DISCONNECTED before), and the finish
 * ends at the minimum the bundle adjustment reaches from the true cameras (BA RMSE to 1e-6). */
START_TEST(test_graph_clusters_two_shared_views)
{
    scene s = scene_make(235, 48, 1500, 0.5, 1);
    static const size_t first[4] = {0, 20, 40, 54};
    size_t views[54];
    unsigned char inner[54];
    for (size_t i = 0; i < 20; ++i)
        views[i] = i, views[20 + i] = 18 + i;
    for (size_t i = 0; i < 14; ++i)
        views[40 + i] = (36 + i) % 48;
    memset(inner, 1, sizeof inner);
    trn_graph_clusters c = {3, (size_t *)first, views, inner};
    double C[54 * 12], rmse[3] = {0.5, 0.5, 0.5};
    trn_rng rng;
    trn_rng_seed(&rng, 99);
    for (size_t k = 0; k < 3; ++k) {
        double G[16];
        for (int i = 0; i < 16; ++i)
            G[i] = (i % 5 == 0 ? 1.0 : 0.0) + 0.3 * (2.0 * trn_rng_uniform(&rng) - 1.0);
        for (size_t i = first[k]; i < first[k + 1]; ++i)
            trn_la_matmul(3, 4, 4, s.P + 12 * views[i], G, C + 12 * i);
    }
    trn_network_report rep;
    ck_assert_int_eq(trn_graph_clusters_register(s.m, s.n, s.t, &c, C, rmse, NULL, NULL, 100, s.Pe, &rep), TRN_OK);
    double *Po = malloc(12 * s.m * sizeof(double));
    memcpy(Po, s.P, 12 * s.m * sizeof(double));
    trn_network_ba_report br;
    ck_assert_int_eq(trn_network_bundle_adjust(s.m, s.n, s.t, Po, NULL, 200, &br), TRN_OK);
    ck_assert_double_le(fabs(rep.rmse_ba - br.rmse_final), 1e-6 * br.rmse_final);
    free(Po);
    scene_free(&s);
}
END_TEST

/* The clusters' three public steps (trinocular/network.h: trn_graph_clusters_make,
 * trn_graph_cluster_tracks and _calibrate, trn_graph_clusters_register), run one by one as a
 * distributed caller runs them, give trn_network_calibrate_graph's cameras bitwise: a 48-view
 * ring, 0.5 px, cluster_threshold lowered to 30 and ring_order off so that it goes by
 * clusters (small enough for valgrind). Bad input: exact statuses. */
START_TEST(test_graph_clusters_steps)
{
    scene s = scene_make(233, 48, 1500, 0.5, 1);
    trn_network_report rep, rs;
    trn_triplet_graph_options lo;
    trn_triplet_graph_options_init(&lo);
    lo.cluster_threshold = 30;
    lo.ring_order = 0;
    ck_assert_int_eq(trn_network_calibrate_graph(s.m, s.n, s.t, &lo, 50, s.Pe, &rep, NULL), TRN_OK);
    ck_assert_int_gt(rep.segments, 1);
    trn_graph_clusters c;
    ck_assert_int_eq(trn_graph_clusters_make(s.m, s.n, s.t, &lo, &c), TRN_OK);
    ck_assert_int_eq((int)c.count, rep.segments);
    double *C = calloc(12 * c.first[c.count], sizeof(double)), *rmse = calloc(c.count, sizeof(double));
    int *its = calloc(c.count, sizeof(int)), sum = 0;
    for (size_t k = 0; k < c.count; ++k) {
        const size_t L = c.first[k + 1] - c.first[k];
        size_t ns = 0, ns2 = 0;
        ck_assert_int_eq(trn_graph_cluster_tracks(s.m, s.n, s.t, &c, k, &ns, NULL), TRN_OK);
        ck_assert_uint_gt(ns, 0);
        double *sub = malloc(2 * ns * L * sizeof(double));
        ck_assert_int_eq(trn_graph_cluster_tracks(s.m, s.n, s.t, &c, k, &ns2, sub), TRN_OK);
        ck_assert_uint_eq(ns, ns2);
        ck_assert_int_eq(trn_graph_cluster_calibrate(L, ns, sub, &lo, 50, C + 12 * c.first[k], rmse + k, its + k),
                         TRN_OK);
        ck_assert_double_gt(rmse[k], 0.3);
        ck_assert_double_lt(rmse[k], 0.7); /* 0.5 px of noise */
        sum += its[k];
        free(sub);
    }
    double *P = malloc(12 * s.m * sizeof(double));
    ck_assert_int_eq(trn_graph_clusters_register(s.m, s.n, s.t, &c, C, rmse, its, &lo, 50, P, &rs), TRN_OK);
    ck_assert_mem_eq(P, s.Pe, 12 * s.m * sizeof(double));
    ck_assert_double_eq(rs.rmse_ba, rep.rmse_ba);
    ck_assert_int_eq(rs.segment_ba_iterations, sum);
    ck_assert_int_eq(rs.segment_ba_iterations, rep.segment_ba_iterations);
    /* bad input */
    size_t ns = 0;
    ck_assert_int_eq(trn_graph_cluster_tracks(s.m, s.n, s.t, &c, c.count, &ns, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_graph_cluster_tracks(s.m, s.n, NULL, &c, 0, &ns, NULL), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_graph_cluster_tracks(s.m - 1, s.n, s.t, &c, 0, &ns, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_graph_clusters_register(s.m, s.n, s.t, &c, C, rmse, its, NULL, -1, P, &rs),
                     TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_graph_clusters_register(s.m, s.n, s.t, &c, NULL, rmse, its, NULL, 50, P, &rs),
                     TRN_ERR_NULL_POINTER);
    C[5] = NAN;
    ck_assert_int_eq(trn_graph_clusters_register(s.m, s.n, s.t, &c, C, rmse, its, NULL, 50, P, &rs), TRN_ERR_NONFINITE);
    ck_assert_int_eq(trn_graph_cluster_calibrate(2, 10, s.t, NULL, 50, P, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_graph_cluster_calibrate(20, 10, s.t, NULL, -1, P, NULL, NULL), TRN_ERR_INVALID_ARGUMENT);
    trn_graph_clusters_free(&c);
    ck_assert_ptr_null(c.first);
    trn_graph_clusters_free(&c); /* twice, and NULL: allowed */
    trn_graph_clusters_free(NULL);
    trn_triplet_graph_options go;
    trn_triplet_graph_options_init(&go);
    go.cluster_views = 5;
    ck_assert_int_eq(trn_graph_clusters_make(s.m, s.n, s.t, &go, &c), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_graph_clusters_make(s.m, s.n, NULL, NULL, &c), TRN_ERR_NULL_POINTER);
    for (size_t k = 0; k < s.n; ++k) /* a view that sees nothing: not one connected graph */
        s.t[2 * (k * s.m + 27)] = s.t[2 * (k * s.m + 27) + 1] = NAN;
    ck_assert_int_eq(trn_graph_clusters_make(s.m, s.n, s.t, NULL, &c), TRN_ERR_DISCONNECTED);
    ck_assert_ptr_null(c.first);
    s.t[0] = INFINITY;
    ck_assert_int_eq(trn_graph_clusters_make(s.m, s.n, s.t, NULL, &c), TRN_ERR_NONFINITE);
    free(C), free(rmse), free(its), free(P);
    scene_free(&s);
}
END_TEST

static Suite *network_suite(void)
{
    Suite *s = suite_create("network");
    TCase *t = tcase_create("two_view");
    tcase_add_test(t, test_eight_point_noiseless);
    tcase_add_test(t, test_two_view_bad_input);
    tcase_add_test(t, test_fundamental_robust);
    suite_add_tcase(s, t);
    t = tcase_create("triplet");
    tcase_add_test(t, test_triplet_cameras_keep_fundamentals);
    tcase_add_test(t, test_triplet_gamma_noiseless);
    tcase_add_test(t, test_triplet_homography);
    tcase_add_test(t, test_loop_constraints_noiseless_and_gradient);
    tcase_add_test(t, test_loop_linear_system);
    tcase_add_test(t, test_loop_alternating);
    tcase_add_test(t, test_register_loop_and_pair);
    tcase_add_test(t, test_camera_from_estimates);
    tcase_add_test(t, test_transfer_gamma_noiseless);
    tcase_add_test(t, test_triplet_gamma_ransac);
    suite_add_tcase(s, t);
    t = tcase_create("pipeline");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, test_dproj_invariance);
    tcase_add_test(t, test_calibrate_noiseless);
    tcase_add_test(t, test_calibrate_segments_noiseless);
    tcase_add_test(t, test_calibrate_segments_noisy);
    tcase_add_test(t, test_calibrate_small_noisy_ring);
    tcase_add_test(t, test_calibrate_bad_input);
    tcase_add_test(t, test_calibrate_outliers);
    tcase_add_test(t, test_network_rmse);
    tcase_add_test(t, test_reprojection_jacobian);
    tcase_add_test(t, test_bundle_adjust_reaches_truth_optimum);
    tcase_add_test(t, test_bundle_adjust_stationary);
    suite_add_tcase(s, t);
    t = tcase_create("graph");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, test_cycle_basis);
    tcase_add_test(t, test_triplet_graph_ring);
    tcase_add_test(t, test_calibrate_graph);
    tcase_add_test(t, test_graph_clusters_steps);
    tcase_add_test(t, test_graph_band_as_a_ring);
    tcase_add_test(t, test_graph_clusters_two_shared_views);
    suite_add_tcase(s, t);
    /* the paper's Dinosaur size */
    t = tcase_create("dinosaur");
    tcase_set_timeout(t, 120);
    tcase_add_test(t, test_calibrate_noisy_ring);
    suite_add_tcase(s, t);
    return s;
}

int main(void)
{
    return tu_run(network_suite());
}
