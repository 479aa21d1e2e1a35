/* The bundle-adjustment scene file the benchmarks write and bench/ceres_ba.cc (the plain
 * Ceres peer) reads, so that both solvers start from exactly the same cameras and points:
 *
 *   trinocular-ba-scene 1
 *   m n o                      cameras, points, observations
 *   m lines of 12 numbers      each camera, row-major 3x4 (px)
 *   n lines of 4 numbers       each homogeneous point
 *   o lines "camera point x y" each observation (px)
 *
 * Numbers in %.17g: the peer reads back the same doubles. */
#ifndef TRN_BENCH_SCENE_H
#define TRN_BENCH_SCENE_H

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Monotonic seconds (the caller defines _POSIX_C_SOURCE 199309L or later). */
static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run the peer (bench/ceres_ba.cc) by its command line and read its JSON line: seconds,
 * iterations, initial and final cost. 0 when it ran and its solution is usable. */
static inline int bench_run_peer(const char *cmd, double *seconds, int *iterations, double *initial_cost,
                                 double *final_cost)
{
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    char line[4096] = {0};
    const int got = fgets(line, sizeof line, p) != NULL;
    pclose(p);
    const char *s = got ? strstr(line, "\"seconds\":") : NULL, *it = got ? strstr(line, "\"iterations\":") : NULL;
    const char *ic = got ? strstr(line, "\"initial_cost\":") : NULL, *fc = got ? strstr(line, "\"final_cost\":") : NULL;
    if (!s || !it || !ic || !fc || !strstr(line, "\"usable\":1"))
        return -1;
    *seconds = strtod(s + 10, NULL);
    *iterations = atoi(it + 13);
    *initial_cost = strtod(ic + 15, NULL);
    *final_cost = strtod(fc + 13, NULL);
    return 0;
}

/* A scene whose every point is seen by every camera; u (n x m x 2: point k in camera j at
 * u[2 (k m + j)]). Returns 0, -1 when the file cannot be written. */
static inline int bench_write_full_scene(const char *path, size_t m, size_t n, const double *P, const double *X,
                                  const double *u)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "trinocular-ba-scene 1\n%zu %zu %zu\n", m, n, m * n);
    for (size_t j = 0; j < m; ++j)
        for (int i = 0; i < 12; ++i)
            fprintf(f, "%.17g%c", P[12 * j + i], i == 11 ? '\n' : ' ');
    for (size_t k = 0; k < n; ++k)
        fprintf(f, "%.17g %.17g %.17g %.17g\n", X[4 * k], X[4 * k + 1], X[4 * k + 2], X[4 * k + 3]);
    for (size_t k = 0; k < n; ++k)
        for (size_t j = 0; j < m; ++j)
            fprintf(f, "%zu %zu %.17g %.17g\n", j, k, u[2 * (k * m + j)], u[2 * (k * m + j) + 1]);
    return fclose(f) == 0 ? 0 : -1;
}

/* A scene of tracks (n x m x 2, NaN unseen): the cameras, the points X (n x 4) of the
 * tracks seen twice or more, their observations. Returns 0, -1 when it cannot be written. */
static inline int bench_write_tracks_scene(const char *path, size_t m, size_t n, const double *P, const double *X,
                                           const double *tracks)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    size_t npts = 0, nobs = 0;
    size_t *id = malloc(n * sizeof *id);
    for (size_t t = 0; id && t < n; ++t) {
        size_t seen = 0;
        for (size_t v = 0; v < m; ++v)
            seen += tracks[2 * (t * m + v)] == tracks[2 * (t * m + v)];
        id[t] = seen >= 2 ? npts++ : (size_t)-1;
        if (seen >= 2)
            nobs += seen;
    }
    if (!id) {
        fclose(f);
        return -1;
    }
    fprintf(f, "trinocular-ba-scene 1\n%zu %zu %zu\n", m, npts, nobs);
    for (size_t v = 0; v < m; ++v)
        for (int i = 0; i < 12; ++i)
            fprintf(f, "%.17g%c", P[12 * v + (size_t)i], i == 11 ? '\n' : ' ');
    for (size_t t = 0; t < n; ++t)
        if (id[t] != (size_t)-1)
            fprintf(f, "%.17g %.17g %.17g %.17g\n", X[4 * t], X[4 * t + 1], X[4 * t + 2], X[4 * t + 3]);
    for (size_t t = 0; t < n; ++t)
        if (id[t] != (size_t)-1)
            for (size_t v = 0; v < m; ++v) {
                const double *u = tracks + 2 * (t * m + v);
                if (u[0] == u[0])
                    fprintf(f, "%zu %zu %.17g %.17g\n", v, id[t], u[0], u[1]);
            }
    free(id);
    return fclose(f) == 0 ? 0 : -1;
}

#endif
