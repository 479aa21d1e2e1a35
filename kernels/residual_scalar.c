/* The residual kernels for scalar: the shared body over the scalar vocabulary. */
#include "simd_scalar.h"
#define KSUFFIX scalar
#include "residual_body.h"
