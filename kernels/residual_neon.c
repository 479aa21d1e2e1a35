/* The residual kernels for neon: the shared body over the neon vocabulary. */
#include "simd_neon.h"
#define KSUFFIX neon
#include "residual_body.h"
