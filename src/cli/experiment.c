/* `trinocular experiment`: the paper's synthetic experiments (PHT §4, Fig. 7, 8, 10) on
 * generated scenes, through the estimator's default path (trn_estimate's robust pipeline,
 * which starts from the paper's six-point solver): geometric error (Eq. 15) on the true
 * inliers of the six-point RANSAC model, of the EPI, TRI_EPI, bundle-adjustment and
 * first-order (SAMPSON, not in the paper) fits, the time of each fit, and the triplets
 * the default (SAMPSON) fit left out; --outliers F first replaces a fraction F of the
 * triplets by wrong matches (one image's point swapped with another triplet's). */
#define _POSIX_C_SOURCE 199309L
#include "cli/cli.h"
#include "trinocular.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { FITS = 5, POINTS = 20, MAX_RUNS = 100 };
static const char *const fit_names[FITS] = {"Initial", "Epi", "Tri-Epi", "BA", "Sampson"};

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct setting {
    const char *figure, *label;
    int collinear;
    double noise, slab;
} setting;

/* One scene: the geometric error (px) on the true inliers and time (s) of each fit, and
 * the triplets the SAMPSON fit left out; 0, or a status. */
static trn_status one_run(const setting *st, uint64_t seed, double outliers, double g[FITS], double sec[FITS],
                          int *left_out)
{
    trn_scene_options so;
    trn_scene_options_init(&so);
    so.collinear = st->collinear;
    so.noise = st->noise;
    so.slab = st->slab;
    double P[36], t[6 * POINTS], clean[6 * POINTS];
    trn_status s = trn_scene_generate(&so, seed, POINTS, P, NULL, t);
    if (s != TRN_OK)
        return s;
    /* wrong matches: every k-th triplet (k from the fraction), image (k % 3) a point of another */
    unsigned char truth[POINTS];
    int m = 0;
    const int wrong = (int)lround(outliers * POINTS);
    for (int k = 0; k < POINTS; ++k) {
        truth[k] = !(wrong > 0 && k % (POINTS / wrong) == 0 && k / (POINTS / wrong) < wrong);
        if (truth[k])
            memcpy(clean + 6 * m++, t + 6 * k, sizeof(double) * 6);
    }
    for (int k = 0; k < POINTS; ++k)
        if (!truth[k]) {
            const int j = k % 3, o = (k + POINTS / 2 + 1) % POINTS;
            t[6 * k + 2 * j] = clean[6 * (o % m) + 2 * j], t[6 * k + 2 * j + 1] = clean[6 * (o % m) + 2 * j + 1];
        }
    /* the six-point start the default path begins with */
    double C[36];
    const double t0 = now();
    s = trn_ransac_six_point(POINTS, t, 6, NULL, C, NULL, NULL);
    sec[0] = now() - t0;
    g[0] = s == TRN_OK && trn_geometric_error(C, (size_t)m, clean, 6, &g[0], NULL) == TRN_OK ? g[0] : NAN;
    static const int errors[FITS] = {-1, TRN_ERROR_EPI, TRN_ERROR_TRI_EPI, TRN_ERROR_GEOMETRIC, TRN_ERROR_SAMPSON};
    *left_out = -1;
    for (int f = 1; f < FITS; ++f) {
        trn_estimate_options o;
        trn_estimate_options_init(&o);
        o.error = errors[f];
        o.pinholes = st->collinear;
        trn_estimate_result r;
        memset(&r, 0, sizeof r);
        const double t1 = now();
        s = trn_estimate(POINTS, t, 6, &o, &r);
        sec[f] = now() - t1;
        if (s == TRN_OK)
            s = trn_geometric_error(r.cameras, (size_t)m, clean, 6, &g[f], NULL);
        if (s == TRN_OK && errors[f] == TRN_ERROR_SAMPSON)
            *left_out = POINTS - (int)r.inlier_count;
        if (s != TRN_OK)
            g[f] = NAN;
    }
    return TRN_OK;
}

int trn_cli_experiment(int argc, char **argv, FILE *out)
{
    int runs = 10, json = 0;
    double outliers = 0.0;
    for (int a = 0; a < argc; ++a) {
        if (strcmp(argv[a], "--json") == 0) {
            json = 1;
        } else if (strcmp(argv[a], "--outliers") == 0 && a + 1 < argc) {
            char *end;
            outliers = strtod(argv[++a], &end);
            if (*end || !(outliers >= 0.0 && outliers <= 0.5)) {
                fprintf(stderr, "trinocular experiment: --outliers takes a fraction in [0, 0.5]\n");
                return 2;
            }
        } else if (strcmp(argv[a], "--runs") == 0 && a + 1 < argc) {
            char *end;
            const long v = strtol(argv[++a], &end, 10);
            if (*end || v < 1 || v > MAX_RUNS) {
                fprintf(stderr, "trinocular experiment: --runs takes 1..%d\n", MAX_RUNS);
                return 2;
            }
            runs = (int)v;
        } else {
            fprintf(stderr, "usage: trinocular experiment [--runs N] [--outliers F] [--json]\n");
            return 2;
        }
    }
    static const setting settings[] = {
        {"fig7", "noise 0.25 px", 0, 0.25, -1}, {"fig7", "noise 0.5 px", 0, 0.5, -1},
        {"fig7", "noise 1 px", 0, 1.0, -1},     {"fig7", "noise 1.5 px", 0, 1.5, -1},
        {"fig7", "noise 2 px", 0, 2.0, -1},     {"fig8", "slab 1.0", 0, 1.0, 1.0},
        {"fig8", "slab 0.3", 0, 1.0, 0.3},      {"fig8", "slab 0.1", 0, 1.0, 0.1},
        {"fig8", "slab 0.03", 0, 1.0, 0.03},    {"fig8", "slab 0.01", 0, 1.0, 0.01},
        {"fig10", "noise 0.25 px", 1, 0.25, -1}, {"fig10", "noise 0.5 px", 1, 0.5, -1},
        {"fig10", "noise 1 px", 1, 1.0, -1},     {"fig10", "noise 1.5 px", 1, 1.5, -1},
        {"fig10", "noise 2 px", 1, 2.0, -1},
    };
    const int count = (int)(sizeof settings / sizeof settings[0]);
    const char *figure = "";
    const double t_all = now();
    for (int k = 0; k < count; ++k) {
        const setting *st = &settings[k];
        if (!json && strcmp(figure, st->figure) != 0) {
            figure = st->figure;
            fprintf(out, "\n%s: %s pinholes, %d points (%d wrong matches), %d runs; trinocular.estimate's default "
                         "path;\ngeometric error (Eq. 15, px, mean over the true inliers; failed fits excluded), "
                         "triplets the Sampson fit left out, mean ms per fit\n%-16s",
                    figure, st->collinear ? "collinear" : "non-collinear", POINTS, (int)lround(outliers * POINTS),
                    runs, "");
            for (int f = 0; f < FITS; ++f)
                fprintf(out, " %10s", f ? fit_names[f] : "6-pt RANSAC");
            fprintf(out, " %8s   | %8s %8s %8s %8s\n", "Left out", "Epi ms", "Tri ms", "BA ms", "Samp ms");
        }
        double sum[FITS] = {0}, ss[FITS] = {0}, sec[FITS] = {0}, left = 0.0;
        int ok[FITS] = {0}, left_runs = 0;
        if (now() - t_all > 1.0) /* progress on stderr for runs longer than a second */
            trn_cli_progress("experiment", "setting %d/%d (%s %s), %.1f s", k + 1, count, st->figure, st->label,
                             now() - t_all);
        for (int r = 0; r < runs; ++r) {
            double g[FITS], s[FITS];
            int lo;
            if (one_run(st, 1000 * (uint64_t)k + (uint64_t)r, outliers, g, s, &lo) != TRN_OK)
                continue;
            if (lo >= 0)
                left += lo, ++left_runs;
            for (int f = 0; f < FITS; ++f)
                if (isfinite(g[f]))
                    sum[f] += g[f], ss[f] += g[f] * g[f], sec[f] += s[f], ++ok[f];
        }
        if (json) {
            fprintf(out, "{\"experiment\":\"%s\",\"setting\":\"%s\",\"collinear\":%s,\"noise_px\":%g,\"slab\":%g,"
                         "\"runs\":%d,\"wrong_matches\":%d,\"left_out\":%.4g",
                    st->figure, st->label, st->collinear ? "true" : "false", st->noise, st->slab, runs,
                    (int)lround(outliers * POINTS), left_runs ? left / left_runs : -1.0);
            for (int f = 0; f < FITS; ++f) {
                fprintf(out, ",\"%s\":{\"geometric_px\":", fit_names[f]);
                if (ok[f]) { /* the mean, and the sample standard deviation over the runs */
                    const double mean = sum[f] / ok[f];
                    const double var = ok[f] > 1 ? fmax(0.0, ss[f] - ok[f] * mean * mean) / (ok[f] - 1) : 0.0;
                    fprintf(out, "%.6g,\"sd_px\":%.6g", mean, sqrt(var));
                } else {
                    fprintf(out, "null,\"sd_px\":null");
                }
                fprintf(out, ",\"failed\":%d,\"ms\":%.4g}", runs - ok[f], ok[f] ? 1e3 * sec[f] / ok[f] : 0.0);
            }
            fprintf(out, "}\n");
            continue;
        }
        fprintf(out, "%-16s", st->label);
        for (int f = 0; f < FITS; ++f) {
            if (ok[f])
                fprintf(out, " %10.3f", sum[f] / ok[f]);
            else
                fprintf(out, " %10s", "-");
            if (ok[f] < runs)
                fprintf(out, "(%d failed)", runs - ok[f]);
        }
        fprintf(out, " %8.1f   | %8.2f %8.2f %8.2f %8.2f\n", left_runs ? left / left_runs : -1.0, ok[1] ? 1e3 * sec[1] / ok[1] : 0.0,
                ok[2] ? 1e3 * sec[2] / ok[2] : 0.0, ok[3] ? 1e3 * sec[3] / ok[3] : 0.0,
                ok[4] ? 1e3 * sec[4] / ok[4] : 0.0);
    }
    if (!json)
        fprintf(out, "\n%.1f s in all. Paper: Tri-Epi within a few %% of BA everywhere; Epi close for "
                     "non-collinear pinholes,\ndegrading near the trifocal plane, failing for collinear ones. "
                     "Sampson (the default error, not the paper's):\nwithin 1%% of BA (a fit whose first-order "
                     "distances stop matching falls back to BA); BA frees collinear\npinholes (2 more dof): "
                     "against a BA that keeps them collinear Sampson is within 0.5%% on average\n"
                     "(bench/error_variants.py, docs/estimate.md).\n",
                now() - t_all);
    return 0;
}
