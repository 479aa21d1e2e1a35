"""Synthetic three-view scenes with ground truth (see ``include/trinocular/scene.h``)."""
from __future__ import annotations

import ctypes

import numpy as np

from . import _lib
from ._lib import InputError, check, int_arg, lib, seed_arg

__all__ = ["synthetic_scene"]


def synthetic_scene(n: int = 20, seed: int = 0, **options):
    """Cameras ``P`` (3, 3, 4), scene points ``X`` (n, 4) and pixel triplets (n, 6).

    Keyword options (defaults): ``collinear=False``, ``focal=500``, ``width=500``,
    ``height=500``, ``distance=10``, ``baseline=3``, ``radius=2``, ``slab=-1`` (none),
    ``noise=0`` (px). The same seed gives the same scene.
    """
    opts = _lib.SceneOptions()
    lib.trn_scene_options_init(ctypes.byref(opts))
    for key, value in options.items():
        if key not in dict(opts._fields_):
            raise InputError(f"synthetic_scene: unknown option {key!r}")
        try:
            setattr(opts, key, int(bool(value)) if key == "collinear" else float(value))
        except (TypeError, ValueError):
            raise InputError(f"synthetic_scene: option {key} must be a number, got {value!r}") from None
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise InputError(f"synthetic_scene: n must be a positive integer, got {n!r}")
    if not 0 <= seed < 2**64:
        raise InputError(f"synthetic_scene: seed must be in [0, 2**64), got {seed}")
    P, X, t = np.empty(36), np.empty(4 * n), np.empty(6 * n)
    check(lib.trn_scene_generate(ctypes.byref(opts), seed_arg(seed), int_arg(n, "n", 0, 2**40), P, X, t),
          "synthetic_scene")
    return P.reshape(3, 3, 4), X.reshape(n, 4), t.reshape(n, 6)
