/* The residual kernels for sse2: the shared body over the sse2 vocabulary. */
#include "simd_sse2.h"
#define KSUFFIX sse2
#include "residual_body.h"
