/* The peak probe in the scalar vocabulary (bench/fma_probe_body.h). */
#include "simd_scalar.h"
#define PROBE trn_bench_fma_probe_scalar
#include "fma_probe_body.h"
