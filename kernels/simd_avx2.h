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
/* 1 / sqrt(a): the 12-bit float estimate, then three Newton steps in double. */
static inline V V_RSQRT(V a)
{
    V y = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(a)));
    const V h = _mm256_mul_pd(_mm256_set1_pd(0.5), a), t = _mm256_set1_pd(1.5);
    for (int i = 0; i < 3; ++i)
        y = _mm256_mul_pd(y, _mm256_fnmadd_pd(h, _mm256_mul_pd(y, y), t));
    return y;
}

/* 1.0 where a > b (a >= b), else 0.0 */
static inline V V_GT01(V a, V b) { return _mm256_and_pd(_mm256_cmp_pd(a, b, _CMP_GT_OQ), _mm256_set1_pd(1.0)); }
static inline V V_GE01(V a, V b) { return _mm256_and_pd(_mm256_cmp_pd(a, b, _CMP_GE_OQ), _mm256_set1_pd(1.0)); }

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
static inline W W_RSQRT(W a)
{
    const W y = _mm256_rsqrt_ps(a);
    return _mm256_mul_ps(y, _mm256_fnmadd_ps(_mm256_mul_ps(_mm256_set1_ps(0.5f), a), _mm256_mul_ps(y, y),
                                             _mm256_set1_ps(1.5f)));
}

#endif
