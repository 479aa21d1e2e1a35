/* A vocabulary that counts floating-point operations instead of running fast: compiled
 * into the benchmark to get the flop count per triplet of every kernel. add, sub, mul,
 * div and sqrt count 1, fma 2; abs, min, max, loads and stores count 0. */
#ifndef TRN_SIMD_COUNT_H
#define TRN_SIMD_COUNT_H

#include <math.h>

extern double trn_flop_counter;

typedef double V;
#define VL 1
static inline V V_SET1(double x) { return x; }
static inline V V_LOAD(const double *p) { return *p; }
static inline void V_STORE(double *p, V v) { *p = v; }
static inline V V_ADD(V a, V b) { trn_flop_counter += 1; return a + b; }
static inline V V_SUB(V a, V b) { trn_flop_counter += 1; return a - b; }
static inline V V_MUL(V a, V b) { trn_flop_counter += 1; return a * b; }
static inline V V_DIV(V a, V b) { trn_flop_counter += 1; return a / b; }
static inline V V_SQRT(V a) { trn_flop_counter += 1; return sqrt(a); }
static inline V V_FMA(V a, V b, V c) { trn_flop_counter += 2; return a * b + c; }
static inline V V_ABS(V a) { return fabs(a); }
static inline V V_MAX(V a, V b) { return a > b ? a : b; }
static inline V V_MIN(V a, V b) { return a < b ? a : b; }
static inline V V_RSQRT(V a) { trn_flop_counter += 2; return 1.0 / sqrt(a); } /* sqrt + div */
static inline V V_GT01(V a, V b) { trn_flop_counter += 1; return a > b ? 1.0 : 0.0; } /* a compare */
static inline V V_GE01(V a, V b) { trn_flop_counter += 1; return a >= b ? 1.0 : 0.0; }

typedef float W;
#define WL 1
static inline W W_SET1(float x) { return x; }
static inline W W_LOAD(const float *p) { return *p; }
static inline void W_STORE(float *p, W v) { *p = v; }
static inline W W_ADD(W a, W b) { trn_flop_counter += 1; return a + b; }
static inline W W_SUB(W a, W b) { trn_flop_counter += 1; return a - b; }
static inline W W_MUL(W a, W b) { trn_flop_counter += 1; return a * b; }
static inline W W_DIV(W a, W b) { trn_flop_counter += 1; return a / b; }
static inline W W_SQRT(W a) { trn_flop_counter += 1; return sqrtf(a); }
static inline W W_FMA(W a, W b, W c) { trn_flop_counter += 2; return a * b + c; }
static inline W W_RSQRT(W a) { trn_flop_counter += 2; return 1.0f / sqrtf(a); }

#endif
