/* The `trinocular` command: dispatch, the options every subcommand shares (--help,
 * --version, --quiet, --progress) and the check that the output was written. */
#define _POSIX_C_SOURCE 200809L
#include "cli/cli.h"
#include "trinocular.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

enum { EXIT_OK = 0, EXIT_USAGE = 2, EXIT_OUTPUT = 4 };

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trinocular <command> [options]\n"
            "\n"
            "commands:\n"
            "  demo [--seed N]   walk through rays, the minors T0..T3, the six configurations\n"
            "                    of three lines (PHT Lemma 1) and convergence (Prop. 2) on\n"
            "                    generated data\n"
            "  estimate FILE|-   cameras from pixel triplets (x1 y1 x2 y2 x3 y3 per line), by default\n"
            "                    robustly on the first-order (Sampson) error; --error tri-epi for the\n"
            "                    paper's; 'trinocular estimate --help' for its options\n"
            "  calibrate TRACKS|- [--approach alternating|lp|none] [--open | --graph] [--no-ba] [--json]\n"
            "                    cameras of a sequence or ring of views (or, --graph, of any view graph)\n"
            "                    from point tracks (CDKS); 'trinocular calibrate --help' for the formats\n"
            "  experiment [--runs N] [--outliers F] [--json]\n"
            "                    the paper's synthetic experiments (Fig. 7, 8, 10): geometric\n"
            "                    error and time of Initial, Epi, Tri-Epi and bundle adjustment\n"
            "  version           print the library version and build features\n"
            "  isa [--available] the kernels' instruction set (or every one this machine runs)\n"
            "  help              print this message\n"
            "\n"
            "every command: --help (its usage, on stdout), --version, --quiet (no progress lines),\n"
            "--progress (progress lines on stderr also when it is not a terminal; by default they\n"
            "appear on a terminal, for work that takes more than about a second)\n"
            "exit: 0 done, 1 the computation failed (said on stderr), 2 usage, 3 unreadable or\n"
            "malformed input, 4 the output could not be written (full disk, closed pipe)\n");
}

/* The usage texts of the subcommands that main runs itself. */
static const char demo_usage[] =
    "usage: trinocular demo [--seed N]\n"
    "Walks through rays, the minors T0..T3, the six configurations of three lines (PHT\n"
    "Lemma 1) and convergence (Prop. 2) on data generated from seed N (default 2015).\n"
    "exit: 0, or 2 for a bad option.\n";
static const char experiment_usage[] =
    "usage: trinocular experiment [--runs N] [--outliers F] [--json]\n"
    "The paper's synthetic experiments (Fig. 7, 8, 10): geometric error and time of Initial,\n"
    "Epi, Tri-Epi and bundle adjustment over N runs (default 10, at most 100) per setting,\n"
    "with a fraction F in [0, 0.5] of wrong matches injected (default 0).\n"
    "exit: 0, 1 a fit failed, or 2 for a bad option.\n";
static const char isa_usage[] =
    "usage: trinocular isa [--available]\n"
    "The instruction set the kernels run on (TRINOCULAR_ISA chooses it), or with --available\n"
    "every compiled one this machine can run.\n"
    "exit: 0, 1 when no kernel runs, 2 for a bad option.\n";
static const char version_usage[] = "usage: trinocular version\nThe library version, build features and kernels.\n";

static int print_version(void)
{
    printf("trinocular %s (%s; kernels: %s, running %s)\n", trn_version_string(), trn_build_features(),
           trn_kernel_isa_list(), trn_kernel_isa());
    return EXIT_OK;
}

static int isa(int argc, char **argv)
{
    for (int a = 0; a < argc; ++a)
        if (a > 0 || strcmp(argv[a], "--available") != 0) {
            fprintf(stderr, "trinocular isa: unknown option '%s'\n", argv[a]);
            fputs(isa_usage, stderr);
            return EXIT_USAGE;
        }
    if (argc == 1) {
        char buf[128];
        snprintf(buf, sizeof buf, "%s", trn_kernel_isa_list());
        const char *sep = "";
        for (char *w = strtok(buf, " "); w; w = strtok(NULL, " "))
            if (trn_kernel_isa_available(w)) {
                printf("%s%s", sep, w);
                sep = " ";
            }
        printf("\n");
        return EXIT_OK;
    }
    printf("%s\n", trn_kernel_isa());
    return strcmp(trn_kernel_isa(), "none") == 0 ? 1 : 0;
}

/* The exit code, after making sure that what was written reached its file. */
static int finish(int rc)
{
    if (fflush(stdout) == EOF || ferror(stdout)) {
        const int e = errno;
        fprintf(stderr, "trinocular: the output could not be written: %s\n", e ? strerror(e) : "write error");
        return EXIT_OUTPUT;
    }
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    /* the shared options, taken out of the subcommand's arguments */
    int help = 0, n = 0;
    char **args = argv + 2;
    for (int a = 2; a < argc; ++a) {
        const char *s = argv[a];
        if (strcmp(s, "--version") == 0)
            return finish(print_version());
        if (strcmp(s, "--quiet") == 0)
            trn_cli_progress_mode = 0;
        else if (strcmp(s, "--progress") == 0)
            trn_cli_progress_mode = 2;
        else {
            if (strcmp(s, "--help") == 0 || strcmp(s, "-h") == 0)
                help = 1;
            args[n++] = argv[a];
        }
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "-V") == 0)
        return finish(print_version());
    if (strcmp(cmd, "demo") == 0) {
        if (help) {
            fputs(demo_usage, stdout);
            return finish(EXIT_OK);
        }
        return finish(trn_cli_demo(n, args, stdout));
    }
    if (strcmp(cmd, "estimate") == 0)
        return finish(trn_cli_estimate(n, args, stdout));
    if (strcmp(cmd, "calibrate") == 0)
        return finish(trn_cli_calibrate(n, args, stdout));
    if (strcmp(cmd, "experiment") == 0) {
        if (help) {
            fputs(experiment_usage, stdout);
            return finish(EXIT_OK);
        }
        return finish(trn_cli_experiment(n, args, stdout));
    }
    if (strcmp(cmd, "version") == 0) {
        if (help) {
            fputs(version_usage, stdout);
            return finish(EXIT_OK);
        }
        if (n) {
            fprintf(stderr, "trinocular version: unknown option '%s'\n", args[0]);
            return EXIT_USAGE;
        }
        return finish(print_version());
    }
    if (strcmp(cmd, "isa") == 0) {
        if (help) {
            fputs(isa_usage, stdout);
            return finish(EXIT_OK);
        }
        return finish(isa(n, args));
    }
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return finish(EXIT_OK);
    }
    fprintf(stderr, "trinocular: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return EXIT_USAGE;
}
