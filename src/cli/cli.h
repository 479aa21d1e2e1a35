/* Internal: subcommands of the `trinocular` command. Each returns a process exit code. */
#ifndef TRN_CLI_H
#define TRN_CLI_H

#include <stdio.h>

int trn_cli_demo(int argc, char **argv, FILE *out);
int trn_cli_estimate(int argc, char **argv, FILE *out);
int trn_cli_experiment(int argc, char **argv, FILE *out);

#endif
