/* The text readers of `trinocular estimate` (triplets) and `trinocular calibrate`
 * (tracks) (cli.h), also the fuzz targets' input (tests/fuzz/). */
#define _POSIX_C_SOURCE 200809L /* getline */
#include "cli/cli.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define REPORT(...) (err ? (void)fprintf(err, __VA_ARGS__) : (void)0)

/* Rows of finite numbers, `cols` per row (0: as many as the first row has, at most
 * TRN_CLI_MAX_COLS); what the two readers below share. star: a lone '*' reads as -1 (the
 * VGG match files' "unseen"). */
static int read_rows(FILE *in, const char *name, FILE *err, const char *what, const char *cmd, int star, int *cols,
                     double **out, size_t *count)
{
    size_t cap = 256, n = 0, lineno = 0;
    int bad = 0, k_want = *cols;
    double *t = NULL, v[TRN_CLI_MAX_COLS];
    char *line = NULL;
    size_t line_cap = 0;
    ssize_t got;
    while ((got = getline(&line, &line_cap, in)) >= 0) {
        ++lineno;
        const size_t len = (size_t)got;
        if (len > TRN_CLI_MAX_LINE + (line[len - 1] == '\n')) {
            REPORT("%s:%zu: line longer than %d characters\n", name, lineno, TRN_CLI_MAX_LINE);
            ++bad;
            continue;
        }
        if (strlen(line) != len) { /* a NUL byte would end the line early: refused, not dropped */
            REPORT("%s:%zu: a NUL byte in the line\n", name, lineno);
            ++bad;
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
        int k = 0, ok = 1;
        const int limit = k_want ? k_want : TRN_CLI_MAX_COLS;
        while (ok && *p) {
            char *end;
            errno = 0;
            double x;
            if (star && *p == '*' && (p[1] == '\0' || isspace((unsigned char)p[1]))) /* VGG's "unseen" */
                x = -1.0, end = p + 1;
            else
                x = strtod(p, &end);
            if (end == p || errno == ERANGE || !isfinite(x) || (*end && !isspace((unsigned char)*end)))
                ok = 0;
            else if (k < limit)
                v[k++] = x;
            else
                ok = 0, k = limit + 1;
            p = end;
            while (isspace((unsigned char)*p))
                ++p;
        }
        if (ok && !k_want)
            k_want = k;
        if (!ok || k != k_want) {
            REPORT("%s:%zu: expected %s\n", name, lineno, what);
            ++bad;
            continue;
        }
        if (!t || n == cap) {
            const size_t newcap = t ? 2 * cap : cap;
            double *g = realloc(t, newcap * (size_t)k_want * sizeof *t);
            if (!g) {
                free(t), free(line);
                REPORT("trinocular %s: out of memory\n", cmd);
                return -1;
            }
            t = g, cap = newcap;
        }
        memcpy(t + (size_t)k_want * n++, v, (size_t)k_want * sizeof *v);
    }
    free(line);
    if (ferror(in)) {
        REPORT("%s: read error: %s\n", name, strerror(errno));
        ++bad;
    }
    if (bad) {
        REPORT("trinocular %s: %d bad line(s) in %s; nothing %s\n", cmd, bad, name,
               strcmp(cmd, "estimate") == 0 ? "estimated" : "calibrated");
        free(t);
        return -1;
    }
    if (!t && !(t = malloc(sizeof *t))) { /* an empty file: an empty, non-NULL array */
        REPORT("trinocular %s: out of memory\n", cmd);
        return -1;
    }
    *out = t, *count = n, *cols = k_want;
    return 0;
}

int trn_cli_read_triplets(FILE *in, const char *name, FILE *err, double **out, size_t *count)
{
    int cols = 6;
    return read_rows(in, name, err, "six finite numbers x1 y1 x2 y2 x3 y3", "estimate", 0, &cols, out, count);
}

int trn_cli_read_tracks(FILE *in, const char *name, FILE *err, double **out, size_t *count, size_t *views)
{
    int cols = 0;
    double *t = NULL;
    size_t n = 0;
    if (read_rows(in, name, err, "the same even number of finite numbers on every line (x y per view)",
                  "calibrate", 0, &cols, &t, &n) != 0)
        return -1;
    if (n == 0 || cols % 2 != 0) {
        REPORT("%s: %s\n", name, n == 0 ? "no track" : "an odd number of coordinates per line");
        free(t);
        return -1;
    }
    for (size_t i = 0; i < n * (size_t)cols; i += 2)
        if (t[i] == -1.0 && t[i + 1] == -1.0)
            t[i] = t[i + 1] = NAN;
    *out = t, *count = n, *views = (size_t)cols / 2;
    return 0;
}

int trn_cli_nview_first(const char *path)
{
    static const char base[] = "nview-corners";
    const size_t len = strlen(path), bl = sizeof base - 1;
    if (len < bl || strcmp(path + len - bl, base) != 0)
        return -1;
    if (len == bl || path[len - bl - 1] == '/')
        return 1; /* DIR/nview-corners: 001.corners ... */
    return path[len - bl - 1] == '.' && len > bl + 1 ? 0 : -1; /* PREFIX.nview-corners */
}

int trn_cli_read_nview(const char *path, FILE *err, double **out, size_t *count, size_t *views)
{
    /* PREFIX.nview-corners with PREFIX.000.corners ... (0-based: Model House, Corridor), or a
     * file named nview-corners with 001.corners ... beside it (1-based: Merton, Wadham) */
    const int first = trn_cli_nview_first(path);
    if (first < 0) {
        REPORT("%s: a match file is named PREFIX.nview-corners or nview-corners\n", path);
        return -1;
    }
    const size_t len = strlen(path), sl = sizeof "nview-corners" - 1;
    FILE *in = fopen(path, "r");
    if (!in) {
        REPORT("%s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    double *idx = NULL;
    size_t n = 0;
    int cols = 0;
    const int rc = read_rows(in, path, err, "the same number of corner indices (or -1 / *) on every line",
                             "calibrate", 1, &cols, &idx, &n);
    fclose(in);
    (void)rc;
    if (rc != 0)
        return -1;
    if (n == 0 || cols < 3) {
        REPORT("%s: %s\n", path, n == 0 ? "no match" : "fewer than three views");
        free(idx);
        return -1;
    }
    const size_t m = (size_t)cols;
    double *t = malloc(2 * n * m * sizeof(double));
    char *name = malloc(len + 32);
    if (!t || !name) {
        free(idx), free(t), free(name);
        REPORT("trinocular calibrate: out of memory\n");
        return -1;
    }
    for (size_t i = 0; i < 2 * n * m; ++i)
        t[i] = NAN;
    int bad = 0;
    for (size_t v = 0; v < m && !bad; ++v) {
        snprintf(name, len + 32, "%.*s%03zu.corners", (int)(len - sl), path, v + (size_t)first);
        FILE *cf = fopen(name, "r");
        if (!cf) {
            REPORT("%s: cannot open the corner file of view %zu: %s\n", name, v, strerror(errno));
            bad = 1;
            break;
        }
        double *xy = NULL;
        size_t nc = 0;
        int two = 2;
        const int r2 = read_rows(cf, name, err, "two finite numbers x y", "calibrate", 0, &two, &xy, &nc);
        fclose(cf);
        if (r2 != 0) {
            bad = 1;
            break;
        }
        for (size_t p = 0; p < n && !bad; ++p) {
            const double k = idx[p * m + v];
            if (k < 0.0)
                continue;
            if (k != floor(k) || k >= (double)nc) {
                REPORT("%s:%zu: corner index %g of view %zu is not in 0..%zu\n", path, p + 1, k, v, nc - 1);
                bad = 1;
                break;
            }
            t[2 * (p * m + v)] = xy[2 * (size_t)k];
            t[2 * (p * m + v) + 1] = xy[2 * (size_t)k + 1];
        }
        free(xy);
    }
    free(idx), free(name);
    if (bad) {
        free(t);
        return -1;
    }
    *out = t, *count = n, *views = m;
    return 0;
}
