/* OpenBLAS held to one thread during a call (blas_threads.h). */
#include "common/blas_threads.h"

#if defined(__GNUC__) || defined(__clang__)
extern int openblas_get_num_threads(void) __attribute__((weak));
extern void openblas_set_num_threads(int) __attribute__((weak));
#define TRN_HAVE_WEAK_OPENBLAS 1
#endif

int trn_blas_single_begin(void)
{
#ifdef TRN_HAVE_WEAK_OPENBLAS
    if (openblas_get_num_threads && openblas_set_num_threads) {
        const int previous = openblas_get_num_threads();
        if (previous > 1) {
            openblas_set_num_threads(1);
            return previous;
        }
    }
#endif
    return 0;
}

void trn_blas_single_end(int previous)
{
#ifdef TRN_HAVE_WEAK_OPENBLAS
    if (previous > 0 && openblas_set_num_threads)
        openblas_set_num_threads(previous);
#else
    (void)previous;
#endif
}
