/* bench_estimate's peer: the same problem through Ceres (bench_estimate_ceres.cc). */
#ifndef TRN_BENCH_ESTIMATE_CERES_H
#define TRN_BENCH_ESTIMATE_CERES_H

#include <stddef.h>

typedef struct bench_ceres_result {
    double seconds;       /* problem construction + solve */
    double solve_seconds; /* Ceres' own total_time_in_seconds */
    double initial_cost, final_cost;
    int iterations;
    int usable;
} bench_ceres_result;

/* n normalised triplets t (stride 6); x the 27 normal-form rows (in: start, out: end);
 * free_index / nfree the entries Ceres may move (trn_param_map). */
int bench_estimate_ceres(size_t n, const double *t, double x[27], const int *free_index, int nfree,
                         int max_iterations, double function_tolerance, bench_ceres_result *out);

/* The same problem with the full parameterisation: x the 27 rows of the FULL start (in:
 * start, retracted to its balanced representative first; out: end), on FULL's manifold. */
int bench_estimate_ceres_full(size_t n, const double *t, double x[27], int max_iterations, double function_tolerance,
                              bench_ceres_result *out);

#endif
