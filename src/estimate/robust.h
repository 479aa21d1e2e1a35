/* Internal: the stages of the estimator's robust default (trn_estimate with
 * TRN_INIT_SIX_POINT_RANSAC), each in its own file:
 *   robust_score.c   the per-triplet score (first-order geometric distance, px^2), MSAC
 *                    cost, the noise estimate and the threshold that follows from it;
 *   robust_sample.c  drawing a six-triplet sample and refusing a degenerate one
 *                    (duplicated or near-collinear image points, five of six on a plane);
 *   robust_plane.c   the dominant plane (a pair of homographies) and plane-and-parallax
 *                    completion (cameras from the plane and two triplets off it);
 *   ransac.c         the sampling loop with local optimisation (trn_ransac_six_point);
 *   robust.c         re-growth (refit, re-classify, repeat), the non-robust candidate, the
 *                    consensus check and the report: trn_est_robust.
 * The refinement itself (LM on the chosen error) stays in estimate.c (trn_est_refine). */
#ifndef TRN_ESTIMATE_ROBUST_H
#define TRN_ESTIMATE_ROBUST_H

#include "trinocular/estimate.h"

#include <stddef.h>

/* chi^2 with 3 degrees of freedom (the codimension of the triplets' 3-manifold in the
 * 6 coordinates): its 0.995 quantile */
#define TRN_CHI2_3_Q995 12.838156
/* E[chi^2_3 | chi^2_3 <= its 0.995 quantile] / 3 = P(chi^2_5 <= q) / 0.995 */
#define TRN_CHI2_3_TRUNCATED 0.979956
/* chi^2 with 4 degrees of freedom (a point of a plane: 6 coordinates, 2 free): 0.995 */
#define TRN_CHI2_4_Q995 14.860259
/* the threshold never falls below this (px): noiseless data */
#define TRN_ROBUST_MIN_THRESHOLD 0.05
/* the fewest triplets a consensus may have (the linear solver's 7, and one to check it) */
#define TRN_ROBUST_MIN_INLIERS 8

/* ---- robust_score.c */

/* s[k] = the squared first-order (Sampson) geometric distance of triplet k to the
 * cameras C (pixel frame), px^2; +inf where it is undefined. Returns TRN_OK, or the
 * model's status when C gives no model. */
trn_status trn_est_sampson_sq(const double C[36], size_t n, const double *triplets, size_t stride, double *s);

/* MSAC: cost sum_k min(s_k, thr2), inliers s_k <= thr2 (mask may be NULL); returns the
 * inlier count. */
size_t trn_est_msac(size_t n, const double *s, double thr2, unsigned char *mask, double *cost);

/* The noise sigma (px) from the squared distances of the m inliers (mask) of a
 * least-squares fit with dof_removed parameters: sum(s) / (3m - dof_removed), divided by
 * the share of chi^2_3's variance that its 0.995 quantile keeps (the inliers are the
 * triplets below the threshold); -1 when 3m <= dof_removed. The mean, not the median:
 * half the variance, and 20-triplet fits did not shrink their own consensus with it. */
double trn_est_noise(size_t n, const double *s, const unsigned char *mask, int dof_removed);

/* The threshold (px) that a noise sigma gives: sqrt(chi^2_3 0.995) sigma, within
 * [TRN_ROBUST_MIN_THRESHOLD, max_threshold]. */
double trn_est_threshold(double sigma, double max_threshold);

/* The images' extent: the median distance of each image's points to their coordinate-wise
 * median, averaged over the three images (a mean is dominated by the few points a
 * synthetic slab scene sends to 1e8 px). work: n doubles. */
double trn_est_extent(size_t n, const double *triplets, size_t stride, double *work);

/* m (<= n) distinct indices of 0..n-1, increasing, uniformly at random for the seed:
 * the subsets hypotheses are scored on (an evenly strided subset aliases with data
 * ordered in a pattern: every fifth triplet wrong, stride 100, saw only wrong ones) */
void trn_est_subset(size_t n, size_t m, uint64_t seed, size_t *idx);

/* ---- robust_sample.c */

/* 1 when the six rows (stride 6) are a usable sample: in every image no two points closer
 * than min_dist, no three nearly collinear (twice the triangle's area below 1e-3 of its
 * longest side squared), and no five of them on one plane to within plane_thr px (the
 * transfers of the homography pair of four onto the fifth). */
int trn_est_sample_ok(const double sample[36], double min_dist, double plane_thr);

/* ---- robust_plane.c */

/* The homography pair (H12, H13: image 1 to 2 and 3, 3x3 row-major each) of four rows
 * (stride 6) by the projective basis; 0, or -1 when three of the points are collinear. */
int trn_est_homography4(const double *rows[4], double H[18]);

/* Squared transfer error |x2 - H12 x1|^2 + |x3 - H13 x1|^2 (px^2) of one row. */
double trn_est_plane_error(const double H[18], const double *row);

/* The dominant plane among the rows with mask[k] set: RANSAC over four-row samples (at
 * most 107: enough to find a plane of half the rows with confidence 0.999) scored on a
 * random subset of at most 1000 of them, refit by DLT on its inliers. H out; plane out (n bytes): rows of the mask within thr2 of the
 * plane. Returns how many, 0 when none found. */
size_t trn_est_dominant_plane(size_t n, const double *triplets, size_t stride, const unsigned char *mask,
                              double thr2, uint64_t seed, double H[18], unsigned char *plane);

/* The noise sigma (px) a homography pair (DLT of the rows in mask) leaves on those rows:
 * sqrt(sum e / (4m - 16)), e each row's first-order squared distance to the pair (four
 * residuals, whitened by their Jacobian in the six coordinates; 16 parameters); -1 when
 * m < 5 or no fit. */
double trn_est_plane_noise(size_t n, const double *triplets, size_t stride, const unsigned char *mask);

/* Plane-and-parallax completion: the cameras (pixel frame) with P1 = [I | 0],
 * P2 = [H12 | e2], P3 = [H13 | e3], the epipoles from the parallax of two rows a, b off
 * the plane. 0, or -1 when the rows' parallax does not fix them. */
int trn_est_plane_parallax(const double H[18], const double *a, const double *b, double C[36]);

/* ---- ransac.c: the sampling loop (trn_ransac_six_point) */

/* The sampling loop with a pool: the best model and up to keep - 1 runners-up whose
 * consensus sets differ from every better one's by more than a tenth, within
 * TRN_EST_AMBIGUOUS of the best cost (cameras: kept x 36, the best first). A near-degenerate
 * scene (points near the trifocal plane) can give a wrong model that explains most
 * triplets a little better than the sampled right ones, which only LM separates.
 * inliers: the best model's on all n. trn_ransac_six_point is keep = 1. */
#define TRN_EST_POOL 4
#define TRN_EST_AMBIGUOUS 1.5
trn_status trn_est_ransac(size_t n, const double *triplets, size_t stride, const trn_ransac_options *o, int keep,
                          double *cameras, int *kept, unsigned char *inliers, trn_ransac_report *report);

/* 1 when the options are in their documented ranges */
int trn_ransac_options_ok(const trn_ransac_options *o);

/* ---- robust.c */

/* The robust default: sampling with a pool of starts (trn_est_ransac), the dominant-plane
 * check with plane-and-parallax completion, the non-robust (linear on all) candidate,
 * re-growth of every candidate, the choice (least MSAC cost over all triplets at the
 * largest of their thresholds), the consensus check. refine(user, slot, quick, mask, start, out):
 * the caller's refinement of the triplets selected by mask (n bytes) from start (pixel
 * cameras), its cameras in out (quick 1: a candidate's refit, which may skip what only
 * the final fit needs, such as the estimator's fallback to bundle adjustment; 2: one on a
 * random subset of its inliers, which may also stop LM early; 0: the final fit); each candidate has its own slot (< TRN_EST_SLOTS) so that
 * the caller keeps each one's last fit. Writes the winner's refined cameras, its inlier
 * mask (the triplets of its last fit, which its cameras classify as inliers unless the
 * rounds ran out) and its slot; report: everything trn_ransac_report records. On an error
 * status none of these is written. */
#define TRN_EST_SLOTS (TRN_EST_POOL + 4)
typedef trn_status (*trn_est_refine_fn)(void *user, int slot, int quick, const unsigned char *mask,
                                        const double start[36], double out[36]);
trn_status trn_est_robust(const double *triplets, size_t n, size_t stride, const trn_ransac_options *o,
                          trn_est_refine_fn refine, void *user, double cameras[36], unsigned char *mask,
                          int *slot, trn_ransac_report *report);

#endif
