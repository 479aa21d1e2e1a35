/* Thread safety and determinism: two threads run the estimator (RANSAC start, TRI_EPI),
 * the kernels and the bundle adjustment on different scenes at the same time; their
 * results are bit-identical to the same calls made one after the other. Meant for a
 * ThreadSanitizer build too (-fsanitize=thread). */
#include "trinocular.h"
#include "test_util.h"

#include <check.h>
#include <pthread.h>
#include <string.h>

enum { N = 60 };

typedef struct job {
    uint64_t seed;
    trn_status st[3];
    double cameras[36], ba[36], cost, JtJ[27 * 27], Jtr[27];
} job;

static void *work(void *arg)
{
    job *j = (job *)arg;
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.noise = 0.7;
    double P[36], t[6 * N];
    if (trn_scene_generate(&so, j->seed, N, P, NULL, t) != TRN_OK)
        return NULL;
    trn_estimate_options o;
    trn_estimate_options_init(&o);
    trn_estimate_result r;
    r.inliers = NULL;
    j->st[0] = trn_estimate(N, t, 6, &o, &r);
    memcpy(j->cameras, r.cameras, sizeof j->cameras);
    trn_model m;
    j->st[1] = trn_model_from_cameras(P, NULL, &m);
    if (j->st[1] == TRN_OK)
        j->st[1] = trn_normal_equations(&m, N, t, 6, NULL, &j->cost, j->JtJ, j->Jtr);
    double g;
    j->st[2] = trn_bundle_adjust(r.cameras, N, t, 6, NULL, j->ba, NULL, &g, NULL);
    return NULL;
}

START_TEST(test_concurrent_equals_sequential)
{
    job seq[2], par[2];
    memset(seq, 0, sizeof seq);
    memset(par, 0, sizeof par);
    /* the threads first: they also race for the kernels' one-time dispatch */
    pthread_t th[2];
    for (int k = 0; k < 2; ++k) {
        seq[k].seed = par[k].seed = 40 + (uint64_t)k;
        ck_assert_int_eq(pthread_create(&th[k], NULL, work, &par[k]), 0);
    }
    for (int k = 0; k < 2; ++k)
        ck_assert_int_eq(pthread_join(th[k], NULL), 0);
    for (int k = 0; k < 2; ++k)
        work(&seq[k]);
    for (int k = 0; k < 2; ++k) {
        for (int i = 0; i < 3; ++i) {
            ck_assert_int_eq(seq[k].st[i], TRN_OK);
            ck_assert_int_eq(par[k].st[i], TRN_OK);
        }
        ck_assert_mem_eq(seq[k].cameras, par[k].cameras, sizeof seq[k].cameras);
        ck_assert_mem_eq(seq[k].ba, par[k].ba, sizeof seq[k].ba);
        ck_assert_mem_eq(&seq[k].cost, &par[k].cost, sizeof(double));
        ck_assert_mem_eq(seq[k].JtJ, par[k].JtJ, sizeof seq[k].JtJ);
        ck_assert_mem_eq(seq[k].Jtr, par[k].Jtr, sizeof seq[k].Jtr);
    }
}
END_TEST

/* OpenBLAS's thread controls, when the BLAS is OpenBLAS (weak: NULL otherwise). */
extern int openblas_get_num_threads(void) __attribute__((weak));
extern void openblas_set_num_threads(int) __attribute__((weak));

/* trn_estimate_many: each set's result bitwise the same on 1, 2, 3 threads and the
 * cores, and bitwise trn_estimate's on the set alone with OpenBLAS on one thread (the pool
 * holds it there); a set that fails has its own status (and the call returns the first
 * failing set's); bad arguments run nothing. */
START_TEST(test_estimate_many)
{
    enum { SETS = 7, NMAX = 90 };
    static double t[SETS][6 * NMAX];
    const double *tp[SETS];
    size_t n[SETS];
    for (int i = 0; i < SETS; ++i) {
        trn_scene_options so;
        trn_scene_options_init(&so);
        so.noise = 0.8;
        double P[36];
        n[i] = i == 4 ? 3 : 40 + 8 * (size_t)i; /* set 4: too few triplets */
        ck_assert_int_eq(trn_scene_generate(&so, 70 + (uint64_t)i, i == 4 ? 10 : n[i], P, NULL, t[i]), TRN_OK);
        tp[i] = t[i];
    }
    /* trn_estimate alone with OpenBLAS on one thread, as the pool holds it (its threads
     * round otherwise: seen 1.5e-4 apart in the final cost) */
    trn_estimate_result alone[SETS];
    memset(alone, 0, sizeof alone);
    const int blas = openblas_get_num_threads && openblas_set_num_threads ? openblas_get_num_threads() : 0;
    if (blas)
        openblas_set_num_threads(1);
    for (int i = 0; i < SETS; ++i)
        alone[i].status = trn_estimate(n[i], t[i], 6, NULL, &alone[i]);
    if (blas)
        openblas_set_num_threads(blas);
    ck_assert_int_eq(alone[4].status, TRN_ERR_TOO_FEW_POINTS);
    static trn_estimate_result one[SETS];
    memset(one, 0, sizeof one);
    ck_assert_int_eq(trn_estimate_many(SETS, tp, n, 6, NULL, 1, one), TRN_ERR_TOO_FEW_POINTS);
    for (int i = 0; i < SETS; ++i) {
        ck_assert_int_eq(one[i].status, alone[i].status);
        if (alone[i].status == TRN_OK && blas)
            ck_assert_mem_eq(one[i].cameras, alone[i].cameras, sizeof one[i].cameras);
        else if (alone[i].status == TRN_OK) /* another BLAS: the same fit to its rounding */
            ck_assert_double_eq_tol(one[i].report.final_cost, alone[i].report.final_cost,
                                    1e-3 * alone[i].report.final_cost);
    }
    static const int threads[3] = {2, 3, 0};
    for (int k = 0; k < 3; ++k) {
        trn_estimate_result many[SETS];
        memset(many, 0, sizeof many);
        ck_assert_int_eq(trn_estimate_many(SETS, tp, n, 6, NULL, threads[k], many), TRN_ERR_TOO_FEW_POINTS);
        for (int i = 0; i < SETS; ++i) {
            ck_assert_int_eq(many[i].status, one[i].status);
            if (one[i].status != TRN_OK)
                continue;
            ck_assert_mem_eq(many[i].cameras, one[i].cameras, sizeof many[i].cameras);
            ck_assert_mem_eq(&many[i].report.final_cost, &one[i].report.final_cost, sizeof(double));
            ck_assert_int_eq(many[i].report.iterations, one[i].report.iterations);
            ck_assert_uint_eq(many[i].inlier_count, one[i].inlier_count);
        }
    }
    /* all good sets: TRN_OK */
    const double *good[2] = {t[0], t[1]};
    trn_estimate_result two[2];
    memset(two, 0, sizeof two);
    ck_assert_int_eq(trn_estimate_many(2, good, n, 6, NULL, 2, two), TRN_OK);
    ck_assert_mem_eq(two[1].cameras, one[1].cameras, sizeof two[1].cameras);
    /* bad arguments */
    trn_estimate_result r[SETS];
    ck_assert_int_eq(trn_estimate_many(0, tp, n, 6, NULL, 1, r), TRN_ERR_INVALID_ARGUMENT);
    ck_assert_int_eq(trn_estimate_many(SETS, NULL, n, 6, NULL, 1, r), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_estimate_many(SETS, tp, NULL, 6, NULL, 1, r), TRN_ERR_NULL_POINTER);
    ck_assert_int_eq(trn_estimate_many(SETS, tp, n, 6, NULL, 1, NULL), TRN_ERR_NULL_POINTER);
    const double *holey[2] = {t[0], NULL};
    ck_assert_int_eq(trn_estimate_many(2, holey, n, 6, NULL, 2, r), TRN_ERR_NULL_POINTER);
    /* a bad stride is every set's own error */
    memset(two, 0, sizeof two);
    ck_assert_int_eq(trn_estimate_many(2, good, n, 5, NULL, 2, two), TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(two[0].status, TRN_ERR_BAD_STRIDE);
    ck_assert_int_eq(two[1].status, TRN_ERR_BAD_STRIDE);
}
END_TEST

/* A ring by overlapping segments on two threads (trn_network_options.threads): the same
 * cameras bitwise as on one (and, under TSan, no race). */
START_TEST(test_network_segments_threads)
{
    const size_t m = 40, n = 1500;
    double *P = malloc(12 * m * sizeof(double)), *X = malloc(4 * n * sizeof(double));
    double *t = malloc(2 * n * m * sizeof(double)), *C1 = malloc(12 * m * sizeof(double));
    double *C2 = malloc(12 * m * sizeof(double));
    trn_ring_scene_options so;
    trn_ring_scene_options_init(&so);
    ck_assert_int_eq(trn_network_ring_scene(&so, 5, m, n, P, X, t), TRN_OK);
    trn_network_options o;
    trn_network_options_init(&o);
    o.segment_threshold = 20, o.segment_views = 10, o.threads = 1;
    trn_network_report r1, r2;
    ck_assert_int_eq(trn_network_calibrate(m, n, t, &o, C1, &r1), TRN_OK);
    o.threads = 2;
    ck_assert_int_eq(trn_network_calibrate(m, n, t, &o, C2, &r2), TRN_OK);
    ck_assert_int_eq(r1.segments, 8);
    ck_assert_int_eq(r2.segments, 8);
    ck_assert_int_eq(memcmp(C1, C2, 12 * m * sizeof(double)), 0);
    free(P), free(X), free(t), free(C1), free(C2);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("threads");
    TCase *tc = tcase_create("threads");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_concurrent_equals_sequential);
    tcase_add_test(tc, test_estimate_many);
    tcase_add_test(tc, test_network_segments_threads);
    suite_add_tcase(s, tc);
    return tu_run(s);
}
