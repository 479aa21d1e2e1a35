/* Helpers shared by the Check suites: random geometry and independent formulas. */
#ifndef TRN_TEST_UTIL_H
#define TRN_TEST_UTIL_H

#include "common/rng.h"
#include "trinocular/residual.h"

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static inline double tu_norm(const double *v, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; ++i)
        s += v[i] * v[i];
    return sqrt(s);
}

/* Sarrus' rule on a row-major 3x3 matrix: independent of the library's cross products. */
static inline double tu_det3(const double m[9])
{
    return m[0] * m[4] * m[8] + m[1] * m[5] * m[6] + m[2] * m[3] * m[7] -
           m[2] * m[4] * m[6] - m[1] * m[3] * m[8] - m[0] * m[5] * m[7];
}

/* Determinant of a row-major 4x4 matrix by cofactor expansion along row 0. */
static inline double tu_det4(const double m[16])
{
    double d = 0.0;
    for (int c = 0; c < 4; ++c) {
        double sub[9];
        int k = 0;
        for (int r = 1; r < 4; ++r)
            for (int cc = 0; cc < 4; ++cc)
                if (cc != c)
                    sub[k++] = m[4 * r + cc];
        d += ((c % 2) ? -1.0 : 1.0) * m[c] * tu_det3(sub);
    }
    return d;
}

/* The plane through three points: p_i = cofactor, so that p . x = det[x; a; b; c]. */
static inline void tu_plane3(const double a[4], const double b[4], const double c[4], double p[4])
{
    for (int i = 0; i < 4; ++i) {
        double m[16];
        for (int k = 0; k < 4; ++k) {
            m[k] = (k == i) ? 1.0 : 0.0;
            m[4 + k] = a[k];
            m[8 + k] = b[k];
            m[12 + k] = c[k];
        }
        p[i] = tu_det4(m);
    }
}

/* Plücker vector from the 2x2 minors p_ij = x_i y_j - x_j y_i (1-based):
 * u = (p41, p42, p43), v = (p23, p31, p12): a second statement of Eq. 1. */
static inline void tu_plucker_minors(const double x[4], const double y[4], double xi[6])
{
#define TU_P(i, j) (x[(i)-1] * y[(j)-1] - x[(j)-1] * y[(i)-1])
    xi[0] = TU_P(4, 1);
    xi[1] = TU_P(4, 2);
    xi[2] = TU_P(4, 3);
    xi[3] = TU_P(2, 3);
    xi[4] = TU_P(3, 1);
    xi[5] = TU_P(1, 2);
#undef TU_P
}

static inline void tu_random(trn_rng *rng, double *v, int n)
{
    trn_rng_normal_vector(rng, v, n);
}

/* A random well-conditioned homography of P^3: I + 0.4 G, G standard normal. */
static inline void tu_random_homography(trn_rng *rng, double H[16])
{
    for (int i = 0; i < 16; ++i)
        H[i] = 0.4 * trn_rng_normal(rng) + ((i % 5) == 0 ? 1.0 : 0.0);
}

static inline void tu_apply4(const double H[16], const double x[4], double y[4])
{
    for (int r = 0; r < 4; ++r)
        y[r] = H[4 * r] * x[0] + H[4 * r + 1] * x[1] + H[4 * r + 2] * x[2] + H[4 * r + 3] * x[3];
}

/* A random scale of either sign with magnitude in [1e-3, 1e3]. */
static inline double tu_random_scale(trn_rng *rng)
{
    const double mag = pow(10.0, 6.0 * trn_rng_uniform(rng) - 3.0);
    return trn_rng_uniform(rng) < 0.5 ? -mag : mag;
}

static inline double tu_dot(const double *a, const double *b, int n)
{
    double d = 0.0;
    for (int i = 0; i < n; ++i)
        d += a[i] * b[i];
    return d;
}

/* |cos| of the angle between two vectors. */
static inline double tu_abs_cos(const double *a, const double *b, int n)
{
    double d = 0.0;
    for (int i = 0; i < n; ++i)
        d += a[i] * b[i];
    return fabs(d) / (tu_norm(a, n) * tu_norm(b, n));
}

/* F^{ab} of two cameras (x_a^T F x_b = 0, up to scale) by the bilinear-determinant formula
 * F[r][c] = (-1)^(r+c) det[P_a without row r; P_b without row c]: independent of any
 * estimation code. */
static inline void tu_fundamental_from_cameras(const double *Pa, const double *Pb, double F[9])
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            double M[16];
            int k = 0;
            for (int i = 0; i < 3; ++i)
                if (i != r)
                    memcpy(M + 4 * k++, Pa + 4 * i, 4 * sizeof(double));
            for (int i = 0; i < 3; ++i)
                if (i != c)
                    memcpy(M + 4 * k++, Pb + 4 * i, 4 * sizeof(double));
            F[3 * r + c] = (((r + c) % 2) ? -1.0 : 1.0) * tu_det4(M);
        }
}

/* The kernel ISAs of this build that this machine runs (names in a static buffer). */
static inline int tu_isas(const char *names[8])
{
    static char buf[128];
    snprintf(buf, sizeof buf, "%s", trn_kernel_isa_list());
    int n = 0;
    for (char *w = strtok(buf, " "); w && n < 8; w = strtok(NULL, " "))
        if (trn_kernel_isa_available(w))
            names[n++] = w;
    return n;
}

/* Run the kernels on the named ISA from now on (asserted). */
static inline void tu_force(const char *name)
{
    ck_assert_int_eq(trn_kernel_force_isa(name), TRN_OK);
    ck_assert_str_eq(trn_kernel_isa(), name);
}

/* Run a suite (normal output) and return the process exit code. */
static inline int tu_run(Suite *s)
{
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    const int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}

#endif
