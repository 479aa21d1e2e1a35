/* The `trinocular` command. */
#include "cli/cli.h"
#include "trinocular.h"

#include <stdio.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: trinocular <command> [options]\n"
            "\n"
            "commands:\n"
            "  demo [--seed N]   walk through rays, the minors T0..T3, the six configurations\n"
            "                    of three lines (PHT Lemma 1) and convergence (Prop. 2) on\n"
            "                    generated data\n"
            "  estimate FILE|-   cameras from pixel triplets (x1 y1 x2 y2 x3 y3 per line);\n"
            "                    'trinocular estimate --help' for its options\n"
            "  calibrate TRACKS|- [--approach alternating|lp|none] [--open] [--no-ba] [--json]\n"
            "                    cameras of a sequence or ring of views from point tracks (CDKS);\n"
            "                    'trinocular calibrate --help' for the file format\n"
            "  experiment [--runs N] [--json]\n"
            "                    the paper's synthetic experiments (Fig. 7, 8, 10): geometric\n"
            "                    error and time of Initial, Epi, Tri-Epi and bundle adjustment\n"
            "  version           print the library version and build features\n"
            "  isa [--available] the kernels' instruction set (or every one this machine runs)\n"
            "  help              print this message\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "demo") == 0)
        return trn_cli_demo(argc - 2, argv + 2, stdout);
    if (strcmp(cmd, "estimate") == 0)
        return trn_cli_estimate(argc - 2, argv + 2, stdout);
    if (strcmp(cmd, "calibrate") == 0)
        return trn_cli_calibrate(argc - 2, argv + 2, stdout);
    if (strcmp(cmd, "experiment") == 0)
        return trn_cli_experiment(argc - 2, argv + 2, stdout);
    if (strcmp(cmd, "version") == 0 || strcmp(cmd, "--version") == 0) {
        printf("trinocular %s (%s; kernels: %s, running %s)\n", trn_version_string(), trn_build_features(),
               trn_kernel_isa_list(), trn_kernel_isa());
        return 0;
    }
    if (strcmp(cmd, "isa") == 0) {
        if (argc > 2 && strcmp(argv[2], "--available") == 0) {
            char buf[128];
            snprintf(buf, sizeof buf, "%s", trn_kernel_isa_list());
            const char *sep = "";
            for (char *w = strtok(buf, " "); w; w = strtok(NULL, " "))
                if (trn_kernel_isa_available(w)) {
                    printf("%s%s", sep, w);
                    sep = " ";
                }
            printf("\n");
            return 0;
        }
        printf("%s\n", trn_kernel_isa());
        return strcmp(trn_kernel_isa(), "none") == 0 ? 1 : 0;
    }
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "trinocular: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return 2;
}
