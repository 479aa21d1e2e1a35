/* trn_estimate_many (trinocular/estimate.h): independent sets of triplets on a pool of
 * POSIX threads, each set estimated by trn_estimate exactly as alone; OpenBLAS held to one
 * thread during the call (resolved at run time: weak symbols, so that another BLAS works
 * too). */
#include "trinocular/estimate.h"
#include "common/blas_threads.h"
#include "common/parallel.h"

typedef struct many_job {
    const double *const *triplets;
    const size_t *n;
    size_t stride;
    const trn_estimate_options *options;
    trn_estimate_result *results;
} many_job;

static void run_one(void *ctx, size_t i)
{
    const many_job *job = (const many_job *)ctx;
    trn_estimate_result *r = &job->results[i];
    r->status = trn_estimate(job->n[i], job->triplets[i], job->stride, job->options, r);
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
    many_job job = {triplets, n, stride, options, results};
    const int blas_threads = trn_blas_single_begin();
    trn_parallel_for(count, threads, run_one, &job);
    trn_blas_single_end(blas_threads);
    trn_status st = TRN_OK;
    for (size_t i = 0; i < count && st == TRN_OK; ++i)
        if (results[i].status != TRN_OK)
            st = (trn_status)results[i].status;
    return st;
}
