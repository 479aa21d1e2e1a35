/* Vocabulary of the kernel bodies: the portable scalar one (a "vector" of one lane).
 * Every simd_<isa>.h defines the same names: V / VL / V_* for double, W / WL / W_*
 * for float. No fused multiply-add: C99's fma() is a slow library call without
 * hardware support, and the scalar kernel is the reference. */
#ifndef TRN_SIMD_SCALAR_H
#define TRN_SIMD_SCALAR_H

#include <math.h>

typedef double V;
#define VL 1
static inline V V_SET1(double x) { return x; }
static inline V V_LOAD(const double *p) { return *p; }
static inline void V_STORE(double *p, V v) { *p = v; }
static inline V V_ADD(V a, V b) { return a + b; }
static inline V V_SUB(V a, V b) { return a - b; }
static inline V V_MUL(V a, V b) { return a * b; }
static inline V V_DIV(V a, V b) { return a / b; }
static inline V V_SQRT(V a) { return sqrt(a); }
static inline V V_FMA(V a, V b, V c) { return a * b + c; }
static inline V V_ABS(V a) { return fabs(a); }
static inline V V_MAX(V a, V b) { return a > b ? a : b; }
static inline V V_MIN(V a, V b) { return a < b ? a : b; }
/* 1 / sqrt(a); exact here (the reference), estimate + Newton in the SIMD vocabularies */
static inline V V_RSQRT(V a) { return 1.0 / sqrt(a); }

/* 1.0 where a > b (a >= b), else 0.0 */
static inline V V_GT01(V a, V b) { return a > b ? 1.0 : 0.0; }
static inline V V_GE01(V a, V b) { return a >= b ? 1.0 : 0.0; }

typedef float W;
#define WL 1
static inline W W_SET1(float x) { return x; }
static inline W W_LOAD(const float *p) { return *p; }
static inline void W_STORE(float *p, W v) { *p = v; }
static inline W W_ADD(W a, W b) { return a + b; }
static inline W W_SUB(W a, W b) { return a - b; }
static inline W W_MUL(W a, W b) { return a * b; }
static inline W W_DIV(W a, W b) { return a / b; }
static inline W W_SQRT(W a) { return sqrtf(a); }
static inline W W_FMA(W a, W b, W c) { return a * b + c; }
static inline W W_RSQRT(W a) { return 1.0f / sqrtf(a); }

#endif
