#include "common/linalg.h"
#include "common/vec.h"

#include <cblas.h>
#include <math.h>
#include <string.h>

/* SVD by one-sided Jacobi (Hestenes): rotate pairs of columns of A until they are
 * orthogonal; the column norms are the singular values and the accumulated rotations V the
 * right singular vectors (m >= n; m < n: svd_wide, on the columns of A^T). Plain C on
 * purpose: for these sizes LAPACK's overhead, and OpenBLAS's threads for the BLAS inside
 * it, cost far more than the arithmetic. */

/* One-sided Jacobi on the cols columns of the rows x cols row-major A until they are
 * orthogonal, the rotations accumulated in V (cols x cols, identity on entry) unless NULL;
 * then each column's norm, and the columns' order by descending norm. */
static void jacobi_columns(int rows, int cols, double *A, double *V, double *norm, int *order)
{
    double frob = 0.0;
    for (int i = 0; i < rows * cols; ++i)
        frob += A[i] * A[i];
    /* columns below this are numerically zero: rotating them against others gains nothing */
    const double tiny = 1e-32 * frob;
    for (int sweep = 0; sweep < 60; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < cols - 1; ++p)
            for (int q = p + 1; q < cols; ++q) {
                double alpha = 0.0, beta = 0.0, gamma = 0.0;
                for (int i = 0; i < rows; ++i) {
                    const double x = A[i * cols + p], y = A[i * cols + q];
                    alpha += x * x, beta += y * y, gamma += x * y;
                }
                if (gamma == 0.0 || alpha <= tiny || beta <= tiny || fabs(gamma) <= 1e-16 * sqrt(alpha * beta))
                    continue;
                off = fmax(off, fabs(gamma) / sqrt(alpha * beta));
                const double zeta = (beta - alpha) / (2.0 * gamma);
                const double t = copysign(1.0, zeta) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                const double c = 1.0 / sqrt(1.0 + t * t), sn = c * t;
                for (int i = 0; i < rows; ++i) {
                    const double x = A[i * cols + p], y = A[i * cols + q];
                    A[i * cols + p] = c * x - sn * y, A[i * cols + q] = sn * x + c * y;
                }
                for (int i = 0; V && i < cols; ++i) {
                    const double x = V[i * cols + p], y = V[i * cols + q];
                    V[i * cols + p] = c * x - sn * y, V[i * cols + q] = sn * x + c * y;
                }
            }
        if (!(off > 1e-15))
            break;
    }
    for (int j = 0; j < cols; ++j) {
        double q = 0.0;
        for (int i = 0; i < rows; ++i)
            q += A[i * cols + j] * A[i * cols + j];
        norm[j] = sqrt(q);
        order[j] = j;
    }
    for (int i = 1; i < cols; ++i) /* descending */
        for (int j = i; j > 0 && norm[order[j - 1]] < norm[order[j]]; --j) {
            const int t = order[j];
            order[j] = order[j - 1], order[j - 1] = t;
        }
}

static int svd_wide(int m, int n, const double *a, double *s, double *vt);

int trn_la_svd(int m, int n, const double *a, double *s, double *vt)
{
    double A[32 * 32], V[32 * 32], norm[32];
    int order[32];
    if (m < 1 || n < 1 || m > 32 || n > 32)
        return -1;
    if (m < n && svd_wide(m, n, a, s, vt) == 0)
        return 0;
    memcpy(A, a, (size_t)(m * n) * sizeof(double));
    for (int i = 0; i < n * n; ++i)
        V[i] = (i % (n + 1)) == 0 ? 1.0 : 0.0;
    jacobi_columns(m, n, A, V, norm, order); /* m < n: the columns past m go to zero */
    for (int k = 0; k < n; ++k) {
        if (k < m)
            s[k] = norm[order[k]];
        for (int i = 0; i < n; ++i)
            vt[k * n + i] = V[i * n + order[k]];
    }
    return trn_all_finite(vt, n * n) ? 0 : -1;
}

/* m < n: one-sided Jacobi on the m columns of a^T (m (m - 1) / 2 pairs, not the n (n - 1) /
 * 2 of a's columns, n - m of which the rotations must drive to zero: a 3 x 4 camera took 5
 * sweeps of 6 pairs). a^T V = W with orthogonal columns: s_k = |W_k| and a's right singular
 * vectors are W_k / s_k, to eps s_0 / s_k; the null space comes from a Householder QR of a^T
 * (row complement), as accurate as the rotations' own V was. Returns 1, and leaves the
 * matrix to the rotations of all n columns, when s_min / s_max is below WIDE_MIN_RATIO
 * (the vectors' error would show: test_svd_shapes asks for 1e-13). */
#define WIDE_MIN_RATIO 1e-3 /* s_min / s_max below which svd_wide leaves the matrix to trn_la_svd */

static int svd_wide(int m, int n, const double *a, double *s, double *vt)
{
    double W[32 * 32], null[32 * 32], norm[32]; /* W: n x m, a^T */
    int order[32], rank;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j)
            W[j * m + i] = a[i * n + j];
    jacobi_columns(n, m, W, NULL, norm, order);
    if (!(norm[order[m - 1]] > WIDE_MIN_RATIO * norm[order[0]]))
        return 1; /* W_k / s_k would be off by eps s_0 / s_k: the rotations' own V instead */
    trn_la_row_complement(m, n, a, 0.0, null, &rank);
    if (rank != m)
        return 1;
    for (int k = 0; k < m; ++k)
        s[k] = norm[order[k]];
    for (int k = 0; k < n; ++k)
        for (int i = 0; i < n; ++i) {
            if (k < m) /* the singular vectors of the nonzero values (rank m, checked) */
                vt[k * n + i] = W[i * m + order[k]] / norm[order[k]];
            else /* the null space */
                vt[k * n + i] = null[i * n + (k - m)];
        }
    return trn_all_finite(vt, n * n) ? 0 : -1;
}

void trn_la_qr_add_row(int n, double *R, double *row)
{
    for (int k = 0; k < n; ++k) {
        const double a = R[k * n + k], b = row[k];
        if (b == 0.0)
            continue;
        const double r = sqrt(a * a + b * b), c = a / r, sn = b / r; /* DLT rows: no overflow */
        R[k * n + k] = r, row[k] = 0.0;
        for (int j = k + 1; j < n; ++j) {
            const double x = R[k * n + j], y = row[j];
            R[k * n + j] = c * x + sn * y, row[j] = c * y - sn * x;
        }
    }
}

int trn_la_rank2(const double a[9], double out[9])
{
    double s[3], vt[9];
    if (trn_la_svd(3, 3, a, s, vt) != 0)
        return -1;
    const double *v = vt + 6;
    for (int r = 0; r < 3; ++r) {
        const double av = a[3 * r] * v[0] + a[3 * r + 1] * v[1] + a[3 * r + 2] * v[2];
        for (int c = 0; c < 3; ++c)
            out[3 * r + c] = a[3 * r + c] - av * v[c];
    }
    return 0;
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
    /* Gauss-Jordan with partial pivoting (n <= 4): no LAPACK for these sizes, see trn_la_svd */
    double M[4 * 8];
    if (n < 1 || n > 4)
        return -1;
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < 2 * n; ++c)
            M[r * 2 * n + c] = c < n ? a[r * n + c] : (c - n == r ? 1.0 : 0.0);
    for (int col = 0; col < n; ++col) {
        int piv = col;
        for (int r = col + 1; r < n; ++r)
            if (fabs(M[r * 2 * n + col]) > fabs(M[piv * 2 * n + col]))
                piv = r;
        if (M[piv * 2 * n + col] == 0.0)
            return -1;
        if (piv != col)
            for (int c = 0; c < 2 * n; ++c) {
                const double t = M[col * 2 * n + c];
                M[col * 2 * n + c] = M[piv * 2 * n + c], M[piv * 2 * n + c] = t;
            }
        const double d = M[col * 2 * n + col];
        for (int c = 0; c < 2 * n; ++c)
            M[col * 2 * n + c] /= d;
        for (int r = 0; r < n; ++r) {
            if (r == col)
                continue;
            const double f = M[r * 2 * n + col];
            if (f != 0.0)
                for (int c = 0; c < 2 * n; ++c)
                    M[r * 2 * n + c] -= f * M[col * 2 * n + c];
        }
    }
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c)
            inv[r * n + c] = M[r * 2 * n + n + c];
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

void trn_la_congruence(int n, int k, const double *a, const double *b, int ldb, const double *g, double *c,
                       double *h)
{
    /* column-major: b is the k x n matrix bt = b^T (leading dimension ldb); t = bt a
     * (k x n), c = t bt^T (symmetric: the same in either order) */
    double t[32 * 32];
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, k, n, n, 1.0, b, ldb, a, n, 0.0, t, k);
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, k, k, n, 1.0, t, k, b, ldb, 0.0, c, k);
    if (g)
        cblas_dgemv(CblasColMajor, CblasNoTrans, k, n, 1.0, b, ldb, g, 1, 0.0, h, 1);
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

int trn_la_row_complement(int m, int n, const double *a, double rtol, double *basis, int *rank)
{
    /* w = a^T kept as its m columns of n (a's rows, contiguous); the Householder vectors
     * overwrite them from row k down */
    double w[32 * 32], beta[32], cn[32];
    memcpy(w, a, (size_t)m * (size_t)n * sizeof(double));
    int r = 0;
    double first = 0.0;
    for (int k = 0; k < m; ++k) {
        /* pivot: the remaining column of largest norm (below row k); the sums over i run
         * for all columns at once (independent accumulators, each in the order of i) */
        for (int j = k; j < m; ++j)
            cn[j] = 0.0;
        for (int i = k; i < n; ++i)
            for (int j = k; j < m; ++j)
                cn[j] += w[j * n + i] * w[j * n + i];
        int best = k;
        for (int j = k; j < m; ++j)
            if (cn[j] > cn[best])
                best = j;
        if (best != k)
            for (int i = 0; i < n; ++i) {
                const double tmp = w[k * n + i];
                w[k * n + i] = w[best * n + i], w[best * n + i] = tmp;
            }
        const double nrm = sqrt(cn[best]);
        if (k == 0)
            first = nrm;
        if (!(nrm > rtol * first) || nrm == 0.0)
            break;
        /* reflector v = x - alpha e_k, alpha = -sign(x_k) |x| */
        double *v = w + k * n;
        const double alpha = v[k] > 0.0 ? -nrm : nrm;
        v[k] -= alpha;
        double vv = 0.0;
        for (int i = k; i < n; ++i)
            vv += v[i] * v[i];
        beta[k] = 2.0 / vv;
        double d[32];
        for (int j = k + 1; j < m; ++j)
            d[j] = 0.0;
        for (int i = k; i < n; ++i)
            for (int j = k + 1; j < m; ++j)
                d[j] += v[i] * w[j * n + i];
        for (int j = k + 1; j < m; ++j) {
            double *wj = w + j * n;
            const double dj = d[j] * beta[k];
            for (int i = k; i < n; ++i)
                wj[i] -= dj * v[i];
        }
        ++r;
    }
    /* columns r .. n-1 of Q = H_0 ... H_{r-1}: the reflectors, last first, applied to the
     * unit vectors e_r .. e_{n-1} at once (basis row-major: the loops over the columns
     * are contiguous) */
    const int nz = n - r;
    for (int i = 0; i < n; ++i)
        for (int c = 0; c < nz; ++c)
            basis[i * n + c] = i == r + c ? 1.0 : 0.0;
    for (int k = r - 1; k >= 0; --k) {
        const double *v = w + k * n;
        double d[32];
        for (int c = 0; c < nz; ++c)
            d[c] = 0.0;
        for (int i = k; i < n; ++i) {
            const double vi = v[i], *row = basis + i * n;
            for (int c = 0; c < nz; ++c)
                d[c] += vi * row[c];
        }
        for (int c = 0; c < nz; ++c)
            d[c] *= beta[k];
        for (int i = k; i < n; ++i) {
            const double vi = v[i];
            double *row = basis + i * n;
            for (int c = 0; c < nz; ++c)
                row[c] -= vi * d[c];
        }
    }
    *rank = r;
    return nz;
}

int trn_la_spd_solve(int n, double *a, double *b)
{
    for (int j = 0; j < n; ++j) {
        double d = a[j * n + j];
        for (int k = 0; k < j; ++k)
            d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0.0) || !isfinite(d))
            return -1;
        const double l = sqrt(d), il = 1.0 / l;
        a[j * n + j] = l;
        for (int i = j + 1; i < n; ++i) {
            double v = a[i * n + j];
            for (int k = 0; k < j; ++k)
                v -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = v * il;
        }
    }
    for (int i = 0; i < n; ++i) { /* L y = b */
        double v = b[i];
        for (int k = 0; k < i; ++k)
            v -= a[i * n + k] * b[k];
        b[i] = v / a[i * n + i];
    }
    for (int i = n; i-- > 0;) { /* L^T x = y */
        double v = b[i];
        for (int k = i + 1; k < n; ++k)
            v -= a[k * n + i] * b[k];
        b[i] = v / a[i * n + i];
    }
    return trn_all_finite(b, n) ? 0 : -1;
}

double trn_la_det4(const double A[16])
{
    const double s0 = A[0] * A[5] - A[1] * A[4], s1 = A[0] * A[6] - A[2] * A[4];
    const double s2 = A[0] * A[7] - A[3] * A[4], s3 = A[1] * A[6] - A[2] * A[5];
    const double s4 = A[1] * A[7] - A[3] * A[5], s5 = A[2] * A[7] - A[3] * A[6];
    const double c5 = A[10] * A[15] - A[11] * A[14], c4 = A[9] * A[15] - A[11] * A[13];
    const double c3 = A[9] * A[14] - A[10] * A[13], c2 = A[8] * A[15] - A[11] * A[12];
    const double c1 = A[8] * A[14] - A[10] * A[12], c0 = A[8] * A[13] - A[9] * A[12];
    return s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
}

/* the k-th smallest of a[0..m-1] (a is reordered): Wirth's selection */
static double select_kth(double *a, size_t m, size_t k)
{
    long lo = 0, hi = (long)m - 1;
    const long kk = (long)k;
    while (lo < hi) {
        const double pivot = a[kk];
        long i = lo, j = hi;
        do {
            while (a[i] < pivot)
                ++i;
            while (pivot < a[j])
                --j;
            if (i <= j) {
                const double t = a[i];
                a[i] = a[j], a[j] = t;
                ++i, --j;
            }
        } while (i <= j);
        if (j < kk)
            lo = i;
        if (kk < i)
            hi = j;
    }
    return a[kk];
}

double trn_median(double *a, size_t m)
{
    if (!m)
        return NAN;
    const double hi = select_kth(a, m, m / 2);
    return m % 2 ? hi : 0.5 * (hi + select_kth(a, m, m / 2 - 1));
}

int trn_la_hartley(size_t n, const double *x, size_t stride, double T[9], double Ti[9])
{
    double cx = 0.0, cy = 0.0, d = 0.0;
    for (size_t p = 0; p < n; ++p)
        cx += x[p * stride], cy += x[p * stride + 1];
    cx /= (double)n, cy /= (double)n;
    for (size_t p = 0; p < n; ++p)
        d += hypot(x[p * stride] - cx, x[p * stride + 1] - cy);
    d /= (double)n;
    if (!(d > 0.0))
        return -1;
    const double s = sqrt(2.0) / d;
    const double M[9] = {s, 0.0, -s * cx, 0.0, s, -s * cy, 0.0, 0.0, 1.0};
    memcpy(T, M, sizeof M);
    if (Ti) {
        const double Mi[9] = {1.0 / s, 0.0, cx, 0.0, 1.0 / s, cy, 0.0, 0.0, 1.0};
        memcpy(Ti, Mi, sizeof Mi);
    }
    return 0;
}
