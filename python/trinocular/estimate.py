"""Initial solvers of the estimator (trinocular/estimate.h): six-point and linear."""
from __future__ import annotations

import ctypes

import numpy as np

from . import _lib
from ._lib import Error, check, lib
from .model import _triplets

__all__ = ["six_point", "linear_cameras", "ransac"]


def six_point(triplets6) -> list:
    """Every projective reconstruction (up to three) of six pixel triplets (6, 6): a list
    of camera arrays (3, 3, 4). Raises trinocular.Error (status 7) for degenerate
    sextuples: three collinear image points, four coplanar scene points."""
    t = _triplets(triplets6)
    if t.shape != (6, 6):
        raise Error(f"six_point takes six triplets (6, 6), got {t.shape}")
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


def ransac(triplets, threshold: float = 2.0, confidence: float = 0.999, max_iterations: int = 2000, seed: int = 0):
    """RANSAC over the six-point solver (LO step by the linear cameras), consensus on the
    epipolar distances (px) of the float32 kernel. Returns (cameras (3, 3, 4), inliers
    (n,) bool, report dict)."""
    t = _triplets(triplets)
    o = _lib.RansacOptions()
    lib.trn_ransac_options_init(ctypes.byref(o))
    o.threshold, o.confidence, o.max_iterations = float(threshold), float(confidence), int(max_iterations)
    if not 0 <= seed < 2**64:
        raise Error(f"ransac: seed must be in [0, 2**64), got {seed}")
    o.seed = int(seed)
    C, mask, rep = np.empty(36), np.zeros(t.shape[0], dtype=np.uint8), _lib.RansacReport()
    check(lib.trn_ransac_six_point(t.shape[0], t.reshape(-1), 6, ctypes.byref(o), C, mask, ctypes.byref(rep)),
          "ransac")
    return C.reshape(3, 3, 4), mask.astype(bool), {name: getattr(rep, name) for name, _ in rep._fields_}
