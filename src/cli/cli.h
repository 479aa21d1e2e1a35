/* Internal: subcommands of the `trinocular` command. Each returns a process exit code. */
#ifndef TRN_CLI_H
#define TRN_CLI_H

#include <stdio.h>

int trn_cli_demo(int argc, char **argv, FILE *out);
int trn_cli_estimate(int argc, char **argv, FILE *out);
int trn_cli_experiment(int argc, char **argv, FILE *out);

/* Read pixel triplets, one 'x1 y1 x2 y2 x3 y3' per line ('#' comments, blank lines
 * skipped) from in until EOF. Every bad line (not six finite numbers, longer than 4094
 * characters, holding a NUL byte) is reported to err (if not NULL) as "name:LINE: ..."; then nothing is
 * returned. On success *out (malloc'd, 6 * count doubles; the caller frees it) and
 * *count. Returns 0, or -1 (bad lines, read error, no memory). */
int trn_cli_read_triplets(FILE *in, const char *name, FILE *err, double **out, size_t *count);

/* Longest line the readers accept, in characters without its newline. */
#define TRN_CLI_MAX_LINE 4094

/* Most numbers on one line of a text file the readers accept (256 views of x y). */
#define TRN_CLI_MAX_COLS 512

/* Read tracks in the Dinosaur viff.xy style: one track per line, 'x y' per view, '-1 -1'
 * where the view does not see it (becoming NaN), the same number of views on every line;
 * comments and errors as trn_cli_read_triplets. *out (n x views x 2, malloc'd), *count,
 * *views. Returns 0 or -1. */
int trn_cli_read_tracks(FILE *in, const char *name, FILE *err, double **out, size_t *count, size_t *views);

/* 0 for a VGG match file PREFIX.nview-corners (corner files PREFIX.000.corners, ...), 1 for
 * one named nview-corners (001.corners, ... beside it), -1 for any other name. */
int trn_cli_nview_first(const char *path);

/* Read tracks in a VGG multi-view layout: PATH is PREFIX.nview-corners (corner files
 * PREFIX.000.corners, ..., 0-based: Model House, Corridor) or DIR/nview-corners (DIR/001.corners,
 * ..., 1-based: Merton, Wadham), one match per line with a corner index per view (-1 or *
 * where unseen), the corner files with 'x y' per corner. The line numbers of errors
 * are reported as in trn_cli_read_triplets (the line of the match; a corner index out of
 * range names it). Returns 0 or -1. */
int trn_cli_read_nview(const char *path, FILE *err, double **out, size_t *count, size_t *views);

/* 1 when the first data line of path is three non-negative integers (a Bundle Adjustment in
 * the Large header), 0 when not, -1 unreadable. */
int trn_cli_looks_bal(const char *path);

/* Tracks of a BAL problem: its observations (px, BAL's centred frame), point by camera,
 * NaN unseen; the cameras and points after them are not read. Returns 0 or -1 (reported). */
int trn_cli_read_bal(const char *path, FILE *err, double **out, size_t *count, size_t *views);

/* Tracks of a COLMAP text model in dir (images.txt: the POINTS2D of each image, in file
 * order = view order; points3D.txt: one track per point). Returns 0 or -1 (reported). */
int trn_cli_read_colmap(const char *dir, FILE *err, double **out, size_t *count, size_t *views);

int trn_cli_calibrate(int argc, char **argv, FILE *out);

/* Progress lines on stderr (main.c sets it): 0 never (--quiet), 1 when stderr is a
 * terminal (the default), 2 always (--progress). */
extern int trn_cli_progress_mode;

/* Seconds on a monotonic clock. */
double trn_cli_now(void);

/* A progress line "[cmd] ..." on stderr when the mode allows it. */
void trn_cli_progress(const char *cmd, const char *fmt, ...);

#endif
