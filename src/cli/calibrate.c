/* `trinocular calibrate TRACKS`: the CDKS pipeline on an ordered sequence or ring of views. */
#define _POSIX_C_SOURCE 200809L /* stat */
#include "cli/cli.h"
#include "trinocular.h"

#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <sys/stat.h>
#include <string.h>

static void calibrate_usage(FILE *f)
{
    fprintf(f, "usage: trinocular calibrate TRACKS|- [--approach alternating|lp|none] [--open | --graph] [--no-ba] [--json]\n"
               "  TRACKS: one track per line, 'x y' (px) per view, '-1 -1' where the view misses it\n"
               "  (the Dinosaur viff.xy layout); '#' starts a comment. A file named PREFIX.nview-corners\n"
               "  or nview-corners is read in the VGG layout instead: corner indices per view (-1 or *\n"
               "  unseen) and the corner files PREFIX.000.corners, ... (0-based) or 001.corners, ...\n"
               "  (1-based) beside it. A directory is read as a COLMAP text model (images.txt and\n"
               "  points3D.txt: one track per 3D point, views in images.txt's order), a file whose first\n"
               "  line is three integers as a Bundle Adjustment in the Large problem (its observations).\n"
               "  Views are an ordered ring (view m-1 meets view 0) unless --open; triplets are\n"
               "  consecutive views; a ring whose consecutive triplets do not all share 8 tracks is\n"
               "  calibrated as its longest open chain (said on stderr and in the JSON). --approach alternating (default) enforces the loop constraints\n"
               "  by alternating linear minimisation (CDKS Sec. 4), lp by sequential LP (Sec. 3;\n"
               "  needs GLPK), none only registers the triplets;\n"
               "  --no-ba skips the final projective bundle adjustment. --graph: the views need no\n"
               "  order: the graph of triplets of every pair with enough common tracks, several loops\n"
               "  registered, the rest along a spanning forest, then bundle adjustment; each\n"
               "  component in its own frame (views in none: zero cameras).\n"
               "  --graph excludes --open and --approach.\n"
               "  Exit: 0 cameras written, 1 the calibration failed (status on stderr, and in the JSON;\n"
               "  with TRN_ERR_DISCONNECTED the partial cameras are printed too, JSON \"partial\": true),\n"
               "  2 bad usage, 3 unreadable or malformed input, 4 the output could not be written.\n");
}

static const char *approach_name(int approach)
{
    return approach == TRN_NETWORK_LP ? "lp" : (approach == TRN_NETWORK_ALTERNATING ? "alternating" : "none");
}

/* The command line: the TRACKS path, the flags and the network options. */
typedef struct cal_args {
    const char *path;
    int json, graph, approach_given;
    trn_network_options o;
} cal_args;

/* -1 to go on, else the exit code (0 for --help). */
static int parse_args(int argc, char **argv, FILE *out, cal_args *c)
{
    memset(c, 0, sizeof *c);
    trn_network_options_init(&c->o);
    for (int i = 0; i < argc; ++i) {
        const char *arg = argv[i];
        if (strcmp(arg, "--json") == 0) {
            c->json = 1;
        } else if (strcmp(arg, "--open") == 0) {
            c->o.closed = 0;
        } else if (strcmp(arg, "--graph") == 0) {
            c->graph = 1;
        } else if (strcmp(arg, "--no-ba") == 0) {
            c->o.final_ba = 0;
        } else if (strcmp(arg, "--approach") == 0 && i + 1 < argc) {
            const char *v = argv[++i];
            c->approach_given = 1;
            if (strcmp(v, "alternating") == 0)
                c->o.approach = TRN_NETWORK_ALTERNATING;
            else if (strcmp(v, "lp") == 0)
                c->o.approach = TRN_NETWORK_LP;
            else if (strcmp(v, "none") == 0)
                c->o.approach = TRN_NETWORK_NONE;
            else {
                fprintf(stderr, "trinocular calibrate: unknown value '%s' for --approach (alternating, lp, none)\n", v);
                return 2;
            }
        } else if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            calibrate_usage(out);
            return 0;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            fprintf(stderr, "trinocular calibrate: unknown option '%s'\n", arg);
            calibrate_usage(stderr);
            return 2;
        } else if (!c->path) {
            c->path = arg;
        } else {
            fprintf(stderr, "trinocular calibrate: one TRACKS file only\n");
            return 2;
        }
    }
    if (!c->path) {
        calibrate_usage(stderr);
        return 2;
    }
    if (c->graph && (!c->o.closed || c->approach_given)) {
        fprintf(stderr, "trinocular calibrate: --graph takes neither --open nor --approach (its loops are the "
                        "graph's cycles, its method its own)\n");
        return 2;
    }
    return -1;
}

/* The tracks of path in whichever layout it has (a COLMAP model, VGG n-view corners, a BAL
 * problem, a tracks file or standard input); 0, or 3 (said on stderr). */
static int read_input(const char *path, double **tracks, size_t *n, size_t *m)
{
    struct stat sb;
    const int is_dir = strcmp(path, "-") != 0 && stat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
    if (is_dir) /* a COLMAP text model */
        return trn_cli_read_colmap(path, stderr, tracks, n, m) != 0 ? 3 : 0;
    if (trn_cli_nview_first(path) >= 0)
        return trn_cli_read_nview(path, stderr, tracks, n, m) != 0 ? 3 : 0;
    if (strcmp(path, "-") != 0 && trn_cli_looks_bal(path) == 1)
        return trn_cli_read_bal(path, stderr, tracks, n, m) != 0 ? 3 : 0;
    FILE *in = strcmp(path, "-") == 0 ? stdin : fopen(path, "r");
    if (!in) {
        fprintf(stderr, "trinocular calibrate: cannot open %s: %s\n", path, strerror(errno));
        return 3;
    }
    const int rc = trn_cli_read_tracks(in, path, stderr, tracks, n, m);
    if (in != stdin)
        fclose(in);
    return rc != 0 ? 3 : 0;
}

/* A failed calibration: why (stderr), and the JSON refusal. */
static void print_failure(const cal_args *c, trn_status st, size_t m, size_t n, const trn_network_report *r,
                          FILE *out)
{
    if (st == TRN_ERR_NO_CONSENSUS)
        fprintf(stderr,
                "trinocular calibrate: the data do not support a calibration: the wrong-match removal took "
                "%.0f%% of the observations, view %d lost %.0f%% of its own (%d view(s) above %.0f%%)\n",
                100.0 * r->rejected_share, r->worst_view, 100.0 * r->worst_view_rejected, r->inconsistent_views,
                100.0 * TRN_NETWORK_MAX_REJECTED);
    if (c->json)
        fprintf(out,
                "{\"status\":\"%s\",\"code\":%d,\"views\":%zu,\"tracks\":%zu,\"rejected_share\":%.6g,"
                "\"worst_view\":%d,\"worst_view_rejected\":%.6g,\"inconsistent_views\":%d}\n",
                trn_status_string(st), (int)st, m, n, r->rejected_share, r->worst_view, r->worst_view_rejected,
                r->inconsistent_views);
    else
        fprintf(stderr, "trinocular calibrate: calibration failed: %s\n", trn_status_string(st));
}

static void print_ring_open(const trn_network_report *r, size_t m)
{
    fprintf(stderr,
            "trinocular calibrate: the ring does not close: %d consecutive triplet(s) from views (%d, %d, %d) on "
            "share fewer than %d tracks (the fewest: %d); calibrated the open chain of views %d..%d (%d of %zu "
            "views%s)\n",
            r->weak_triplets, r->first_weak_triplet, (int)((size_t)(r->first_weak_triplet + 1) % m),
            (int)((size_t)(r->first_weak_triplet + 2) % m), TRN_RING_MIN_TRACKS, r->weakest_tracks, r->chain_first,
            (int)((size_t)(r->chain_first + r->chain_views - 1) % m), r->chain_views, m,
            (size_t)r->chain_views < m ? "; the others get zero cameras" : "");
}

static void print_json(const cal_args *c, trn_status st, size_t m, size_t n, const double *tracks, const double *P,
                       const trn_network_report *r, FILE *out)
{
    const int partial = st == TRN_ERR_DISCONNECTED, graph = c->graph;
    fprintf(out, "{\"status\":\"%s\",\"partial\":%s,\"views\":%zu,", partial ? trn_status_string(st) : "ok",
            partial ? "true" : "false", m);
    fprintf(out, "\"tracks\":%zu,\"triplets\":%d,\"loops\":%d,\"cameras\":[", n, r->triplets, r->loops);
    for (size_t v = 0; v < m; ++v) {
        fprintf(out, "%s[", v ? "," : "");
        for (int e = 0; e < 12; ++e)
            fprintf(out, "%s%.17g", e ? "," : "", P[12 * v + (size_t)e]);
        fprintf(out, "]");
    }
    fprintf(out, "],\"approach\":\"%s\",\"closure_initial\":%.6g,\"closure_final\":%.6g,\"lp_iterations\":%d,"
                 "\"lp_epsilon\":%g,\"alt_iterations\":%d,\"alt_converged\":%d,\"loops_registered\":%d,"
                 "\"components_calibrated\":%d,\"outliers\":%d,"
                 "\"rmse_px\":%.10g,\"rmse_ba_px\":%.10g,\"ba_iterations\":%d,\"seconds\":{\"fundamental\":%.6f,"
                 "\"gamma\":%.6f,\"loop\":%.6f,\"registration\":%.6f,\"ba\":%.6f},",
            graph ? "graph" : approach_name(c->o.approach), r->closure_initial, r->closure_final, r->lp_iterations,
            r->lp_epsilon, r->alt_iterations, r->alt_converged, r->loops_registered, r->components_calibrated,
            r->outliers, r->rmse, r->rmse_ba, r->ba_iterations, r->seconds_fundamental, r->seconds_gamma,
            r->seconds_loop, r->seconds_registration, r->seconds_ba);
    fprintf(out, "\"rejected_share\":%.6g,\"worst_view\":%d,\"worst_view_rejected\":%.6g,", r->rejected_share,
            r->worst_view, r->worst_view_rejected);
    fprintf(out, "\"ring_open\":%s,\"weak_triplets\":%d,\"first_weak_triplet\":%d,\"weakest_tracks\":%d,"
                 "\"chain_first\":%d,\"chain_views\":%d,",
            r->ring_open ? "true" : "false", r->weak_triplets, r->first_weak_triplet, r->weakest_tracks,
            r->chain_first, r->chain_views);
    /* the reprojection RMSE of each consecutive triplet (v, v+1, v+2) calibrated (of the
     * chain when the ring did not close); none for --graph */
    const size_t first = r->ring_open ? (size_t)r->chain_first : 0;
    const size_t nt = graph ? 0 : r->ring_open ? (size_t)r->chain_views - 2 : (c->o.closed ? m : m - 2);
    fprintf(out, "\"rmse_triplets_px\":[");
    for (size_t k = 0; k < nt; ++k) {
        const size_t v = (first + k) % m;
        const int tri[3] = {(int)v, (int)((v + 1) % m), (int)((v + 2) % m)};
        double e = 0.0;
        if (trn_network_rmse(m, n, tracks, P, 3, tri, &e, NULL) == TRN_OK)
            fprintf(out, "%s%.6g", k ? "," : "", e);
        else
            fprintf(out, "%snull", k ? "," : "");
    }
    fprintf(out, "]}\n");
}

static void print_text(const cal_args *c, size_t m, size_t n, const double *P, const trn_network_report *r,
                       FILE *out)
{
    const int graph = c->graph;
    fprintf(out, "%zu views, %zu tracks, %d triplets, %d loop(s)%s\n", m, n, r->triplets, r->loops,
            r->ring_open ? " (the ring did not close: its open chain)" : "");
    if (graph)
        fprintf(out, "%d loop(s) registered, %d component(s) calibrated\n", r->loops_registered,
                r->components_calibrated);
    if (r->outliers)
        fprintf(out, "%d observation(s) removed as wrong matches\n", r->outliers);
    if (r->loops && !graph && c->o.approach == TRN_NETWORK_LP)
        fprintf(out, "loop-closure error %.3e -> %.3e (%d LP iterations, epsilon %g)\n", r->closure_initial,
                r->closure_final, r->lp_iterations, r->lp_epsilon);
    else if (r->loops && !graph)
        fprintf(out, "loop-closure error %.3e -> %.3e (%s, %d alternating iterations)\n", r->closure_initial,
                r->closure_final, approach_name(c->o.approach), r->alt_iterations);
    fprintf(out, "reprojection RMSE %.4f px, after bundle adjustment %.4f px (%d iterations)\n", r->rmse, r->rmse_ba,
            r->ba_iterations);
    for (size_t v = 0; v < m; ++v) {
        fprintf(out, "P%zu =\n", v);
        for (int a = 0; a < 3; ++a)
            fprintf(out, "  % .10e % .10e % .10e % .10e\n", P[12 * v + 4 * (size_t)a], P[12 * v + 4 * (size_t)a + 1],
                    P[12 * v + 4 * (size_t)a + 2], P[12 * v + 4 * (size_t)a + 3]);
    }
}

int trn_cli_calibrate(int argc, char **argv, FILE *out)
{
    cal_args c;
    const int rc = parse_args(argc, argv, out, &c);
    if (rc >= 0)
        return rc;
    double *tracks = NULL;
    size_t n = 0, m = 0;
    if (read_input(c.path, &tracks, &n, &m) != 0)
        return 3;
    double *P = malloc((m ? m : 1) * 12 * sizeof(double));
    if (!P) {
        free(tracks);
        fprintf(stderr, "trinocular calibrate: out of memory\n");
        return 1;
    }
    trn_network_report r;
    memset(&r, 0, sizeof r);
    const double t0 = trn_cli_now();
    if (m * n > 20000) /* progress on stderr for runs that may take more than a second */
        trn_cli_progress("calibrate", "%zu views, %zu tracks: %s...", m, n,
                         c.graph ? "graph of triplets, registration, bundle adjustment"
                                 : "F, gammas, loop constraints, registration, bundle adjustment");
    const trn_status st = c.graph ? trn_network_calibrate_graph(m, n, tracks, NULL, c.o.final_ba, P, &r, NULL)
                                  : trn_network_calibrate(m, n, tracks, &c.o, P, &r);
    if (trn_cli_now() - t0 > 1.0)
        trn_cli_progress("calibrate", "done in %.1f s: %s", trn_cli_now() - t0, trn_status_string(st));
    const int partial = st == TRN_ERR_DISCONNECTED; /* cameras written for part of the views */
    if (partial)
        fprintf(stderr, "trinocular calibrate: %s: %s\n", trn_status_string(st),
                c.graph ? "the views fall in several components (each in its own frame) or some in none (zero cameras)"
                        : "the chain calibrated leaves views out (zero cameras)");
    if (st != TRN_OK && !partial) {
        print_failure(&c, st, m, n, &r, out);
        free(tracks), free(P);
        return 1;
    }
    if (r.ring_open) /* said on stderr whatever the output format */
        print_ring_open(&r, m);
    if (c.json)
        print_json(&c, st, m, n, tracks, P, &r, out);
    else
        print_text(&c, m, n, P, &r, out);
    free(P), free(tracks);
    return partial ? 1 : 0;
}
