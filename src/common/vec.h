/* Internal: small dense vector helpers shared by the geometry code. */
#ifndef TRN_VEC_H
#define TRN_VEC_H

#include "trinocular/common.h"

#include <math.h>
#include <stddef.h>

static inline int trn_all_finite(const double *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* The checks every entry point taking n pixel triplets (x1 y1 x2 y2 x3 y3, rows `stride`
 * doubles apart) makes: TRN_ERR_BAD_STRIDE for stride < 6, TRN_ERR_NONFINITE for a NaN or
 * Inf in a row, else TRN_OK. */
static inline trn_status trn_check_triplets(const double *triplets, size_t n, size_t stride)
{
    if (stride < 6)
        return TRN_ERR_BAD_STRIDE;
    for (size_t k = 0; k < n; ++k)
        if (!trn_all_finite(triplets + k * stride, 6))
            return TRN_ERR_NONFINITE;
    return TRN_OK;
}

static inline double trn_max_abs(const double *v, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; ++i) {
        const double a = fabs(v[i]);
        m = a > m ? a : m; /* fmax's NaN rule (a NaN entry is passed over), inlined */
    }
    return m;
}

/* Euclidean norm without overflow or underflow for any finite input. */
static inline double trn_norm(const double *v, int n)
{
    const double m = trn_max_abs(v, n);
    if (m == 0.0)
        return 0.0;
    double s = 0.0;
    for (int i = 0; i < n; ++i) {
        const double t = v[i] / m;
        s += t * t;
    }
    return m * sqrt(s);
}

/* out = v / ‖v‖; returns ‖v‖ (0 leaves out untouched). */
static inline double trn_normalize(const double *v, int n, double *out)
{
    const double nv = trn_norm(v, n);
    if (nv == 0.0)
        return 0.0;
    const double m = trn_max_abs(v, n);
    /* Divide in two steps so that a norm near DBL_MIN does not lose bits. */
    const double r = m / nv;
    for (int i = 0; i < n; ++i)
        out[i] = (v[i] / m) * r;
    return nv;
}

static inline double trn_dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double trn_dot4(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

static inline double trn_dot(const double *a, const double *b, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; ++i)
        s += a[i] * b[i];
    return s;
}

static inline void trn_cross3(const double *a, const double *b, double *out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double trn_det3_rows(const double *r0, const double *r1, const double *r2)
{
    double c[3];
    trn_cross3(r1, r2, c);
    return trn_dot3(r0, c);
}

static inline int trn_tol_ok(double tol)
{
    return isfinite(tol) && tol >= 0.0;
}

#endif
