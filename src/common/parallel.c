/* trn_parallel_for (common/parallel.h). */
#define _POSIX_C_SOURCE 200809L
#include "common/parallel.h"

#include <pthread.h>
#include <unistd.h>

typedef struct pool_job {
    size_t count, next;
    void (*fn)(void *ctx, size_t i);
    void *ctx;
    pthread_mutex_t lock;
} pool_job;

static void *worker(void *arg)
{
    pool_job *job = (pool_job *)arg;
    for (;;) {
        pthread_mutex_lock(&job->lock);
        const size_t i = job->next < job->count ? job->next++ : job->count;
        pthread_mutex_unlock(&job->lock);
        if (i >= job->count)
            return NULL;
        job->fn(job->ctx, i);
    }
}

size_t trn_pool_size(int threads, size_t count)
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

void trn_parallel_for(size_t count, int threads, void (*fn)(void *ctx, size_t i), void *ctx)
{
    pool_job job = {count, 0, fn, ctx, PTHREAD_MUTEX_INITIALIZER};
    const size_t workers = trn_pool_size(threads, count);
    pthread_t pool[256];
    size_t started = 0;
    while (workers > 1 && started < workers - 1 && pthread_create(&pool[started], NULL, worker, &job) == 0)
        ++started;
    worker(&job);
    for (size_t w = 0; w < started; ++w)
        pthread_join(pool[w], NULL);
    pthread_mutex_destroy(&job.lock);
}
