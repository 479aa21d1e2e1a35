/* The linear programs of CDKS Eq. 11 solved by GLPK (optional backend). */
#include "network/internal.h"
#include "common/vec.h"
#include "trn_config.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#if TRN_HAVE_GLPK
#include <glpk.h>

int trn_net_lp_available(void)
{
    return 1;
}

struct trn_net_lp {
    glp_prob *prob;
    size_t T, R, nc;
    const int *node;
    const double *M, *m, *w;
    int *ind;    /* 1 + 4T column indices of a loop row */
    double *val; /* 1 + 4T values */
    int solved;
};

trn_net_lp *trn_net_lp_create(size_t T, size_t R, const int *node, const double *M, const double *m,
                              const double *w, size_t nc)
{
    const size_t ng = 4 * T, ncols = ng + 2 * R, nrows = R + nc, nnz = 6 * R;
    if (nrows > (size_t)INT32_MAX / 2 || ncols > (size_t)INT32_MAX / 2 || nnz > (size_t)INT32_MAX / 2)
        return NULL;
    trn_net_lp *lp = calloc(1, sizeof *lp);
    int *ia = malloc((nnz + 1) * sizeof(int)), *ja = malloc((nnz + 1) * sizeof(int));
    double *ar = malloc((nnz + 1) * sizeof(double));
    if (lp) {
        lp->ind = malloc((ng + 1) * sizeof(int));
        lp->val = malloc((ng + 1) * sizeof(double));
    }
    if (!lp || !ia || !ja || !ar || !lp->ind || !lp->val) {
        free(ia), free(ja), free(ar);
        if (lp)
            free(lp->ind), free(lp->val);
        free(lp);
        return NULL;
    }
    lp->T = T, lp->R = R, lp->nc = nc;
    lp->node = node, lp->M = M, lp->m = m, lp->w = w;
    glp_prob *p = glp_create_prob();
    lp->prob = p;
    glp_set_obj_dir(p, GLP_MIN);
    glp_add_rows(p, (int)nrows);
    glp_add_cols(p, (int)ncols);
    for (size_t c = 0; c < ng; ++c)
        glp_set_col_bnds(p, (int)c + 1, GLP_FR, 0.0, 0.0);
    for (size_t r = 0; r < R; ++r)
        for (int s = 0; s < 2; ++s) {
            const int col = (int)(ng + 2 * r + (size_t)s) + 1;
            glp_set_col_bnds(p, col, GLP_LO, 0.0, 0.0);
            glp_set_obj_coef(p, col, w[r]);
        }
    size_t k = 1;
    for (size_t r = 0; r < R; ++r) {
        const int row = (int)r + 1;
        glp_set_row_bnds(p, row, GLP_FX, m[r], m[r]);
        for (int a = 0; a < 4; ++a) {
            ia[k] = row, ja[k] = 4 * node[r] + a + 1, ar[k] = M[4 * r + (size_t)a];
            ++k;
        }
        ia[k] = row, ja[k] = (int)(ng + 2 * r) + 1, ar[k] = -1.0;
        ++k;
        ia[k] = row, ja[k] = (int)(ng + 2 * r) + 2, ar[k] = 1.0;
        ++k;
    }
    for (size_t c = 0; c < nc; ++c)
        glp_set_row_bnds(p, (int)(R + c) + 1, GLP_FR, 0.0, 0.0);
    glp_load_matrix(p, (int)(k - 1), ia, ja, ar);
    free(ia), free(ja), free(ar);
    return lp;
}

/* The first LP's starting basis: without the loop rows the LP separates into one small L1
 * fit per triplet; their optimal bases together, with the loop rows' auxiliaries basic,
 * are dual feasible for the whole LP, so the dual simplex only repairs the loop rows
 * (a cold start from GLPK's own basis took most of a second on a 52-view ring).
 * Returns 0, or -1 when a small LP fails (GLPK's own basis is used then). */
static int separable_basis(trn_net_lp *lp)
{
    glp_prob *big = lp->prob;
    const size_t ng = 4 * lp->T;
    size_t r0 = 0;
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF;
    while (r0 < lp->R) {
        const int v = lp->node[r0];
        size_t r1 = r0;
        while (r1 < lp->R && lp->node[r1] == v) /* the rows of one node are contiguous */
            ++r1;
        const int rows = (int)(r1 - r0);
        glp_prob *sub = glp_create_prob();
        glp_set_obj_dir(sub, GLP_MIN);
        glp_add_rows(sub, rows);
        glp_add_cols(sub, 4 + 2 * rows);
        for (int a = 0; a < 4; ++a)
            glp_set_col_bnds(sub, a + 1, GLP_FR, 0.0, 0.0);
        for (int r = 0; r < rows; ++r) {
            const size_t R = r0 + (size_t)r;
            int ind[7];
            double val[7];
            for (int a = 0; a < 4; ++a)
                ind[a + 1] = a + 1, val[a + 1] = lp->M[4 * R + (size_t)a];
            ind[5] = 5 + 2 * r, val[5] = -1.0;
            ind[6] = 6 + 2 * r, val[6] = 1.0;
            glp_set_row_bnds(sub, r + 1, GLP_FX, lp->m[R], lp->m[R]);
            glp_set_mat_row(sub, r + 1, 6, ind, val);
            for (int q = 0; q < 2; ++q) {
                glp_set_col_bnds(sub, 5 + 2 * r + q, GLP_LO, 0.0, 0.0);
                glp_set_obj_coef(sub, 5 + 2 * r + q, lp->w[R]);
            }
        }
        const int ok = glp_simplex(sub, &parm) == 0 && glp_get_status(sub) == GLP_OPT;
        if (ok) {
            for (int a = 0; a < 4; ++a)
                glp_set_col_stat(big, 4 * v + a + 1, glp_get_col_stat(sub, a + 1));
            for (int r = 0; r < rows; ++r) {
                const int R = (int)(r0 + (size_t)r);
                glp_set_row_stat(big, R + 1, glp_get_row_stat(sub, r + 1));
                for (int q = 0; q < 2; ++q)
                    glp_set_col_stat(big, (int)(ng + 2 * (size_t)R) + q + 1, glp_get_col_stat(sub, 5 + 2 * r + q));
            }
        }
        glp_delete_prob(sub);
        if (!ok)
            return -1;
        r0 = r1;
    }
    for (size_t c = 0; c < lp->nc; ++c)
        glp_set_row_stat(big, (int)(lp->R + c) + 1, GLP_BS);
    return 0;
}

trn_status trn_net_lp_solve(trn_net_lp *lp, const double *f, const double *G, const double *gamma_k,
                            double eps, double bound, double *gamma_out)
{
    glp_prob *p = lp->prob;
    const size_t ng = 4 * lp->T;
    for (size_t c = 0; c < ng; ++c) {
        if (bound > 0.0)
            glp_set_col_bnds(p, (int)c + 1, GLP_DB, gamma_k[c] - bound, gamma_k[c] + bound);
        else
            glp_set_col_bnds(p, (int)c + 1, GLP_FR, 0.0, 0.0);
    }
    for (size_t c = 0; c < lp->nc; ++c) {
        const double *g = G + c * ng;
        const double gn = trn_norm(g, (int)ng);
        const double inv = gn > 0.0 ? 1.0 / gn : 0.0;
        /* (G Gamma) / |G| in [(G Gamma_k - f - eps) / |G|, (G Gamma_k - f + eps) / |G|] */
        double base = -f[c];
        int k = 0;
        for (size_t j = 0; j < ng; ++j) {
            base += g[j] * gamma_k[j];
            if (g[j] != 0.0) {
                ++k;
                lp->ind[k] = (int)j + 1;
                lp->val[k] = g[j] * inv;
            }
        }
        const int row = (int)(lp->R + c) + 1;
        glp_set_mat_row(p, row, k, lp->ind, lp->val);
        if (k == 0)
            glp_set_row_bnds(p, row, GLP_FR, 0.0, 0.0);
        else
            glp_set_row_bnds(p, row, GLP_DB, (base - eps) * inv, (base + eps) * inv);
    }
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF; /* the library prints nothing (residual.h's ISA refusal aside) */
    parm.meth = GLP_DUALP;
    glp_term_out(parm.msg_lev == GLP_MSG_OFF ? GLP_OFF : GLP_ON); /* scaling and basis messages */
    if (!lp->solved) {
        glp_scale_prob(p, GLP_SF_AUTO);
        if (getenv("TRINOCULAR_LP_COLD_START") || separable_basis(lp) != 0)
            glp_adv_basis(p, 0);
    }
    int ret = glp_simplex(p, &parm);
    if (ret == GLP_EFAIL || ret == GLP_ESING || ret == GLP_ECOND) { /* a bad warm basis: start over */
        glp_adv_basis(p, 0);
        ret = glp_simplex(p, &parm);
    }
    if (ret == GLP_EFAIL || ret == GLP_ESING || ret == GLP_ECOND) { /* the slack basis, primal simplex */
        glp_std_basis(p);
        parm.meth = GLP_PRIMAL;
        ret = glp_simplex(p, &parm);
    }
    trn_status st = TRN_OK;
    if (ret != 0) {
        st = TRN_ERR_LAPACK;
    } else {
        const int status = glp_get_status(p);
        if (status == GLP_NOFEAS || status == GLP_INFEAS)
            st = TRN_ERR_DEGENERATE;
        else if (status != GLP_OPT)
            st = TRN_ERR_LAPACK;
    }
    if (st == TRN_OK) {
        lp->solved = 1;
        for (size_t c = 0; c < ng; ++c)
            gamma_out[c] = glp_get_col_prim(p, (int)c + 1);
    }
    return st;
}

void trn_net_lp_free(trn_net_lp *lp)
{
    if (!lp)
        return;
    glp_delete_prob(lp->prob);
    free(lp->ind);
    free(lp->val);
    free(lp);
}

#else

int trn_net_lp_available(void)
{
    return 0;
}

trn_net_lp *trn_net_lp_create(size_t T, size_t R, const int *node, const double *M, const double *m,
                              const double *w, size_t nc)
{
    (void)T, (void)R, (void)node, (void)M, (void)m, (void)w, (void)nc;
    return NULL;
}

trn_status trn_net_lp_solve(trn_net_lp *lp, const double *f, const double *G, const double *gamma_k,
                            double eps, double bound, double *gamma_out)
{
    (void)lp, (void)f, (void)G, (void)gamma_k, (void)eps, (void)bound, (void)gamma_out;
    return TRN_ERR_UNSUPPORTED;
}

void trn_net_lp_free(trn_net_lp *lp)
{
    (void)lp;
}

#endif
