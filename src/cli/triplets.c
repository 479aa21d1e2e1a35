/* The triplet-file reader of `trinocular estimate` (cli.h), also the fuzz target's input
 * (tests/fuzz/fuzz_triplets.c). */
#include "cli/cli.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define REPORT(...) (err ? (void)fprintf(err, __VA_ARGS__) : (void)0)

int trn_cli_read_triplets(FILE *in, const char *name, FILE *err, double **out, size_t *count)
{
    size_t cap = 256, n = 0, lineno = 0;
    int bad = 0;
    double *t = malloc(cap * 6 * sizeof *t);
    char line[4096];
    if (!t) {
        REPORT("trinocular estimate: out of memory\n");
        return -1;
    }
    while (fgets(line, sizeof line, in)) {
        ++lineno;
        const size_t len = strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n' && !feof(in)) {
            REPORT("%s:%zu: line longer than %zu characters\n", name, lineno, sizeof line - 2);
            ++bad;
            int c;
            while ((c = fgetc(in)) != EOF && c != '\n')
                ;
            continue;
        }
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char *p = line;
        while (isspace((unsigned char)*p))
            ++p;
        if (*p == '\0')
            continue;
        double v[6];
        int k = 0, ok = 1;
        while (ok && *p) {
            char *end;
            errno = 0;
            const double x = strtod(p, &end);
            if (end == p || errno == ERANGE || !isfinite(x) || (*end && !isspace((unsigned char)*end)))
                ok = 0;
            else if (k < 6)
                v[k++] = x;
            else
                ok = 0, k = 7;
            p = end;
            while (isspace((unsigned char)*p))
                ++p;
        }
        if (!ok || k != 6) {
            REPORT("%s:%zu: expected six finite numbers x1 y1 x2 y2 x3 y3\n", name, lineno);
            ++bad;
            continue;
        }
        if (n == cap) {
            double *g = realloc(t, 2 * cap * 6 * sizeof *t);
            if (!g) {
                free(t);
                REPORT("trinocular estimate: out of memory\n");
                return -1;
            }
            t = g, cap *= 2;
        }
        memcpy(t + 6 * n++, v, sizeof v);
    }
    if (ferror(in)) {
        REPORT("%s: read error\n", name);
        ++bad;
    }
    if (bad) {
        REPORT("trinocular estimate: %d bad line(s) in %s; nothing estimated\n", bad, name);
        free(t);
        return -1;
    }
    *out = t, *count = n;
    return 0;
}

