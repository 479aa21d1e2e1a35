/* The public ABI as data (trinocular/abi.h): every public enum constant and the layout of
 * every public struct, from the compiler (offsetof, sizeof), so that a binding (the Python
 * package) takes them from the library instead of re-typing them. tests/python/test_abi.py
 * checks these tables against the headers. The one file that includes every public header:
 * it sits above every layer and calls none. */
#include "trinocular.h"

#include <stddef.h>
#include <string.h>

typedef struct abi_enum {
    const char *name;
    int value;
} abi_enum;

#define E(c) {#c, (int)(c)}
static const abi_enum enums[] = {
    E(TRN_OK),
    E(TRN_ERR_NULL_POINTER),
    E(TRN_ERR_INVALID_ARGUMENT),
    E(TRN_ERR_BAD_STRIDE),
    E(TRN_ERR_NONFINITE),
    E(TRN_ERR_ZERO_VECTOR),
    E(TRN_ERR_NOT_A_LINE),
    E(TRN_ERR_DEGENERATE),
    E(TRN_ERR_RANGE),
    E(TRN_ERR_LAPACK),
    E(TRN_ERR_UNSUPPORTED),
    E(TRN_ERR_TOO_FEW_POINTS),
    E(TRN_ERR_NO_MEMORY),
    E(TRN_ERR_NO_CONSENSUS),
    E(TRN_ERR_DISCONNECTED),
    E(TRN_CANDIDATE_SAMPLED),
    E(TRN_CANDIDATE_PLANE_PARALLAX),
    E(TRN_CANDIDATE_LINEAR),
    E(TRN_INIT_SIX_POINT_RANSAC),
    E(TRN_INIT_LINEAR),
    E(TRN_INIT_GIVEN),
    E(TRN_PINHOLES_AUTO),
    E(TRN_PINHOLES_NONCOLLINEAR),
    E(TRN_PINHOLES_COLLINEAR),
    E(TRN_X0_CENTRE),
    E(TRN_X0_INFINITY),
    E(TRN_X0_MATCHED),
    E(TRN_X0_MOTION_AUTO),
    E(TRN_X0_HELD),
    E(TRN_X0_FREE),
    E(TRN_ERROR_GEOMETRIC),
    E(TRN_LINES_NOT_DISTINCT),
    E(TRN_LINES_CONCURRENT),
    E(TRN_LINES_FLAT_PENCIL),
    E(TRN_LINES_TRIANGLE),
    E(TRN_LINES_TWO_PAIRS_COPLANAR),
    E(TRN_LINES_ONE_PAIR_COPLANAR),
    E(TRN_LINES_PAIRWISE_SKEW),
    E(TRN_LM_CONVERGED_FUNCTION),
    E(TRN_LM_CONVERGED_GRADIENT),
    E(TRN_LM_CONVERGED_PARAMETER),
    E(TRN_LM_MAX_ITERATIONS),
    E(TRN_LM_NUMERICAL_FAILURE),
    E(TRN_LM_ABORTED),
    E(TRN_CONVERGENT),
    E(TRN_NOT_CONVERGENT_EPIPOLAR),
    E(TRN_NOT_CONVERGENT_TRIFOCAL_PLANE),
    E(TRN_NOT_CONVERGENT_BASELINE_PLANE),
    E(TRN_PARAMS_FULL),
    E(TRN_PARAMS_MINIMAL),
    E(TRN_NETWORK_NONE),
    E(TRN_NETWORK_LP),
    E(TRN_NETWORK_ALTERNATING),
    E(TRN_REGISTRATION_SVD),
    E(TRN_REGISTRATION_CHAIN),
    E(TRN_ERROR_TRI_EPI),
    E(TRN_ERROR_EPI),
    E(TRN_ERROR_SAMPSON),
    E(TRN_LOSS_NONE),
    E(TRN_LOSS_HUBER),
    E(TRN_LOSS_CAUCHY),
};
#undef E

typedef struct abi_field {
    const char *name;
    size_t offset, size;
} abi_field;

#define F(s, f) {#f, offsetof(s, f), sizeof(((s *)0)->f)}
static const abi_field fields_trn_estimate_options[] = {
    F(trn_estimate_options, error),
    F(trn_estimate_options, params),
    F(trn_estimate_options, pinholes),
    F(trn_estimate_options, x0),
    F(trn_estimate_options, init),
    F(trn_estimate_options, cameras),
    F(trn_estimate_options, loss),
    F(trn_estimate_options, loss_scale),
    F(trn_estimate_options, ransac),
    F(trn_estimate_options, lm),
    F(trn_estimate_options, x0_motion),
};
static const abi_field fields_trn_estimate_result[] = {
    F(trn_estimate_result, inliers),
    F(trn_estimate_result, inlier_count),
    F(trn_estimate_result, cameras),
    F(trn_estimate_result, initial_cameras),
    F(trn_estimate_result, model),
    F(trn_estimate_result, collinear),
    F(trn_estimate_result, table_count),
    F(trn_estimate_result, table),
    F(trn_estimate_result, initial_table),
    F(trn_estimate_result, initial_rms),
    F(trn_estimate_result, final_rms),
    F(trn_estimate_result, report),
    F(trn_estimate_result, ransac),
    F(trn_estimate_result, scale),
    F(trn_estimate_result, first_order_mismatch),
    F(trn_estimate_result, ba_fallback),
    F(trn_estimate_result, charts),
    F(trn_estimate_result, status),
};
static const abi_field fields_trn_fundamental_options[] = {
    F(trn_fundamental_options, threshold),
    F(trn_fundamental_options, confidence),
    F(trn_fundamental_options, max_iterations),
    F(trn_fundamental_options, refine),
    F(trn_fundamental_options, seed),
};
static const abi_field fields_trn_lm_options[] = {
    F(trn_lm_options, max_iterations),
    F(trn_lm_options, function_tolerance),
    F(trn_lm_options, gradient_tolerance),
    F(trn_lm_options, parameter_tolerance),
    F(trn_lm_options, initial_damping),
    F(trn_lm_options, diagonal_scaling),
    F(trn_lm_options, min_diagonal),
    F(trn_lm_options, max_diagonal),
};
static const abi_field fields_trn_lm_problem[] = {
    F(trn_lm_problem, n_params),
    F(trn_lm_problem, n_residuals),
    F(trn_lm_problem, evaluate),
    F(trn_lm_problem, fused),
    F(trn_lm_problem, iteration),
    F(trn_lm_problem, user),
    F(trn_lm_problem, plus),
    F(trn_lm_problem, n_ambient),
    F(trn_lm_problem, solve),
};
static const abi_field fields_trn_lm_report[] = {
    F(trn_lm_report, initial_cost),
    F(trn_lm_report, final_cost),
    F(trn_lm_report, iterations),
    F(trn_lm_report, accepted_steps),
    F(trn_lm_report, evaluations),
    F(trn_lm_report, jacobian_evaluations),
    F(trn_lm_report, gradient_max_norm),
    F(trn_lm_report, final_damping),
    F(trn_lm_report, eigen_fallbacks),
    F(trn_lm_report, termination),
};
static const abi_field fields_trn_loop_alternating_options[] = {
    F(trn_loop_alternating_options, K),
    F(trn_loop_alternating_options, max_iterations),
};
static const abi_field fields_trn_loop_alternating_report[] = {
    F(trn_loop_alternating_report, iterations),
    F(trn_loop_alternating_report, converged),
    F(trn_loop_alternating_report, error_initial),
    F(trn_loop_alternating_report, error_final),
    F(trn_loop_alternating_report, closure_initial),
    F(trn_loop_alternating_report, closure_final),
    F(trn_loop_alternating_report, seconds),
};
static const abi_field fields_trn_model[] = {
    F(trn_model, pi),
    F(trn_model, H),
    F(trn_model, collinear),
};
static const abi_field fields_trn_model_options[] = {
    F(trn_model_options, collinear_tol),
    F(trn_model_options, collinear),
    F(trn_model_options, x0),
    F(trn_model_options, x3),
};
static const abi_field fields_trn_network_ba_report[] = {
    F(trn_network_ba_report, rmse_initial),
    F(trn_network_ba_report, rmse_final),
    F(trn_network_ba_report, iterations),
    F(trn_network_ba_report, observations),
    F(trn_network_ba_report, termination),
    F(trn_network_ba_report, sparse),
    F(trn_network_ba_report, points),
};
static const abi_field fields_trn_network_options[] = {
    F(trn_network_options, approach),
    F(trn_network_options, closed),
    F(trn_network_options, max_correspondences),
    F(trn_network_options, lp_epsilon),
    F(trn_network_options, lp_max_iterations),
    F(trn_network_options, lp_step_bound),
    F(trn_network_options, weighted),
    F(trn_network_options, final_ba),
    F(trn_network_options, fundamental_threshold),
    F(trn_network_options, registration),
    F(trn_network_options, alt_k),
    F(trn_network_options, alt_max_iterations),
    F(trn_network_options, gamma_ransac_threshold),
    F(trn_network_options, outlier_threshold),
    F(trn_network_options, segment_views),
    F(trn_network_options, segment_threshold),
    F(trn_network_options, threads),
};
static const abi_field fields_trn_network_report[] = {
    F(trn_network_report, triplets),
    F(trn_network_report, loops),
    F(trn_network_report, closure_initial),
    F(trn_network_report, closure_final),
    F(trn_network_report, lp_iterations),
    F(trn_network_report, alt_iterations),
    F(trn_network_report, alt_converged),
    F(trn_network_report, lp_epsilon),
    F(trn_network_report, algebraic_initial),
    F(trn_network_report, algebraic_final),
    F(trn_network_report, rmse),
    F(trn_network_report, rmse_ba),
    F(trn_network_report, ba_iterations),
    F(trn_network_report, loops_registered),
    F(trn_network_report, outliers),
    F(trn_network_report, components_calibrated),
    F(trn_network_report, seconds_fundamental),
    F(trn_network_report, seconds_gamma),
    F(trn_network_report, seconds_loop),
    F(trn_network_report, seconds_registration),
    F(trn_network_report, seconds_ba),
    F(trn_network_report, ring_open),
    F(trn_network_report, weak_triplets),
    F(trn_network_report, first_weak_triplet),
    F(trn_network_report, weakest_tracks),
    F(trn_network_report, chain_first),
    F(trn_network_report, chain_views),
    F(trn_network_report, rejected_share),
    F(trn_network_report, inconsistent_views),
    F(trn_network_report, worst_view),
    F(trn_network_report, worst_view_rejected),
    F(trn_network_report, segments),
    F(trn_network_report, segments_failed),
    F(trn_network_report, segment_ba_iterations),
    F(trn_network_report, seconds_segments),
    F(trn_network_report, segment_stride),
    F(trn_network_report, adjusted_first),
    F(trn_network_report, ring_order),
};
static const abi_field fields_trn_normal_options[] = {
    F(trn_normal_options, error),
    F(trn_normal_options, params),
    F(trn_normal_options, chart),
    F(trn_normal_options, loss),
    F(trn_normal_options, loss_scale),
    F(trn_normal_options, sampson_subset),
    F(trn_normal_options, sampson_hysteresis),
};
static const abi_field fields_trn_ransac_options[] = {
    F(trn_ransac_options, threshold),
    F(trn_ransac_options, confidence),
    F(trn_ransac_options, max_iterations),
    F(trn_ransac_options, seed),
    F(trn_ransac_options, max_threshold),
    F(trn_ransac_options, min_inlier_ratio),
};
static const abi_field fields_trn_ransac_report[] = {
    F(trn_ransac_report, iterations),
    F(trn_ransac_report, models),
    F(trn_ransac_report, degenerate),
    F(trn_ransac_report, local_optimisations),
    F(trn_ransac_report, inliers),
    F(trn_ransac_report, sampled_inliers),
    F(trn_ransac_report, threshold),
    F(trn_ransac_report, noise),
    F(trn_ransac_report, regrowth_rounds),
    F(trn_ransac_report, plane_inliers),
    F(trn_ransac_report, plane_parallax_samples),
    F(trn_ransac_report, candidates),
    F(trn_ransac_report, winner),
};
static const abi_field fields_trn_ring_scene_options[] = {
    F(trn_ring_scene_options, radius),
    F(trn_ring_scene_options, height),
    F(trn_ring_scene_options, focal),
    F(trn_ring_scene_options, width),
    F(trn_ring_scene_options, height_px),
    F(trn_ring_scene_options, noise),
    F(trn_ring_scene_options, min_length),
    F(trn_ring_scene_options, max_length),
    F(trn_ring_scene_options, closed),
    F(trn_ring_scene_options, outliers),
};
static const abi_field fields_trn_scene_options[] = {
    F(trn_scene_options, collinear),
    F(trn_scene_options, focal),
    F(trn_scene_options, width),
    F(trn_scene_options, height),
    F(trn_scene_options, distance),
    F(trn_scene_options, baseline),
    F(trn_scene_options, radius),
    F(trn_scene_options, slab),
    F(trn_scene_options, noise),
};
static const abi_field fields_trn_triplet_graph_options[] = {
    F(trn_triplet_graph_options, min_pair_tracks),
    F(trn_triplet_graph_options, min_pair_inliers),
    F(trn_triplet_graph_options, min_triplet_tracks),
    F(trn_triplet_graph_options, noise),
    F(trn_triplet_graph_options, registration_loops),
    F(trn_triplet_graph_options, gamma_ransac_threshold),
    F(trn_triplet_graph_options, outlier_threshold),
    F(trn_triplet_graph_options, fundamental),
    F(trn_triplet_graph_options, strong_triplet_tracks),
    F(trn_triplet_graph_options, cluster_views),
    F(trn_triplet_graph_options, cluster_threshold),
    F(trn_triplet_graph_options, threads),
    F(trn_triplet_graph_options, ring_order),
};
static const abi_field fields_trn_graph_clusters[] = {
    F(trn_graph_clusters, count),
    F(trn_graph_clusters, first),
    F(trn_graph_clusters, views),
    F(trn_graph_clusters, inner),
};
#undef F

typedef struct abi_struct {
    const char *name;
    size_t size, count;
    const abi_field *fields;
} abi_struct;

#define S(s) {#s, sizeof(s), sizeof fields_##s / sizeof fields_##s[0], fields_##s}
static const abi_struct structs[] = {
    S(trn_estimate_options),
    S(trn_estimate_result),
    S(trn_fundamental_options),
    S(trn_graph_clusters),
    S(trn_lm_options),
    S(trn_lm_problem),
    S(trn_lm_report),
    S(trn_loop_alternating_options),
    S(trn_loop_alternating_report),
    S(trn_model),
    S(trn_model_options),
    S(trn_network_ba_report),
    S(trn_network_options),
    S(trn_network_report),
    S(trn_normal_options),
    S(trn_ransac_options),
    S(trn_ransac_report),
    S(trn_ring_scene_options),
    S(trn_scene_options),
    S(trn_triplet_graph_options),
};
#undef S

trn_status trn_abi_enum(const char *name, int *value)
{
    if (!name || !value)
        return TRN_ERR_NULL_POINTER;
    for (size_t i = 0; i < sizeof enums / sizeof enums[0]; ++i)
        if (strcmp(enums[i].name, name) == 0) {
            *value = enums[i].value;
            return TRN_OK;
        }
    return TRN_ERR_INVALID_ARGUMENT;
}

static const abi_struct *find_struct(const char *name)
{
    for (size_t i = 0; i < sizeof structs / sizeof structs[0]; ++i)
        if (strcmp(structs[i].name, name) == 0)
            return &structs[i];
    return NULL;
}

trn_status trn_abi_struct(const char *name, size_t *size, size_t *fields)
{
    if (!name || !size)
        return TRN_ERR_NULL_POINTER;
    const abi_struct *s = find_struct(name);
    if (!s)
        return TRN_ERR_INVALID_ARGUMENT;
    *size = s->size;
    if (fields)
        *fields = s->count;
    return TRN_OK;
}

trn_status trn_abi_field(const char *name, size_t k, const char **field, size_t *offset, size_t *size)
{
    if (!name || !field || !offset || !size)
        return TRN_ERR_NULL_POINTER;
    const abi_struct *s = find_struct(name);
    if (!s || k >= s->count)
        return TRN_ERR_INVALID_ARGUMENT;
    *field = s->fields[k].name, *offset = s->fields[k].offset, *size = s->fields[k].size;
    return TRN_OK;
}
