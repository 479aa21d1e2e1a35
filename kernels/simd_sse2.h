/* Vocabulary for SSE2 (x86-64 baseline): 2 doubles, 4 floats, no FMA. */
#ifndef TRN_SIMD_SSE2_H
#define TRN_SIMD_SSE2_H

#include <emmintrin.h>

typedef __m128d V;
#define VL 2
static inline V V_SET1(double x) { return _mm_set1_pd(x); }
static inline V V_LOAD(const double *p) { return _mm_loadu_pd(p); }
static inline void V_STORE(double *p, V v) { _mm_storeu_pd(p, v); }
static inline V V_ADD(V a, V b) { return _mm_add_pd(a, b); }
static inline V V_SUB(V a, V b) { return _mm_sub_pd(a, b); }
static inline V V_MUL(V a, V b) { return _mm_mul_pd(a, b); }
static inline V V_DIV(V a, V b) { return _mm_div_pd(a, b); }
static inline V V_SQRT(V a) { return _mm_sqrt_pd(a); }
static inline V V_FMA(V a, V b, V c) { return _mm_add_pd(_mm_mul_pd(a, b), c); }
static inline V V_ABS(V a) { return _mm_andnot_pd(_mm_set1_pd(-0.0), a); }
static inline V V_MAX(V a, V b) { return _mm_max_pd(a, b); }
static inline V V_MIN(V a, V b) { return _mm_min_pd(a, b); }

typedef __m128 W;
#define WL 4
static inline W W_SET1(float x) { return _mm_set1_ps(x); }
static inline W W_LOAD(const float *p) { return _mm_loadu_ps(p); }
static inline void W_STORE(float *p, W v) { _mm_storeu_ps(p, v); }
static inline W W_ADD(W a, W b) { return _mm_add_ps(a, b); }
static inline W W_SUB(W a, W b) { return _mm_sub_ps(a, b); }
static inline W W_MUL(W a, W b) { return _mm_mul_ps(a, b); }
static inline W W_DIV(W a, W b) { return _mm_div_ps(a, b); }
static inline W W_SQRT(W a) { return _mm_sqrt_ps(a); }
static inline W W_FMA(W a, W b, W c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }

#endif
