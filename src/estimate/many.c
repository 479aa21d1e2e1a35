/* trn_estimate_many (trinocular/estimate.h): independent sets of triplets on a pool of
 * POSIX threads, each set estimated by trn_estimate exactly as alone; OpenBLAS held to one
 * thread during the call (resolved at run time: weak symbols, so that another BLAS works
 * too). */
#define _POSIX_C_SOURCE 200809L
#include "trinocular/estimate.h"
#include "common/blas_threads.h"

#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>


typedef struct many_job {
    size_t count, next;
    const double *const *triplets;
    const size_t *n;
    size_t stride;
    const trn_estimate_options *options;
    trn_estimate_result *results;
    pthread_mutex_t lock;
} many_job;

static void run_one(many_job *job, size_t i)
{
    trn_estimate_result *r = &job->results[i];
    r->status = trn_estimate(job->triplets[i], job->n[i], job->stride, job->options, r);
}

static void *worker(void *arg)
{
    many_job *job = (many_job *)arg;
    for (;;) {
        pthread_mutex_lock(&job->lock);
        const size_t i = job->next < job->count ? job->next++ : job->count;
        pthread_mutex_unlock(&job->lock);
        if (i >= job->count)
            return NULL;
        run_one(job, i);
    }
}

/* The pool's size: threads, or the online cores for threads <= 0; at most count and 256. */
static size_t pool_size(int threads, size_t count)
{
    long t = threads;
    if (t <= 0) {
        t = sysconf(_SC_NPROCESSORS_ONLN);
        if (t < 1)
            t = 1;
    }
    if ((size_t)t > count)
        t = (long)count;
    return t > 256 ? 256 : (size_t)t;
}

trn_status trn_estimate_many(size_t count, const double *const *triplets, const size_t *n, size_t stride,
                             const trn_estimate_options *options, int threads, trn_estimate_result *results)
{
    if (count == 0)
        return TRN_ERR_INVALID_ARGUMENT;
    if (!triplets || !n || !results)
        return TRN_ERR_NULL_POINTER;
    for (size_t i = 0; i < count; ++i)
        if (!triplets[i])
            return TRN_ERR_NULL_POINTER;
    many_job job = {count, 0, triplets, n, stride, options, results, PTHREAD_MUTEX_INITIALIZER};
    const int blas_threads = trn_blas_single_begin();
    const size_t workers = pool_size(threads, count);
    pthread_t pool[256];
    size_t started = 0;
    trn_status st = TRN_OK;
    /* the caller is the last worker; a worker that cannot be started leaves its sets to
     * the others */
    while (workers > 1 && started < workers - 1 && pthread_create(&pool[started], NULL, worker, &job) == 0)
        ++started;
    worker(&job);
    for (size_t w = 0; w < started; ++w)
        pthread_join(pool[w], NULL);
    trn_blas_single_end(blas_threads);
    pthread_mutex_destroy(&job.lock);
    for (size_t i = 0; i < count && st == TRN_OK; ++i)
        if (results[i].status != TRN_OK)
            st = (trn_status)results[i].status;
    return st;
}
