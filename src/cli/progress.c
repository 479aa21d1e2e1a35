/* The subcommands' shared service: the monotonic clock and the progress lines on stderr
 * (trn_cli_progress_mode: set by main from --quiet / --progress). */
#define _POSIX_C_SOURCE 200809L
#include "cli/cli.h"

#include <stdarg.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>

int trn_cli_progress_mode = 1;

double trn_cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void trn_cli_progress(const char *cmd, const char *fmt, ...)
{
    if (trn_cli_progress_mode == 0 || (trn_cli_progress_mode == 1 && !isatty(fileno(stderr))))
        return;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "[%s] ", cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}
