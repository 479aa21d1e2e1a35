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

/* ---------------------------------------------------------------- BAL and COLMAP */

/* Is the first non-blank, non-comment line of path three non-negative integers (a BAL
 * header "cameras points observations")? 1 yes, 0 no, -1 unreadable. */
int trn_cli_looks_bal(const char *path)
{
    FILE *in = fopen(path, "r");
    if (!in)
        return -1;
    char *line = NULL;
    size_t cap = 0;
    int yes = 0;
    while (getline(&line, &cap, in) >= 0) {
        char *p = line;
        while (isspace((unsigned char)*p))
            ++p;
        if (!*p || *p == '#')
            continue;
        unsigned long a, b, c;
        int used = 0;
        yes = sscanf(p, "%lu %lu %lu %n", &a, &b, &c, &used) == 3 && p[used] == '\0' && strchr(p, '-') == NULL &&
              strchr(p, '.') == NULL;
        break;
    }
    free(line);
    fclose(in);
    return yes;
}

int trn_cli_read_bal(const char *path, FILE *err, double **out, size_t *count, size_t *views)
{
    FILE *in = fopen(path, "r");
    if (!in) {
        REPORT("%s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    unsigned long nc = 0, np = 0, no = 0;
    if (fscanf(in, "%lu %lu %lu", &nc, &np, &no) != 3 || nc < 3 || np < 1 || no < 1 ||
        nc > (1ul << 20) || np > (1ul << 31) || (double)nc * (double)np > 2e9) {
        REPORT("%s:1: expected a BAL header 'cameras points observations' (at least 3 cameras; at most 2e9 "
               "camera-point pairs for the dense tracks)\n", path);
        fclose(in);
        return -1;
    }
    double *t = malloc(2 * (size_t)np * (size_t)nc * sizeof *t);
    if (!t) {
        REPORT("trinocular calibrate: out of memory for %lu x %lu tracks\n", np, nc);
        fclose(in);
        return -1;
    }
    for (size_t i = 0; i < 2 * (size_t)np * (size_t)nc; ++i)
        t[i] = NAN;
    for (unsigned long k = 0; k < no; ++k) {
        unsigned long c, p;
        double x, y;
        if (fscanf(in, "%lu %lu %lf %lf", &c, &p, &x, &y) != 4 || c >= nc || p >= np || !isfinite(x) ||
            !isfinite(y)) {
            REPORT("%s:%lu: expected an observation 'camera point x y' with camera < %lu, point < %lu\n", path,
                   k + 2, nc, np);
            free(t);
            fclose(in);
            return -1;
        }
        t[2 * (p * nc + c)] = x, t[2 * (p * nc + c) + 1] = y;
    }
    fclose(in); /* the cameras and points that follow are a start the calibration does not need */
    *out = t, *count = np, *views = nc;
    return 0;
}

/* One COLMAP text file's data lines (comments skipped; blank lines kept when keep_blank),
 * each handed to fn with its line number; fn returns 0 or -1 (it reported the error). */
static int colmap_lines(const char *path, FILE *err, int keep_blank, int (*fn)(void *, size_t, char *), void *ctx)
{
    FILE *in = fopen(path, "r");
    if (!in) {
        REPORT("%s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    char *line = NULL;
    size_t cap = 0, lineno = 0;
    ssize_t got;
    int rc = 0;
    while (rc == 0 && (got = getline(&line, &cap, in)) >= 0) {
        ++lineno;
        if (strlen(line) != (size_t)got) {
            REPORT("%s:%zu: a NUL byte in the line\n", path, lineno);
            rc = -1;
            break;
        }
        char *p = line;
        while (isspace((unsigned char)*p))
            ++p;
        if (*p == '#' || (!*p && !keep_blank))
            continue;
        rc = fn(ctx, lineno, line);
    }
    free(line);
    fclose(in);
    return rc;
}

typedef struct colmap_image {
    long id;
    size_t count; /* POINTS2D */
    double *xy;   /* 2 per point */
} colmap_image;

typedef struct colmap_ctx {
    const char *path;
    FILE *err;
    colmap_image *img;
    size_t n_img, cap_img;
    int expect_points; /* images.txt: the next line is the last image's POINTS2D */
    /* points3D.txt: rows of (image index, x, y) per track */
    double *t;
    size_t n_pts, cap_pts;
} colmap_ctx;

static int colmap_image_line(void *v, size_t lineno, char *line)
{
    colmap_ctx *c = v;
    FILE *err = c->err;
    if (c->expect_points) { /* X Y POINT3D_ID triples */
        colmap_image *im = &c->img[c->n_img - 1];
        size_t cap = 0;
        char *p = line, *end;
        c->expect_points = 0;
        for (;;) {
            double x = strtod(p, &end);
            if (end == p)
                break;
            p = end;
            const double y = strtod(p, &end);
            if (end == p)
                goto bad;
            p = end;
            (void)strtol(p, &end, 10);
            if (end == p || !isfinite(x) || !isfinite(y))
                goto bad;
            p = end;
            if (im->count == cap) {
                cap = cap ? 2 * cap : 64;
                double *g = realloc(im->xy, 2 * cap * sizeof *g);
                if (!g)
                    goto bad;
                im->xy = g;
            }
            im->xy[2 * im->count] = x, im->xy[2 * im->count + 1] = y;
            ++im->count;
        }
        while (isspace((unsigned char)*p))
            ++p;
        if (*p)
            goto bad;
        return 0;
    bad:
        REPORT("%s:%zu: expected triples X Y POINT3D_ID\n", c->path, lineno);
        return -1;
    }
    long id, cam;
    double q[7];
    int used = 0;
    const char *b = line;
    while (isspace((unsigned char)*b))
        ++b;
    if (!*b)
        return 0; /* a blank line between images (after an image's POINTS2D line) */
    if (sscanf(line, "%ld %lf %lf %lf %lf %lf %lf %lf %ld %n", &id, q, q + 1, q + 2, q + 3, q + 4, q + 5, q + 6, &cam,
               &used) != 9 || !line[used]) {
        REPORT("%s:%zu: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME\n", c->path, lineno);
        return -1;
    }
    if (c->n_img == c->cap_img) {
        c->cap_img = c->cap_img ? 2 * c->cap_img : 16;
        colmap_image *g = realloc(c->img, c->cap_img * sizeof *g);
        if (!g) {
            REPORT("trinocular calibrate: out of memory\n");
            return -1;
        }
        c->img = g;
    }
    c->img[c->n_img++] = (colmap_image){id, 0, NULL};
    c->expect_points = 1;
    return 0;
}

static int colmap_point_line(void *v, size_t lineno, char *line)
{
    colmap_ctx *c = v;
    FILE *err = c->err;
    long pid;
    double xyz[3], rgb[3], e;
    int used = 0;
    if (sscanf(line, "%ld %lf %lf %lf %lf %lf %lf %lf %n", &pid, xyz, xyz + 1, xyz + 2, rgb, rgb + 1, rgb + 2, &e,
               &used) != 8) {
        REPORT("%s:%zu: expected POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)...\n", c->path, lineno);
        return -1;
    }
    const size_t m = c->n_img;
    if (c->n_pts == c->cap_pts) {
        c->cap_pts = c->cap_pts ? 2 * c->cap_pts : 256;
        double *g = realloc(c->t, 2 * m * c->cap_pts * sizeof *g);
        if (!g) {
            REPORT("trinocular calibrate: out of memory\n");
            return -1;
        }
        c->t = g;
    }
    double *row = c->t + 2 * m * c->n_pts;
    for (size_t i = 0; i < 2 * m; ++i)
        row[i] = NAN;
    char *p = line + used, *end;
    for (;;) {
        const long img = strtol(p, &end, 10);
        if (end == p)
            break;
        p = end;
        const long idx = strtol(p, &end, 10);
        if (end == p) {
            REPORT("%s:%zu: an IMAGE_ID without its POINT2D_IDX\n", c->path, lineno);
            return -1;
        }
        p = end;
        size_t v = 0;
        while (v < m && c->img[v].id != img)
            ++v;
        if (v == m || idx < 0 || (size_t)idx >= c->img[v].count) {
            REPORT("%s:%zu: image %ld %s\n", c->path, lineno, img,
                   v == m ? "is not in images.txt" : "has no such point (POINT2D_IDX)");
            return -1;
        }
        row[2 * v] = c->img[v].xy[2 * idx], row[2 * v + 1] = c->img[v].xy[2 * idx + 1];
    }
    while (isspace((unsigned char)*p))
        ++p;
    if (*p) {
        REPORT("%s:%zu: expected pairs IMAGE_ID POINT2D_IDX after the error\n", c->path, lineno);
        return -1;
    }
    ++c->n_pts;
    return 0;
}

int trn_cli_read_colmap(const char *dir, FILE *err, double **out, size_t *count, size_t *views)
{
    const size_t len = strlen(dir);
    char *name = malloc(len + 16);
    if (!name)
        return -1;
    colmap_ctx c;
    memset(&c, 0, sizeof c);
    c.err = err;
    snprintf(name, len + 16, "%s/images.txt", dir);
    c.path = name;
    int rc = colmap_lines(name, err, 1, colmap_image_line, &c);
    if (rc == 0 && c.n_img < 3) {
        REPORT("%s: %zu image(s), at least 3 needed\n", name, c.n_img);
        rc = -1;
    }
    if (rc == 0) {
        snprintf(name, len + 16, "%s/points3D.txt", dir);
        c.path = name;
        rc = colmap_lines(name, err, 0, colmap_point_line, &c);
    }
    if (rc == 0 && c.n_pts == 0) {
        REPORT("%s: no point\n", name);
        rc = -1;
    }
    for (size_t v = 0; v < c.n_img; ++v)
        free(c.img[v].xy);
    free(c.img), free(name);
    if (rc != 0) {
        free(c.t);
        return -1;
    }
    *out = c.t, *count = c.n_pts, *views = c.n_img;
    return 0;
}
