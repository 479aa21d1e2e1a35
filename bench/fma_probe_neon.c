/* The peak probe in the neon vocabulary (bench/fma_probe_body.h). */
#include "simd_neon.h"
#define PROBE trn_bench_fma_probe_neon
#include "fma_probe_body.h"
