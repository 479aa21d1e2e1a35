#include "common/linalg.h"
#include "common/vec.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

int trn_la_svd(int m, int n, const double *a, double *s, double *vt)
{
    double work[32 * 32], superb[32];
    if (m > 32 || n > 32)
        return -1;
    memcpy(work, a, (size_t)(m * n) * sizeof(double));
    const lapack_int info =
        LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', m, n, work, n, s, NULL, 1, vt, n, superb);
    return info == 0 ? 0 : -1;
}

void trn_la_canonical_sign_unit(double *v, int n)
{
    double u[32];
    if (n > 32 || trn_normalize(v, n, u) == 0.0)
        return;
    int big = 0;
    for (int i = 1; i < n; ++i)
        if (fabs(u[i]) > fabs(u[big]))
            big = i;
    const double sign = u[big] < 0.0 ? -1.0 : 1.0;
    for (int i = 0; i < n; ++i)
        v[i] = sign * u[i];
}

int trn_la_null_vector(int m, int n, const double *a, double *v, double *ratio)
{
    double s[32], vt[32 * 32];
    if (n > 32 || trn_la_svd(m, n, a, s, vt) != 0)
        return -1;
    memcpy(v, vt + (n - 1) * n, (size_t)n * sizeof(double));
    trn_la_canonical_sign_unit(v, n);
    /* with m < n the (n-1)-th singular value does not exist: it is zero */
    const double smin = m >= n ? s[n - 1] : 0.0;
    *ratio = s[0] > 0.0 ? smin / s[0] : 1.0;
    return 0;
}

int trn_la_inverse(int n, const double *a, double *inv)
{
    double lu[16];
    lapack_int piv[4];
    if (n > 4)
        return -1;
    memcpy(lu, a, (size_t)(n * n) * sizeof(double));
    for (int i = 0; i < n * n; ++i)
        inv[i] = (i % (n + 1)) == 0 ? 1.0 : 0.0;
    const lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, n, lu, n, piv, inv, n);
    if (info != 0)
        return -1;
    return trn_all_finite(inv, n * n) ? 0 : -1;
}

void trn_la_matmul(int m, int k, int n, const double *a, const double *b, double *c)
{
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) {
            double acc = 0.0;
            for (int t = 0; t < k; ++t)
                acc += a[i * k + t] * b[t * n + j];
            c[i * n + j] = acc;
        }
}

double trn_la_solve2(double a, double b, double c, double d, const double r[2], double x[2])
{
    const double n1 = hypot(a, b), n2 = hypot(c, d);
    if (n1 == 0.0 || n2 == 0.0)
        return 0.0;
    const double det = a * d - b * c;
    const double q = fabs(det) / (n1 * n2);
    if (det != 0.0) {
        x[0] = (d * r[0] - b * r[1]) / det;
        x[1] = (a * r[1] - c * r[0]) / det;
    }
    return q;
}
