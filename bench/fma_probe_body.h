/* The peak probe's one body, compiled once per ISA (bench/fma_probe_<isa>.c) in that ISA's
 * vocabulary (kernels/simd_<isa>.h, V_* and VL), as the kernels are: `iters` rounds of 8
 * independent FMA chains on full vectors. Returns the flops executed (2 per lane per FMA) and
 * writes a checksum so that nothing is elided. PROBE names the function. */
double PROBE(long iters, double *checksum);

double PROBE(long iters, double *checksum)
{
    V a0 = V_SET1(1.0), a1 = V_SET1(1.1), a2 = V_SET1(1.2), a3 = V_SET1(1.3);
    V a4 = V_SET1(1.4), a5 = V_SET1(1.5), a6 = V_SET1(1.6), a7 = V_SET1(1.7);
    const V m = V_SET1(0.9999999), c = V_SET1(1e-7);
    for (long i = 0; i < iters; ++i) {
        a0 = V_FMA(a0, m, c), a1 = V_FMA(a1, m, c), a2 = V_FMA(a2, m, c), a3 = V_FMA(a3, m, c);
        a4 = V_FMA(a4, m, c), a5 = V_FMA(a5, m, c), a6 = V_FMA(a6, m, c), a7 = V_FMA(a7, m, c);
    }
    double out[VL];
    V_STORE(out, V_ADD(V_ADD(V_ADD(a0, a1), V_ADD(a2, a3)), V_ADD(V_ADD(a4, a5), V_ADD(a6, a7))));
    *checksum = out[0];
    return 16.0 * VL * (double)iters;
}
