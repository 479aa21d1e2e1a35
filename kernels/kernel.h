/* Internal interface between the public residual API (src/residual/api.c) and the per-ISA
 * kernels (kernels/residual_<isa>.c, all compiled from kernels/residual_body.h).
 * Nothing here is public; nothing here knows more of the model than its 27 numbers. */
#ifndef TRN_KERNEL_H
#define TRN_KERNEL_H

#include <stddef.h>

/* The 27 full parameters, three per row, in this order of rows (the row index q used
 * throughout the kernels): 0 pi21, 1 pi31, 2 pi41, 3 pi12, 4 pi32, 5 pi42,
 * 6 pi13 (collinear: omega3), 7 pi23 (collinear: pi33), 8 pi43. */
#define TRN_K_ROWS 9
#define TRN_K_NPARAM 27
#define TRN_K_MAXRES 12
/* Packed upper triangle of a 27x27 matrix, row-major: (a, b), a <= b, at
 * a * (2 * 27 - a - 1) / 2 + b. */
#define TRN_K_NPACK 378
/* Accumulators of the fused normal equations per lane: J^T J (packed), J^T r, cost. */
#define TRN_K_NACC (TRN_K_NPACK + TRN_K_NPARAM + 1)

enum { TRN_K_LOSS_NONE = 0, TRN_K_LOSS_HUBER = 1, TRN_K_LOSS_CAUCHY = 2 };

typedef struct trn_kernel_args {
    double prm[TRN_K_NPARAM]; /* parameters of the float64 kernels */
    float prmf[TRN_K_NPARAM]; /* parameters of the float32 kernel (normalised images) */
    int collinear;
    int nres;        /* 6 (epipolar only), 6 + 3 / 6 + 6 (trinocular-epipolar), 3 (Sampson) */
    int sampson;     /* 1: the whitened first-order error (TRN_ERROR_SAMPSON), nres = 3 */
    int loss;        /* TRN_K_LOSS_* */
    double loss_scale;
    /* Sampson only: the constraint each triplet leaves out (0-3 as doubles, one per
     * triplet of the block the kernel is called on), NULL to choose it at the model; with
     * it, the best-conditioned choice replaces it only where its score exceeds samp_hyst
     * times the held one's (INFINITY: held). samp_out (NULL or the same length) receives
     * the choice made. */
    const double *samp_keep;
    double *samp_out;
    double samp_hyst;
} trn_kernel_args;

/* Every kernel takes n triplets in structure-of-arrays form: six arrays of length ld
 * (x1, y1, x2, y2, x3, y3 at soa + c * ld), n a multiple of the kernel's lanes. */
typedef struct trn_kernel_table {
    const char *name;
    int lanes;  /* doubles per vector */
    int flanes; /* floats per vector */
    /* r: nres arrays of length ld */
    void (*residuals)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r);
    /* r as above; J: nres x 27 arrays of length ld, J[(q * 27 + p) * ld + k] */
    void (*jacobian)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r, double *J);
    /* mask: 1 or 0 per triplet; acc: TRN_K_NACC x lanes accumulators, acc[e * lanes + lane] */
    void (*normal)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, const double *mask,
                   double *acc);
    void (*residuals_f32)(const trn_kernel_args *a, size_t n, const float *soa, size_t ld, float *r);
    /* The Sampson residuals (3 arrays of length ld) and first-order corrected triplets
     * (6 arrays of length ld): TRN_ERROR_SAMPSON's args only */
    void (*sampson_correct)(const trn_kernel_args *a, size_t n, const double *soa, size_t ld, double *r,
                            double *out);
} trn_kernel_table;

extern const trn_kernel_table trn_kernels_scalar;
#if defined(TRN_KERNEL_SSE2)
extern const trn_kernel_table trn_kernels_sse2;
#endif
#if defined(TRN_KERNEL_AVX2)
extern const trn_kernel_table trn_kernels_avx2;
#endif
#if defined(TRN_KERNEL_AVX512)
extern const trn_kernel_table trn_kernels_avx512;
#endif
#if defined(TRN_KERNEL_NEON)
extern const trn_kernel_table trn_kernels_neon;
#endif

/* Every table compiled in, from the slowest to the fastest (scalar first). */
const trn_kernel_table *const *trn_kernel_tables(size_t *count);

/* Can this machine (CPU and OS state) run the named table? */
int trn_kernel_cpu_supports(const char *name);

/* The table in use (chosen once; see dispatch.c); NULL if TRINOCULAR_ISA named an ISA
 * that this machine or build cannot run and no ISA was forced since. */
const trn_kernel_table *trn_kernel_active(void);

#endif
