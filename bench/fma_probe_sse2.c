/* The peak probe in the sse2 vocabulary (bench/fma_probe_body.h). */
#include "simd_sse2.h"
#define PROBE trn_bench_fma_probe_sse2
#include "fma_probe_body.h"
