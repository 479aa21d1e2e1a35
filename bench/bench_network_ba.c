/* The m-view projective bundle adjustment (trn_network_bundle_adjust) against the peer a
 * user would pick, a plain Ceres program (bench/ceres_ba.cc: autodiff, SphereManifold on
 * cameras and points, points eliminated first, one thread) with SPARSE_SCHUR and
 * ITERATIVE_SCHUR, on real problems, both from the same cameras and the same points (the
 * DLT points of trn_network_bundle_adjust, written to the scene file bench/scene.h):
 *   ladybug   data/bal-ladybug-49 (49 cameras, 7776 points, 31843 observations), as a
 *             projective problem: each BAL camera R, t, f as P = diag(-f, -f, 1) [R | t]
 *             (the radial distortion k1, k2 is left to the residuals), the observations as
 *             given;
 *   dinosaur  data/vgg-dinosaur (36 views, 4983 tracks, 16432 observations) from the
 *             published cameras.
 * Rounds alternate own, Ceres SPARSE_SCHUR, Ceres ITERATIVE_SCHUR, the Ceres backend
 * (trn_network_bundle_adjust_ceres); the best time of each is kept. Every solver runs to
 * 1e-10 relative decrease (100 iterations at most).
 * usage: bench_network_ba [--data DIR] [--ceres PATH] [--rounds R] [--dir TMP]
 * JSON lines on stdout, a table on stderr. */
#define _POSIX_C_SOURCE 200809L
#include "trinocular.h"
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef TRN_CERES_BA_PATH
#define TRN_CERES_BA_PATH ""
#endif
#ifndef TRN_DATA_DIR
#define TRN_DATA_DIR "data"
#endif

#define now bench_now

typedef struct problem {
    const char *name;
    size_t m, n;
    double *tracks; /* n x m x 2, NaN unseen */
    double *P;      /* m x 12 */
} problem;

/* BAL: "m n o", o lines "camera point x y", m x 9 camera parameters, n x 3 points. */
static int load_bal(const char *path, problem *pr)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    size_t m, n, o;
    if (fscanf(f, "%zu %zu %zu", &m, &n, &o) != 3 || m == 0 || n == 0) {
        fclose(f);
        return -1;
    }
    pr->m = m, pr->n = n;
    pr->tracks = malloc(2 * m * n * sizeof(double));
    pr->P = malloc(12 * m * sizeof(double));
    if (!pr->tracks || !pr->P) {
        fclose(f);
        return -1;
    }
    for (size_t i = 0; i < 2 * m * n; ++i)
        pr->tracks[i] = NAN;
    for (size_t i = 0; i < o; ++i) {
        size_t c, p;
        double x, y;
        if (fscanf(f, "%zu %zu %lf %lf", &c, &p, &x, &y) != 4 || c >= m || p >= n) {
            fclose(f);
            return -1;
        }
        pr->tracks[2 * (p * m + c)] = x, pr->tracks[2 * (p * m + c) + 1] = y;
    }
    for (size_t c = 0; c < m; ++c) {
        double q[9];
        for (int k = 0; k < 9; ++k)
            if (fscanf(f, "%lf", &q[k]) != 1) {
                fclose(f);
                return -1;
            }
        /* Rodrigues */
        const double th = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        double R[9];
        if (th < 1e-12) {
            const double I[9] = {1, -q[2], q[1], q[2], 1, -q[0], -q[1], q[0], 1};
            memcpy(R, I, sizeof R);
        } else {
            const double k[3] = {q[0] / th, q[1] / th, q[2] / th}, s = sin(th), cth = cos(th);
            const double K[9] = {0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0};
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    double kk = 0.0;
                    for (int l = 0; l < 3; ++l)
                        kk += K[3 * i + l] * K[3 * l + j];
                    R[3 * i + j] = (i == j ? 1.0 : 0.0) + s * K[3 * i + j] + (1.0 - cth) * kk;
                }
        }
        const double fl = q[6], diag[3] = {-fl, -fl, 1.0};
        for (int r = 0; r < 3; ++r) {
            for (int j = 0; j < 3; ++j)
                pr->P[12 * c + 4 * (size_t)r + (size_t)j] = diag[r] * R[3 * r + j];
            pr->P[12 * c + 4 * (size_t)r + 3] = diag[r] * q[3 + r];
        }
    }
    fclose(f);
    return 0;
}

/* The next number of f, '#' comments to the end of their line skipped; 0 at the end. */
static int next_number(FILE *f, double *v)
{
    for (;;) {
        int c = fgetc(f);
        while (c == ' ' || c == '\t' || c == '\n' || c == '\r')
            c = fgetc(f);
        if (c == EOF)
            return 0;
        if (c == '#') {
            while ((c = fgetc(f)) != EOF && c != '\n')
                ;
            continue;
        }
        ungetc(c, f);
        return fscanf(f, "%lf", v) == 1;
    }
}

/* VGG Dinosaur: viff.xy (one track a line, x y per view, -1 -1 unseen), dino_Ps.txt. */
static int load_dino(const char *dir, problem *pr)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/vgg-dinosaur/dino_Ps.txt", dir);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    const size_t m = 36;
    pr->m = m;
    pr->P = malloc(12 * m * sizeof(double));
    for (size_t i = 0; pr->P && i < 12 * m; ++i)
        if (!next_number(f, &pr->P[i])) {
            fclose(f);
            return -1;
        }
    fclose(f);
    snprintf(path, sizeof path, "%s/vgg-dinosaur/viff.xy", dir);
    f = fopen(path, "r");
    if (!f || !pr->P)
        return -1;
    size_t cap = 8192, n = 0;
    pr->tracks = malloc(cap * 2 * m * sizeof(double));
    for (;;) {
        double v[72];
        int got = 0;
        while (got < 72 && next_number(f, &v[got]))
            ++got;
        if (got < 72)
            break;
        if (n == cap) {
            cap *= 2;
            double *t = realloc(pr->tracks, cap * 2 * m * sizeof(double));
            if (!t)
                break;
            pr->tracks = t;
        }
        for (size_t j = 0; j < m; ++j) {
            const int seen = !(v[2 * j] == -1.0 && v[2 * j + 1] == -1.0);
            pr->tracks[2 * (n * m + j)] = seen ? v[2 * j] : NAN;
            pr->tracks[2 * (n * m + j) + 1] = seen ? v[2 * j + 1] : NAN;
        }
        ++n;
    }
    fclose(f);
    pr->n = n;
    return n > 0 ? 0 : -1;
}

typedef struct run {
    double seconds, rms0, rms;
    int iterations, ok;
} run;

static int run_ceres(const char *exe, const char *scene, const char *solver, size_t nobs, run *out)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "'%s' '%s' --solver %s --function-tolerance 1e-10 --max-iterations 100", exe, scene,
             solver);
    double c0, c1;
    if (bench_run_peer(cmd, &out->seconds, &out->iterations, &c0, &c1) != 0)
        return -1;
    out->rms0 = sqrt(2.0 * c0 / (double)nobs);
    out->rms = sqrt(2.0 * c1 / (double)nobs);
    out->ok = 1;
    return 0;
}

static void keep(run *best, const run *r)
{
    if (r->ok && (!best->ok || r->seconds < best->seconds))
        *best = *r;
}

int main(int argc, char **argv)
{
    const char *data = getenv("TRINOCULAR_DATA") ? getenv("TRINOCULAR_DATA") : TRN_DATA_DIR;
    const char *exe = TRN_CERES_BA_PATH, *tmp = "/tmp";
    int rounds = 3;
    for (int a = 1; a + 1 < argc; a += 2) {
        if (!strcmp(argv[a], "--data"))
            data = argv[a + 1];
        else if (!strcmp(argv[a], "--ceres"))
            exe = argv[a + 1];
        else if (!strcmp(argv[a], "--rounds"))
            rounds = atoi(argv[a + 1]);
        else if (!strcmp(argv[a], "--dir"))
            tmp = argv[a + 1];
    }
    problem probs[2];
    memset(probs, 0, sizeof probs);
    char path[1200];
    snprintf(path, sizeof path, "%s/bal-ladybug-49/problem-49-7776-pre.txt", data);
    probs[0].name = "ladybug";
    probs[1].name = "dinosaur";
    if (load_bal(path, &probs[0]) != 0 || load_dino(data, &probs[1]) != 0) {
        fprintf(stderr, "bench_network_ba: cannot read the problems under %s\n", data);
        return 1;
    }
    fprintf(stderr, "%-9s %-16s %10s %6s %12s %12s\n", "problem", "solver", "ms", "iters", "rms0 px", "rms px");
    for (int k = 0; k < 2; ++k) {
        const problem *pr = &probs[k];
        double *X = malloc(4 * pr->n * sizeof *X), *P = malloc(12 * pr->m * sizeof *P);
        trn_network_ba_report rep;
        memcpy(P, pr->P, 12 * pr->m * sizeof *P);
        if (trn_network_bundle_adjust(pr->m, pr->n, pr->tracks, P, X, 0, &rep) != TRN_OK) {
            fprintf(stderr, "%s: no start\n", pr->name);
            return 1;
        }
        const size_t nobs = (size_t)rep.observations;
        char scene[1100];
        snprintf(scene, sizeof scene, "%s/trn_network_scene_%s.txt", tmp, pr->name);
        const int have_ceres = exe[0] && bench_write_tracks_scene(scene, pr->m, pr->n, pr->P, X, pr->tracks) == 0;
        enum { OWN, SPARSE, ITER, BACKEND, SOLVERS };
        static const char *const names[SOLVERS] = {"own", "ceres_sparse", "ceres_iterative", "backend"};
        run best[SOLVERS];
        memset(best, 0, sizeof best);
        int sparse_used = 0, termination = -1;
        for (int round = 0; round < rounds; ++round) {
            run r;
            memset(&r, 0, sizeof r);
            memcpy(P, pr->P, 12 * pr->m * sizeof *P);
            double t0 = now();
            const trn_status st = trn_network_bundle_adjust(pr->m, pr->n, pr->tracks, P, NULL, 100, &rep);
            r.seconds = now() - t0;
            r.ok = st == TRN_OK, r.rms0 = rep.rmse_initial, r.rms = rep.rmse_final, r.iterations = rep.iterations;
            sparse_used = rep.sparse, termination = rep.termination;
            keep(&best[OWN], &r);
            if (!have_ceres)
                continue;
            memset(&r, 0, sizeof r);
            if (run_ceres(exe, scene, "sparse_schur", nobs, &r) == 0)
                keep(&best[SPARSE], &r);
            memset(&r, 0, sizeof r);
            if (run_ceres(exe, scene, "iterative_schur", nobs, &r) == 0)
                keep(&best[ITER], &r);
#ifdef TRN_BENCH_CERES
            memset(&r, 0, sizeof r);
            memcpy(P, pr->P, 12 * pr->m * sizeof *P);
            t0 = now();
            const trn_status sc = trn_network_bundle_adjust_ceres(pr->m, pr->n, pr->tracks, P, NULL, 100, &rep);
            r.seconds = now() - t0;
            r.ok = sc == TRN_OK, r.rms0 = rep.rmse_initial, r.rms = rep.rmse_final, r.iterations = rep.iterations;
            keep(&best[BACKEND], &r);
#endif
        }
        for (int s = 0; s < SOLVERS; ++s) {
            if (!best[s].ok)
                continue;
            printf("{\"bench\":\"network_ba\",\"problem\":\"%s\",\"solver\":\"%s\",\"cameras\":%zu,\"observations\":%zu,"
                   "\"seconds\":%.6g,\"iterations\":%d,\"rms_initial_px\":%.9g,\"rms_final_px\":%.9g%s}\n",
                   pr->name, names[s], pr->m, nobs, best[s].seconds, best[s].iterations, best[s].rms0, best[s].rms,
                   s == OWN ? (sparse_used ? ",\"linear\":\"cholmod\"" : ",\"linear\":\"dense\"") : "");
            fprintf(stderr, "%-9s %-16s %10.1f %6d %12.6f %12.6f\n", pr->name, names[s], 1e3 * best[s].seconds,
                    best[s].iterations, best[s].rms0, best[s].rms);
        }
        if (best[OWN].ok && best[SPARSE].ok) {
            printf("{\"bench\":\"network_ba_ratio\",\"problem\":\"%s\",\"ceres_sparse_over_own\":%.3f,"
                   "\"ceres_iterative_over_own\":%.3f,\"backend_over_ceres_sparse\":%.3f,"
                   "\"rms_rel_diff\":%.3g,\"own_termination\":%d}\n",
                   pr->name, best[SPARSE].seconds / best[OWN].seconds,
                   best[ITER].ok ? best[ITER].seconds / best[OWN].seconds : NAN,
                   best[BACKEND].ok ? best[BACKEND].seconds / best[SPARSE].seconds : NAN,
                   (best[OWN].rms - best[SPARSE].rms) / best[SPARSE].rms, termination);
            fprintf(stderr, "%-9s Ceres SPARSE_SCHUR / own: %.2fx (ITERATIVE_SCHUR: %.2fx); final RMS differ by %.1e\n",
                    pr->name, best[SPARSE].seconds / best[OWN].seconds,
                    best[ITER].ok ? best[ITER].seconds / best[OWN].seconds : NAN,
                    (best[OWN].rms - best[SPARSE].rms) / best[SPARSE].rms);
        }
        if (have_ceres)
            remove(scene);
        free(X), free(P);
    }
    return 0;
}
