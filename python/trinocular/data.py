"""Readers for the real data the project is tested on (``$TRINOCULAR_DATA``, see README)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ._lib import InputError

__all__ = ["model_house", "model_house_triplets", "model_house_tracks", "vgg_dataset", "vgg_triplets"]


def model_house(root):
    """The Oxford VGG Model House: (corners, matches, cameras). ``corners`` is a list of ten
    (k_v, 2) arrays (px), ``matches`` (672, 10) int with -1 where a point is not seen,
    ``cameras`` (10, 3, 4) the ground-truth projection matrices."""
    root = Path(root)
    if not (root / "house.nview-corners").is_file():
        raise InputError(f"model_house: no house.nview-corners in {root}")
    corners = [np.loadtxt(root / f"house.{v:03d}.corners", ndmin=2) for v in range(10)]
    rows = []
    for lineno, line in enumerate((root / "house.nview-corners").read_text().splitlines(), 1):
        tok = line.split()
        if not tok:
            continue
        if len(tok) != 10:
            raise InputError(f"model_house: house.nview-corners:{lineno}: expected 10 entries, got {len(tok)}")
        rows.append([-1 if x in ("*", "-1") else int(x) for x in tok])
    matches = np.array(rows, dtype=np.int64)
    cameras = np.stack([np.loadtxt(root / f"house.{v:03d}.P").reshape(3, 4) for v in range(10)])
    return corners, matches, cameras


def model_house_triplets(root, views):
    """Pixel triplets (n, 6) of the points seen in all three of ``views`` (e.g. (0, 1, 2))."""
    corners, matches, _ = model_house(root)
    views = tuple(int(v) for v in views)
    if len(views) != 3 or not all(0 <= v < 10 for v in views):
        raise InputError(f"model_house_triplets: views must be three indices in 0..9, got {views}")
    sel = matches[np.all(matches[:, views] >= 0, axis=1)]
    return np.hstack([corners[v][sel[:, v]] for v in views])


def model_house_tracks(root):
    """The Model House as tracks (672, 10, 2), px, NaN where a point is not seen (the layout
    of :func:`trinocular.calibrate_network`), and the ground-truth cameras (10, 3, 4)."""
    corners, matches, cameras = model_house(root)
    tracks = np.full(matches.shape + (2,), np.nan)
    for v in range(matches.shape[1]):
        seen = matches[:, v] >= 0
        tracks[seen, v] = corners[v][matches[seen, v]]
    return tracks, cameras


def _vgg_layout(root):
    """(prefix, first index, views) of a VGG multi-view folder: ``PREFIX.nview-corners`` with
    0-based ``PREFIX.000.corners`` (Model House, Corridor) or ``nview-corners`` with 1-based
    ``001.corners`` (Merton College, Wadham College)."""
    root = Path(root)
    named = sorted(root.glob("*.nview-corners"))
    if named:
        prefix, first = named[0].name[: -len("nview-corners")], 0
    elif (root / "nview-corners").is_file():
        prefix, first = "", 1
    else:
        raise InputError(f"vgg_dataset: no nview-corners in {root}")
    views = 0
    while (root / f"{prefix}{first + views:03d}.corners").is_file():
        views += 1
    if views < 3:
        raise InputError(f"vgg_dataset: {root} has {views} views with corners, need at least 3")
    return prefix, first, views


def vgg_dataset(root, cameras_optional=False):
    """A VGG multi-view set in its original layout (``data/vgg-*``; see
    :func:`_vgg_layout` for the two namings): (corners, matches, cameras). ``corners`` is a
    list of (k_v, 2) arrays (px), ``matches`` (tracks, views) int with -1 where a point is
    not seen, ``cameras`` (views, 3, 4) the published projection matrices (None, with
    ``cameras_optional``, when the folder has no ``.P`` files)."""
    root = Path(root)
    prefix, first, views = _vgg_layout(root)
    corners = [np.loadtxt(root / f"{prefix}{first + v:03d}.corners", ndmin=2) for v in range(views)]
    rows = []
    for lineno, line in enumerate((root / f"{prefix}nview-corners").read_text().splitlines(), 1):
        tok = line.split()
        if not tok:
            continue
        if len(tok) != views:
            raise InputError(f"vgg_dataset: {prefix}nview-corners:{lineno}: expected {views} entries, got {len(tok)}")
        rows.append([-1 if x in ("*", "-1") else int(x) for x in tok])
    matches = np.array(rows, dtype=np.int64)
    for v in range(views):
        if matches[:, v].max() >= len(corners[v]):
            raise InputError(f"vgg_dataset: view {v} refers to corner {matches[:, v].max()} of {len(corners[v])}")
    pfiles = [root / f"{prefix}{first + v:03d}.P" for v in range(views)]
    if cameras_optional and not any(p.is_file() for p in pfiles):
        return corners, matches, None
    cameras = np.stack([np.loadtxt(p).reshape(3, 4) for p in pfiles])
    return corners, matches, cameras


def vgg_triplets(root, views):
    """Pixel triplets (n, 6) of the points of a VGG set seen in all three of ``views``
    (0-based), and the published cameras of those views (3, 3, 4)."""
    corners, matches, cameras = vgg_dataset(root)
    views = tuple(int(v) for v in views)
    if len(views) != 3 or len(set(views)) != 3 or not all(0 <= v < len(corners) for v in views):
        raise InputError(f"vgg_triplets: views must be three distinct indices in 0..{len(corners) - 1}, got {views}")
    sel = matches[np.all(matches[:, views] >= 0, axis=1)]
    return np.hstack([corners[v][sel[:, v]] for v in views]), cameras[list(views)]
