/* Configurations of three lines (PHT Lemma 1, Lemma 2) and their convergence (Prop. 2). */
#include "geometry/internal.h"
#include "common/rng.h"
#include "common/vec.h"

#include <math.h>

static const char *const config_names[7] = {
    "lines not distinct",
    "not all coplanar, meeting in exactly one point",
    "coplanar, meeting in exactly one point",
    "coplanar, meeting pairwise in three different points",
    "exactly two pairs of them coplanar",
    "exactly two of them coplanar",
    "pairwise skew",
};

static const char *const family_names[7] = {
    "undefined (lines not distinct)",
    "a bundle of lines",
    "a degenerate congruence: a line field and a bundle of lines",
    "a line field",
    "two pencils of lines having one of the input lines in common",
    "two pencils of lines having in common a line through the intersection of two input lines",
    "a non-degenerate regulus, the input lines in one ruling and the transversals in the other",
};

const char *trn_line_config_string(int config)
{
    if (config < 0 || config > 6)
        return "unknown";
    return config_names[config];
}

const char *trn_transversal_family_string(int config)
{
    if (config < 0 || config > 6)
        return "unknown";
    return family_names[config];
}

static int coplanar_pairs(const trn_unit_triple *t, double tol)
{
    return (fabs(trn_geometry_bilinear(t->l[0], t->l[1])) <= tol) +
           (fabs(trn_geometry_bilinear(t->l[0], t->l[2])) <= tol) +
           (fabs(trn_geometry_bilinear(t->l[1], t->l[2])) <= tol);
}

/* max_j |T_j| of unit lines: the normalised residual of "a transversal through every x_j". */
static double minors_residual(const double *a, const double *b, const double *c)
{
    double T[4];
    trn_geometry_minors(a, b, c, T);
    return trn_max_abs(T, 4);
}

static void dual_line(const double *xi, double *dual)
{
    for (int i = 0; i < 3; ++i) {
        dual[i] = xi[i + 3];
        dual[i + 3] = xi[i];
    }
}

trn_status trn_classify_lines(const double xi1[6], const double xi2[6], const double xi3[6],
                              double tol, trn_line_config *config)
{
    if (!xi1 || !xi2 || !xi3 || !config)
        return TRN_ERR_NULL_POINTER;
    trn_unit_triple t;
    const trn_status st = trn_geometry_unit_triple(xi1, xi2, xi3, tol, &t);
    if (st != TRN_OK)
        return st;
    if (!t.distinct) {
        *config = TRN_LINES_NOT_DISTINCT;
        return TRN_OK;
    }
    const int pairs = coplanar_pairs(&t, tol);
    if (pairs < 3) {
        *config = (trn_line_config)(TRN_LINES_PAIRWISE_SKEW - pairs);
        return TRN_OK;
    }
    double d[3][6];
    for (int k = 0; k < 3; ++k)
        dual_line(t.l[k], d[k]);
    const double r_point = minors_residual(t.l[0], t.l[1], t.l[2]);
    const double r_plane = minors_residual(d[0], d[1], d[2]);
    const int concurrent = r_point <= tol, coplanar = r_plane <= tol;
    if (concurrent && coplanar)
        *config = TRN_LINES_FLAT_PENCIL;
    else if (concurrent || coplanar)
        *config = concurrent ? TRN_LINES_CONCURRENT : TRN_LINES_TRIANGLE;
    else
        *config = r_point <= r_plane ? TRN_LINES_CONCURRENT : TRN_LINES_TRIANGLE;
    return TRN_OK;
}

trn_status trn_lines_converge(const double xi1[6], const double xi2[6], const double xi3[6],
                              double tol, int *converge, double point[4])
{
    if (!xi1 || !xi2 || !xi3 || !converge)
        return TRN_ERR_NULL_POINTER;
    trn_unit_triple t;
    trn_status st = trn_geometry_unit_triple(xi1, xi2, xi3, tol, &t);
    if (st != TRN_OK)
        return st;
    if (!t.distinct)
        return TRN_ERR_DEGENERATE;
    const int meets = coplanar_pairs(&t, tol) == 3 && minors_residual(t.l[0], t.l[1], t.l[2]) <= tol;
    if (meets && point) {
        double s[4], p[4];
        st = trn_geometry_join_svd(&t, s, p);
        if (st != TRN_OK)
            return st;
        for (int i = 0; i < 4; ++i)
            point[i] = p[i];
    }
    *converge = meets;
    return TRN_OK;
}

static trn_status random_line(trn_rng *rng, double xi[6])
{
    double x[4], y[4];
    trn_rng_normal_vector(rng, x, 4);
    trn_rng_normal_vector(rng, y, 4);
    return trn_plucker(x, y, xi);
}

trn_status trn_line_config_example(int config, uint64_t seed,
                                   double xi1[6], double xi2[6], double xi3[6])
{
    if (!xi1 || !xi2 || !xi3)
        return TRN_ERR_NULL_POINTER;
    if (config < 0 || config > 6)
        return TRN_ERR_INVALID_ARGUMENT;
    trn_rng rng;
    trn_rng_seed(&rng, seed);
    double p[5][4];
    for (int k = 0; k < 5; ++k)
        trn_rng_normal_vector(&rng, p[k], 4);
    const double *A = p[0], *B = p[1], *C = p[2], *X = p[3], *Y = p[4];
    trn_status st = TRN_OK;
    switch ((trn_line_config)config) {
    case TRN_LINES_NOT_DISTINCT: {
        st = random_line(&rng, xi1);
        if (st == TRN_OK)
            st = random_line(&rng, xi2);
        const double scale = -2.5;
        for (int i = 0; i < 6 && st == TRN_OK; ++i)
            xi3[i] = scale * xi1[i];
        return st;
    }
    case TRN_LINES_CONCURRENT: /* three lines through A */
        st = trn_plucker(A, B, xi1);
        if (st == TRN_OK) st = trn_plucker(A, C, xi2);
        if (st == TRN_OK) st = trn_plucker(A, X, xi3);
        return st;
    case TRN_LINES_FLAT_PENCIL: { /* through A, in the plane of A, B, C */
        const double a = trn_rng_normal(&rng), b = trn_rng_normal(&rng);
        double D[4];
        for (int i = 0; i < 4; ++i)
            D[i] = a * B[i] + b * C[i];
        st = trn_plucker(A, B, xi1);
        if (st == TRN_OK) st = trn_plucker(A, C, xi2);
        if (st == TRN_OK) st = trn_plucker(A, D, xi3);
        return st;
    }
    case TRN_LINES_TRIANGLE:
        st = trn_plucker(A, B, xi1);
        if (st == TRN_OK) st = trn_plucker(B, C, xi2);
        if (st == TRN_OK) st = trn_plucker(C, A, xi3);
        return st;
    case TRN_LINES_TWO_PAIRS_COPLANAR: /* xi1 meets xi2 at A, xi2 meets xi3 at B */
        st = trn_plucker(X, A, xi1);
        if (st == TRN_OK) st = trn_plucker(A, B, xi2);
        if (st == TRN_OK) st = trn_plucker(B, Y, xi3);
        return st;
    case TRN_LINES_ONE_PAIR_COPLANAR: /* xi1, xi2 through A; xi3 random */
        st = trn_plucker(A, X, xi1);
        if (st == TRN_OK) st = trn_plucker(A, Y, xi2);
        if (st == TRN_OK) st = random_line(&rng, xi3);
        return st;
    case TRN_LINES_PAIRWISE_SKEW:
        st = random_line(&rng, xi1);
        if (st == TRN_OK) st = random_line(&rng, xi2);
        if (st == TRN_OK) st = random_line(&rng, xi3);
        return st;
    }
    return TRN_ERR_INVALID_ARGUMENT;
}
