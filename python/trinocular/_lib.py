"""Loading libtrinocular and declaring its C signatures (ctypes).

Search order (the first that exists wins):

1. the path in the environment variable ``TRINOCULAR_LIB`` (an error if it does
   not load: an explicit choice is never silently replaced);
2. a ``libtrinocular`` shared library next to this package's files;
3. the CMake build tree of a source checkout: ``<checkout>/build*/lib``;
4. the system's library path (``ctypes.util.find_library("trinocular")``).
"""
from __future__ import annotations

import ctypes
import math
import ctypes.util
import os
import re
import sys
from pathlib import Path

import numpy as np
from numpy.ctypeslib import ndpointer

__all__ = ["lib", "library_path", "Error", "InputError", "DegenerateError", "NumericalError", "UnsupportedError",
           "OutOfMemoryError", "error_class", "check", "int_arg", "seed_arg", "positive_arg"]

_SUFFIXES = {"darwin": ".dylib", "win32": ".dll"}
_SUFFIX = _SUFFIXES.get(sys.platform, ".so")


class Error(ValueError):
    """A trinocular call failed.

    ``status`` is the C library's ``trn_status`` code (``None`` for an error found
    by the Python layer before calling C, such as a wrong shape); ``str(err)``
    carries ``trn_status_string()``.
    """

    def __init__(self, message: str, status: int | None = None):
        super().__init__(message)
        self.status = status


class InputError(Error):
    """Bad input: a wrong shape, dtype or range found in Python (``status`` None), or the C
    library's NULL_POINTER, INVALID_ARGUMENT, BAD_STRIDE, NONFINITE, ZERO_VECTOR, NOT_A_LINE,
    TOO_FEW_POINTS."""


class DegenerateError(Error):
    """Valid input the method cannot use: DEGENERATE, NO_CONSENSUS, DISCONNECTED."""


class NumericalError(Error):
    """A computation failed: RANGE (overflow / underflow), LAPACK."""


class UnsupportedError(Error):
    """Not in this build or on this machine: UNSUPPORTED (an ISA, a backend)."""


class OutOfMemoryError(Error, MemoryError):
    """An allocation failed: NO_MEMORY (also a MemoryError)."""


# the Error subclass of each status, by its C name (the values come from the library: enum())
_FAMILY_NAMES = {"NULL_POINTER": InputError, "INVALID_ARGUMENT": InputError, "BAD_STRIDE": InputError,
                 "NONFINITE": InputError, "ZERO_VECTOR": InputError, "NOT_A_LINE": InputError,
                 "DEGENERATE": DegenerateError, "RANGE": NumericalError, "LAPACK": NumericalError,
                 "UNSUPPORTED": UnsupportedError, "TOO_FEW_POINTS": InputError, "NO_MEMORY": OutOfMemoryError,
                 "NO_CONSENSUS": DegenerateError, "DISCONNECTED": DegenerateError}
_FAMILY: dict = {}


INT_MAX = 2**31 - 1
U64_MAX = 2**64 - 1


def int_arg(value, name: str, lo: int = 0, hi: int = INT_MAX) -> int:
    """``value`` as an int in [lo, hi] for a C int (or uint64_t) argument: bools, non-integral
    numbers and out-of-range values are refused (ctypes would wrap them silently)."""
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be an integer, got the bool {value!r}")
    try:
        v = int(value)
        integral = v == value
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be an integer, got {value!r}") from None
    if not integral:
        raise InputError(f"{name} must be an integer, got {value!r}")
    if not lo <= v <= hi:
        raise InputError(f"{name} must be in [{lo}, {hi}], got {v}")
    return v


def seed_arg(value, name: str = "seed") -> int:
    """A uint64_t seed: an integer in [0, 2**64)."""
    return int_arg(value, name, 0, U64_MAX)


def positive_arg(value, name: str) -> float:
    """A finite number > 0 (a scale, a threshold)."""
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"{name} must be a number, got the bool {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} must be finite and > 0, got {value!r}")
    return v


def error_class(status):
    """The :class:`Error` subclass of a ``trn_status`` family (Error itself for an unknown code)."""
    return _FAMILY.get(status, Error)


def _candidates():
    here = Path(__file__).resolve().parent
    yield from sorted(here.glob(f"libtrinocular*{_SUFFIX}*"))
    checkout = here.parent.parent
    for build in sorted(checkout.glob("build*")):
        yield from sorted((build / "lib").glob(f"libtrinocular{_SUFFIX}*"))
    system = ctypes.util.find_library("trinocular")
    if system:
        yield system


def _load():
    env = os.environ.get("TRINOCULAR_LIB")
    if env:
        try:
            return ctypes.CDLL(env), env
        except OSError as exc:
            raise ImportError(f"TRINOCULAR_LIB={env!r} could not be loaded: {exc}") from exc
    tried = []
    for cand in _candidates():
        try:
            return ctypes.CDLL(str(cand)), str(cand)
        except OSError as exc:
            tried.append(f"{cand}: {exc}")
    raise ImportError(
        "libtrinocular not found: build it (see README.md) or set TRINOCULAR_LIB to its path"
        + ("; tried " + "; ".join(tried) if tried else "")
    )


lib, library_path = _load()

_d = ctypes.c_double
_i = ctypes.c_int
_sz = ctypes.c_size_t
_ip = ctypes.POINTER(ctypes.c_int)
_dp = ctypes.POINTER(ctypes.c_double)


def _arr(n: int | None = None):
    """A C-contiguous, aligned float64 array argument, of n elements when n is given (an
    unaligned one is refused here, never read by C: the functions copy theirs aligned first)."""
    if n is None:
        return ndpointer(dtype=np.float64, flags="C_CONTIGUOUS,ALIGNED")
    return ndpointer(dtype=np.float64, shape=(n,), flags="C_CONTIGUOUS,ALIGNED")


declared: dict = {}
"""Every C function this binding declares, by name (tests compare them with include/)."""


def _declare(name, restype, *argtypes):
    fn = getattr(lib, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    declared[name] = fn
    return fn


_declare("trn_status_string", ctypes.c_char_p, _i)
_declare("trn_version_string", ctypes.c_char_p)
_declare("trn_version_number", ctypes.c_uint)

# The C API these bindings are written for: the same major and minor version (the argument
# orders of 0.2 differ from 0.1's, which ctypes cannot see; a struct layout that differs is
# caught below by abi_mismatches).
API_VERSION = (0, 2)
if divmod(lib.trn_version_number() // 100, 100) != API_VERSION:
    raise ImportError(f"{library_path} is libtrinocular {lib.trn_version_string().decode()}; this package binds "
                      f"{API_VERSION[0]}.{API_VERSION[1]}.x (rebuild one or the other)")
_declare("trn_build_features", ctypes.c_char_p)
_declare("trn_default_tolerance", _d)
_declare("trn_line_config_string", ctypes.c_char_p, _i)
_declare("trn_transversal_family_string", ctypes.c_char_p, _i)
_declare("trn_plucker", _i, _arr(4), _arr(4), _arr(6))
_declare("trn_bilinear", _i, _arr(6), _arr(6), _dp)
_declare("trn_is_line", _i, _arr(6), _d, _ip)
_declare("trn_lines_coplanar", _i, _arr(6), _arr(6), _d, _ip)
_declare("trn_join_matrix", _i, _arr(6), _arr(16))
_declare("trn_plane_through_line_point", _i, _arr(6), _arr(4), _arr(4))
_declare("trn_point_on_line", _i, _arr(6), _arr(4), _d, _ip)
_declare("trn_ray", _i, _arr(4), _arr(12), _arr(3), _arr(6))
_declare("trn_line_minors", _i, _arr(6), _arr(6), _arr(6), _arr(4))
_declare("trn_line_minors_batch", _i, _sz, _arr(), _sz, _arr(), _sz, _arr(), _sz, _arr(), _sz)
_declare("trn_classify_lines", _i, _arr(6), _arr(6), _arr(6), _d, _ip)
_declare("trn_lines_converge", _i, _arr(6), _arr(6), _arr(6), _d, _ip, _arr(4))
_declare("trn_line_config_example", _i, _i, ctypes.c_uint64, _arr(6), _arr(6), _arr(6))
_declare("trn_join_system_converges", _i, _arr(6), _arr(6), _arr(6), _d, _ip, _arr(4), _dp)
_declare("trn_reduced_minor", _i, _arr(6), _arr(6), _arr(6), _i, _i, _i, _i, _dp)
_declare("trn_reduced_minors_converge", _i, _arr(6), _arr(6), _arr(6), _i, _i, _d, _ip, _ip)
_declare("trn_fundamental_quadrics", _i, _arr(4), _arr(4), _arr(4), _arr(18))
_declare("trn_ambiguous_ray_triples", _i, _arr(4), _arr(4), _arr(4), _sz, ctypes.c_uint64, _arr())


class Model(ctypes.Structure):
    """Mirror of the C struct trn_model (trinocular/model.h)."""

    _fields_ = [("pi", ctypes.c_double * 36), ("H", ctypes.c_double * 16), ("collinear", ctypes.c_int)]


class ModelOptions(ctypes.Structure):
    """Mirror of the C struct trn_model_options."""

    _fields_ = [
        ("collinear_tol", ctypes.c_double),
        ("collinear", ctypes.c_int),
        ("x0", ctypes.POINTER(ctypes.c_double)),
        ("x3", ctypes.POINTER(ctypes.c_double)),
    ]


_mp = ctypes.POINTER(Model)
_i3 = ctypes.c_int * 3
_i3p = ctypes.POINTER(ctypes.c_int)
_declare("trn_model_options_init", None, ctypes.POINTER(ModelOptions))
_declare("trn_model_from_cameras", _i, _arr(36), ctypes.POINTER(ModelOptions), _mp)
_declare("trn_model_cameras", _i, _mp, _arr(36))
_declare("trn_model_x0", _i, _mp, _arr(4), _arr(4))
_declare("trn_model_fundamental", _i, _mp, _i, _i, _arr(9))
_declare("trn_model_epipolar_line", _i, _mp, _i, _i, _arr(3), _arr(3))
_declare("trn_model_trinocular_lines", _i, _mp, _arr(9), _arr(), _ip)
_declare("trn_point_line_distance", _i, _arr(3), _arr(3), _dp)
_declare("trn_model_trinocular_count", _i, _mp)
_declare("trn_model_distances", _i, _mp, _sz, _arr(), _sz, _dp, _sz, _dp, _sz)
_declare("trn_convergence_string", ctypes.c_char_p, _i)
_declare("trn_model_converges", _i, _mp, _arr(9), _d, _ip)
_declare("trn_param_count", _i, _i, _i)
_declare("trn_param_map", _i, _i, _i, _i3p, ctypes.POINTER(ctypes.c_int))
_declare("trn_model_chart_quality", _i, _mp, _i3p, _dp)
_declare("trn_model_best_chart", _i, _mp, _i3p, _dp)
_declare("trn_model_general_configuration", _i, _mp, _d, _ip, _dp)
_declare("trn_model_normal_form", _i, _mp, _i3p, _mp)
_declare("trn_model_to_params", _i, _mp, _i, _i3p, _arr())
_declare("trn_model_from_params", _i, _i, _i, _i3p, _arr(), _dp, _mp)


class SceneOptions(ctypes.Structure):
    """Mirror of the C struct trn_scene_options."""

    _fields_ = [
        ("collinear", ctypes.c_int),
        ("focal", ctypes.c_double),
        ("width", ctypes.c_double),
        ("height", ctypes.c_double),
        ("distance", ctypes.c_double),
        ("baseline", ctypes.c_double),
        ("radius", ctypes.c_double),
        ("slab", ctypes.c_double),
        ("noise", ctypes.c_double),
    ]


_declare("trn_scene_options_init", None, ctypes.POINTER(SceneOptions))
_declare("trn_scene_generate", _i, ctypes.POINTER(SceneOptions), ctypes.c_uint64, _sz, _arr(36), _arr(), _arr())


class NormalOptions(ctypes.Structure):
    """Mirror of the C struct trn_normal_options."""

    _fields_ = [
        ("error", ctypes.c_int),
        ("params", ctypes.c_int),
        ("chart", ctypes.c_int * 3),
        ("loss", ctypes.c_int),
        ("loss_scale", ctypes.c_double),
        ("sampson_subset", ctypes.c_void_p),
        ("sampson_hysteresis", ctypes.c_double),
    ]


_f32 = ndpointer(dtype=np.float32, flags="C_CONTIGUOUS")
_declare("trn_residual_count", _i, _mp, _i)
_declare("trn_residuals", _i, _mp, _i, _sz, _arr(), _sz, _arr(), _sz)
_declare("trn_residuals_soa", _i, _mp, _i, _sz, _arr(), _sz, _arr(), _sz)
_declare("trn_sampson_correct", _i, _mp, _sz, _arr(), _sz, _arr(), _sz)
_declare("trn_triplets_to_soa", _i, _sz, _arr(), _sz, _arr(), _sz)
_declare("trn_residuals_jacobian", _i, _mp, _i, _i, _i3p, _sz, _arr(), _sz, _arr(), _arr())
_declare("trn_normal_options_init", None, ctypes.POINTER(NormalOptions))
_declare("trn_normal_equations", _i, _mp, _sz, _arr(), _sz, ctypes.POINTER(NormalOptions), _dp, _arr(), _arr())
_declare("trn_normal_cost", _i, _mp, _sz, _arr(), _sz, ctypes.POINTER(NormalOptions), _dp)
_declare("trn_residuals_f32", _i, _mp, _i, _sz, _f32, _sz, _f32, _sz)
_declare("trn_kernel_isa", ctypes.c_char_p)
_declare("trn_kernel_isa_list", ctypes.c_char_p)
_declare("trn_kernel_isa_available", _i, ctypes.c_char_p)
_declare("trn_kernel_isa_error", ctypes.c_char_p)
_declare("trn_kernel_force_isa", _i, ctypes.c_char_p)


class LMOptions(ctypes.Structure):
    """Mirror of the C struct trn_lm_options."""

    _fields_ = [
        ("max_iterations", ctypes.c_int),
        ("function_tolerance", ctypes.c_double),
        ("gradient_tolerance", ctypes.c_double),
        ("parameter_tolerance", ctypes.c_double),
        ("initial_damping", ctypes.c_double),
        ("diagonal_scaling", ctypes.c_int),
        ("min_diagonal", ctypes.c_double),
        ("max_diagonal", ctypes.c_double),
    ]


class LMReport(ctypes.Structure):
    """Mirror of the C struct trn_lm_report."""

    _fields_ = [
        ("initial_cost", ctypes.c_double),
        ("final_cost", ctypes.c_double),
        ("iterations", ctypes.c_int),
        ("accepted_steps", ctypes.c_int),
        ("evaluations", ctypes.c_int),
        ("jacobian_evaluations", ctypes.c_int),
        ("gradient_max_norm", ctypes.c_double),
        ("final_damping", ctypes.c_double),
        ("eigen_fallbacks", ctypes.c_int),
        ("termination", ctypes.c_int),
    ]


LM_EVALUATE = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, _dp, _dp, _dp)
LM_FUSED = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, _dp, _dp, _dp, _dp)
LM_ITERATION = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int, _dp, ctypes.c_double)
LM_PLUS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, _dp, _dp, _dp)


class LMProblem(ctypes.Structure):
    """Mirror of the C struct trn_lm_problem."""

    _fields_ = [
        ("n_params", ctypes.c_int),
        ("n_residuals", ctypes.c_int),
        ("evaluate", LM_EVALUATE),
        ("fused", LM_FUSED),
        ("iteration", LM_ITERATION),
        ("user", ctypes.c_void_p),
        ("plus", LM_PLUS),
        ("n_ambient", ctypes.c_int),
        ("solve", ctypes.c_void_p),  # trn_lm_solve_fn: the C problems' own solver; NULL from Python
    ]


_declare("trn_lm_termination_string", ctypes.c_char_p, _i)
_declare("trn_lm_options_init", None, ctypes.POINTER(LMOptions))
_declare("trn_bundle_adjust_options_init", None, ctypes.POINTER(LMOptions))
_declare("trn_lm_workspace_size", _sz, ctypes.POINTER(LMProblem))
_declare("trn_lm_solve", _i, ctypes.POINTER(LMProblem), ctypes.POINTER(LMOptions), _arr(), _arr(), _sz,
         ctypes.POINTER(LMReport))
_declare("trn_linear_cameras", _i, _sz, _arr(), _sz, _arr(36))
_declare("trn_six_point", _i, _arr(), _sz, _arr(108), _dp, _ip)


class RansacOptions(ctypes.Structure):
    """Mirror of the C struct trn_ransac_options."""

    _fields_ = [("threshold", ctypes.c_double), ("confidence", ctypes.c_double), ("max_iterations", ctypes.c_int),
                ("seed", ctypes.c_uint64), ("max_threshold", ctypes.c_double), ("min_inlier_ratio", ctypes.c_double)]


class RansacReport(ctypes.Structure):
    """Mirror of the C struct trn_ransac_report."""

    _fields_ = [("iterations", ctypes.c_int), ("models", ctypes.c_int), ("degenerate", ctypes.c_int),
                ("local_optimisations", ctypes.c_int), ("inliers", ctypes.c_size_t),
                ("sampled_inliers", ctypes.c_size_t), ("threshold", ctypes.c_double), ("noise", ctypes.c_double),
                ("regrowth_rounds", ctypes.c_int), ("plane_inliers", ctypes.c_size_t),
                ("plane_parallax_samples", ctypes.c_int), ("candidates", ctypes.c_int), ("winner", ctypes.c_int)]


class EstimateOptions(ctypes.Structure):
    """Mirror of the C struct trn_estimate_options."""

    _fields_ = [
        ("error", ctypes.c_int),
        ("params", ctypes.c_int),
        ("pinholes", ctypes.c_int),
        ("x0", ctypes.c_int),
        ("init", ctypes.c_int),
        ("cameras", ctypes.POINTER(ctypes.c_double)),
        ("loss", ctypes.c_int),
        ("loss_scale", ctypes.c_double),
        ("ransac", RansacOptions),
        ("lm", LMOptions),
        ("x0_motion", ctypes.c_int),
    ]


class EstimateResult(ctypes.Structure):
    """Mirror of the C struct trn_estimate_result."""

    _fields_ = [
        ("inliers", ctypes.POINTER(ctypes.c_ubyte)),
        ("inlier_count", ctypes.c_size_t),
        ("cameras", ctypes.c_double * 36),
        ("initial_cameras", ctypes.c_double * 36),
        ("model", Model),
        ("collinear", ctypes.c_int),
        ("table_count", ctypes.c_int),
        ("table", ctypes.c_double * 12),
        ("initial_table", ctypes.c_double * 12),
        ("initial_rms", ctypes.c_double),
        ("final_rms", ctypes.c_double),
        ("report", LMReport),
        ("ransac", RansacReport),
        ("scale", ctypes.c_double),
        ("first_order_mismatch", ctypes.c_double),
        ("ba_fallback", ctypes.c_int),
        ("charts", ctypes.c_int),
        ("status", ctypes.c_int),
    ]


_declare("trn_ransac_options_init", None, ctypes.POINTER(RansacOptions))
_declare("trn_candidate_name", ctypes.c_char_p, _i)
_declare("trn_estimate_options_init", None, ctypes.POINTER(EstimateOptions))
_declare("trn_estimate", _i, _sz, _arr(), _sz, ctypes.POINTER(EstimateOptions), ctypes.POINTER(EstimateResult))
_declare("trn_estimate_many", _i, _sz, ctypes.POINTER(ctypes.POINTER(ctypes.c_double)), ctypes.POINTER(_sz), _sz,
         ctypes.POINTER(EstimateOptions), _i, ctypes.POINTER(EstimateResult))
_declare("trn_table_column_name", ctypes.c_char_p, _i, _i)
_declare("trn_ransac_six_point", _i, _sz, _arr(), _sz, ctypes.POINTER(RansacOptions), _arr(36),
         ndpointer(dtype=np.uint8, flags="C_CONTIGUOUS"), ctypes.POINTER(RansacReport))


_declare("trn_triangulate", _i, _arr(36), _sz, _arr(), _sz, _arr(), _arr())
_declare("trn_bundle_adjust", _i, _arr(36), _sz, _arr(), _sz, ctypes.POINTER(LMOptions), _arr(36), _arr(), _dp,
         ctypes.POINTER(LMReport))
_declare("trn_bundle_adjust_points", _i, _arr(36), _arr(), _sz, _arr(), _sz, ctypes.POINTER(LMOptions), _arr(36),
         _arr(), _dp, ctypes.POINTER(LMReport))
_declare("trn_triangulate_linear", _i, _arr(36), _sz, _arr(), _sz, _arr())

_declare("trn_geometric_error", _i, _arr(36), _sz, _arr(), _sz, ctypes.POINTER(ctypes.c_double), _arr(3))


def _load_ceres():
    """libtrinocular_ceres (the Ceres backend of the bundle adjustment, built when Ceres was
    found) beside the loaded libtrinocular; None when it is not there."""
    here = Path(library_path).parent if os.path.sep in str(library_path) else None
    cands = [here / f"libtrinocular_ceres{_SUFFIX}"] if here else []
    system = ctypes.util.find_library("trinocular_ceres")
    if system:
        cands.append(system)
    for cand in cands:
        try:
            return ctypes.CDLL(str(cand))
        except OSError:
            continue
    return None


ceres = _load_ceres()


def _declare_ceres(name, like):
    """Declare libtrinocular_ceres' `name` with the signature of libtrinocular's `like`."""
    if ceres is not None:
        fn = getattr(ceres, name)
        fn.restype = _i
        fn.argtypes = list(getattr(lib, like).argtypes)
        declared[name] = fn


def backend_function(own: str, backend: str, what: str):
    """The C function of a bundle adjustment backend: 'own' (libtrinocular's `own`) or
    'ceres' (libtrinocular_ceres' `own`_ceres); Error naming what is available otherwise."""
    available = ["own"] + (["ceres"] if ceres is not None else [])
    if backend not in available:
        why = " (this build has no libtrinocular_ceres: Ceres was not found)" if backend == "ceres" else ""
        raise Error(f"{what}: backend {backend!r} is not available{why}; available: {available}")
    return getattr(lib, own) if backend == "own" else declared[own + "_ceres"]


_declare_ceres("trn_bundle_adjust_ceres", "trn_bundle_adjust")


def status_string(status: int) -> str:
    return lib.trn_status_string(status).decode()


def check(status: int, what: str) -> None:
    """Raise the :class:`Error` subclass of its family for a non-zero ``trn_status``."""
    if status != 0:
        raise error_class(status)(f"{what}: {status_string(status)}", status)


class NetworkOptions(ctypes.Structure):
    """Mirror of the C struct trn_network_options (trinocular/network.h)."""

    _fields_ = [
        ("approach", ctypes.c_int),
        ("closed", ctypes.c_int),
        ("max_correspondences", ctypes.c_int),
        ("lp_epsilon", ctypes.c_double),
        ("lp_max_iterations", ctypes.c_int),
        ("lp_step_bound", ctypes.c_double),
        ("weighted", ctypes.c_int),
        ("final_ba", ctypes.c_int),
        ("fundamental_threshold", ctypes.c_double),
        ("registration", ctypes.c_int),
        ("alt_k", ctypes.c_double),
        ("alt_max_iterations", ctypes.c_int),
        ("gamma_ransac_threshold", ctypes.c_double),
        ("outlier_threshold", ctypes.c_double),
        ("segment_views", ctypes.c_int),
        ("segment_threshold", ctypes.c_int),
        ("threads", ctypes.c_int),
    ]


class NetworkReport(ctypes.Structure):
    """Mirror of the C struct trn_network_report (trinocular/network.h)."""

    _fields_ = [
        ("triplets", ctypes.c_int),
        ("loops", ctypes.c_int),
        ("closure_initial", ctypes.c_double),
        ("closure_final", ctypes.c_double),
        ("lp_iterations", ctypes.c_int),
        ("alt_iterations", ctypes.c_int),
        ("alt_converged", ctypes.c_int),
        ("lp_epsilon", ctypes.c_double),
        ("algebraic_initial", ctypes.c_double),
        ("algebraic_final", ctypes.c_double),
        ("rmse", ctypes.c_double),
        ("rmse_ba", ctypes.c_double),
        ("ba_iterations", ctypes.c_int),
        ("loops_registered", ctypes.c_int),
        ("outliers", ctypes.c_int),
        ("components_calibrated", ctypes.c_int),
        ("seconds_fundamental", ctypes.c_double),
        ("seconds_gamma", ctypes.c_double),
        ("seconds_loop", ctypes.c_double),
        ("seconds_registration", ctypes.c_double),
        ("seconds_ba", ctypes.c_double),
        ("ring_open", ctypes.c_int),
        ("weak_triplets", ctypes.c_int),
        ("first_weak_triplet", ctypes.c_int),
        ("weakest_tracks", ctypes.c_int),
        ("chain_first", ctypes.c_int),
        ("chain_views", ctypes.c_int),
        ("rejected_share", ctypes.c_double),
        ("inconsistent_views", ctypes.c_int),
        ("worst_view", ctypes.c_int),
        ("worst_view_rejected", ctypes.c_double),
        ("segments", ctypes.c_int),
        ("segments_failed", ctypes.c_int),
        ("segment_ba_iterations", ctypes.c_int),
        ("seconds_segments", ctypes.c_double),
        ("segment_stride", ctypes.c_int),
        ("adjusted_first", ctypes.c_int),
        ("ring_order", ctypes.c_int),
    ]


class RingSceneOptions(ctypes.Structure):
    """Mirror of the C struct trn_ring_scene_options (trinocular/network.h)."""

    _fields_ = [
        ("radius", ctypes.c_double),
        ("height", ctypes.c_double),
        ("focal", ctypes.c_double),
        ("width", ctypes.c_double),
        ("height_px", ctypes.c_double),
        ("noise", ctypes.c_double),
        ("min_length", ctypes.c_int),
        ("max_length", ctypes.c_int),
        ("closed", ctypes.c_int),
        ("outliers", ctypes.c_double),
    ]


_declare("trn_fundamental_8point", _i, _sz, _arr(), _sz, _arr(), _sz, _arr(9))
class FundamentalOptions(ctypes.Structure):
    """Mirror of the C struct trn_fundamental_options (trinocular/network.h)."""

    _fields_ = [
        ("threshold", ctypes.c_double),
        ("confidence", ctypes.c_double),
        ("max_iterations", ctypes.c_int),
        ("refine", ctypes.c_int),
        ("seed", ctypes.c_uint64),
    ]


_declare("trn_fundamental_options_init", None, ctypes.POINTER(FundamentalOptions))
_declare("trn_fundamental_estimate", _i, _sz, _arr(), _sz, _arr(), _sz, ctypes.POINTER(FundamentalOptions),
         _arr(9), ctypes.POINTER(ctypes.c_ubyte), ctypes.POINTER(ctypes.c_size_t), _dp)
_declare("trn_fundamental_gric", _i, _arr(9), _sz, _arr(), _sz, _arr(), _sz, _d, _dp)
_declare("trn_fundamental_epipoles", _i, _arr(9), _arr(3), _arr(3))
_declare("trn_sampson_distances", _i, _arr(9), _sz, _arr(), _sz, _arr(), _sz, _arr())
_declare("trn_triplet_cameras", _i, _arr(9), _arr(9), _arr(4), _arr(36))
_declare("trn_triplet_trifocal", _i, _arr(9), _arr(9), _arr(4), _arr(27))
_declare("trn_triplet_system", _i, _arr(9), _arr(9), _sz, _arr(), _sz, _arr(), _arr())
_declare("trn_triplet_gamma", _i, _arr(9), _arr(9), _sz, _arr(), _sz, _arr(4), _dp)
_declare("trn_triplet_transfer_system", _i, _arr(9), _arr(9), _sz, _arr(), _sz, _dp, _arr(), _arr())
_declare("trn_triplet_gamma_transfer", _i, _arr(9), _arr(9), _sz, _arr(), _sz, _arr(4), _dp)
_declare("trn_triplet_homography", _i, _arr(9), _arr(4), _arr(16), _dp)
_declare("trn_loop_constraints", _i, _sz, _arr(), _arr(), _arr(15), _dp)
_declare("trn_loop_closure_error", _i, _sz, _arr(), _arr(), _dp)


class LoopAlternatingOptions(ctypes.Structure):
    """Mirror of the C struct trn_loop_alternating_options (trinocular/network.h)."""

    _fields_ = [("K", ctypes.c_double), ("max_iterations", ctypes.c_int)]


class LoopAlternatingReport(ctypes.Structure):
    """Mirror of the C struct trn_loop_alternating_report (trinocular/network.h)."""

    _fields_ = [
        ("iterations", ctypes.c_int),
        ("converged", ctypes.c_int),
        ("error_initial", ctypes.c_double),
        ("error_final", ctypes.c_double),
        ("closure_initial", ctypes.c_double),
        ("closure_final", ctypes.c_double),
        ("seconds", ctypes.c_double),
    ]


_declare("trn_loop_alternating_options_init", None, ctypes.POINTER(LoopAlternatingOptions))
_declare("trn_loop_alternating", _i, _sz, _arr(), _sz, ctypes.POINTER(ctypes.c_int),
         _arr(), _arr(), _dp, ctypes.POINTER(LoopAlternatingOptions), _arr(), ctypes.POINTER(LoopAlternatingReport))
_declare("trn_loop_linear_system", _i, _sz, _arr(), _arr(), ctypes.POINTER(ctypes.c_int), _arr(240), _arr(15),
         _arr(16), _arr(16))
_declare("trn_network_options_init", None, ctypes.POINTER(NetworkOptions))
_declare("trn_network_calibrate", _i, _sz, _sz, _arr(), ctypes.POINTER(NetworkOptions), _arr(),
         ctypes.POINTER(NetworkReport))
_declare("trn_network_dproj", _i, _sz, _arr(), _arr(), _dp)
_declare("trn_network_rmse", _i, _sz, _sz, _arr(), _arr(), _sz, ctypes.POINTER(ctypes.c_int), _dp,
         ctypes.POINTER(ctypes.c_size_t))


class NetworkBAReport(ctypes.Structure):
    """Mirror of the C struct trn_network_ba_report (trinocular/network.h)."""

    _fields_ = [
        ("rmse_initial", ctypes.c_double),
        ("rmse_final", ctypes.c_double),
        ("iterations", ctypes.c_int),
        ("observations", ctypes.c_int),
        ("termination", ctypes.c_int),
        ("sparse", ctypes.c_int),
        ("points", ctypes.c_int),
    ]


_declare("trn_network_bundle_adjust", _i, _sz, _sz, _arr(), _arr(), _dp, _i, ctypes.POINTER(NetworkBAReport))
_declare_ceres("trn_network_bundle_adjust_ceres", "trn_network_bundle_adjust")
_declare("trn_ring_scene_options_init", None, ctypes.POINTER(RingSceneOptions))
_declare("trn_network_ring_scene", _i, ctypes.POINTER(RingSceneOptions), ctypes.c_uint64, _sz, _sz, _dp, _dp,
         _arr())


class TripletGraphOptions(ctypes.Structure):
    """Mirror of the C struct trn_triplet_graph_options (trinocular/network.h)."""

    _fields_ = [
        ("min_pair_tracks", ctypes.c_int),
        ("min_pair_inliers", ctypes.c_int),
        ("min_triplet_tracks", ctypes.c_int),
        ("noise", ctypes.c_double),
        ("registration_loops", ctypes.c_int),
        ("gamma_ransac_threshold", ctypes.c_double),
        ("outlier_threshold", ctypes.c_double),
        ("fundamental", FundamentalOptions),
        ("strong_triplet_tracks", ctypes.c_int),
        ("cluster_views", ctypes.c_int),
        ("cluster_threshold", ctypes.c_int),
        ("threads", ctypes.c_int),
        ("ring_order", ctypes.c_int),
    ]


_ip_ = ctypes.POINTER(ctypes.c_int)
_szp = ctypes.POINTER(ctypes.c_size_t)
_declare("trn_graph_cycle_basis", _i, _sz, _sz, _ip_, _ip_, _szp, _ip_, _sz, _szp, _szp)
_declare("trn_triplet_graph_options_init", None, ctypes.POINTER(TripletGraphOptions))
_declare("trn_triplet_graph_build", _i, _sz, _sz, _arr(), ctypes.POINTER(TripletGraphOptions),
         ctypes.POINTER(ctypes.c_void_p))
_declare("trn_triplet_graph_free", None, ctypes.c_void_p)
_declare("trn_triplet_graph_counts", _i, ctypes.c_void_p, _szp, _szp, _szp, _szp, _szp)
_declare("trn_triplet_graph_triplet", _i, ctypes.c_void_p, _sz, _ip_, _szp, _ip_)
_declare("trn_triplet_graph_loop", _i, ctypes.c_void_p, _sz, _ip_, _sz, _szp)
_declare("trn_triplet_graph_fundamental", _i, ctypes.c_void_p, _i, _i, _arr(9))
_declare("trn_triplet_graph_edge", _i, ctypes.c_void_p, _sz, _ip_)
_declare("trn_network_calibrate_graph", _i, _sz, _sz, _arr(), ctypes.POINTER(TripletGraphOptions), _i, _arr(),
         ctypes.POINTER(NetworkReport), _ip_)


class GraphClusters(ctypes.Structure):
    """Mirror of the C struct trn_graph_clusters (trinocular/network.h)."""

    _fields_ = [
        ("count", ctypes.c_size_t),
        ("first", ctypes.POINTER(ctypes.c_size_t)),
        ("views", ctypes.POINTER(ctypes.c_size_t)),
        ("inner", ctypes.POINTER(ctypes.c_ubyte)),
    ]


_declare("trn_graph_clusters_make", _i, _sz, _sz, _arr(), ctypes.POINTER(TripletGraphOptions),
         ctypes.POINTER(GraphClusters))
_declare("trn_graph_clusters_free", None, ctypes.POINTER(GraphClusters))
_declare("trn_graph_cluster_tracks", _i, _sz, _sz, _arr(), ctypes.POINTER(GraphClusters), _sz, _szp, _dp)
_declare("trn_graph_cluster_calibrate", _i, _sz, _sz, _arr(), ctypes.POINTER(TripletGraphOptions), _i, _arr(), _dp,
         _ip_)
_declare("trn_graph_clusters_register", _i, _sz, _sz, _arr(), ctypes.POINTER(GraphClusters), _arr(), _arr(), _ip_,
         ctypes.POINTER(TripletGraphOptions), _i, _arr(), ctypes.POINTER(NetworkReport))
_declare("trn_triplet_gamma_ransac", _i, _arr(9), _arr(9), _sz, _arr(), _sz, _d, _d, _i, ctypes.c_uint64, _arr(4),
         ctypes.POINTER(ctypes.c_ubyte), _szp, _dp)


# ---- the ABI as data (trinocular/abi.h): the enums come from the library, and every mirror
# above is checked against the library's own layout when the package loads it.
_declare("trn_abi_enum", _i, ctypes.c_char_p, _ip)
_declare("trn_abi_struct", _i, ctypes.c_char_p, _szp, _szp)
_declare("trn_abi_field", _i, ctypes.c_char_p, _sz, ctypes.POINTER(ctypes.c_char_p), _szp, _szp)


def enum(name: str) -> int:
    """The value of the public C enum constant ``name`` (``trn_abi_enum``), e.g. ``enum("TRN_X0_MATCHED")``."""
    v = ctypes.c_int()
    if lib.trn_abi_enum(name.encode(), ctypes.byref(v)) != 0:
        raise KeyError(f"{name} is not a public enum constant of {library_path}")
    return v.value


def c_defaults(cls, init):
    """The C library's defaults of an options struct (its ``*_init``): the packages' keyword
    defaults are read from these, never typed in Python."""
    o = cls()
    init(ctypes.byref(o))
    return o


def name_of(names: dict, value: int) -> str:
    """The Python name of a C enum value in a {name: value} table."""
    return next(k for k, v in names.items() if v == value)


def mirrors():
    """(C struct name, ctypes class) of every mirror in this module."""
    for obj in list(globals().values()):
        if isinstance(obj, type) and issubclass(obj, ctypes.Structure) and obj is not ctypes.Structure:
            m = re.search(r"Mirror of the C struct (trn_\w+)", obj.__doc__ or "")
            if m:
                yield m.group(1), obj


def abi_mismatches() -> list:
    """How the ctypes mirrors differ from the loaded library's structs (empty: they agree):
    size, field names and order, offsets and sizes (``trn_abi_struct``, ``trn_abi_field``)."""
    out = []
    for cname, cls in mirrors():
        size, count = ctypes.c_size_t(), ctypes.c_size_t()
        if lib.trn_abi_struct(cname.encode(), ctypes.byref(size), ctypes.byref(count)) != 0:
            out.append(f"{cname}: not a struct of the library")
            continue
        if size.value != ctypes.sizeof(cls):
            out.append(f"{cname}: {size.value} bytes in C, {ctypes.sizeof(cls)} in the mirror")
        if count.value != len(cls._fields_):
            out.append(f"{cname}: {count.value} fields in C, {len(cls._fields_)} in the mirror")
        for k, (fname, ftype, *_) in enumerate(cls._fields_[: count.value]):
            name, off, fsize = ctypes.c_char_p(), ctypes.c_size_t(), ctypes.c_size_t()
            lib.trn_abi_field(cname.encode(), k, ctypes.byref(name), ctypes.byref(off), ctypes.byref(fsize))
            mine = getattr(cls, fname)
            if name.value.decode() != fname or off.value != mine.offset or fsize.value != mine.size:
                out.append(f"{cname}.{fname}: C has {name.value.decode()} at {off.value} ({fsize.value} bytes), "
                           f"the mirror at {mine.offset} ({mine.size} bytes)")
    return out


_FAMILY.update({enum("TRN_ERR_" + k): v for k, v in _FAMILY_NAMES.items()})
NO_CONSENSUS, DISCONNECTED = enum("TRN_ERR_NO_CONSENSUS"), enum("TRN_ERR_DISCONNECTED")

_mismatch = abi_mismatches()
if _mismatch:
    raise ImportError(f"{library_path} does not match this trinocular package (rebuild one or the other): "
                      + "; ".join(_mismatch))
