/* Vocabulary for AVX2 + FMA: 4 doubles, 8 floats. */
#ifndef TRN_SIMD_AVX2_H
#define TRN_SIMD_AVX2_H

#include <immintrin.h>

typedef __m256d V;
#define VL 4
static inline V V_SET1(double x) { return _mm256_set1_pd(x); }
static inline V V_LOAD(const double *p) { return _mm256_loadu_pd(p); }
static inline void V_STORE(double *p, V v) { _mm256_storeu_pd(p, v); }
static inline V V_ADD(V a, V b) { return _mm256_add_pd(a, b); }
static inline V V_SUB(V a, V b) { return _mm256_sub_pd(a, b); }
static inline V V_MUL(V a, V b) { return _mm256_mul_pd(a, b); }
static inline V V_DIV(V a, V b) { return _mm256_div_pd(a, b); }
static inline V V_SQRT(V a) { return _mm256_sqrt_pd(a); }
static inline V V_FMA(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
static inline V V_ABS(V a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
static inline V V_MAX(V a, V b) { return _mm256_max_pd(a, b); }
static inline V V_MIN(V a, V b) { return _mm256_min_pd(a, b); }

typedef __m256 W;
#define WL 8
static inline W W_SET1(float x) { return _mm256_set1_ps(x); }
static inline W W_LOAD(const float *p) { return _mm256_loadu_ps(p); }
static inline void W_STORE(float *p, W v) { _mm256_storeu_ps(p, v); }
static inline W W_ADD(W a, W b) { return _mm256_add_ps(a, b); }
static inline W W_SUB(W a, W b) { return _mm256_sub_ps(a, b); }
static inline W W_MUL(W a, W b) { return _mm256_mul_ps(a, b); }
static inline W W_DIV(W a, W b) { return _mm256_div_ps(a, b); }
static inline W W_SQRT(W a) { return _mm256_sqrt_ps(a); }
static inline W W_FMA(W a, W b, W c) { return _mm256_fmadd_ps(a, b, c); }

#endif
