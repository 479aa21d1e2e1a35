"""Initial solvers of the estimator (trinocular/estimate.h): six-point and linear."""
from __future__ import annotations

import ctypes
import inspect

import numpy as np

from . import _lib
from ._lib import Error, InputError, check, int_arg, lib, positive_arg, seed_arg
from .model import _ERRORS, _KINDS, _triplets

__all__ = ["six_point", "linear_cameras", "ransac", "estimate", "estimate_many", "Estimate"]


def six_point(triplets6) -> list:
    """Every projective reconstruction (up to three) of six pixel triplets (6, 6): a list
    of camera arrays (3, 3, 4). Raises trinocular.Error (status 7) for degenerate
    sextuples: three collinear image points, four coplanar scene points."""
    t = _triplets(triplets6)
    if t.shape != (6, 6):
        raise InputError(f"six_point takes six triplets (6, 6), got {t.shape}")
    C, count = np.empty(108), ctypes.c_int()
    check(lib.trn_six_point(t.reshape(-1), 6, C, None, ctypes.byref(count)), "six_point")
    return [C[36 * k:36 * (k + 1)].reshape(3, 3, 4).copy() for k in range(count.value)]


def linear_cameras(triplets) -> np.ndarray:
    """Three cameras (3, 3, 4) from >= 7 pixel triplets (n, 6) by the normalised linear
    trifocal tensor (Hartley & Zisserman Alg. 16.1 and 15.1)."""
    t = _triplets(triplets)
    P = np.empty(36)
    check(lib.trn_linear_cameras(t.shape[0], t.reshape(-1), 6, P), "linear_cameras")
    return P.reshape(3, 3, 4)


def _ransac_options(o, threshold, max_threshold, min_inlier_ratio, where):
    """Fill the threshold fields of a RansacOptions (None: the C default)."""
    for name, value in (("threshold", threshold), ("max_threshold", max_threshold),
                        ("min_inlier_ratio", min_inlier_ratio)):
        if value is None:
            continue
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{where}: {name} must be a number, got {value!r}") from None
        setattr(o, name, value)


_RANSAC = _lib.c_defaults(_lib.RansacOptions, lib.trn_ransac_options_init)
_EST = _lib.c_defaults(_lib.EstimateOptions, lib.trn_estimate_options_init)


def ransac(triplets, threshold=None, confidence: float = _RANSAC.confidence,
           max_iterations: int = _RANSAC.max_iterations, seed: int = _RANSAC.seed, max_threshold=None):
    """RANSAC over the six-point solver (trinocular/estimate.h): MSAC on the first-order
    geometric distance of each triplet (px), degenerate samples refused, LO by the linear
    cameras. threshold None (or 0): from the data (3.58 sigma of the best model's noise,
    at most max_threshold, default 10 px); a number: that threshold in px. Returns
    (cameras (3, 3, 4), inliers (n,) bool, report dict)."""
    t = _triplets(triplets)
    o = _lib.RansacOptions()
    lib.trn_ransac_options_init(ctypes.byref(o))
    _ransac_options(o, threshold, max_threshold, None, "ransac")
    o.confidence = float(confidence)
    o.max_iterations = int_arg(max_iterations, "ransac: max_iterations", 1)
    o.seed = seed_arg(seed, "ransac: seed")
    C, mask, rep = np.empty(36), np.zeros(t.shape[0], dtype=np.uint8), _lib.RansacReport()
    check(lib.trn_ransac_six_point(t.shape[0], t.reshape(-1), 6, ctypes.byref(o), C, mask, ctypes.byref(rep)),
          "ransac")
    return C.reshape(3, 3, 4), mask.astype(bool), {name: getattr(rep, name) for name, _ in rep._fields_}


# the Python names of the C enums; the values are the library's (trn_abi_enum)
_INITS = {k: _lib.enum(c) for k, c in (("six-point", "TRN_INIT_SIX_POINT_RANSAC"), ("linear", "TRN_INIT_LINEAR"),
                                       ("given", "TRN_INIT_GIVEN"))}
_PINHOLES = {k: _lib.enum(c) for k, c in (("auto", "TRN_PINHOLES_AUTO"), ("noncollinear", "TRN_PINHOLES_NONCOLLINEAR"),
                                          ("collinear", "TRN_PINHOLES_COLLINEAR"))}
_X0 = {k: _lib.enum(c) for k, c in (("centre", "TRN_X0_CENTRE"), ("infinity", "TRN_X0_INFINITY"),
                                    ("matched", "TRN_X0_MATCHED"))}
_X0_MOTION = {k: _lib.enum(c) for k, c in (("auto", "TRN_X0_MOTION_AUTO"), ("held", "TRN_X0_HELD"),
                                           ("free", "TRN_X0_FREE"))}


class Estimate:
    """Result of :func:`estimate`: ``cameras`` (3, 3, 4) in pixels, ``initial_cameras``,
    ``model`` (a :class:`trinocular.Model` of the pixel cameras), ``collinear``, ``table``
    (column name -> mean distance in px, Table 1 / 3 order), ``initial_table``,
    ``inliers`` (n,) bool, ``report`` (the LM report as a dict), ``ransac`` (dict),
    ``initial_rms`` and ``final_rms`` (px); for error 'sampson' ``first_order_mismatch``
    (how far its distances are from the geometric ones at the fit, -1 otherwise) and
    ``ba_fallback`` (True when that exceeded 0.05 and the cameras are bundle adjustment's);
    ``charts``: for params 'minimal' the charts of the atlas of normal forms the fit went
    through (1, or more when an 'epi' fit left a degrading chart), 0 for 'full'."""

    def __repr__(self) -> str:
        return f"Estimate(collinear={self.collinear}, final_rms={self.final_rms:.4g} px, inliers={self.inliers.sum()})"


def estimate(triplets, error: str = _lib.name_of(_ERRORS, _EST.error),
             params: str = _lib.name_of(_KINDS, _EST.params), pinholes: str = _lib.name_of(_PINHOLES, _EST.pinholes),
             init: str = _lib.name_of(_INITS, _EST.init), cameras=None, loss=None, ransac_threshold=None,
             seed: int = _EST.ransac.seed, max_iterations: int = _EST.lm.max_iterations,
             x0: str = _lib.name_of(_X0, _EST.x0), function_tolerance=None, max_threshold=None,
             min_inlier_ratio=None, x0_motion: str = _lib.name_of(_X0_MOTION, _EST.x0_motion)):
    """Estimate three cameras from pixel triplets (n, 6) (trinocular/estimate.h).
    error: 'sampson' (the default: the first-order geometric error, within 1% of bundle
    adjustment in the paper's settings, docs/estimate.md), 'tri-epi' (the paper's
    trinocular-epipolar error), 'epi', or 'geometric' (bundle adjustment).
    x0: 'matched' (the default: for 'sampson' with collinear pinholes, x0 and x3 where the
    first-order and geometric distances agree; for 'tri-epi' 'infinity'; otherwise
    'centre'), 'centre' (the point seen at every image's centroid) or 'infinity' (it
    projects at infinity in the initial images, PHT §4.1), where the fit starts the point
    its trinocular lines are built on. x0_motion: 'auto' (the default: 'free' for 'tri-epi'
    with params 'full', as the paper refines every entry; 'held' otherwise), 'held' or
    'free' (params 'full' only: x0 moves with the parameters). max_iterations and
    function_tolerance are LM's (trinocular/lm.h; None: the estimator's 1e-8).
    init 'six-point' (the default) is the robust pipeline (trinocular/estimate.h): RANSAC
    with the threshold from the data (ransac_threshold None; a number fixes it, px, on the
    first-order geometric distance of a triplet), dominant-plane completion, re-growth
    from the refined cameras, the linear start on all triplets as a second candidate;
    fewer than max(8, min_inlier_ratio * n) inliers (default 0.1) raise Error with status
    TRN_ERR_NO_CONSENSUS. 'linear' refines the linear start on every triplet, 'given'
    the cameras passed."""
    t = _triplets(triplets)
    o, keep = _estimate_options(error, params, pinholes, init, cameras, loss, ransac_threshold, seed,
                                max_iterations, x0, function_tolerance, max_threshold, min_inlier_ratio,
                                "estimate", x0_motion)
    mask = np.zeros(t.shape[0], dtype=np.uint8)
    res = _lib.EstimateResult()
    res.inliers = mask.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte))
    check(lib.trn_estimate(t.shape[0], t.reshape(-1), 6, ctypes.byref(o), ctypes.byref(res)), "estimate")
    del keep
    return _estimate_result(res, mask, init)


def _estimate_options(error, params, pinholes, init, cameras, loss, ransac_threshold, seed, max_iterations, x0,
                      function_tolerance, max_threshold, min_inlier_ratio, where, x0_motion="auto"):
    """The C options of estimate()'s keywords, and the array the options point into (keep
    it alive while they are used)."""
    from .model import _ERRORS, _KINDS, _loss_arg

    o = _lib.EstimateOptions()
    lib.trn_estimate_options_init(ctypes.byref(o))
    try:
        o.error, o.params = {**_ERRORS, "geometric": _lib.enum("TRN_ERROR_GEOMETRIC")}[error], _KINDS[params]
        o.pinholes, o.init = _PINHOLES[pinholes], _INITS[init]
        o.x0 = _X0[x0]
        o.x0_motion = _X0_MOTION[x0_motion]
    except KeyError as exc:
        raise InputError(f"{where}: unknown value {exc.args[0]!r}") from None
    if x0_motion == "free" and params != "full":
        raise InputError(f"{where}: x0_motion 'free' needs params 'full' (the minimal normal form fixes x0)")
    keep = None
    if cameras is not None:
        keep = np.ascontiguousarray(np.asarray(cameras, dtype=np.float64)).reshape(-1)
        if keep.shape != (36,):
            raise InputError(f"{where}: cameras must have shape (3, 3, 4)")
        o.cameras = keep.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
    if loss is not None:
        o.loss, o.loss_scale = _loss_arg(loss, f"{where}: ")
    _ransac_options(o.ransac, ransac_threshold, max_threshold, min_inlier_ratio, where)
    o.ransac.seed = seed_arg(seed, f"{where}: seed")
    o.lm.max_iterations = int_arg(max_iterations, f"{where}: max_iterations")
    if function_tolerance is not None:
        o.lm.function_tolerance = float(function_tolerance)
    return o, keep


def _estimate_result(res, mask, init) -> "Estimate":
    """The Estimate of a C result whose inliers point into mask."""
    from .model import Model

    out = Estimate()
    out.cameras = np.array(res.cameras[:]).reshape(3, 3, 4)
    out.initial_cameras = np.array(res.initial_cameras[:]).reshape(3, 3, 4)
    model = _lib.Model()
    ctypes.memmove(ctypes.byref(model), ctypes.byref(res.model), ctypes.sizeof(model))
    out.model = Model(model)
    out.collinear = bool(res.collinear)
    names = [lib.trn_table_column_name(res.collinear, k).decode() for k in range(res.table_count)]
    out.table = dict(zip(names, res.table[:res.table_count]))
    out.initial_table = dict(zip(names, res.initial_table[:res.table_count]))
    out.inliers = mask.astype(bool)
    out.report = {name: getattr(res.report, name) for name, _ in _lib.LMReport._fields_}
    out.report["termination"] = lib.trn_lm_termination_string(res.report.termination).decode()
    out.ransac = {name: getattr(res.ransac, name) for name, _ in _lib.RansacReport._fields_}
    if init == "six-point":  # which start won the robust default: 'sampled', 'plane-and-parallax', 'linear'
        out.ransac["winner"] = lib.trn_candidate_name(res.ransac.winner).decode()
    out.initial_rms, out.final_rms = res.initial_rms, res.final_rms
    out.first_order_mismatch, out.ba_fallback = res.first_order_mismatch, bool(res.ba_fallback)
    out.charts = res.charts
    return out


_ESTIMATE_DEFAULTS = {k: p.default for k, p in inspect.signature(estimate).parameters.items() if k != "triplets"}


def estimate_many(triplet_sets, threads=None, on_error: str = "raise", **estimate_kwargs) -> list:
    """estimate() on many independent sets of pixel triplets at once (trn_estimate_many): a
    list of Estimate, one per set, in order. The sets run on a pool of `threads` C threads
    (None: every core) with the GIL released, each exactly as estimate() would run it alone
    with the same keywords (the same keywords for every set), so the results do not depend
    on the number of threads; OpenBLAS is held to one thread during the call.
    on_error: 'raise' (the default: trinocular.Error for the first set that failed, its
    index in the message and in .index, after every set has run), 'none' (None in that
    set's place) or 'return' (that set's trinocular.Error, with .status and .index, in its
    place)."""
    if on_error not in ("raise", "none", "return"):
        raise InputError(f"estimate_many: on_error must be 'raise', 'none' or 'return', got {on_error!r}")
    if threads is not None:
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise InputError(f"estimate_many: threads must be a positive int or None, got {threads!r}")
    sets = [_triplets(t) for t in triplet_sets]
    if not sets:
        return []
    kw = dict(_ESTIMATE_DEFAULTS)
    unknown = set(estimate_kwargs) - set(kw)
    if unknown:
        raise InputError(f"estimate_many: unknown keyword {sorted(unknown)[0]!r} (estimate's keywords only)")
    kw.update(estimate_kwargs)
    o, keep = _estimate_options(*(kw[k] for k in ("error", "params", "pinholes", "init", "cameras", "loss",
                                                   "ransac_threshold", "seed", "max_iterations", "x0",
                                                   "function_tolerance", "max_threshold", "min_inlier_ratio")),
                                "estimate_many", kw["x0_motion"])
    count = len(sets)
    flat = [np.ascontiguousarray(t.reshape(-1)) for t in sets]
    ptrs = (ctypes.POINTER(ctypes.c_double) * count)(*[f.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
                                                        for f in flat])
    sizes = (ctypes.c_size_t * count)(*[t.shape[0] for t in sets])
    results = (_lib.EstimateResult * count)()
    masks = [np.zeros(t.shape[0], dtype=np.uint8) for t in sets]
    for r, m in zip(results, masks):
        r.inliers = m.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte))
    st = lib.trn_estimate_many(count, ptrs, sizes, 6, ctypes.byref(o), 0 if threads is None else int(threads),
                               results)
    del keep
    if st in (1, 2):  # TRN_ERR_NULL_POINTER, TRN_ERR_INVALID_ARGUMENT: nothing ran
        check(st, "estimate_many")
    out = []
    for i, (r, m) in enumerate(zip(results, masks)):
        if r.status != 0:
            try:
                check(r.status, f"estimate_many: set {i}")
            except Error as exc:
                exc.index = i
                if on_error == "raise":
                    raise
                out.append(exc if on_error == "return" else None)
            continue
        out.append(_estimate_result(r, m, kw["init"]))
    return out
