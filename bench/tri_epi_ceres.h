// The trinocular-epipolar residuals (9 per triplet, PHT Eq. 17) on the 27 model rows as a
// Ceres autodiff functor: the peer of trinocular's kernel in bench_ceres and bench_estimate.
#ifndef TRN_BENCH_TRI_EPI_CERES_H
#define TRN_BENCH_TRI_EPI_CERES_H

#include <ceres/ceres.h>

// rows: pi21 pi31 pi41 pi12 pi32 pi42 pi13 pi23 pi43 (kernels/kernel.h), 3 entries each
struct TriEpi {
    double u[6];
    template <typename T>
    bool operator()(const T *p, T *r) const
    {
        T y[9];
        for (int q = 0; q < 9; ++q) {
            const int j = q / 3;
            y[q] = p[3 * q] * u[2 * j] + p[3 * q + 1] * u[2 * j + 1] + p[3 * q + 2];
        }
        // r = (ca y_ma + cb y_mb) / hypot(ca rho_ma + cb rho_mb), image i
        auto res = [&](int ma, int mb, const T &ca, const T &cb) {
            const T l0 = ca * p[3 * ma] + cb * p[3 * mb], l1 = ca * p[3 * ma + 1] + cb * p[3 * mb + 1];
            return (ca * y[ma] + cb * y[mb]) / ceres::sqrt(l0 * l0 + l1 * l1);
        };
        r[0] = res(2, 1, y[4], -y[5]);
        r[1] = res(2, 0, y[7], -y[8]);
        r[2] = res(5, 3, y[6], -y[8]);
        r[3] = res(4, 5, y[2], -y[1]);
        r[4] = res(7, 8, y[2], -y[0]);
        r[5] = res(6, 8, y[5], -y[3]);
        r[6] = res(0, 1, y[4] * y[6], -y[3] * y[7]);
        r[7] = res(4, 3, y[0] * y[6], -y[1] * y[7]);
        r[8] = res(6, 7, y[0] * y[4], -y[1] * y[3]);
        return true;
    }
};

#endif
