/* Every compiled SIMD kernel table against the scalar one, at the level of the kernel
 * tables (kernels/kernel.h): no model, no LAPACK, no Check, so that it also builds with a
 * cross compiler and runs under qemu (the NEON kernels in CI). Prints one line per check
 * and closes with "N passed, N failed". */
#include "kernel.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>



static uint64_t state = 0x9e3779b97f4a7c15ULL;
static double uniform(void)
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return (double)(state >> 11) * 0x1.0p-53;
}

static int passed, failed;
static void report(int ok, const char *what, const char *isa, double value, double bound)
{
    printf("%s %-8s %-34s %.3g (bound %.3g)\n", ok ? "ok  " : "FAIL", isa, what, value, bound);
    ok ? ++passed : ++failed;
}

#define N 64 /* a multiple of every ISA's lanes */

/* max_i |x_i - ref_i| / max(|ref_i|, floor) */
static double max_rel(const double *x, const double *ref, int n, double floor)
{
    double e = 0.0;
    for (int i = 0; i < n; ++i)
        e = fmax(e, fabs(x[i] - ref[i]) / fmax(fabs(ref[i]), floor));
    return e;
}

/* max_i |x_i - ref_i| / max_i |ref_i| */
static double max_rel_to_max(const double *x, const double *ref, int n)
{
    double e = 0.0, m = 0.0;
    for (int i = 0; i < n; ++i)
        m = fmax(m, fabs(ref[i]));
    for (int i = 0; i < n; ++i)
        e = fmax(e, fabs(x[i] - ref[i]) / m);
    return e;
}

/* The normal equations of table T (acc, lanes summed) against the scalar sums ref, relative
 * to their largest entry. */
static double normal_diff(const trn_kernel_table *T, const double *acc, const double *ref)
{
    double sums[TRN_K_NACC];
    for (int e = 0; e < TRN_K_NACC; ++e) {
        double s = 0.0;
        for (int l = 0; l < T->lanes; ++l)
            s += acc[e * T->lanes + l];
        sums[e] = s;
    }
    return max_rel_to_max(sums, ref, TRN_K_NACC);
}


int main(void)
{
    static double soa[6 * N], r0[12 * N], r1[12 * N], J0[12 * 27 * N], J1[12 * 27 * N], mask[N];
    static double acc0[TRN_K_NACC * 8], acc1[TRN_K_NACC * 8];
    static float sf[6 * N], f0[12 * N], f1[12 * N];
    for (int k = 0; k < N; ++k)
        mask[k] = k % 5 == 4 ? 0.0 : 1.0;
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (int trial = 0; trial < 8; ++trial) {
            trn_kernel_args a;
            memset(&a, 0, sizeof a);
            a.collinear = collinear;
            a.nres = collinear ? 12 : 9;
            a.loss = trial % 3;
            a.loss_scale = 1.5;
            for (int i = 0; i < 27; ++i) { /* rows like those of a model for 500 px images */
                const double s = (i % 3 == 2) ? 1.0 : 1.0 / 500.0;
                a.prm[i] = s * (2.0 * uniform() - 1.0);
                a.prmf[i] = (float)(a.prm[i] * (i % 3 == 2 ? 1.0 : 500.0));
            }
            for (int i = 0; i < 6 * N; ++i) {
                soa[i] = 500.0 * uniform();
                sf[i] = (float)(soa[i] / 500.0);
            }
            trn_kernels_scalar.residuals(&a, N, soa, N, r0);
            trn_kernels_scalar.jacobian(&a, N, soa, N, r0, J0);
            memset(acc0, 0, sizeof acc0);
            trn_kernels_scalar.normal(&a, N, soa, N, mask, acc0);
            trn_kernels_scalar.residuals_f32(&a, N, sf, N, f0);
            size_t nt;
            const trn_kernel_table *const *tables = trn_kernel_tables(&nt);
            for (size_t t = 1; t < nt; ++t) { /* every table after scalar */
                const trn_kernel_table *T = tables[t];
                if (!trn_kernel_cpu_supports(T->name))
                    continue;
                T->residuals(&a, N, soa, N, r1);
                const double er = max_rel(r1, r0, a.nres * N, 1.0);
                T->jacobian(&a, N, soa, N, r1, J1);
                const double ej = max_rel_to_max(J1, J0, a.nres * 27 * N);
                memset(acc1, 0, sizeof acc1);
                T->normal(&a, N, soa, N, mask, acc1);
                const double en = normal_diff(T, acc1, acc0);
                T->residuals_f32(&a, N, sf, N, f1);
                double ef = 0.0;
                for (int i = 0; i < a.nres * N; ++i)
                    ef = fmax(ef, fabs((double)f1[i] - (double)f0[i]) / fmax(fabs((double)f0[i]), 1.0));
                char what[64];
                snprintf(what, sizeof what, "residuals collinear=%d trial=%d", collinear, trial);
                report(er <= 1e-9, what, T->name, er, 1e-9);
                snprintf(what, sizeof what, "jacobian collinear=%d trial=%d", collinear, trial);
                report(ej <= 1e-10, what, T->name, ej, 1e-10);
                snprintf(what, sizeof what, "normal eq. collinear=%d trial=%d", collinear, trial);
                report(en <= 1e-12, what, T->name, en, 1e-12);
                snprintf(what, sizeof what, "float32 collinear=%d trial=%d", collinear, trial);
                report(ef <= 1e-3, what, T->name, ef, 1e-3);
            }
        }
    /* the first-order (Sampson) kernels: residuals, Jacobian, normal equations, corrections */
    static double c0[6 * N], c1[6 * N];
    for (int collinear = 0; collinear <= 1; ++collinear)
        for (int trial = 0; trial < 8; ++trial) {
            trn_kernel_args a;
            memset(&a, 0, sizeof a);
            a.collinear = collinear;
            a.nres = 3;
            a.sampson = 1;
            a.loss = trial % 3;
            a.loss_scale = 1.5;
            for (int i = 0; i < 27; ++i) {
                const double s = (i % 3 == 2) ? 1.0 : 1.0 / 500.0;
                a.prm[i] = s * (2.0 * uniform() - 1.0);
            }
            for (int i = 0; i < 6 * N; ++i)
                soa[i] = 500.0 * uniform();
            trn_kernels_scalar.residuals(&a, N, soa, N, r0);
            trn_kernels_scalar.jacobian(&a, N, soa, N, r0, J0);
            memset(acc0, 0, sizeof acc0);
            trn_kernels_scalar.normal(&a, N, soa, N, mask, acc0);
            trn_kernels_scalar.sampson_correct(&a, N, soa, N, r1, c0);
            size_t nt;
            const trn_kernel_table *const *tables = trn_kernel_tables(&nt);
            for (size_t t = 1; t < nt; ++t) {
                const trn_kernel_table *T = tables[t];
                if (!trn_kernel_cpu_supports(T->name))
                    continue;
                T->residuals(&a, N, soa, N, r1);
                const double er = max_rel(r1, r0, 3 * N, 1.0);
                T->jacobian(&a, N, soa, N, r1, J1);
                const double ej = max_rel_to_max(J1, J0, 3 * 27 * N);
                memset(acc1, 0, sizeof acc1);
                T->normal(&a, N, soa, N, mask, acc1);
                const double en = normal_diff(T, acc1, acc0);
                T->sampson_correct(&a, N, soa, N, r1, c1);
                const double ec = max_rel(c1, c0, 6 * N, 1.0);
                char what[64];
                snprintf(what, sizeof what, "sampson residuals col=%d trial=%d", collinear, trial);
                report(er <= 1e-9, what, T->name, er, 1e-9);
                snprintf(what, sizeof what, "sampson jacobian col=%d trial=%d", collinear, trial);
                report(ej <= 1e-9, what, T->name, ej, 1e-9);
                snprintf(what, sizeof what, "sampson normal eq. col=%d trial=%d", collinear, trial);
                report(en <= 1e-11, what, T->name, en, 1e-11);
                snprintf(what, sizeof what, "sampson corrections col=%d trial=%d", collinear, trial);
                report(ec <= 1e-9, what, T->name, ec, 1e-9);
            }
        }
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 && passed > 0 ? 0 : 1;
}
