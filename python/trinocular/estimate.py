"""Initial solvers of the estimator (trinocular/estimate.h): six-point and linear."""
from __future__ import annotations

import ctypes

import numpy as np

from ._lib import Error, check, lib
from .model import _triplets

__all__ = ["six_point", "linear_cameras"]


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
