/* The peak probe in the avx2 vocabulary (bench/fma_probe_body.h). */
#include "simd_avx2.h"
#define PROBE trn_bench_fma_probe_avx2
#include "fma_probe_body.h"
