/* `trinocular demo`: the line geometry of PHT §2 on generated data. */
#include "cli/cli.h"
#include "common/rng.h"
#include "trinocular.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct camera {
    double c[4];   /* pinhole */
    double Pi[12]; /* retinal basis, 4x3 row-major */
} camera;

static void print_vec(FILE *out, const char *name, const double *v, int n)
{
    fprintf(out, "  %-10s (", name);
    for (int i = 0; i < n; ++i)
        fprintf(out, "%s%+.6f", i ? ", " : "", v[i]);
    fprintf(out, ")\n");
}

/* Image point u of the scene point X: [Pi | c] (u; s) = X. */
static int project(const camera *cam, const double X[4], double u[3])
{
    double A[16], b[4];
    lapack_int piv[4];
    for (int r = 0; r < 4; ++r) {
        for (int k = 0; k < 3; ++k)
            A[4 * r + k] = cam->Pi[3 * r + k];
        A[4 * r + 3] = cam->c[r];
        b[r] = X[r];
    }
    if (LAPACKE_dgesv(LAPACK_ROW_MAJOR, 4, 1, A, 4, piv, b, 1) != 0)
        return -1;
    memcpy(u, b, 3 * sizeof(double));
    return 0;
}

static int check(FILE *out, int ok, const char *what)
{
    fprintf(out, "  [%s] %s\n", ok ? "ok" : "MISMATCH", what);
    return ok ? 0 : 1;
}

static double max_abs_normalised_minor(const double *T, const double *a, const double *b, const double *c)
{
    double na = 0, nb = 0, nc = 0, m = 0;
    for (int i = 0; i < 6; ++i) {
        na += a[i] * a[i];
        nb += b[i] * b[i];
        nc += c[i] * c[i];
    }
    for (int j = 0; j < 4; ++j)
        m = fmax(m, fabs(T[j]));
    return m / sqrt(na * nb * nc);
}

static int demo_rays(FILE *out, trn_rng *rng, const camera cam[3], double tol)
{
    int bad = 0;
    double X[4], u[3][3], xi[3][6], T[4], p[4];
    trn_rng_normal_vector(rng, X, 4);
    fprintf(out, "\n1. Visual rays of a scene point seen by three cameras (PHT §3.3)\n");
    print_vec(out, "X", X, 4);
    for (int j = 0; j < 3; ++j) {
        if (project(&cam[j], X, u[j]) != 0 || trn_ray(cam[j].c, cam[j].Pi, u[j], xi[j]) != TRN_OK) {
            fprintf(out, "  camera %d is degenerate for this seed\n", j + 1);
            return 1;
        }
        char name[16];
        snprintf(name, sizeof name, "ray %d", j + 1);
        print_vec(out, name, xi[j], 6);
    }
    trn_line_minors(xi[0], xi[1], xi[2], T);
    print_vec(out, "T0..T3", T, 4);
    int conv = 0;
    trn_lines_converge(xi[0], xi[1], xi[2], tol, &conv, p);
    bad += check(out, conv, "the three rays converge (Prop. 2)");
    if (conv) {
        double nX = sqrt(X[0] * X[0] + X[1] * X[1] + X[2] * X[2] + X[3] * X[3]), dot = 0;
        for (int i = 0; i < 4; ++i)
            dot += p[i] * X[i] / nX;
        print_vec(out, "meet", p, 4);
        fprintf(out, "  |cos(meet, X)| = %.15f\n", fabs(dot));
        bad += check(out, fabs(fabs(dot) - 1.0) < 1e-9, "the common point is X");
    }

    fprintf(out, "\n2. A wrong match: the third image point moved by 1%%\n");
    u[2][0] *= 1.01;
    trn_ray(cam[2].c, cam[2].Pi, u[2], xi[2]);
    trn_line_minors(xi[0], xi[1], xi[2], T);
    print_vec(out, "T0..T3", T, 4);
    fprintf(out, "  max |T_j| / (|xi1||xi2||xi3|) = %.3e\n", max_abs_normalised_minor(T, xi[0], xi[1], xi[2]));
    trn_lines_converge(xi[0], xi[1], xi[2], tol, &conv, NULL);
    bad += check(out, !conv, "the rays do not converge");
    return bad;
}

/* Fig. 1 right: rays in the trifocal plane are pairwise coplanar but need not meet. */
static int demo_trifocal_plane(FILE *out, trn_rng *rng, const camera cam[3], double tol)
{
    int bad = 0;
    double c12[6], tau[4], xi[3][6];
    fprintf(out, "\n3. Three rays in the trifocal plane (PHT Fig. 1, right)\n");
    if (trn_plucker(cam[0].c, cam[1].c, c12) != TRN_OK ||
        trn_plane_through_line_point(c12, cam[2].c, tau) != TRN_OK) {
        fprintf(out, "  collinear pinholes for this seed\n");
        return 1;
    }
    print_vec(out, "plane", tau, 4);
    for (int j = 0; j < 3; ++j) {
        /* u on the image line Pi_j^T tau, so that Pi_j u lies in the trifocal plane. */
        double l[3], r[3], u[3];
        for (int k = 0; k < 3; ++k)
            l[k] = cam[j].Pi[k] * tau[0] + cam[j].Pi[3 + k] * tau[1] + cam[j].Pi[6 + k] * tau[2] +
                   cam[j].Pi[9 + k] * tau[3];
        trn_rng_normal_vector(rng, r, 3);
        u[0] = l[1] * r[2] - l[2] * r[1];
        u[1] = l[2] * r[0] - l[0] * r[2];
        u[2] = l[0] * r[1] - l[1] * r[0];
        trn_ray(cam[j].c, cam[j].Pi, u, xi[j]);
    }
    double b12, b13, b23;
    trn_bilinear(xi[0], xi[1], &b12);
    trn_bilinear(xi[0], xi[2], &b13);
    trn_bilinear(xi[1], xi[2], &b23);
    fprintf(out, "  (xi1|xi2) = %+.3e  (xi1|xi3) = %+.3e  (xi2|xi3) = %+.3e\n", b12, b13, b23);
    trn_line_config cfg;
    int conv = 1;
    trn_classify_lines(xi[0], xi[1], xi[2], tol, &cfg);
    trn_lines_converge(xi[0], xi[1], xi[2], tol, &conv, NULL);
    fprintf(out, "  configuration %d: %s\n", (int)cfg, trn_line_config_string(cfg));
    bad += check(out, cfg == TRN_LINES_TRIANGLE, "pairwise coplanar, all in one plane, three meeting points");
    bad += check(out, !conv, "epipolar constraints hold, yet the rays do not converge");
    return bad;
}

static int demo_configurations(FILE *out, uint64_t seed, double tol)
{
    int bad = 0;
    fprintf(out, "\n4. The six configurations of three lines (PHT Lemma 1) and their transversals (Lemma 2)\n");
    for (int k = 0; k <= 6; ++k) {
        double a[6], b[6], c[6], T[4];
        trn_line_config cfg;
        trn_line_config_example(k, seed + (uint64_t)k, a, b, c);
        trn_classify_lines(a, b, c, tol, &cfg);
        trn_line_minors(a, b, c, T);
        fprintf(out, "  built (%d) %-52s -> classified (%d)\n", k, trn_line_config_string(k), (int)cfg);
        fprintf(out, "      transversals: %s\n", trn_transversal_family_string(cfg));
        fprintf(out, "      max |T_j| normalised = %.3e\n", max_abs_normalised_minor(T, a, b, c));
        bad += cfg != (trn_line_config)k;
    }
    return check(out, bad == 0, "every example classified as built") ;
}

/* PHT §3-4 on a synthetic scene: the model, its epipolar and trinocular distances. */
static int demo_model(FILE *out, uint64_t seed, double tol)
{
    enum { N = 20 };
    int bad = 0;
    for (int collinear = 0; collinear <= 1; ++collinear) {
        trn_scene_options o;
        trn_scene_options_init(&o);
        o.collinear = collinear;
        double P[36], X[4 * N], t[6 * N], epi[6 * N], tri[6 * N];
        trn_model m;
        if (trn_scene_generate(&o, seed, N, P, X, t) != TRN_OK || trn_model_from_cameras(P, NULL, &m) != TRN_OK) {
            fprintf(out, "  scene %d: no model\n", collinear);
            return 1;
        }
        const int ntri = trn_model_trinocular_count(&m);
        fprintf(out, "\n%d. A synthetic scene with %s pinholes: %d points, 500 px images\n", 5 + collinear,
                collinear ? "collinear" : "non-collinear", N);
        if (trn_model_distances(&m, N, t, 6, epi, 6, tri, (size_t)ntri) != TRN_OK)
            return 1;
        double e = 0.0, d = 0.0;
        for (int k = 0; k < 6 * N; ++k)
            e = fmax(e, fabs(epi[k]));
        for (int k = 0; k < ntri * N; ++k)
            d = fmax(d, fabs(tri[k]));
        fprintf(out, "  model: collinear = %d, noiseless max |epipolar| = %.1e px, max |trinocular| = %.1e px\n",
                m.collinear, e, d);
        bad += check(out, m.collinear == collinear && e < 1e-9 && d < 1e-9, "noiseless distances vanish");
        /* one wrong match: move the third image point by 2 px */
        double row[6];
        memcpy(row, t, sizeof row);
        row[4] += 2.0;
        const double u[9] = {row[0], row[1], 1, row[2], row[3], 1, row[4], row[5], 1};
        trn_convergence c;
        trn_model_distances(&m, 1, row, 6, epi, 6, tri, (size_t)ntri);
        trn_model_converges(&m, u, tol, &c);
        fprintf(out, "  third point moved 2 px: Epi31 = %+.3f px, Tr3%s = %+.3f px: %s\n", epi[4],
                collinear ? "A" : "", tri[collinear ? 4 : 2], trn_convergence_string(c));
        bad += check(out, c != TRN_CONVERGENT, "the wrong match does not converge");
        int chart[3];
        double q, params[27];
        if (trn_model_best_chart(&m, chart, &q) == TRN_OK &&
            trn_model_to_params(&m, TRN_PARAMS_MINIMAL, chart, params) == TRN_OK)
            fprintf(out, "  minimal form: %d parameters, chart (%d, %d, %d), quality %.3f\n",
                    trn_param_count(TRN_PARAMS_MINIMAL, collinear), chart[0] + 1, chart[1] + 1, chart[2] + 1, q);
        else
            bad += check(out, 0, "a chart for the minimal form");
    }
    return bad;
}

/* Appendix II, Prop. A: rays with T0..T3 = 0 that do not meet, judged by three routes. */
static int demo_ambiguity(FILE *out, uint64_t seed, double tol)
{
    static const double c[3][4] = {{1, 0, 1, 1}, {0, 1, 1, 1}, {1, 1, 0, 1}};
    double xi[18], T[4];
    fprintf(out, "\n7. Trilinearities alone do not guarantee convergence (PHT Appendix II, Prop. A)\n");
    if (trn_ambiguous_ray_triples(c[0], c[1], c[2], 1, seed, xi) != TRN_OK ||
        trn_line_minors(xi, xi + 6, xi + 12, T) != TRN_OK)
        return check(out, 0, "a ray triple of the Prop. A family");
    fprintf(out, "  pinholes (1,0,1,1), (0,1,1,1), (1,1,0,1); rays in one ruling of a quadric of Eq. 26\n");
    fprintf(out, "  max |T_j| = %.1e (unit rays)\n", max_abs_normalised_minor(T, xi, xi + 6, xi + 12));
    int c2 = 1, c19 = 1, cb = 1, pair[2] = {0, 0};
    double r = 0.0;
    const int ok = trn_lines_converge(xi, xi + 6, xi + 12, tol, &c2, NULL) == TRN_OK &&
                   trn_join_system_converges(xi, xi + 6, xi + 12, tol, &c19, NULL, &r) == TRN_OK &&
                   trn_reduced_minors_converge(xi, xi + 6, xi + 12, -1, -1, tol, &cb, pair) == TRN_OK;
    fprintf(out, "  Prop. 2: %s; Eq. 19: %s (s4/sqrt 3 = %.3f); Prop. B with A_%d%d..: %s\n",
            c2 ? "meet" : "do not meet", c19 ? "meet" : "do not meet", r, pair[0], pair[1],
            cb ? "meet" : "do not meet");
    return check(out, ok && !c2 && !c19 && !cb && max_abs_normalised_minor(T, xi, xi + 6, xi + 12) < 1e-10,
                 "T0..T3 vanish, yet all three tests say the rays do not meet");
}

/* CDKS on the paper's Dinosaur setting: a 36-view turntable ring, 0.5 px. */
static int demo_network(FILE *out, uint64_t seed)
{
    enum { M = 36, N = 2160 };
    fprintf(out, "\n8. Calibrating a ring of %d views from %d tracks, 0.5 px noise (Courchay et al.)\n", M, N);
    double *P = malloc(12 * M * sizeof(double)), *t = malloc(2 * (size_t)N * M * sizeof(double));
    double *E = malloc(12 * M * sizeof(double));
    if (!P || !t || !E) {
        free(P), free(t), free(E);
        return check(out, 0, "memory for the ring");
    }
    int bad = 0;
    trn_network_options o;
    trn_network_options_init(&o);
    trn_network_report r;
    double d = -1.0;
    trn_status st = trn_network_ring_scene(NULL, seed, M, N, P, NULL, t);
    if (st == TRN_OK) {
        st = trn_network_calibrate(M, N, t, &o, E, &r); /* the alternating approach: no GLPK needed */
    }
    if (st == TRN_OK)
        st = trn_network_dproj(M, E, P, &d);
    if (st != TRN_OK) {
        fprintf(out, "  failed: %s\n", trn_status_string(st));
        bad = 1;
    } else {
        fprintf(out, "  %d triplets in one loop; loop-closure error %.2e -> %.2e (%d %s iterations)\n", r.triplets,
                r.closure_initial, r.closure_final, o.approach == TRN_NETWORK_LP ? r.lp_iterations : r.alt_iterations,
                o.approach == TRN_NETWORK_LP ? "LP" : "alternating");
        fprintf(out, "  reprojection RMSE %.3f px, %.3f px after bundle adjustment; d_proj to the truth %.1e\n",
                r.rmse, r.rmse_ba, d);
        fprintf(out, "  time: F %.3f s, gammas %.3f s, loop %.3f s, registration %.3f s, BA %.3f s\n",
                r.seconds_fundamental, r.seconds_gamma, r.seconds_loop, r.seconds_registration, r.seconds_ba);
        bad += check(out, r.rmse_ba < 0.75 && d < 1e-3, "the ring is calibrated to the noise level");
    }
    free(P), free(t), free(E);
    return bad;
}

int trn_cli_demo(int argc, char **argv, FILE *out)
{
    uint64_t seed = 2015;
    for (int i = 0; i < argc; ++i) {
        if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
            char *end = NULL;
            seed = strtoull(argv[++i], &end, 10);
            if (!end || *end) {
                fprintf(stderr, "trinocular demo: --seed takes a non-negative integer\n");
                return 2;
            }
        } else {
            fprintf(stderr, "trinocular demo: unknown option '%s'\n", argv[i]);
            return 2;
        }
    }
    const double tol = trn_default_tolerance();
    fprintf(out, "trinocular %s demo (seed %llu, tolerance %g)\n", trn_version_string(),
            (unsigned long long)seed, tol);
    trn_rng rng;
    trn_rng_seed(&rng, seed);
    camera cam[3];
    fprintf(out, "\n0. Three random cameras: pinhole c_j and retinal basis Pi_j (4x3)\n");
    for (int j = 0; j < 3; ++j) {
        trn_rng_normal_vector(&rng, cam[j].c, 4);
        trn_rng_normal_vector(&rng, cam[j].Pi, 12);
        char name[16];
        snprintf(name, sizeof name, "c%d", j + 1);
        print_vec(out, name, cam[j].c, 4);
    }
    int bad = demo_rays(out, &rng, cam, tol);
    bad += demo_trifocal_plane(out, &rng, cam, tol);
    bad += demo_configurations(out, seed, tol);
    bad += demo_model(out, seed, tol);
    bad += demo_ambiguity(out, seed, tol);
    bad += demo_network(out, seed);
    fprintf(out, "\n%s\n", bad ? "demo: some checks did not hold" : "demo: every check held");
    fprintf(out, "\nThe paper's synthetic experiments (trinocular experiment):\n");
    fflush(out);
    const int rc = trn_cli_experiment(0, NULL, out);
    return bad ? 1 : rc;
}
