/* The FMA peak probe of every ISA compiled in (bench/fma_probe_body.h): bench_kernels reports
 * each kernel's flop rate as a fraction of its ISA's peak measured in the same run. */
#ifndef TRN_BENCH_FMA_PROBE_H
#define TRN_BENCH_FMA_PROBE_H

#include <string.h>

typedef double (*trn_bench_probe)(long iters, double *checksum);

double trn_bench_fma_probe_scalar(long iters, double *checksum);
double trn_bench_fma_probe_sse2(long iters, double *checksum);
double trn_bench_fma_probe_avx2(long iters, double *checksum);
double trn_bench_fma_probe_avx512(long iters, double *checksum);
double trn_bench_fma_probe_neon(long iters, double *checksum);

/* The probe of the kernel table named `isa` ("scalar", "avx2", ...), NULL if not compiled. */
static inline trn_bench_probe trn_bench_fma_probe(const char *isa)
{
    static const struct {
        const char *name;
        trn_bench_probe probe;
    } probes[] = {
        {"scalar", trn_bench_fma_probe_scalar},
#if defined(TRN_KERNEL_SSE2)
        {"sse2", trn_bench_fma_probe_sse2},
#endif
#if defined(TRN_KERNEL_AVX2)
        {"avx2", trn_bench_fma_probe_avx2},
#endif
#if defined(TRN_KERNEL_AVX512)
        {"avx512", trn_bench_fma_probe_avx512},
#endif
#if defined(TRN_KERNEL_NEON)
        {"neon", trn_bench_fma_probe_neon},
#endif
    };
    for (size_t i = 0; i < sizeof probes / sizeof probes[0]; ++i)
        if (strcmp(probes[i].name, isa) == 0)
            return probes[i].probe;
    return NULL;
}

#endif
