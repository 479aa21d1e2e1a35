/* Internal helpers of the model layer. */
#ifndef TRN_MODEL_INTERNAL_H
#define TRN_MODEL_INTERNAL_H

#include "trinocular/model.h"

/* Row i (1..4) of Pi_j (j = 1..3): pi_ij, 3 doubles. */
static inline const double *trn_model_row(const trn_model *m, int i, int j)
{
    return &m->pi[j - 1][3 * (i - 1)];
}

/* The pinhole of camera j (1..3) in the model frame. */
void trn_model_pinhole(const trn_model *m, int j, double c[4]);

/* omega3 = pi23 - pi13 (collinear models). */
void trn_model_omega3(const trn_model *m, double w[3]);

/* Zero the rows no constraint uses (row j of Pi_j; collinear camera 3: pi13 = 0, pi23 = omega3). */
void trn_model_canonicalize(trn_model *m);

/* Finite entries everywhere (pi and H). */
int trn_model_finite(const trn_model *m);

/* For searches over many models (estimate/atlas.c), without building the normal forms
 * that cannot beat the best so far:
 * - trn_model_normal_form_above: the chart's quality (trn_model_chart_quality) and, when
 *   it can exceed floor, its normal form in *nf (valid when the quality returned is at
 *   least TRN_CHART_MIN_QUALITY); a returned value <= floor says no more than that;
 * - trn_model_best_chart_above: trn_model_best_chart among the charts of quality above
 *   floor: the best quality, its chart and (nf may be NULL) its normal form, or floor
 *   (chart and nf untouched) when none is above. */
double trn_model_normal_form_above(const trn_model *m, const int chart[3], double floor, trn_model *nf);
double trn_model_best_chart_above(const trn_model *m, double floor, int chart[3], trn_model *nf);

#endif
