"""Optimal three-view triangulation and the geometric error of PHT Eq. 15
(trinocular/triangulate.h)."""
from __future__ import annotations

import ctypes

import numpy as np

from ._lib import Error, check, lib
from .geometry import _real_array
from .model import _triplets

__all__ = ["triangulate", "geometric_error"]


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
