/* Internal: OpenBLAS held to one thread for the length of a call. The library's LAPACK and
 * BLAS calls are small (3x3 to a few hundred unknowns, or CHOLMOD's supernodes on 2 cores);
 * with OpenBLAS's own threads awake they spend their time spinning in sched_yield (measured:
 * the 200-view graph calibration 11.5 s with two threads, 7.2 s with one; docs/parallel.md),
 * and the results then depend on the thread count. Resolved at run time through weak
 * symbols, so that another BLAS works too (then nothing is done). Not reentrant across
 * threads: the count is process-wide, as OpenBLAS keeps it. */
#ifndef TRN_COMMON_BLAS_THREADS_H
#define TRN_COMMON_BLAS_THREADS_H

/* Hold OpenBLAS at one thread; returns the count to give back (0: nothing to restore). */
int trn_blas_single_begin(void);

/* Give the count back (previous from trn_blas_single_begin; 0 does nothing). */
void trn_blas_single_end(int previous);

#endif
