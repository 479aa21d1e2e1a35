/* Benchmark of the residual kernels (never a pass/fail test).
 *
 * For n in {64, 1024, 65536, 1048576} triplets: ns per triplet of every entry point on
 * every ISA this machine runs, rounds alternating the ISAs (A B A B ...) and keeping the
 * best; GFLOP/s from the exact flop count per triplet (the kernel body compiled over a
 * counting vocabulary, bench/simd_count.h); the measured double-precision FMA peak of
 * each ISA (a probe loop of 8 independent FMA chains, in this run) and the fraction of it;
 * the ratio to the scalar kernel; and the peer "materialise J with our kernel, then
 * OpenBLAS dsyrk + dgemv" against the fused normal equations; the same for the first-order
 * (TRN_ERROR_SAMPSON) residuals and normal equations.
 * JSON lines on stdout, a readable table on stderr.
 * usage: bench_kernels [--quick] */
#define _POSIX_C_SOURCE 199309L
#include "fma_probe.h"
#include "kernel.h"
#include "trinocular.h"

#include <cblas.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

extern const trn_kernel_table trn_kernels_count;
extern double trn_flop_counter;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

enum { E_RES, E_SOA, E_F32, E_JAC, E_NORMAL, E_DSYRK, E_SRES, E_SNORMAL, NENTRY };
static const char *const entry_names[NENTRY] = {"residuals",  "residuals_soa", "residuals_f32",
                                                "jacobian",   "normal_equations", "peer_materialise_dsyrk",
                                                "sampson_residuals", "sampson_normal_equations"};

typedef struct ctx {
    trn_model m;
    size_t n;
    const double *t, *soa;
    const float *tf;
    double *r, *J, *JtJ, *Jtr;
    float *rf;
} ctx;

static int run(int e, const ctx *c)
{
    double cost;
    switch (e) {
    case E_SRES:
        return trn_residuals(&c->m, TRN_ERROR_SAMPSON, c->n, c->t, 6, c->r, 3);
    case E_SNORMAL: {
        trn_normal_options no;
        trn_normal_options_init(&no);
        no.error = TRN_ERROR_SAMPSON;
        return trn_normal_equations(&c->m, c->n, c->t, 6, &no, &cost, c->JtJ, c->Jtr);
    }
    case E_RES:
        return trn_residuals(&c->m, 0, c->n, c->t, 6, c->r, 9);
    case E_SOA:
        return trn_residuals_soa(&c->m, 0, c->n, c->soa, c->n, c->r, c->n);
    case E_F32:
        return trn_residuals_f32(&c->m, 0, c->n, c->tf, 6, c->rf, 9);
    case E_JAC:
        return trn_residuals_jacobian(&c->m, 0, TRN_PARAMS_FULL, NULL, c->n, c->t, 6, c->r, c->J);
    case E_NORMAL:
        return trn_normal_equations(&c->m, c->n, c->t, 6, NULL, &cost, c->JtJ, c->Jtr);
    default: { /* the peer: J from our kernel, then BLAS */
        const int st = trn_residuals_jacobian(&c->m, 0, TRN_PARAMS_FULL, NULL, c->n, c->t, 6, c->r, c->J);
        const int rows = (int)(c->n * 9);
        cblas_dsyrk(CblasRowMajor, CblasUpper, CblasTrans, 27, rows, 1.0, c->J, 27, 0.0, c->JtJ, 27);
        cblas_dgemv(CblasRowMajor, CblasTrans, rows, 27, 1.0, c->J, 27, c->r, 1, 0.0, c->Jtr, 1);
        return st;
    }
    }
}

/* Seconds per call, best of `reps` calls. */
static double time_entry(int e, const ctx *c, int reps)
{
    double best = 1e300;
    for (int i = 0; i < reps; ++i) {
        const double t0 = now();
        if (run(e, c) != TRN_OK) {
            fprintf(stderr, "bench_kernels: %s failed\n", entry_names[e]);
            exit(1);
        }
        const double dt = now() - t0;
        if (dt < best)
            best = dt;
    }
    return best;
}

/* Flops per triplet of an entry, counted on 8 triplets by the counting kernel. */
static double flops_per_triplet(int e, const trn_model *m, const double *t)
{
    trn_kernel_args a;
    memset(&a, 0, sizeof a);
    trn_model_to_params(m, TRN_PARAMS_FULL, NULL, a.prm);
    for (int i = 0; i < 27; ++i)
        a.prmf[i] = (float)a.prm[i];
    a.nres = 9;
    static double soa[6 * 8], r[12 * 8], J[12 * 27 * 8], mask[8], acc[TRN_K_NACC];
    static float sf[6 * 8], rf[12 * 8];
    for (int k = 0; k < 8; ++k)
        for (int q = 0; q < 6; ++q) {
            soa[q * 8 + k] = t[6 * k + q];
            sf[q * 8 + k] = (float)t[6 * k + q];
            mask[k] = 1.0;
        }
    trn_flop_counter = 0.0;
    if (e == E_SRES || e == E_SNORMAL) {
        a.sampson = 1;
        a.nres = 3;
    }
    switch (e) {
    case E_SRES:
    case E_RES:
    case E_SOA:
        trn_kernels_count.residuals(&a, 8, soa, 8, r);
        break;
    case E_F32:
        trn_kernels_count.residuals_f32(&a, 8, sf, 8, rf);
        break;
    case E_JAC:
        trn_kernels_count.jacobian(&a, 8, soa, 8, r, J);
        break;
    case E_NORMAL:
    case E_SNORMAL:
        trn_kernels_count.normal(&a, 8, soa, 8, mask, acc);
        break;
    default: /* jacobian, then dsyrk (upper: 27*28/2 FMAs per row) and dgemv (27 FMAs per row) */
        trn_kernels_count.jacobian(&a, 8, soa, 8, r, J);
        trn_flop_counter += 8.0 * 9.0 * (27.0 * 28.0 + 2.0 * 27.0);
        break;
    }
    return trn_flop_counter / 8.0;
}

static double probe_peak(const trn_kernel_table *t)
{
    const trn_bench_probe probe = trn_bench_fma_probe(t->name);
    double checksum, best = 0.0;
    if (!probe)
        return 0.0;
    for (int rep = 0; rep < 5; ++rep) {
        const long iters = 4000000;
        const double t0 = now();
        const double flops = probe(iters, &checksum);
        const double dt = now() - t0;
        if (flops / dt > best)
            best = flops / dt;
    }
    return best * 1e-9;
}

int main(int argc, char **argv)
{
    const int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    static const size_t sizes_full[] = {64, 1024, 65536, 1048576}, sizes_quick[] = {64, 1024, 65536};
    const size_t *sizes = quick ? sizes_quick : sizes_full;
    const int nsizes = quick ? 3 : 4, rounds = quick ? 2 : 4;
    const size_t nmax = sizes[nsizes - 1];

    trn_scene_options o;
    trn_scene_options_init(&o);
    o.noise = 1.0;
    double P[36];
    double *t = malloc(6 * nmax * sizeof *t), *soa = malloc(6 * nmax * sizeof *soa);
    float *tf = malloc(6 * nmax * sizeof *tf), *rf = malloc(12 * nmax * sizeof *rf);
    double *r = malloc(12 * nmax * sizeof *r);
    const size_t njac = 65536;
    double *J = malloc(njac * 12 * 27 * sizeof *J), JtJ[27 * 27], Jtr[27];
    if (!t || !soa || !tf || !rf || !r || !J) {
        fprintf(stderr, "bench_kernels: out of memory\n");
        return 1;
    }
    ctx c;
    if (trn_scene_generate(&o, 1, nmax, P, NULL, t) != TRN_OK || trn_model_from_cameras(P, NULL, &c.m) != TRN_OK)
        return 1;
    for (size_t i = 0; i < 6 * nmax; ++i)
        tf[i] = (float)t[i];
    c.t = t, c.soa = soa, c.tf = tf, c.r = r, c.rf = rf, c.J = J, c.JtJ = JtJ, c.Jtr = Jtr;

    /* the ISAs this machine runs, and their FMA peaks */
    const char *isas[8];
    const trn_kernel_table *tabs[8];
    int ni = 0;
    size_t nall;
    const trn_kernel_table *const *all = trn_kernel_tables(&nall);
    for (size_t i = 0; i < nall; ++i)
        if (trn_kernel_isa_available(all[i]->name))
            isas[ni] = all[i]->name, tabs[ni++] = all[i];
    double peak[8];
    for (int i = 0; i < ni; ++i) {
        peak[i] = probe_peak(tabs[i]);
        printf("{\"bench\":\"fma_peak\",\"isa\":\"%s\",\"gflops\":%.3f}\n", isas[i], peak[i]);
    }
    double flops[NENTRY];
    for (int e = 0; e < NENTRY; ++e) {
        flops[e] = flops_per_triplet(e, &c.m, t);
        printf("{\"bench\":\"flops_per_triplet\",\"entry\":\"%s\",\"flops\":%.1f}\n", entry_names[e], flops[e]);
    }
    fprintf(stderr, "%-24s %-8s %9s %12s %9s %8s %8s\n", "entry", "isa", "n", "ns/triplet", "GFLOP/s", "%peak",
            "x scalar");
    /* The kernels proper: the table functions on one L1-resident block of 64 triplets
     * (structure of arrays), without the API's checks and layout conversions. */
    {
        static double bs[6 * 64], br[12 * 64], bmask[64], bacc[TRN_K_NACC * 8];
        trn_kernel_args ka;
        memset(&ka, 0, sizeof ka);
        trn_model_to_params(&c.m, TRN_PARAMS_FULL, NULL, ka.prm);
        ka.nres = 9;
        trn_triplets_to_soa(64, t, 6, bs, 64);
        for (int k = 0; k < 64; ++k)
            bmask[k] = 1.0;
        static const char *const kn[2] = {"kernel_residuals_block", "kernel_normal_block"};
        const double kf[2] = {flops[E_RES], flops[E_NORMAL]};
        for (int which = 0; which < 2; ++which) {
            double best[8];
            for (int i = 0; i < ni; ++i)
                best[i] = 1e300;
            const int reps = which ? 2000 : 20000;
            for (int round = 0; round < rounds; ++round)
                for (int i = 0; i < ni; ++i) {
                    const double t0 = now();
                    for (int rep = 0; rep < reps; ++rep) {
                        if (which)
                            tabs[i]->normal(&ka, 64, bs, 64, bmask, bacc);
                        else
                            tabs[i]->residuals(&ka, 64, bs, 64, br);
                    }
                    const double dt = (now() - t0) / reps;
                    if (dt < best[i])
                        best[i] = dt;
                }
            for (int i = 0; i < ni; ++i) {
                const double ns = 1e9 * best[i] / 64.0, gf = kf[which] * 64.0 / best[i] * 1e-9;
                printf("{\"bench\":\"kernels\",\"entry\":\"%s\",\"isa\":\"%s\",\"n\":64,\"ns_per_triplet\":%.3f,"
                       "\"gflops\":%.3f,\"peak_gflops\":%.3f,\"fraction_of_peak\":%.4f,\"ratio_to_scalar\":%.3f}\n",
                       kn[which], isas[i], ns, gf, peak[i], gf / peak[i], best[0] / best[i]);
                fprintf(stderr, "%-24s %-8s %9d %12.2f %9.2f %7.1f%% %8.2f\n", kn[which], isas[i], 64, ns, gf,
                        100.0 * gf / peak[i], best[0] / best[i]);
            }
        }
    }
    for (int si = 0; si < nsizes; ++si) {
        const size_t n = sizes[si];
        c.n = n;
        trn_triplets_to_soa(n, t, 6, soa, n);
        const int reps = n >= 1048576 ? 1 : n >= 65536 ? 3 : (int)(200000 / n);
        for (int e = 0; e < NENTRY; ++e) {
            if ((e == E_JAC || e == E_DSYRK) && n > njac)
                continue;
            const int only_best = e == E_DSYRK; /* the peer runs on the best ISA only */
            double best[8];
            for (int i = 0; i < ni; ++i)
                best[i] = 1e300;
            for (int round = 0; round < rounds; ++round)
                for (int i = only_best ? ni - 1 : 0; i < ni; ++i) { /* A B A B ... */
                    trn_kernel_force_isa(isas[i]);
                    const double dt = time_entry(e, &c, reps);
                    if (dt < best[i])
                        best[i] = dt;
                }
            for (int i = only_best ? ni - 1 : 0; i < ni; ++i) {
                const double ns = 1e9 * best[i] / (double)n, gf = flops[e] * (double)n / best[i] * 1e-9;
                const double ratio = only_best ? 0.0 : best[0] / best[i];
                printf("{\"bench\":\"kernels\",\"entry\":\"%s\",\"isa\":\"%s\",\"n\":%zu,\"ns_per_triplet\":%.3f,"
                       "\"gflops\":%.3f,\"peak_gflops\":%.3f,\"fraction_of_peak\":%.4f,\"ratio_to_scalar\":%.3f}\n",
                       entry_names[e], isas[i], n, ns, gf, peak[i], gf / peak[i], ratio);
                fprintf(stderr, "%-24s %-8s %9zu %12.2f %9.2f %7.1f%% %8.2f\n", entry_names[e], isas[i], n, ns, gf,
                        100.0 * gf / peak[i], ratio);
            }
        }
    }
    /* the fused normal equations against the peer at n = 65536, same ISA, same run */
    free(t), free(soa), free(tf), free(rf), free(r), free(J);
    trn_kernel_force_isa("auto");
    return 0;
}
