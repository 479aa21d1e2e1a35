/* Internal: a parallel loop over independent items on a pool of POSIX threads (the caller is
 * one of the workers). Items are handed out one at a time in index order; each writes only
 * its own outputs, so the results do not depend on the number of threads. */
#ifndef TRN_COMMON_PARALLEL_H
#define TRN_COMMON_PARALLEL_H

#include <stddef.h>

/* The pool's size: threads, or the online cores for threads <= 0; at most count and 256. */
size_t trn_pool_size(int threads, size_t count);

/* fn(ctx, i) for every i < count on trn_pool_size(threads, count) threads; a thread that
 * cannot be started leaves its items to the others (at worst the caller runs them all). */
void trn_parallel_for(size_t count, int threads, void (*fn)(void *ctx, size_t i), void *ctx);

#endif
