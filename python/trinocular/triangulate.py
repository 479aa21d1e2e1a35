"""Optimal three-view triangulation and the geometric error of PHT Eq. 15
(trinocular/triangulate.h)."""
from __future__ import annotations

import ctypes

import numpy as np

from . import _lib
from ._lib import InputError, check, int_arg, lib
from .geometry import _real_array
from .model import _triplets

__all__ = ["triangulate", "geometric_error", "bundle_adjust"]


def _cameras(cameras, who: str) -> np.ndarray:
    C = _real_array(cameras, "cameras")
    if C.shape != (3, 3, 4):
        raise InputError(f"{who}: cameras must have shape (3, 3, 4), got {C.shape}")
    return np.ascontiguousarray(C).reshape(36)


def triangulate(cameras, triplets, return_delta: bool = False, method: str = "optimal"):
    """Homogeneous points (n, 4), unit norm, minimising each triplet's reprojection error
    (DLT start, LM on the sphere). With return_delta, also (n,) the Eq. 15 terms in px^2
    (inf for a point on a camera's focal plane). method 'linear': the DLT points in the
    normalised image frame instead (trn_triangulate_linear, the bundle adjustment's start;
    return_delta is then not available)."""
    if method not in ("optimal", "linear"):
        raise InputError(f"triangulate: method must be 'optimal' or 'linear', got {method!r}")
    C, t = _cameras(cameras, "triangulate"), _triplets(triplets)
    if method == "linear":
        if return_delta:
            raise InputError("triangulate: return_delta needs method 'optimal'")
        X = np.empty(4 * t.shape[0])
        check(lib.trn_triangulate_linear(C, t.shape[0], t.reshape(-1), 6, X), "triangulate")
        return X.reshape(-1, 4)
    X, d = np.empty(4 * t.shape[0]), np.empty(t.shape[0])
    check(lib.trn_triangulate(C, t.shape[0], t.reshape(-1), 6, X, d), "triangulate")
    X = X.reshape(-1, 4)
    return (X, d) if return_delta else X


def geometric_error(cameras, triplets, per_view: bool = False):
    """The geometric distance error of Eq. 15 as an RMS over all image points (px); with
    per_view, also the three per-view RMS values."""
    C, t = _cameras(cameras, "geometric_error"), _triplets(triplets)
    rms, pv = ctypes.c_double(), np.empty(3)
    check(lib.trn_geometric_error(C, t.shape[0], t.reshape(-1), 6, ctypes.byref(rms), pv), "geometric_error")
    return (rms.value, pv) if per_view else rms.value


def bundle_adjust(cameras, triplets, backend: str = "own", max_iterations: int | None = None, points=None):
    """Projective bundle adjustment (trinocular/ba.h) from cameras (3, 3, 4) on pixel
    triplets (n, 6): returns (cameras (3, 3, 4), points (n, 4), report dict with the final
    geometric error 'rms' in px). backend: 'own' (the joint problem with the points
    eliminated in closed form, on the LM driver) or 'ceres' (the same problem through
    Ceres, libtrinocular_ceres: built when Ceres is found; the same minimum to 1e-8
    relative cost). points: (n, 4) start points (own backend only; None: the linear ones,
    triangulate(method='linear')). max_iterations: None for the C default
    (trn_bundle_adjust_options_init: 100, function tolerance 1e-10)."""
    fn = _lib.backend_function("trn_bundle_adjust", backend, "bundle_adjust")
    C, t = _cameras(cameras, "bundle_adjust"), _triplets(triplets)
    X0 = None
    if points is not None:
        if backend != "own":
            raise InputError("bundle_adjust: start points need backend 'own'")
        X0 = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
        if X0.shape != (t.shape[0], 4):
            raise InputError(f"bundle_adjust: points must have shape ({t.shape[0]}, 4), got {X0.shape}")
    o = _lib.LMOptions()
    lib.trn_bundle_adjust_options_init(ctypes.byref(o))
    if max_iterations is not None:
        o.max_iterations = int_arg(max_iterations, "max_iterations")
    out, X, rms, rep = np.empty(36), np.empty(4 * t.shape[0]), ctypes.c_double(), _lib.LMReport()
    if X0 is not None:
        check(lib.trn_bundle_adjust_points(C, X0.reshape(-1), t.shape[0], t.reshape(-1), 6, ctypes.byref(o), out, X,
                                           ctypes.byref(rms), ctypes.byref(rep)), "bundle_adjust")
    else:
        check(fn(C, t.shape[0], t.reshape(-1), 6, ctypes.byref(o), out, X, ctypes.byref(rms), ctypes.byref(rep)),
              "bundle_adjust")
    report = {name: getattr(rep, name) for name, _ in rep._fields_}
    report["termination"] = lib.trn_lm_termination_string(rep.termination).decode()
    report["rms"] = rms.value
    return out.reshape(3, 3, 4), X.reshape(-1, 4), report
