/* The residual kernels for avx512: the shared body over the avx512 vocabulary. */
#include "simd_avx512.h"
#define KSUFFIX avx512
#include "residual_body.h"
