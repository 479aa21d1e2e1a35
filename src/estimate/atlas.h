/* Internal: MINIMAL's atlas of normal forms (atlas.c), for the estimator and for the
 * benchmark's Ceres peer of the same problem.
 *
 * The normal form of PHT Prop. 7 / 8 fixes one column of each Pi_j, i.e. one basis point
 * of each image; in the normalised image frame the 27 column charts were all poorly
 * conditioned on ordinary scenes, and LM in them crawled (docs/estimate.md). A chart of the
 * atlas is, per image, a Euclidean motion T_j of the normalised image (data u -> T_j u,
 * model Pi_j -> Pi_j T_j^-1: every point-line distance is unchanged) and a column chart of
 * trn_model_normal_form in those frames: the basis points become any origin and any pair of
 * orthogonal directions. */
#ifndef TRN_ESTIMATE_ATLAS_H
#define TRN_ESTIMATE_ATLAS_H

#include "trinocular/model.h"

#include <stddef.h>

typedef struct trn_est_atlas_chart {
    double T[3][9]; /* per image, row-major 3 x 3: [R t; 0 0 1] */
    int chart[3];   /* the column chart in those frames */
} trn_est_atlas_chart;

/* Frames tried per search (the first: the normalised frame itself). */
#define TRN_EST_ATLAS_FRAMES 64

/* The chart of best quality (trn_model_chart_quality) at the model m (normalised frame)
 * among TRN_EST_ATLAS_FRAMES frame triples (a fixed pseudo-random sequence). Without
 * keep_x0: rotations in [0, pi/2) (the column charts cover the rest), origins in [-1, 1]^2
 * (where the normalised data lie), each with its best column chart. With keep_x0 (non-
 * collinear models; ignored for collinear ones) only charts whose normal form keeps x0
 * where m has it: the chart point of camera 1 on the plane x2 = 0 of m's frame (pi_21 = 0
 * at the chart column), camera 2's on x3 = 0 (pi_32 = 0), camera 3's on x1 = 0
 * (pi_13 = 0), so that the Q of Eq. 33 is diagonal; per image a line of image points: the
 * frame's origin on it (column 2) or its axis along it (column 0). The normal form, in the
 * chart's frames, in *nf. Returns the quality, -1 when no chart has a normal form. */
double trn_est_atlas_best(const trn_model *m, int keep_x0, trn_est_atlas_chart *best, trn_model *nf);

/* Triplets t (n, stride 6, normalised frame) in the frames of chart c: tc (stride 6). */
void trn_est_atlas_data(const trn_est_atlas_chart *c, size_t n, const double *t, double *tc);

/* A model of chart c's frames back in the normalised frame: Pi_j <- Pi_j T_j. */
void trn_est_atlas_unframe(const trn_est_atlas_chart *c, trn_model *m);

#endif
