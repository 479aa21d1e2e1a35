/* Internal: subcommands of the `trinocular` command. Each returns a process exit code. */
#ifndef TRN_CLI_H
#define TRN_CLI_H

#include <stdio.h>

int trn_cli_demo(int argc, char **argv, FILE *out);
int trn_cli_estimate(int argc, char **argv, FILE *out);
int trn_cli_experiment(int argc, char **argv, FILE *out);

/* Read pixel triplets, one 'x1 y1 x2 y2 x3 y3' per line ('#' comments, blank lines
 * skipped) from in until EOF. Every bad line (not six finite numbers, longer than 4094
 * characters) is reported to err (if not NULL) as "name:LINE: ..."; then nothing is
 * returned. On success *out (malloc'd, 6 * count doubles; the caller frees it) and
 * *count. Returns 0, or -1 (bad lines, read error, no memory). */
int trn_cli_read_triplets(FILE *in, const char *name, FILE *err, double **out, size_t *count);

#endif
