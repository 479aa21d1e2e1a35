/* The residual kernels for avx2: the shared body over the avx2 vocabulary. */
#include "simd_avx2.h"
#define KSUFFIX avx2
#include "residual_body.h"
