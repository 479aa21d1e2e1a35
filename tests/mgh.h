/* The Moré–Garbow–Hillstrom test problems (ACM TOMS 7(1), 1981) used by the LM tests and
 * benchmark (C and C++): residuals and row-major Jacobians, standard starting points,
 * published minima of F = sum f_i^2. */
#ifndef TRN_TEST_MGH_H
#define TRN_TEST_MGH_H

#include <math.h>
#include <string.h>

typedef struct mgh {
    const char *name;
    int n, m;
    double x0[4];
    double fmin[2]; /* published minima of F (Freudenstein-Roth has a local one too) */
    int nmin;
    void (*f)(const double *x, double *r, double *J);
} mgh;

static void rosenbrock(const double *x, double *r, double *J)
{
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    if (J) {
        J[0] = -20 * x[0], J[1] = 10;
        J[2] = -1, J[3] = 0;
    }
}

static void freudenstein_roth(const double *x, double *r, double *J)
{
    r[0] = -13 + x[0] + ((5 - x[1]) * x[1] - 2) * x[1];
    r[1] = -29 + x[0] + ((x[1] + 1) * x[1] - 14) * x[1];
    if (J) {
        J[0] = 1, J[1] = 10 * x[1] - 3 * x[1] * x[1] - 2;
        J[2] = 1, J[3] = 3 * x[1] * x[1] + 2 * x[1] - 14;
    }
}

static void powell_badly_scaled(const double *x, double *r, double *J)
{
    r[0] = 1e4 * x[0] * x[1] - 1;
    r[1] = exp(-x[0]) + exp(-x[1]) - 1.0001;
    if (J) {
        J[0] = 1e4 * x[1], J[1] = 1e4 * x[0];
        J[2] = -exp(-x[0]), J[3] = -exp(-x[1]);
    }
}

static void brown_badly_scaled(const double *x, double *r, double *J)
{
    r[0] = x[0] - 1e6;
    r[1] = x[1] - 2e-6;
    r[2] = x[0] * x[1] - 2;
    if (J) {
        J[0] = 1, J[1] = 0;
        J[2] = 0, J[3] = 1;
        J[4] = x[1], J[5] = x[0];
    }
}

static void beale(const double *x, double *r, double *J)
{
    static const double y[3] = {1.5, 2.25, 2.625};
    for (int i = 0; i < 3; ++i) {
        const double p = pow(x[1], i + 1);
        r[i] = y[i] - x[0] * (1 - p);
        if (J) {
            J[2 * i] = -(1 - p);
            J[2 * i + 1] = x[0] * (i + 1) * pow(x[1], i);
        }
    }
}

static void helical_valley(const double *x, double *r, double *J)
{
    const double tpi = 8.0 * atan(1.0);
    const double theta = atan(x[1] / x[0]) / tpi + (x[0] < 0 ? 0.5 : 0.0);
    const double rr = sqrt(x[0] * x[0] + x[1] * x[1]);
    r[0] = 10 * (x[2] - 10 * theta);
    r[1] = 10 * (rr - 1);
    r[2] = x[2];
    if (J) {
        const double d = x[0] * x[0] + x[1] * x[1];
        J[0] = 100 * x[1] / (tpi * d), J[1] = -100 * x[0] / (tpi * d), J[2] = 10;
        J[3] = 10 * x[0] / rr, J[4] = 10 * x[1] / rr, J[5] = 0;
        J[6] = 0, J[7] = 0, J[8] = 1;
    }
}

static void bard(const double *x, double *r, double *J)
{
    static const double y[15] = {0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39,
                                 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39};
    for (int i = 0; i < 15; ++i) {
        const double u = i + 1, v = 15 - i, w = u < v ? u : v;
        const double den = v * x[1] + w * x[2];
        r[i] = y[i] - (x[0] + u / den);
        if (J) {
            J[3 * i] = -1;
            J[3 * i + 1] = u * v / (den * den);
            J[3 * i + 2] = u * w / (den * den);
        }
    }
}

static void box3d(const double *x, double *r, double *J)
{
    for (int i = 0; i < 10; ++i) {
        const double t = 0.1 * (i + 1);
        r[i] = exp(-t * x[0]) - exp(-t * x[1]) - x[2] * (exp(-t) - exp(-10 * t));
        if (J) {
            J[3 * i] = -t * exp(-t * x[0]);
            J[3 * i + 1] = t * exp(-t * x[1]);
            J[3 * i + 2] = -(exp(-t) - exp(-10 * t));
        }
    }
}

static void powell_singular(const double *x, double *r, double *J)
{
    const double s5 = sqrt(5.0), s10 = sqrt(10.0);
    r[0] = x[0] + 10 * x[1];
    r[1] = s5 * (x[2] - x[3]);
    r[2] = (x[1] - 2 * x[2]) * (x[1] - 2 * x[2]);
    r[3] = s10 * (x[0] - x[3]) * (x[0] - x[3]);
    if (J) {
        memset(J, 0, 16 * sizeof(double));
        J[0] = 1, J[1] = 10;
        J[6] = s5, J[7] = -s5;
        J[9] = 2 * (x[1] - 2 * x[2]), J[10] = -4 * (x[1] - 2 * x[2]);
        J[12] = 2 * s10 * (x[0] - x[3]), J[15] = -2 * s10 * (x[0] - x[3]);
    }
}

static void wood(const double *x, double *r, double *J)
{
    const double s90 = sqrt(90.0), s10 = sqrt(10.0);
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    r[2] = s90 * (x[3] - x[2] * x[2]);
    r[3] = 1 - x[2];
    r[4] = s10 * (x[1] + x[3] - 2);
    r[5] = (x[1] - x[3]) / s10;
    if (J) {
        memset(J, 0, 24 * sizeof(double));
        J[0] = -20 * x[0], J[1] = 10;
        J[4] = -1;
        J[10] = -2 * s90 * x[2], J[11] = s90;
        J[14] = -1;
        J[17] = s10, J[19] = s10;
        J[21] = 1 / s10, J[23] = -1 / s10;
    }
}

static const mgh mgh_problems[] = {
    {"Rosenbrock", 2, 2, {-1.2, 1}, {0}, 1, rosenbrock},
    {"Freudenstein-Roth", 2, 2, {0.5, -2}, {0, 48.98425367924}, 2, freudenstein_roth},
    {"Powell badly scaled", 2, 2, {0, 1}, {0}, 1, powell_badly_scaled},
    {"Brown badly scaled", 2, 3, {1, 1}, {0}, 1, brown_badly_scaled},
    {"Beale", 2, 3, {1, 1}, {0}, 1, beale},
    {"Helical valley", 3, 3, {-1, 0, 0}, {0}, 1, helical_valley},
    {"Bard", 3, 15, {1, 1, 1}, {8.21487730657897e-3}, 1, bard},
    {"Box 3D", 3, 10, {0, 10, 20}, {0}, 1, box3d},
    {"Powell singular", 4, 4, {3, -1, 0, 1}, {0}, 1, powell_singular},
    {"Wood", 4, 6, {-3, -1, -3, -1}, {0}, 1, wood},
};
#define MGH_COUNT ((int)(sizeof mgh_problems / sizeof mgh_problems[0]))

#endif
