/* Vocabulary for NEON (aarch64 Advanced SIMD): 2 doubles, 4 floats, with FMA. */
#ifndef TRN_SIMD_NEON_H
#define TRN_SIMD_NEON_H

#include <arm_neon.h>

typedef float64x2_t V;
#define VL 2
static inline V V_SET1(double x) { return vdupq_n_f64(x); }
static inline V V_LOAD(const double *p) { return vld1q_f64(p); }
static inline void V_STORE(double *p, V v) { vst1q_f64(p, v); }
static inline V V_ADD(V a, V b) { return vaddq_f64(a, b); }
static inline V V_SUB(V a, V b) { return vsubq_f64(a, b); }
static inline V V_MUL(V a, V b) { return vmulq_f64(a, b); }
static inline V V_DIV(V a, V b) { return vdivq_f64(a, b); }
static inline V V_SQRT(V a) { return vsqrtq_f64(a); }
static inline V V_FMA(V a, V b, V c) { return vfmaq_f64(c, a, b); }
static inline V V_ABS(V a) { return vabsq_f64(a); }
static inline V V_MAX(V a, V b) { return vmaxq_f64(a, b); }
static inline V V_MIN(V a, V b) { return vminq_f64(a, b); }
/* 1 / sqrt(a): the 8-bit estimate, then four Newton steps (vrsqrtsq: (3 - a y^2) / 2). */
static inline V V_RSQRT(V a)
{
    V y = vrsqrteq_f64(a);
    for (int i = 0; i < 4; ++i)
        y = vmulq_f64(y, vrsqrtsq_f64(vmulq_f64(a, y), y));
    return y;
}

/* 1.0 where a > b (a >= b), else 0.0 */
static inline V V_GT01(V a, V b) { return vreinterpretq_f64_u64(vandq_u64(vcgtq_f64(a, b), vreinterpretq_u64_f64(vdupq_n_f64(1.0)))); }
static inline V V_GE01(V a, V b) { return vreinterpretq_f64_u64(vandq_u64(vcgeq_f64(a, b), vreinterpretq_u64_f64(vdupq_n_f64(1.0)))); }

typedef float32x4_t W;
#define WL 4
static inline W W_SET1(float x) { return vdupq_n_f32(x); }
static inline W W_LOAD(const float *p) { return vld1q_f32(p); }
static inline void W_STORE(float *p, W v) { vst1q_f32(p, v); }
static inline W W_ADD(W a, W b) { return vaddq_f32(a, b); }
static inline W W_SUB(W a, W b) { return vsubq_f32(a, b); }
static inline W W_MUL(W a, W b) { return vmulq_f32(a, b); }
static inline W W_DIV(W a, W b) { return vdivq_f32(a, b); }
static inline W W_SQRT(W a) { return vsqrtq_f32(a); }
static inline W W_FMA(W a, W b, W c) { return vfmaq_f32(c, a, b); }
static inline W W_RSQRT(W a)
{
    W y = vrsqrteq_f32(a);
    for (int i = 0; i < 2; ++i)
        y = vmulq_f32(y, vrsqrtsq_f32(vmulq_f32(a, y), y));
    return y;
}

#endif
