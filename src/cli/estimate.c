/* `trinocular estimate FILE`: cameras from pixel triplets (trinocular/estimate.h). */
#include "cli/cli.h"
#include "trinocular.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { EXIT_ESTIMATE_FAILED = 1, EXIT_USAGE = 2, EXIT_INPUT = 3 };

static void estimate_usage(FILE *f)
{
    fprintf(f, "usage: trinocular estimate FILE|- [--error sampson|tri-epi|epi|geometric] [--params full|minimal]\n"
               "                           [--pinholes auto|collinear|noncollinear] [--x0 matched|centre|infinity]\n"
               "                           [--x0-motion auto|held|free] [--ransac PX | --no-ransac]\n"
               "                           [--max-threshold PX] [--min-inlier-ratio R]\n"
               "                           [--seed N] [--json]\n"
               "FILE: one triplet 'x1 y1 x2 y2 x3 y3' (px) per line, '#' starts a comment.\n"
               "The default is the robust pipeline of trn_estimate (estimate.h): the inlier threshold from\n"
               "the data's noise (--ransac PX fixes it, px, on each triplet's first-order geometric\n"
               "distance), dominant-plane completion, re-growth, the linear start on every triplet as a\n"
               "second candidate; --no-ransac fits every triplet from the linear start.\n"
               "--ransac PX and --no-ransac exclude each other; --x0-motion free needs --params full.\n"
               "exit: 0 estimated, 1 the estimation failed (status on stderr), 2 usage, 3 unreadable or\n"
               "malformed input (every bad line reported; nothing is estimated), 4 the output could not\n"
               "be written. Progress lines on stderr: see 'trinocular help' (--quiet, --progress).\n");
}

static int pick(const char *value, const char *const *names, int count)
{
    for (int k = 0; k < count; ++k)
        if (value && strcmp(value, names[k]) == 0)
            return k;
    return -1;
}

static const char *const errors[] = {"tri-epi", "epi", "geometric", "sampson"};

/* A value option's number (--ransac, --seed, --max-threshold, --min-inlier-ratio) into o;
 * 0, or EXIT_USAGE (said on stderr). */
static int number_option(const char *arg, const char *val, trn_estimate_options *o)
{
    char *end;
    const double x = strtod(val, &end);
    const int seed = strcmp(arg, "--seed") == 0, ratio = strcmp(arg, "--min-inlier-ratio") == 0;
    if (*end || !isfinite(x) || (ratio ? x < 0.0 || x > 1.0 : x <= 0.0) || (seed && (x != floor(x) || x > 1e18))) {
        fprintf(stderr, "trinocular estimate: bad value '%s' for %s\n", val, arg);
        return EXIT_USAGE;
    }
    if (strcmp(arg, "--ransac") == 0)
        o->ransac.threshold = x, o->init = TRN_INIT_SIX_POINT_RANSAC;
    else if (seed)
        o->ransac.seed = (uint64_t)x;
    else if (ratio)
        o->ransac.min_inlier_ratio = x;
    else
        o->ransac.max_threshold = x;
    return 0;
}

/* The command line into o, *file and *json; -1 to go on, else the exit code (0: --help). */
static int parse_args(int argc, char **argv, FILE *out, trn_estimate_options *o, const char **file, int *json)
{
    static const char *const params[] = {"full", "minimal"};
    static const char *const pinholes[] = {"noncollinear", "collinear", "auto"};
    static const char *const x0s[] = {"centre", "infinity", "matched"};
    static const char *const motions[] = {"held", "free", "auto"};
    int no_ransac = 0;
    trn_estimate_options_init(o);
    *file = NULL, *json = 0;
    for (int a = 0; a < argc; ++a) {
        const char *arg = argv[a], *val = a + 1 < argc ? argv[a + 1] : NULL;
        int k;
        if (strcmp(arg, "--json") == 0) {
            *json = 1;
        } else if (strcmp(arg, "--no-ransac") == 0) {
            no_ransac = 1;
        } else if (strcmp(arg, "--error") == 0 && (k = pick(val, errors, 4)) >= 0) {
            o->error = k, ++a; /* TRN_ERROR_TRI_EPI 0, EPI 1, GEOMETRIC 2, SAMPSON 3 */
        } else if (strcmp(arg, "--params") == 0 && (k = pick(val, params, 2)) >= 0) {
            o->params = k == 0 ? TRN_PARAMS_FULL : TRN_PARAMS_MINIMAL, ++a;
        } else if (strcmp(arg, "--pinholes") == 0 && (k = pick(val, pinholes, 3)) >= 0) {
            o->pinholes = k == 2 ? TRN_PINHOLES_AUTO : k, ++a;
        } else if (strcmp(arg, "--x0") == 0 && (k = pick(val, x0s, 3)) >= 0) {
            o->x0 = k, ++a;
        } else if (strcmp(arg, "--x0-motion") == 0 && (k = pick(val, motions, 3)) >= 0) {
            o->x0_motion = k == 2 ? TRN_X0_MOTION_AUTO : k, ++a; /* TRN_X0_HELD 0, TRN_X0_FREE 1 */
        } else if ((strcmp(arg, "--ransac") == 0 || strcmp(arg, "--seed") == 0 || strcmp(arg, "--max-threshold") == 0 ||
                    strcmp(arg, "--min-inlier-ratio") == 0) &&
                   val) {
            if (number_option(arg, val, o) != 0)
                return EXIT_USAGE;
            ++a;
        } else if ((strcmp(arg, "-") == 0 || arg[0] != '-') && !*file) {
            *file = arg;
        } else if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            estimate_usage(out);
            return 0;
        } else {
            fprintf(stderr, "trinocular estimate: bad argument '%s'%s\n\n", arg,
                    val && arg[0] == '-' ? " (or its value)" : "");
            estimate_usage(stderr);
            return EXIT_USAGE;
        }
    }
    if (!*file) {
        estimate_usage(stderr);
        return EXIT_USAGE;
    }
    if (no_ransac && o->init == TRN_INIT_SIX_POINT_RANSAC && o->ransac.threshold > 0.0) {
        fprintf(stderr, "trinocular estimate: --ransac PX and --no-ransac exclude each other\n");
        return EXIT_USAGE;
    }
    if (o->x0_motion == TRN_X0_FREE && o->params != TRN_PARAMS_FULL) {
        fprintf(stderr, "trinocular estimate: --x0-motion free needs --params full (the minimal normal form fixes x0)\n");
        return EXIT_USAGE;
    }
    if (no_ransac)
        o->init = TRN_INIT_LINEAR;
    return -1;
}

static void print_json(const trn_estimate_options *o, size_t n, const trn_estimate_result *r, double geo, FILE *out)
{
    fprintf(out, "{\"status\":\"ok\",\"n\":%zu,\"inliers\":%zu,\"collinear\":%s,\"cameras\":[", n, r->inlier_count,
            r->collinear ? "true" : "false");
    for (int j = 0; j < 3; ++j) {
        fprintf(out, "%s[", j ? "," : "");
        for (int e = 0; e < 12; ++e)
            fprintf(out, "%s%.17g", e ? "," : "", r->cameras[12 * j + e]);
        fprintf(out, "]");
    }
    fprintf(out, "],\"table\":{");
    for (int c = 0; c < r->table_count; ++c)
        fprintf(out, "%s\"%s\":%.10g", c ? "," : "", trn_table_column_name(r->collinear, c), r->table[c]);
    fprintf(out, "},\"initial_rms_px\":%.10g,\"final_rms_px\":%.10g,", r->initial_rms, r->final_rms);
    if (isfinite(geo))
        fprintf(out, "\"geometric_error_px\":%.10g,", geo);
    else
        fprintf(out, "\"geometric_error_px\":null,");
    fprintf(out, "\"lm\":{\"iterations\":%d,\"termination\":\"%s\",\"initial_cost\":%.10g,\"final_cost\":%.10g},"
                 "\"charts\":%d,\"ransac_iterations\":%d,",
            r->report.iterations, trn_lm_termination_string(r->report.termination), r->report.initial_cost,
            r->report.final_cost, r->charts, r->ransac.iterations);
    const trn_ransac_report *q = &r->ransac;
    fprintf(out,
            "\"robust\":{\"iterations\":%d,\"models\":%d,\"degenerate_samples\":%d,"
            "\"local_optimisations\":%d,\"sampled_inliers\":%zu,\"inliers\":%zu,\"noise_px\":%.10g,"
            "\"threshold_px\":%.10g,\"regrowth_rounds\":%d,\"plane_inliers\":%zu,"
            "\"plane_parallax_samples\":%d,\"candidates\":%d,\"winner\":\"%s\"}}\n",
            q->iterations, q->models, q->degenerate, q->local_optimisations, q->sampled_inliers, q->inliers, q->noise,
            q->threshold, q->regrowth_rounds, q->plane_inliers, q->plane_parallax_samples, q->candidates,
            o->init == TRN_INIT_SIX_POINT_RANSAC ? trn_candidate_name(q->winner) : "none");
}

static void print_text(const trn_estimate_options *o, size_t n, const trn_estimate_result *r, double geo, FILE *out)
{
    fprintf(out, "%zu triplets, %zu used by the fit; %s pinholes; error %s\n", n, r->inlier_count,
            r->collinear ? "collinear" : "non-collinear", errors[o->error]);
    for (int j = 0; j < 3; ++j) {
        fprintf(out, "P%d =\n", j + 1);
        for (int a = 0; a < 3; ++a)
            fprintf(out, "  % .10e % .10e % .10e % .10e\n", r->cameras[12 * j + 4 * a], r->cameras[12 * j + 4 * a + 1],
                    r->cameras[12 * j + 4 * a + 2], r->cameras[12 * j + 4 * a + 3]);
    }
    fprintf(out, "mean distances (px):");
    for (int c = 0; c < r->table_count; ++c)
        fprintf(out, " %s %.4f", trn_table_column_name(r->collinear, c), r->table[c]);
    fprintf(out, "\nRMS of the error: %.4f -> %.4f px; geometric error (Eq. 15): %.4f px\n", r->initial_rms,
            r->final_rms, geo);
    fprintf(out, "LM: %d iterations, %s, cost %.6g -> %.6g", r->report.iterations,
            trn_lm_termination_string(r->report.termination), r->report.initial_cost, r->report.final_cost);
    if (r->charts)
        fprintf(out, "; %d chart%s of the minimal form's atlas", r->charts, r->charts > 1 ? "s" : "");
    fprintf(out, "\n");
    if (o->init == TRN_INIT_SIX_POINT_RANSAC) {
        const trn_ransac_report *q = &r->ransac;
        fprintf(out,
                "robust: %d samples (%d degenerate), noise %.3f px, threshold %.3f px, inliers %zu sampled -> %zu "
                "after %d re-growth rounds; %d candidates, %s won",
                q->iterations, q->degenerate, q->noise, q->threshold, q->sampled_inliers, q->inliers,
                q->regrowth_rounds, q->candidates, trn_candidate_name(q->winner));
        if (q->plane_inliers)
            fprintf(out, "; dominant plane %zu triplets, %d plane-and-parallax samples", q->plane_inliers,
                    q->plane_parallax_samples);
        fprintf(out, "\n");
    }
}

int trn_cli_estimate(int argc, char **argv, FILE *out)
{
    const char *file;
    int json;
    trn_estimate_options o;
    const int prc = parse_args(argc, argv, out, &o, &file, &json);
    if (prc >= 0)
        return prc;
    FILE *in = strcmp(file, "-") == 0 ? stdin : fopen(file, "r");
    if (!in) {
        fprintf(stderr, "trinocular estimate: cannot open %s: %s\n", file, strerror(errno));
        return EXIT_INPUT;
    }
    double *t = NULL;
    size_t n = 0;
    const double t0 = trn_cli_now();
    const int rc = trn_cli_read_triplets(in, strcmp(file, "-") == 0 ? "<stdin>" : file, stderr, &t, &n) ? EXIT_INPUT : 0;
    if (in != stdin)
        fclose(in);
    if (rc)
        return rc;
    if (n >= 100000 || trn_cli_now() - t0 > 1.0) /* work of about a second or more */
        trn_cli_progress("estimate", "%zu triplets read in %.1f s; estimating...", n, trn_cli_now() - t0);
    unsigned char *mask = malloc(n ? n : 1);
    trn_estimate_result r;
    memset(&r, 0, sizeof r);
    r.inliers = mask;
    const trn_status st = mask ? trn_estimate(n, t, 6, &o, &r) : TRN_ERR_NO_MEMORY;
    double geo = NAN;
    if (st == TRN_OK) {
        /* the geometric error (Eq. 15) over the triplets the fit used */
        size_t m = 0;
        for (size_t k = 0; k < n; ++k)
            if (mask[k])
                memmove(t + 6 * m++, t + 6 * k, 6 * sizeof *t);
        if (trn_geometric_error(r.cameras, m, t, 6, &geo, NULL) != TRN_OK)
            geo = NAN;
    }
    free(t), free(mask);
    if (trn_cli_now() - t0 > 1.0)
        trn_cli_progress("estimate", "done in %.1f s: %s", trn_cli_now() - t0, trn_status_string(st));
    if (st != TRN_OK) {
        if (json)
            fprintf(out, "{\"status\":\"%s\",\"code\":%d,\"n\":%zu}\n", trn_status_string(st), (int)st, n);
        fprintf(stderr, "trinocular estimate: %s (%d triplets read)\n", trn_status_string(st), (int)n);
        return EXIT_ESTIMATE_FAILED;
    }
    if (json)
        print_json(&o, n, &r, geo, out);
    else
        print_text(&o, n, &r, geo, out);
    return 0;
}
