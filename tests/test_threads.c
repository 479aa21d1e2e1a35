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
    j->st[0] = trn_estimate(t, N, 6, &o, &r);
    memcpy(j->cameras, r.cameras, sizeof j->cameras);
    trn_model m;
    j->st[1] = trn_model_from_cameras(P, NULL, &m);
    if (j->st[1] == TRN_OK)
        j->st[1] = trn_normal_equations(&m, NULL, N, t, 6, &j->cost, j->JtJ, j->Jtr);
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

int main(void)
{
    Suite *s = suite_create("threads");
    TCase *tc = tcase_create("threads");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_concurrent_equals_sequential);
    suite_add_tcase(s, tc);
    return tu_run(s);
}
