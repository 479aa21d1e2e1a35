/* The estimator's robust default: its stages (src/estimate/robust.h) against
 * independent constructions, and trn_estimate with the defaults on clean, contaminated,
 * planar-dominant, planar and random data. */
#include "test_util.h"
#include "trinocular.h"
#include "estimate/robust.h"
#include "common/linalg.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* pixel triplets of points X (n x 4) through cameras P */
static void project(const double P[36], size_t n, const double *X, double *t)
{
    for (size_t k = 0; k < n; ++k)
        for (int j = 0; j < 3; ++j) {
            double p[3];
            for (int r = 0; r < 3; ++r)
                p[r] = tu_dot(P + 12 * j + 4 * r, X + 4 * k, 4);
            t[6 * k + 2 * j] = p[0] / p[2], t[6 * k + 2 * j + 1] = p[1] / p[2];
        }
}

static double geometric(const double C[36], size_t n, const double *t)
{
    double rms = -1.0;
    ck_assert_int_eq(trn_geometric_error(C, n, t, 6, &rms, NULL), TRN_OK);
    return rms;
}

/* BA from the true cameras on the true inliers: the reference of every accuracy test */
static double ba_truth(const double P[36], size_t n, const double *t)
{
    trn_lm_options lo;
    trn_lm_options_init(&lo);
    lo.function_tolerance = 1e-12;
    double C[36];
    ck_assert_int_eq(trn_bundle_adjust(P, n, t, 6, &lo, C, NULL, NULL, NULL), TRN_OK);
    return geometric(C, n, t);
}

/* wrong matches in every fifth row from the second on: image (k % 3) gets another row's point */
static void contaminate(size_t n, double *t, unsigned char *truth, int every)
{
    for (size_t k = 0; k < n; ++k) {
        truth[k] = k % (size_t)every != 1;
        if (!truth[k]) {
            const int j = (int)(k % 3);
            const size_t o = (k + n / 2 + 7) % n;
            t[6 * k + 2 * j] = t[6 * o + 2 * j], t[6 * k + 2 * j + 1] = t[6 * o + 2 * j + 1];
        }
    }
}

START_TEST(test_noise_estimate)
{
    /* chi^2_3 samples scaled by sigma^2: the estimate is within 5% of sigma (m = 4000) */
    enum { M = 4000 };
    static double s[M];
    static unsigned char mask[M];
    trn_rng rng;
    trn_rng_seed(&rng, 3);
    const double sigma = 0.7;
    for (int k = 0; k < M; ++k) {
        double v[3];
        trn_rng_normal_vector(&rng, v, 3);
        s[k] = sigma * sigma * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        mask[k] = s[k] <= TRN_CHI2_3_Q995 * sigma * sigma; /* the truncation the threshold makes */
    }
    const double est = trn_est_noise(M, s, mask, 0);
    ck_assert_msg(fabs(est / sigma - 1.0) < 0.05, "noise %g for %g", est, sigma);
    /* 3m <= dof: no estimate */
    memset(mask, 0, sizeof mask);
    mask[0] = mask[1] = 1;
    ck_assert_double_eq(trn_est_noise(M, s, mask, 18), -1.0);
    /* the threshold: 3.58 sigma, clamped */
    ck_assert_double_eq_tol(trn_est_threshold(1.0, 10.0), sqrt(TRN_CHI2_3_Q995), 1e-12);
    ck_assert_double_eq(trn_est_threshold(100.0, 10.0), 10.0);
    ck_assert_double_eq(trn_est_threshold(0.0, 10.0), TRN_ROBUST_MIN_THRESHOLD);
    ck_assert_double_eq(trn_est_threshold(-1.0, 10.0), 10.0);
}
END_TEST

START_TEST(test_subset)
{
    size_t idx[100];
    trn_est_subset(1000, 100, 7, idx);
    for (int q = 1; q < 100; ++q)
        ck_assert_uint_lt(idx[q - 1], idx[q]);
    ck_assert_uint_lt(idx[99], 1000);
    trn_est_subset(100, 100, 7, idx);
    for (int q = 0; q < 100; ++q)
        ck_assert_uint_eq(idx[q], (size_t)q);
    /* every fifth row: a random subset sees about a fifth of them (an evenly strided one
     * with stride 100 sees all or none) */
    static size_t big[1000];
    trn_est_subset(100000, 1000, 11, big);
    int fifth = 0;
    for (int q = 0; q < 1000; ++q)
        fifth += big[q] % 5 == 0;
    ck_assert_int_gt(fifth, 150);
    ck_assert_int_lt(fifth, 250);
}
END_TEST

START_TEST(test_median_and_extent)
{
    double a[5] = {5, 1, 4, 2, 3}, b[4] = {4, 1, 3, 2};
    ck_assert_double_eq(trn_median(a, 5), 3.0);
    ck_assert_double_eq(trn_median(b, 4), 2.5);
    /* the extent ignores a point sent far away: 9 points on a circle of radius 10 around
     * (100, 50) in every image, one at 1e8 px */
    double t[60], work[10];
    for (int k = 0; k < 10; ++k)
        for (int j = 0; j < 3; ++j) {
            const double th = 2.0 * 3.14159265358979 * k / 9.0;
            t[6 * k + 2 * j] = k == 9 ? 1e8 : 100.0 + 10.0 * cos(th);
            t[6 * k + 2 * j + 1] = k == 9 ? 1e8 : 50.0 + 10.0 * sin(th);
        }
    const double e = trn_est_extent(10, t, 6, work);
    ck_assert_msg(e > 8.0 && e < 12.0, "extent %g", e);
}
END_TEST

START_TEST(test_msac)
{
    const double s[5] = {0.5, 2.0, 4.0, 9.0, INFINITY};
    unsigned char mask[5];
    double cost;
    ck_assert_uint_eq(trn_est_msac(5, s, 4.0, mask, &cost), 3);
    ck_assert_double_eq(cost, 0.5 + 2.0 + 4.0 + 4.0 + 4.0);
    ck_assert(mask[0] && mask[1] && mask[2] && !mask[3] && !mask[4]);
}
END_TEST

/* a scene plane through the origin: n x 4 points on it */
static void plane_points(trn_rng *rng, size_t n, const double nrm[3], double *X)
{
    for (size_t k = 0; k < n; ++k) {
        double v[3];
        for (int c = 0; c < 3; ++c)
            v[c] = 4.0 * trn_rng_uniform(rng) - 2.0;
        const double d = tu_dot(v, nrm, 3) / tu_dot(nrm, nrm, 3);
        for (int c = 0; c < 3; ++c)
            X[4 * k + c] = v[c] - d * nrm[c];
        X[4 * k + 3] = 1.0;
    }
}

START_TEST(test_homography_and_plane_parallax)
{
    /* exact data: four points of a plane give the homography pair that maps every other point
     * of it (to 1e-9 px); two points off it complete cameras that reproduce every triplet */
    trn_scene_options so;
    trn_scene_options_init(&so);
    double P[36], X[4 * 40], t[6 * 40];
    ck_assert_int_eq(trn_scene_generate(&so, 5, 40, P, X, t), TRN_OK);
    trn_rng rng;
    trn_rng_seed(&rng, 9);
    const double nrm[3] = {0.3, -0.2, 1.0};
    plane_points(&rng, 30, nrm, X); /* rows 0..29 on the plane, 30..39 off it */
    project(P, 40, X, t);
    const double *rows[4] = {t, t + 6, t + 12, t + 18};
    double H[18], C[36];
    ck_assert_int_eq(trn_est_homography4(rows, H), 0);
    for (int k = 0; k < 30; ++k)
        ck_assert_double_lt(trn_est_plane_error(H, t + 6 * k), 1e-18 * 1e6);
    for (int k = 30; k < 40; ++k)
        ck_assert_double_gt(trn_est_plane_error(H, t + 6 * k), 1e-2);
    ck_assert_int_eq(trn_est_plane_parallax(H, t + 6 * 30, t + 6 * 31, C), 0);
    double s[40];
    ck_assert_int_eq(trn_est_sampson_sq(C, 40, t, 6, s), TRN_OK);
    for (int k = 0; k < 40; ++k)
        ck_assert_msg(s[k] < 1e-12, "row %d: %g px^2", k, s[k]);
    /* the plane's noise estimate: exact plane data give ~0, the scene (off-plane rows) not */
    unsigned char mask[40];
    memset(mask, 1, 30);
    memset(mask + 30, 0, 10);
    ck_assert_double_lt(trn_est_plane_noise(40, t, 6, mask), 1e-6);
    memset(mask, 1, 40);
    ck_assert_double_gt(trn_est_plane_noise(40, t, 6, mask), 0.1);
    /* on the plane: no parallax */
    ck_assert_int_eq(trn_est_plane_parallax(H, t, t + 6, C), -1);
    /* three collinear points: no basis */
    double line[24];
    for (int a = 0; a < 4; ++a)
        for (int j = 0; j < 3; ++j)
            line[6 * a + 2 * j] = 10.0 * a + (a == 3) * 5.0 + j, line[6 * a + 2 * j + 1] = a == 3 ? 40.0 : 3.0 * a;
    const double *lr[4] = {line, line + 6, line + 12, line + 18};
    ck_assert_int_eq(trn_est_homography4(lr, H), -1);
}
END_TEST

START_TEST(test_sample_check)
{
    trn_scene_options so;
    trn_scene_options_init(&so);
    double P[36], X[4 * 6], t[36];
    ck_assert_int_eq(trn_scene_generate(&so, 2, 6, P, X, t), TRN_OK);
    ck_assert_int_eq(trn_est_sample_ok(t, 0.5, 1.5), 1);
    double d[36];
    memcpy(d, t, sizeof d); /* a duplicated point in image 2 */
    d[6 * 4 + 2] = d[6 * 1 + 2], d[6 * 4 + 3] = d[6 * 1 + 3];
    ck_assert_int_eq(trn_est_sample_ok(d, 0.5, 1.5), 0);
    memcpy(d, t, sizeof d); /* three collinear points in image 1 */
    d[6 * 2] = 0.5 * (d[0] + d[6]), d[6 * 2 + 1] = 0.5 * (d[1] + d[7]);
    ck_assert_int_eq(trn_est_sample_ok(d, 0.5, 1.5), 0);
    /* five of the six on one plane */
    trn_rng rng;
    trn_rng_seed(&rng, 4);
    const double nrm[3] = {1.0, 0.5, 0.2};
    plane_points(&rng, 5, nrm, X);
    project(P, 6, X, d);
    ck_assert_int_eq(trn_est_sample_ok(d, 0.5, 1.5), 0);
}
END_TEST

/* the default on a synthetic scene; returns the status, fills C, mask, the report */
static trn_status estimate_default(size_t n, const double *t, double C[36], unsigned char *mask, trn_ransac_report *rep)
{
    trn_estimate_result r;
    memset(&r, 0, sizeof r);
    r.inliers = mask;
    const trn_status st = trn_estimate(n, t, 6, NULL, &r);
    if (st == TRN_OK) {
        memcpy(C, r.cameras, 36 * sizeof(double));
        ck_assert_uint_eq(r.inlier_count, r.ransac.inliers);
        size_t m = 0;
        for (size_t k = 0; k < n; ++k)
            m += mask[k];
        ck_assert_uint_eq(m, r.inlier_count);
    }
    if (rep)
        *rep = r.ransac;
    return st;
}

START_TEST(test_default_clean)
{
    /* clean scenes, 1 px: at least 95% of the triplets kept, the geometric error within 2%
     * of bundle adjustment from the true cameras (measured 0.0-0.4%, bench/default_path.py) */
    enum { N = 100 };
    static double t[6 * N];
    static unsigned char mask[N];
    for (uint64_t seed = 0; seed < 3; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36], C[36];
        ck_assert_int_eq(trn_scene_generate(&so, 40 + seed, N, P, NULL, t), TRN_OK);
        trn_ransac_report rep;
        ck_assert_int_eq(estimate_default(N, t, C, mask, &rep), TRN_OK);
        size_t kept = 0;
        for (int k = 0; k < N; ++k)
            kept += mask[k];
        ck_assert_uint_ge(kept, 95);
        const double g = geometric(C, N, t), ref = ba_truth(P, N, t);
        ck_assert_msg(g <= 1.02 * ref, "seed %d: %g px, BA from the truth %g px", (int)seed, g, ref);
        ck_assert_msg(rep.noise > 0.8 && rep.noise < 1.2, "noise %g px (1 px)", rep.noise);
        ck_assert_double_eq_tol(rep.threshold, sqrt(TRN_CHI2_3_Q995) * rep.noise, 0.5);
        ck_assert_int_ge(rep.candidates, 1);
        ck_assert_int_ge(rep.regrowth_rounds, 1);
    }
}
END_TEST

START_TEST(test_default_contaminated)
{
    /* 20% wrong matches: at least 95% of the true inliers kept, at most one wrong match,
     * the geometric error on the true inliers within 3% of BA from the true cameras */
    enum { N = 200 };
    static double t[6 * N], clean[6 * N];
    static unsigned char mask[N], truth[N];
    for (uint64_t seed = 0; seed < 3; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 1.0;
        double P[36], C[36];
        ck_assert_int_eq(trn_scene_generate(&so, 60 + seed, N, P, NULL, t), TRN_OK);
        contaminate(N, t, truth, 5);
        size_t m = 0;
        for (int k = 0; k < N; ++k)
            if (truth[k])
                memcpy(clean + 6 * m++, t + 6 * k, 6 * sizeof(double));
        ck_assert_int_eq(estimate_default(N, t, C, mask, NULL), TRN_OK);
        size_t tp = 0, fp = 0;
        for (int k = 0; k < N; ++k)
            tp += mask[k] && truth[k], fp += mask[k] && !truth[k];
        ck_assert_msg(tp >= 0.95 * (double)m, "seed %d: %zu of %zu", (int)seed, tp, m);
        ck_assert_uint_le(fp, 1);
        const double g = geometric(C, m, clean), ref = ba_truth(P, m, clean);
        ck_assert_msg(g <= 1.03 * ref, "seed %d: %g px, BA from the truth %g px", (int)seed, g, ref);
    }
}
END_TEST

START_TEST(test_default_dominant_plane)
{
    /* 85% of the points on one plane, 15% off it, no wrong matches: every point kept, the
     * error within 2% of BA from the truth; the plane is seen */
    enum { N = 200, OFF = 30 };
    static double X[4 * N], t[6 * N];
    static unsigned char mask[N];
    for (uint64_t seed = 0; seed < 3; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        double P[36], C[36];
        ck_assert_int_eq(trn_scene_generate(&so, 80 + seed, N, P, X, t), TRN_OK);
        trn_rng rng;
        trn_rng_seed(&rng, 800 + seed);
        const double nrm[3] = {0.2, 0.3, 1.0};
        plane_points(&rng, N - OFF, nrm, X);
        project(P, N, X, t);
        for (int k = 0; k < 6 * N; ++k)
            t[k] += 0.5 * trn_rng_normal(&rng);
        trn_ransac_report rep;
        ck_assert_int_eq(estimate_default(N, t, C, mask, &rep), TRN_OK);
        size_t kept = 0;
        for (int k = 0; k < N; ++k)
            kept += mask[k];
        ck_assert_uint_ge(kept, 0.95 * N);
        ck_assert_uint_ge(rep.plane_inliers, (size_t)(0.7 * N));
        const double g = geometric(C, N, t), ref = ba_truth(P, N, t);
        ck_assert_msg(g <= 1.02 * ref, "seed %d: %g px, BA from the truth %g px", (int)seed, g, ref);
    }
}
END_TEST

START_TEST(test_default_honest_failures)
{
    /* every point on one plane (1 px): no camera off it is fixed -> TRN_ERR_NO_CONSENSUS;
     * random triplets -> TRN_ERR_NO_CONSENSUS; the result is left alone */
    enum { N = 300 };
    static double X[4 * N], t[6 * N];
    static unsigned char mask[N];
    trn_estimate_result r;
    for (uint64_t seed = 0; seed < 3; ++seed) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        double P[36];
        ck_assert_int_eq(trn_scene_generate(&so, 90 + seed, N, P, X, t), TRN_OK);
        trn_rng rng;
        trn_rng_seed(&rng, 900 + seed);
        const double nrm[3] = {0.2, 0.3, 1.0};
        plane_points(&rng, N, nrm, X);
        project(P, N, X, t);
        for (int k = 0; k < 6 * N; ++k)
            t[k] += trn_rng_normal(&rng);
        memset(&r, 0, sizeof r);
        r.cameras[0] = 12345.0;
        r.inliers = mask;
        ck_assert_int_eq(trn_estimate(N, t, 6, NULL, &r), TRN_ERR_NO_CONSENSUS);
        ck_assert_double_eq(r.cameras[0], 12345.0);
        for (int k = 0; k < 6 * N; ++k)
            t[k] = 500.0 * trn_rng_uniform(&rng);
        ck_assert_int_eq(trn_estimate(N, t, 6, NULL, &r), TRN_ERR_NO_CONSENSUS);
        ck_assert_double_eq(r.cameras[0], 12345.0);
    }
    /* too few points after rejection: 12 good triplets among 188 random ones */
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 0.5;
    double P[36];
    ck_assert_int_eq(trn_scene_generate(&so, 99, N, P, NULL, t), TRN_OK);
    trn_rng rng;
    trn_rng_seed(&rng, 999);
    for (int k = 12; k < N; ++k)
        for (int c = 0; c < 6; ++c)
            t[6 * k + c] = 500.0 * trn_rng_uniform(&rng);
    memset(&r, 0, sizeof r);
    ck_assert_int_eq(trn_estimate(N, t, 6, NULL, &r), TRN_ERR_NO_CONSENSUS);
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    o.ransac.min_inlier_ratio = -0.1;
    ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_ERR_INVALID_ARGUMENT);
}
END_TEST

START_TEST(test_default_fixed_threshold)
{
    /* a user-given threshold is the threshold: every reported inlier within it, every other
     * triplet beyond it, at the returned cameras */
    enum { N = 100 };
    static double t[6 * N];
    static unsigned char mask[N], truth[N];
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 1.0;
    double P[36], s[N];
    ck_assert_int_eq(trn_scene_generate(&so, 7, N, P, NULL, t), TRN_OK);
    contaminate(N, t, truth, 4);
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    o.ransac.threshold = 2.5;
    trn_estimate_result r;
    memset(&r, 0, sizeof r);
    r.inliers = mask;
    ck_assert_int_eq(trn_estimate(N, t, 6, &o, &r), TRN_OK);
    ck_assert_double_eq(r.ransac.threshold, 2.5);
    ck_assert_int_eq(trn_est_sampson_sq(r.cameras, N, t, 6, s), TRN_OK);
    int off = 0;
    for (int k = 0; k < N; ++k)
        off += mask[k] != (s[k] <= 2.5 * 2.5);
    ck_assert_int_le(off, 1); /* the final fit may move a boundary triplet (0.5% of 100) */
}
END_TEST

START_TEST(test_default_deterministic)
{
    /* the same seed, the same cameras to the bit */
    enum { N = 150 };
    static double t[6 * N];
    static unsigned char mask[N], truth[N];
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 1.0;
    double P[36], C1[36], C2[36];
    ck_assert_int_eq(trn_scene_generate(&so, 8, N, P, NULL, t), TRN_OK);
    contaminate(N, t, truth, 3);
    ck_assert_int_eq(estimate_default(N, t, C1, mask, NULL), TRN_OK);
    ck_assert_int_eq(estimate_default(N, t, C2, mask, NULL), TRN_OK);
    ck_assert_int_eq(memcmp(C1, C2, sizeof C1), 0);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("robust");
    TCase *stages = tcase_create("stages");
    tcase_add_test(stages, test_noise_estimate);
    tcase_add_test(stages, test_subset);
    tcase_add_test(stages, test_msac);
    tcase_add_test(stages, test_median_and_extent);
    tcase_add_test(stages, test_homography_and_plane_parallax);
    tcase_add_test(stages, test_sample_check);
    suite_add_tcase(s, stages);
    TCase *d = tcase_create("default");
    tcase_set_timeout(d, 120);
    tcase_add_test(d, test_default_clean);
    tcase_add_test(d, test_default_contaminated);
    tcase_add_test(d, test_default_dominant_plane);
    tcase_add_test(d, test_default_honest_failures);
    tcase_add_test(d, test_default_fixed_threshold);
    tcase_add_test(d, test_default_deterministic);
    suite_add_tcase(s, d);
    return tu_run(s);
}
