/* Shared by the libFuzzer targets: the finiteness check of outputs returned with TRN_OK. */
#ifndef TRN_FUZZ_UTIL_H
#define TRN_FUZZ_UTIL_H

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

static inline void fuzz_check_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            abort(); /* a non-finite result with TRN_OK: a finding */
}

#endif
