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
            "  version           print the library version and build features\n"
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
    if (strcmp(cmd, "version") == 0 || strcmp(cmd, "--version") == 0) {
        printf("trinocular %s (%s)\n", trn_version_string(), trn_build_features());
        return 0;
    }
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "trinocular: unknown command '%s'\n\n", cmd);
    usage(stderr);
    return 2;
}
