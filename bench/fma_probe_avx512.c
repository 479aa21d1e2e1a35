/* The peak probe in the avx512 vocabulary (bench/fma_probe_body.h). */
#include "simd_avx512.h"
#define PROBE trn_bench_fma_probe_avx512
#include "fma_probe_body.h"
