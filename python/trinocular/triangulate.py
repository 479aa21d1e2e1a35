"""Optimal three-view triangulation and the geometric error of PHT Eq. 15
(trinocular/triangulate.h)."""
from __future__ import annotations

import ctypes

import numpy as np

from . import _lib
from ._lib import Error, check, lib
from .geometry import _real_array
from .model import _triplets

__all__ = ["triangulate", "geometric_error", "bundle_adjust"]


def _cameras(cameras, who: str) -> np.ndarray:
    C = _real_array(cameras, "cameras")
    if C.shape != (3, 3, 4):
        raise Error(f"{who}: cameras must have shape (3, 3, 4), got {C.shape}")
    return np.ascontiguousarray(C).reshape(36)


def triangulate(cameras, triplets, return_delta: bool = False):
    """Homogeneous points (n, 4), unit norm, minimising each triplet's reprojection error
    (DLT start, LM on the sphere). With return_delta, also (n,) the Eq. 15 terms in px^2
    (inf for a point on a camera's focal plane)."""
    C, t = _cameras(cameras, "triangulate"), _triplets(triplets)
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


def bundle_adjust(cameras, triplets, backend: str = "own", max_iterations: int = 100):
    """Projective bundle adjustment (trinocular/ba.h) from cameras (3, 3, 4) on pixel
    triplets (n, 6): returns (cameras (3, 3, 4), points (n, 4), report dict with the final
    geometric error 'rms' in px). backend: 'own' (variable projection on the LM driver) or
    'ceres' (the same problem through Ceres, libtrinocular_ceres: built when Ceres is found;
    the same minimum to 1e-8 relative cost)."""
    fn = _lib.backend_function("trn_bundle_adjust", backend, "bundle_adjust")
    C, t = _cameras(cameras, "bundle_adjust"), _triplets(triplets)
    o = _lib.LMOptions()
    lib.trn_lm_options_init(ctypes.byref(o))
    o.max_iterations, o.function_tolerance = int(max_iterations), 1e-10
    out, X, rms, rep = np.empty(36), np.empty(4 * t.shape[0]), ctypes.c_double(), _lib.LMReport()
    check(fn(C, t.shape[0], t.reshape(-1), 6, ctypes.byref(o), out, X, ctypes.byref(rms), ctypes.byref(rep)),
          "bundle_adjust")
    report = {name: getattr(rep, name) for name, _ in rep._fields_}
    report["termination"] = lib.trn_lm_termination_string(rep.termination).decode()
    report["rms"] = rms.value
    return out.reshape(3, 3, 4), X.reshape(-1, 4), report
