/* The robust default's plane stages (robust.h): a homography pair from four triplets, the
 * dominant plane of a consensus, and plane-and-parallax completion (DEGENSAC's idea for
 * three views: when most of the data lie on a plane, the cameras follow from the plane's
 * two homographies and two triplets off it). */
#include "robust.h"
#include "common/linalg.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* M = [p1 p2 p3] diag(lambda) with lambda = [p1 p2 p3]^-1 p4: the projective basis map of
 * four image points (column k of image j of row k). -1 when three are collinear. */
static int basis(const double *rows[4], int j, double M[9])
{
    double B[9], Bi[9], p4[3] = {rows[3][2 * j], rows[3][2 * j + 1], 1.0}, lam[3];
    for (int k = 0; k < 3; ++k)
        B[k] = rows[k][2 * j], B[3 + k] = rows[k][2 * j + 1], B[6 + k] = 1.0;
    if (trn_la_inverse(3, B, Bi) != 0)
        return -1;
    double scale = 0.0;
    for (int i = 0; i < 3; ++i) {
        lam[i] = Bi[3 * i] * p4[0] + Bi[3 * i + 1] * p4[1] + Bi[3 * i + 2] * p4[2];
        scale += fabs(lam[i]);
    }
    for (int i = 0; i < 3; ++i)
        if (!(fabs(lam[i]) > 1e-9 * scale))
            return -1;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            M[3 * r + c] = B[3 * r + c] * lam[c];
    return 0;
}

int trn_est_homography4(const double *rows[4], double H[18])
{
    double M1[9], M1i[9], Mj[9];
    if (basis(rows, 0, M1) != 0 || trn_la_inverse(3, M1, M1i) != 0)
        return -1;
    for (int j = 1; j < 3; ++j) {
        if (basis(rows, j, Mj) != 0)
            return -1;
        trn_la_matmul(3, 3, 3, Mj, M1i, H + 9 * (j - 1));
    }
    return trn_all_finite(H, 18) ? 0 : -1;
}

static double transfer_sq(const double *Hj, const double *row, int j)
{
    const double x = row[0], y = row[1];
    const double w = Hj[6] * x + Hj[7] * y + Hj[8];
    if (!(fabs(w) > 0.0))
        return INFINITY;
    const double u = (Hj[0] * x + Hj[1] * y + Hj[2]) / w - row[2 * j];
    const double v = (Hj[3] * x + Hj[4] * y + Hj[5]) / w - row[2 * j + 1];
    return u * u + v * v;
}

double trn_est_plane_error(const double H[18], const double *row)
{
    return transfer_sq(H, row, 1) + transfer_sq(H + 9, row, 2);
}

/* DLT of image 1 -> image j over the rows in idx (m >= 4), in normalised coordinates
 * (each image centred, mean distance sqrt 2). 0, or -1. */
static int dlt(const double *triplets, size_t stride, const size_t *idx, size_t m, int j, double Hj[9])
{
    double c[2][2] = {{0}}, d[2] = {0};
    const int im[2] = {0, j};
    for (int a = 0; a < 2; ++a) {
        for (size_t q = 0; q < m; ++q)
            for (int e = 0; e < 2; ++e)
                c[a][e] += triplets[idx[q] * stride + 2 * im[a] + e] / (double)m;
        for (size_t q = 0; q < m; ++q)
            d[a] += hypot(triplets[idx[q] * stride + 2 * im[a]] - c[a][0],
                          triplets[idx[q] * stride + 2 * im[a] + 1] - c[a][1]) / (double)m;
        if (!(d[a] > 0.0))
            return -1;
        d[a] = sqrt(2.0) / d[a];
    }
    double AtA[81];
    memset(AtA, 0, sizeof AtA);
    for (size_t q = 0; q < m; ++q) {
        const double *row = triplets + idx[q] * stride;
        const double x = (row[0] - c[0][0]) * d[0], y = (row[1] - c[0][1]) * d[0];
        const double u = (row[2 * j] - c[1][0]) * d[1], v = (row[2 * j + 1] - c[1][1]) * d[1];
        const double r1[9] = {x, y, 1, 0, 0, 0, -u * x, -u * y, -u};
        const double r2[9] = {0, 0, 0, x, y, 1, -v * x, -v * y, -v};
        for (int a = 0; a < 9; ++a)
            for (int b = 0; b < 9; ++b)
                AtA[9 * a + b] += r1[a] * r1[b] + r2[a] * r2[b];
    }
    double s[9], vt[81];
    if (trn_la_svd(9, 9, AtA, s, vt) != 0)
        return -1;
    const double *h = vt + 72; /* the smallest singular value's vector */
    /* undo the normalisations: Hj = T2^-1 Hn T1 */
    const double T1[9] = {d[0], 0, -d[0] * c[0][0], 0, d[0], -d[0] * c[0][1], 0, 0, 1};
    const double T2i[9] = {1.0 / d[1], 0, c[1][0], 0, 1.0 / d[1], c[1][1], 0, 0, 1};
    double tmp[9];
    trn_la_matmul(3, 3, 3, h, T1, tmp);
    trn_la_matmul(3, 3, 3, T2i, tmp, Hj);
    return trn_all_finite(Hj, 9) ? 0 : -1;
}

/* the plane RANSAC counts on at most this many of the masked rows (a random subset) */
#define PLANE_SUBSET 1000
/* plane samples at most: trn_ransac_samples_needed(0.5, 4, 0.999) */
#define PLANE_SAMPLES 107

static size_t plane_count_idx(const double *triplets, size_t stride, const size_t *idx, size_t m, const double H[18],
                              double thr2, size_t *sel)
{
    size_t good = 0;
    for (size_t q = 0; q < m; ++q)
        if (trn_est_plane_error(H, triplets + idx[q] * stride) <= thr2) {
            if (sel)
                sel[good] = idx[q];
            ++good;
        }
    return good;
}

size_t trn_est_dominant_plane(size_t n, const double *triplets, size_t stride, const unsigned char *mask,
                              double thr2, uint64_t seed, double H[18], unsigned char *plane)
{
    size_t m = 0;
    for (size_t k = 0; k < n; ++k)
        m += mask[k];
    if (m < 5)
        return 0;
    const size_t ms = m < PLANE_SUBSET ? m : PLANE_SUBSET;
    size_t *all = malloc(m * sizeof *all), *idx = malloc(ms * sizeof *idx), *sel = malloc(ms * sizeof *sel);
    if (!all || !idx || !sel) {
        free(all), free(idx), free(sel);
        return 0;
    }
    m = 0;
    for (size_t k = 0; k < n; ++k)
        if (mask[k])
            all[m++] = k;
    trn_est_subset(m, ms, seed, idx);
    for (size_t q = 0; q < ms; ++q)
        idx[q] = all[idx[q]];
    trn_rng rng;
    trn_rng_seed(&rng, seed ^ 0x9e3779b97f4a7c15ull);
    size_t best = 0;
    /* a plane that holds half the rows is found with confidence 0.999 after 107 samples;
     * the caller looks for no smaller one */
    double needed = PLANE_SAMPLES;
    for (int it = 0; it < PLANE_SAMPLES && (double)it < needed; ++it) {
        size_t pick[4];
        trn_rng_distinct(&rng, ms, 4, pick);
        const double *rows[4];
        for (int a = 0; a < 4; ++a)
            rows[a] = triplets + idx[pick[a]] * stride;
        double Hs[18];
        if (trn_est_homography4(rows, Hs) != 0)
            continue;
        size_t good = plane_count_idx(triplets, stride, idx, ms, Hs, thr2, NULL);
        if (good <= best || good < 5)
            continue;
        /* local optimisation: the DLT of its inliers, kept while it gains */
        for (int lo = 0; lo < 3; ++lo) {
            const size_t q = plane_count_idx(triplets, stride, idx, ms, Hs, thr2, sel);
            double Hr[18];
            if (dlt(triplets, stride, sel, q, 1, Hr) != 0 || dlt(triplets, stride, sel, q, 2, Hr + 9) != 0)
                break;
            const size_t g2 = plane_count_idx(triplets, stride, idx, ms, Hr, thr2, NULL);
            if (g2 < good)
                break;
            memcpy(Hs, Hr, sizeof Hs);
            if (g2 == good)
                break;
            good = g2;
        }
        best = good;
        memcpy(H, Hs, 18 * sizeof(double));
        needed = trn_ransac_samples_needed((double)best / (double)ms, 4, 0.999);
    }
    free(all), free(idx), free(sel);
    if (!best)
        return 0;
    best = 0;
    for (size_t k = 0; k < n; ++k) {
        plane[k] = (unsigned char)(mask[k] && trn_est_plane_error(H, triplets + k * stride) <= thr2);
        best += plane[k];
    }
    return best;
}

/* The first-order (Sampson) squared distance of a row to the homography pair: the four
 * transfer residuals r (image 2, image 3) whitened by J J^T, J their 4 x 6 Jacobian in
 * the row's coordinates, so that it is sigma^2 chi^2_4 for noise sigma in every image
 * whatever the homographies' local scale. */
static double plane_sampson(const double H[18], const double *row)
{
    double r[4], D[2][4]; /* D[j]: d(transfer in image j+2) / d(x1, y1), 2 x 2 row-major */
    for (int j = 0; j < 2; ++j) {
        const double *h = H + 9 * j;
        const double x = row[0], y = row[1];
        const double p0 = h[0] * x + h[1] * y + h[2], p1 = h[3] * x + h[4] * y + h[5], w = h[6] * x + h[7] * y + h[8];
        if (!(fabs(w) > 0.0))
            return INFINITY;
        r[2 * j] = p0 / w - row[2 * (j + 1)], r[2 * j + 1] = p1 / w - row[2 * (j + 1) + 1];
        D[j][0] = (h[0] * w - p0 * h[6]) / (w * w), D[j][1] = (h[1] * w - p0 * h[7]) / (w * w);
        D[j][2] = (h[3] * w - p1 * h[6]) / (w * w), D[j][3] = (h[4] * w - p1 * h[7]) / (w * w);
    }
    /* M = J J^T = [D2 D2^T + I, D2 D3^T; D3 D2^T, D3 D3^T + I] (4 x 4), e = r^T M^-1 r */
    double M[16], Mi[16];
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            const double *da = D[a / 2] + 2 * (a % 2), *db = D[b / 2] + 2 * (b % 2);
            M[4 * a + b] = da[0] * db[0] + da[1] * db[1] + (a == b);
        }
    if (trn_la_inverse(4, M, Mi) != 0)
        return INFINITY;
    double e = 0.0;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            e += r[a] * Mi[4 * a + b] * r[b];
    return e;
}

double trn_est_plane_noise(size_t n, const double *triplets, size_t stride, const unsigned char *mask)
{
    size_t m = 0;
    for (size_t k = 0; k < n; ++k)
        m += mask[k];
    if (m < 5)
        return -1.0;
    size_t *idx = malloc(m * sizeof *idx);
    if (!idx)
        return -1.0;
    m = 0;
    for (size_t k = 0; k < n; ++k)
        if (mask[k])
            idx[m++] = k;
    double H[18], sum = 0.0;
    const int ok = dlt(triplets, stride, idx, m, 1, H) == 0 && dlt(triplets, stride, idx, m, 2, H + 9) == 0;
    for (size_t q = 0; ok && q < m; ++q)
        sum += plane_sampson(H, triplets + idx[q] * stride);
    free(idx);
    return ok && isfinite(sum) ? sqrt(sum / (4.0 * (double)m - 16.0)) : -1.0;
}

/* t with x ~ h + t e (least squares in the cross product); its weight |x x e|^2 */
static double parallax(const double x[3], const double h[3], const double e[3], double *weight)
{
    double xh[3], xe[3];
    trn_cross3(x, h, xh);
    trn_cross3(x, e, xe);
    *weight = trn_dot3(xe, xe);
    return *weight > 0.0 ? -trn_dot3(xh, xe) / *weight : 0.0;
}

int trn_est_plane_parallax(const double H[18], const double *a, const double *b, double C[36])
{
    const double *rows[2] = {a, b};
    double e[2][3], hx[2][2][3], xv[2][2][3];
    for (int j = 0; j < 2; ++j) { /* image j + 2 */
        double l[2][3];
        for (int p = 0; p < 2; ++p) {
            const double x1[3] = {rows[p][0], rows[p][1], 1.0};
            for (int r = 0; r < 3; ++r)
                hx[j][p][r] = trn_dot3(H + 9 * j + 3 * r, x1);
            xv[j][p][0] = rows[p][2 * (j + 1)], xv[j][p][1] = rows[p][2 * (j + 1) + 1], xv[j][p][2] = 1.0;
            trn_cross3(xv[j][p], hx[j][p], l[p]);
            const double scale = trn_norm(xv[j][p], 3) * trn_norm(hx[j][p], 3);
            if (!(trn_normalize(l[p], 3, l[p]) > 1e-12 * scale))
                return -1; /* on the plane: no parallax */
        }
        trn_cross3(l[0], l[1], e[j]);
        if (!(trn_normalize(e[j], 3, e[j]) > 1e-9))
            return -1; /* the two parallax lines coincide */
    }
    /* the relative scale of e3 to e2: the same parallax rho in both images */
    double num = 0.0, den = 0.0;
    for (int p = 0; p < 2; ++p) {
        double w2, w3;
        const double t2 = parallax(xv[0][p], hx[0][p], e[0], &w2);
        const double t3 = parallax(xv[1][p], hx[1][p], e[1], &w3);
        num += t2 * t3, den += t2 * t2;
    }
    if (!(den > 0.0))
        return -1;
    const double beta = num / den;
    memset(C, 0, 36 * sizeof(double));
    C[0] = C[5] = C[10] = 1.0;
    for (int j = 0; j < 2; ++j)
        for (int r = 0; r < 3; ++r) {
            memcpy(C + 12 * (j + 1) + 4 * r, H + 9 * j + 3 * r, 3 * sizeof(double));
            C[12 * (j + 1) + 4 * r + 3] = (j ? beta : 1.0) * e[j][r];
        }
    for (int j = 0; j < 3; ++j)
        trn_la_canonical_sign_unit(C + 12 * j, 12);
    return trn_all_finite(C, 36) && beta != 0.0 ? 0 : -1;
}
