/* Status codes, version and build features. */
#include "trinocular.h"
#include "test_util.h"

#include <check.h>
#include <math.h>

#include "common/linalg.h"
#include <lapacke.h>
#include "common/rng.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

START_TEST(test_status_strings_distinct)
{
    for (int s = 0; s < TRN_STATUS_COUNT; ++s) {
        const char *str = trn_status_string(s);
        ck_assert_ptr_nonnull(str);
        ck_assert_int_gt((int)strlen(str), 10);
        ck_assert_ptr_null(strstr(str, "unknown"));
        for (int t = 0; t < s; ++t)
            ck_assert_str_ne(str, trn_status_string(t));
    }
    ck_assert_int_eq(TRN_OK, 0);
    ck_assert_str_eq(trn_status_string(-1), "unknown");
    ck_assert_str_eq(trn_status_string(TRN_STATUS_COUNT), "unknown");
    ck_assert_str_eq(trn_status_string(1 << 30), "unknown");
    /* the string names its own enumerator */
    ck_assert_ptr_nonnull(strstr(trn_status_string(TRN_ERR_NOT_A_LINE), "TRN_ERR_NOT_A_LINE"));
    ck_assert_ptr_nonnull(strstr(trn_status_string(TRN_ERR_LAPACK), "TRN_ERR_LAPACK"));
}
END_TEST

/* Every *_string and *_name function answers a value out of its range the same way. */
START_TEST(test_names_out_of_range)
{
    static const int bad[3] = {-1, 1 << 20, -(1 << 30)};
    for (int i = 0; i < 3; ++i) {
        const int v = bad[i];
        ck_assert_str_eq(trn_status_string(v), "unknown");
        ck_assert_str_eq(trn_lm_termination_string(v), "unknown");
        ck_assert_str_eq(trn_candidate_name(v), "unknown");
        ck_assert_str_eq(trn_table_column_name(0, v), "unknown");
        ck_assert_str_eq(trn_table_column_name(1, v), "unknown");
        ck_assert_str_eq(trn_line_config_string(v), "unknown");
        ck_assert_str_eq(trn_transversal_family_string(v), "unknown");
        ck_assert_str_eq(trn_convergence_string(v), "unknown");
    }
    ck_assert_str_ne(trn_candidate_name(0), "unknown");
    ck_assert_str_ne(trn_table_column_name(1, 11), "unknown");
    ck_assert_str_eq(trn_table_column_name(0, 9), "unknown");
}
END_TEST

START_TEST(test_version_matches_macros)
{
    char expect[64];
    snprintf(expect, sizeof expect, "%d.%d.%d", TRN_VERSION_MAJOR, TRN_VERSION_MINOR, TRN_VERSION_PATCH);
    ck_assert_str_eq(trn_version_string(), expect);
    ck_assert_str_eq(trn_version_string(), TRN_VERSION_STRING);
    ck_assert_uint_eq(trn_version_number(), (unsigned)TRN_VERSION_NUMBER);
    ck_assert_uint_eq(trn_version_number(),
                      (unsigned)(TRN_VERSION_MAJOR * 10000 + TRN_VERSION_MINOR * 100 + TRN_VERSION_PATCH));
}
END_TEST

START_TEST(test_build_features)
{
    const char *f = trn_build_features();
    ck_assert_ptr_nonnull(f);
    ck_assert_ptr_nonnull(strstr(f, "lapacke"));
    /* CI states which optional backends it built with; check that the library agrees. */
    const char *expect = getenv("TRN_EXPECT_FEATURES");
    if (expect) {
        char buf[256];
        snprintf(buf, sizeof buf, "%s", expect);
        for (char *w = strtok(buf, " "); w; w = strtok(NULL, " ")) {
            if (w[0] == '-')
                ck_assert_msg(strstr(f, w + 1) == NULL, "feature '%s' present in '%s'", w + 1, f);
            else
                ck_assert_msg(strstr(f, w) != NULL, "feature '%s' missing from '%s'", w, f);
        }
    }
}
END_TEST

/* The adaptive RANSAC bound log(1 - confidence) / log(1 - w^s), against its closed form,
 * and for tiny w^s (where log(1 - w^s) rounds to 0) large and positive, not -inf. */
START_TEST(test_ransac_samples_needed)
{
    const double w = 0.5, conf = 0.99;
    ck_assert_double_eq_tol(trn_ransac_samples_needed(w, 8, conf), log(0.01) / log(1.0 - pow(0.5, 8)), 1e-9);
    ck_assert_double_eq(trn_ransac_samples_needed(1.0, 8, conf), 1.0);
    ck_assert(isinf(trn_ransac_samples_needed(0.0, 8, conf)) && trn_ransac_samples_needed(0.0, 8, conf) > 0.0);
    const double tiny = trn_ransac_samples_needed(2.0 / 312.0, 8, 0.999); /* w^8 = 3.2e-18 */
    ck_assert_double_gt(tiny, 1e15);
    ck_assert_double_eq_tol(trn_ransac_samples_needed(2.0 / 312.0, 8, 0.999) * pow(2.0 / 312.0, 8), -log(0.001),
                            1e-9);
}
END_TEST

/* trn_la_det4 against closed forms: a triangular matrix (product of the diagonal), a row
 * swap (sign), and det(A B) = det A det B. */
START_TEST(test_det4)
{
    const double U[16] = {2, 1, 5, -3, 0, -1, 4, 2, 0, 0, 3, 7, 0, 0, 0, 0.5};
    ck_assert_double_eq_tol(trn_la_det4(U), -3.0, 1e-14);
    double S[16];
    memcpy(S, U + 4, 4 * sizeof(double));
    memcpy(S + 4, U, 4 * sizeof(double));
    memcpy(S + 8, U + 8, 8 * sizeof(double));
    ck_assert_double_eq_tol(trn_la_det4(S), 3.0, 1e-14);
    const double B[16] = {1, 2, 0, 1, -1, 3, 2, 0, 0.5, 0, 1, 4, 2, -2, 1, 1};
    double AB[16];
    trn_la_matmul(4, 4, 4, U, B, AB);
    ck_assert_double_eq_tol(trn_la_det4(AB), trn_la_det4(U) * trn_la_det4(B), 1e-11 * fabs(trn_la_det4(AB)));
}
END_TEST

START_TEST(test_row_complement)
{
    /* 10 x 27 with row 9 = row 0 + 2 row 3 (rank 9): an orthonormal basis of 18 columns
     * orthogonal to every row, checked against the SVD's null space dimension */
    double a[10 * 27], B[27 * 27], sv[27], vt[27 * 27];
    unsigned x = 12345u;
    for (int i = 0; i < 9 * 27; ++i) {
        x = x * 1103515245u + 12345u;
        a[i] = (double)(x >> 8) / 16777216.0 - 0.5;
    }
    for (int k = 0; k < 27; ++k)
        a[9 * 27 + k] = a[k] + 2.0 * a[3 * 27 + k];
    int rank = -1;
    const int nz = trn_la_row_complement(10, 27, a, 1e-10, B, &rank);
    ck_assert_int_eq(rank, 9);
    ck_assert_int_eq(nz, 18);
    for (int c = 0; c < nz; ++c) {
        for (int d = 0; d < nz; ++d) {
            double dot = 0.0;
            for (int i = 0; i < 27; ++i)
                dot += B[i * 27 + c] * B[i * 27 + d];
            ck_assert_double_eq_tol(dot, c == d ? 1.0 : 0.0, 1e-13);
        }
        for (int r = 0; r < 10; ++r) {
            double dot = 0.0;
            for (int i = 0; i < 27; ++i)
                dot += a[r * 27 + i] * B[i * 27 + c];
            ck_assert_double_eq_tol(dot, 0.0, 1e-13);
        }
    }
    ck_assert_int_eq(trn_la_svd(10, 27, a, sv, vt), 0);
    ck_assert_double_lt(sv[9], 1e-12 * sv[0]);
    ck_assert_double_gt(sv[8], 1e-3 * sv[0]);
}
END_TEST

/* trn_la_svd on every shape against LAPACK's dgesvd (an independent oracle): the singular
 * values, orthonormal right vectors, |a v_k| = s_k, and a v = 0 on the null rows (wide
 * matrices take svd_wide: Jacobi on a^T's columns, the null space by Householder). */
START_TEST(test_svd_shapes)
{
    static const int shapes[][2] = {{3, 4}, {2, 4}, {1, 4}, {4, 4}, {6, 4}, {4, 3}, {10, 27}, {5, 9}};
    unsigned x = 777u;
    for (size_t c = 0; c < sizeof shapes / sizeof shapes[0]; ++c) {
        const int m = shapes[c][0], n = shapes[c][1], r = m < n ? m : n;
        double a[32 * 32], a2[32 * 32], s[32], vt[32 * 32], s2[32], u2[32 * 32], vt2[32 * 32], sup[32];
        for (int i = 0; i < m * n; ++i) {
            x = x * 1103515245u + 12345u;
            a[i] = (double)(x >> 8) / 16777216.0 - 0.5;
        }
        if (m == 10) /* rank deficient: row 9 = row 0 + 2 row 3 */
            for (int k = 0; k < n; ++k)
                a[9 * n + k] = a[k] + 2.0 * a[3 * n + k];
        memcpy(a2, a, sizeof(double) * (size_t)(m * n));
        ck_assert_int_eq(trn_la_svd(m, n, a, s, vt), 0);
        ck_assert_int_eq(LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'N', m, n, a2, n, s2, u2, m, vt2, n, sup), 0);
        for (int k = 0; k < r; ++k) {
            ck_assert_msg(fabs(s[k] - s2[k]) <= 1e-13 * s2[0], "%dx%d s[%d] %.17g, LAPACK %.17g", m, n, k, s[k], s2[k]);
            if (k)
                ck_assert(s[k] <= s[k - 1]);
        }
        for (int k = 0; k < n; ++k) {
            for (int l = 0; l < n; ++l) {
                double d = 0.0;
                for (int i = 0; i < n; ++i)
                    d += vt[k * n + i] * vt[l * n + i];
                ck_assert_msg(fabs(d - (k == l ? 1.0 : 0.0)) <= 1e-13, "%dx%d: vt rows %d, %d: %g", m, n, k, l, d);
            }
            double av = 0.0; /* |a v_k| */
            for (int i = 0; i < m; ++i) {
                double e = 0.0;
                for (int j = 0; j < n; ++j)
                    e += a[i * n + j] * vt[k * n + j];
                av += e * e;
            }
            const double want = k < r && s2[k] > 1e-12 * s2[0] ? s2[k] : 0.0;
            ck_assert_msg(fabs(sqrt(av) - want) <= 1e-12 * s2[0], "%dx%d: |a v_%d| %g, s %g", m, n, k, sqrt(av), want);
        }
    }
}
END_TEST

/* trn_la_congruence (BLAS) against the plain loops: c = b^T a b, h = b^T g, b with a row
 * stride larger than its columns (FULL's tangent basis: 27 x 17 in rows of 27). */
/* trn_la_qr_add_row keeps R^T R = A^T A (rows of any count folded into n x n, upper
 * triangular); trn_la_rank2 is U diag(s1, s2, 0) V^T of LAPACK's full SVD. */
START_TEST(test_qr_rows_and_rank2)
{
    unsigned x = 4242u;
    for (int rows = 1; rows <= 60; rows += 7) {
        double R[16] = {0}, AtA[16] = {0}, row[4];
        for (int r = 0; r < rows; ++r) {
            for (int k = 0; k < 4; ++k) {
                x = x * 1103515245u + 12345u;
                row[k] = (double)(x >> 8) / 16777216.0 - 0.5;
            }
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j)
                    AtA[4 * i + j] += row[i] * row[j];
            trn_la_qr_add_row(4, R, row);
            for (int k = 0; k < 4; ++k)
                ck_assert(row[k] == 0.0);
        }
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                double g = 0.0;
                for (int k = 0; k < 4; ++k)
                    g += R[4 * k + i] * R[4 * k + j];
                ck_assert_double_eq_tol(g, AtA[4 * i + j], 1e-13 * rows);
                if (i > j)
                    ck_assert(R[4 * i + j] == 0.0);
            }
    }
    for (int c = 0; c < 5; ++c) {
        double a[9], a2[9], s[3], u[9], vt[9], sup[2], out[9];
        for (int i = 0; i < 9; ++i) {
            x = x * 1103515245u + 12345u;
            a[i] = (double)(x >> 8) / 16777216.0 - 0.5;
        }
        memcpy(a2, a, sizeof a);
        ck_assert_int_eq(trn_la_rank2(a, out), 0);
        ck_assert_int_eq(LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'A', 'A', 3, 3, a2, 3, s, u, 3, vt, 3, sup), 0);
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) {
                const double want = u[3 * r] * s[0] * vt[k] + u[3 * r + 1] * s[1] * vt[3 + k];
                ck_assert_double_eq_tol(out[3 * r + k], want, 1e-13);
            }
    }
}
END_TEST

START_TEST(test_congruence)
{
    enum { N = 27, K = 17 };
    double a[N * N], b[N * N], g[N], c[K * K], h[K];
    unsigned x = 99u;
    for (int i = 0; i < N; ++i) {
        for (int j = 0; j <= i; ++j) {
            x = x * 1103515245u + 12345u;
            a[i * N + j] = a[j * N + i] = (double)(x >> 8) / 16777216.0 - 0.5;
        }
        for (int j = 0; j < N; ++j) {
            x = x * 1103515245u + 12345u;
            b[i * N + j] = j < K ? (double)(x >> 8) / 16777216.0 - 0.5 : NAN; /* past k: unread */
        }
        g[i] = (double)i - 13.0;
    }
    trn_la_congruence(N, K, a, b, N, g, c, h);
    for (int p = 0; p < K; ++p) {
        double hp = 0.0;
        for (int i = 0; i < N; ++i)
            hp += b[i * N + p] * g[i];
        ck_assert_double_eq_tol(h[p], hp, 1e-12);
        for (int q = 0; q < K; ++q) {
            double cpq = 0.0;
            for (int i = 0; i < N; ++i)
                for (int j = 0; j < N; ++j)
                    cpq += b[i * N + p] * a[i * N + j] * b[j * N + q];
            ck_assert_double_eq_tol(c[p * K + q], cpq, 1e-12);
        }
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("common");
    TCase *t = tcase_create("common");
    tcase_add_test(t, test_status_strings_distinct);
    tcase_add_test(t, test_names_out_of_range);
    tcase_add_test(t, test_version_matches_macros);
    tcase_add_test(t, test_build_features);
    tcase_add_test(t, test_row_complement);
    tcase_add_test(t, test_svd_shapes);
    tcase_add_test(t, test_qr_rows_and_rank2);
    tcase_add_test(t, test_congruence);
    tcase_add_test(t, test_ransac_samples_needed);
    tcase_add_test(t, test_det4);
    suite_add_tcase(s, t);
    return tu_run(s);
}
