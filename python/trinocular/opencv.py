"""OpenCV interoperability without importing OpenCV: keypoints are anything with a ``pt``
pair (``cv2.KeyPoint``), matches anything with ``queryIdx``, ``trainIdx`` and ``distance``
(``cv2.DMatch``). Cameras come back as C-contiguous float64 (3, 4) arrays, the form
``cv2.triangulatePoints(P1, P2, points1, points2)`` accepts."""
from __future__ import annotations

import numpy as np

from ._lib import InputError
from .estimate import estimate

__all__ = ["triplets_from_matches", "opencv_cameras", "estimate_from_opencv"]


def _points(keypoints, name):
    try:
        return np.array([kp.pt for kp in keypoints], dtype=np.float64).reshape(-1, 2)
    except (AttributeError, TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a sequence of keypoints with a .pt (x, y): {exc}") from exc


def _pairs(matches, n_query, n_train, name):
    best = {}
    for m in matches:
        try:
            q, t, d = int(m.queryIdx), int(m.trainIdx), float(m.distance)
        except (AttributeError, TypeError, ValueError) as exc:
            raise InputError(f"{name} must hold matches with queryIdx, trainIdx and distance: {exc}") from exc
        if not (0 <= q < n_query and 0 <= t < n_train):
            raise InputError(f"{name}: match ({q}, {t}) out of range ({n_query}, {n_train} keypoints)")
        if q not in best or d < best[q][1]:
            best[q] = (t, d)
    return {q: t for q, (t, _) in best.items()}


def triplets_from_matches(keypoints1, keypoints2, keypoints3, matches12, matches23):
    """Pixel triplets (n, 6) chained from matches 1->2 and 2->3 (for each query keypoint the
    match of smallest distance), and their keypoint indices (n, 3)."""
    p1, p2, p3 = (_points(k, f"keypoints{i}") for i, k in enumerate((keypoints1, keypoints2, keypoints3), 1))
    a = _pairs(matches12, len(p1), len(p2), "matches12")
    b = _pairs(matches23, len(p2), len(p3), "matches23")
    idx = np.array([(i, j, b[j]) for i, j in sorted(a.items()) if j in b], dtype=np.int64).reshape(-1, 3)
    t = np.hstack([p1[idx[:, 0]], p2[idx[:, 1]], p3[idx[:, 2]]]) if len(idx) else np.empty((0, 6))
    return t, idx


def opencv_cameras(cameras):
    """Three C-contiguous float64 (3, 4) arrays from cameras (3, 3, 4)."""
    c = np.asarray(cameras, dtype=np.float64)
    if c.shape != (3, 3, 4):
        raise InputError(f"cameras must have shape (3, 3, 4), got {c.shape}")
    return [np.ascontiguousarray(c[j]) for j in range(3)]


def estimate_from_opencv(keypoints1, keypoints2, keypoints3, matches12, matches23, **options):
    """:func:`trinocular.estimate` on the triplets of :func:`triplets_from_matches`. Returns
    ``(result, [P1, P2, P3], indices)``: the :class:`Estimate`, the cameras for
    ``cv2.triangulatePoints``, and the keypoint indices (n, 3) of the triplets."""
    t, idx = triplets_from_matches(keypoints1, keypoints2, keypoints3, matches12, matches23)
    result = estimate(t, **options)
    return result, opencv_cameras(result.cameras), idx
