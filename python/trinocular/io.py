"""Readers and writers for the multi-view formats users hold, as the arrays the library
takes: tracks (t, m, 2) in px with NaN where a point is not seen (the layout of
:func:`trinocular.calibrate_network` and ``trinocular calibrate``), cameras (m, 3, 4).

- VGG multi-view folders (Model House, Corridor, Merton College, Wadham College):
  :func:`read_vgg`, both namings (``PREFIX.nview-corners`` with 0-based
  ``PREFIX.000.corners`` / ``.P``, or ``nview-corners`` with 1-based ``001.corners``).
- Track files in the layout of VGG's ``viff.xy`` (the Dinosaur): one line per track, two
  numbers per view, ``-1 -1`` where unseen: :func:`read_tracks`, :func:`write_tracks`.
- Bundle Adjustment in the Large problems: :func:`read_bal`.
- COLMAP text models (``cameras.txt``, ``images.txt``, ``points3D.txt``):
  :func:`read_colmap`, :func:`write_colmap`.

Errors are :class:`trinocular.InputError` naming the file and, where it applies, the line.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._lib import InputError
from .data import vgg_dataset

__all__ = ["read_vgg", "read_tracks", "write_tracks", "read_bal", "BALProblem", "read_colmap", "write_colmap"]


def read_vgg(root):
    """A VGG multi-view folder as (tracks (t, m, 2) px, NaN where unseen; cameras (m, 3, 4)
    or None when the folder has no ``.P`` files)."""
    root = Path(root)
    try:
        corners, matches, cameras = vgg_dataset(root, cameras_optional=True)
    except FileNotFoundError as exc:
        raise InputError(f"read_vgg: {exc.filename}: no such file") from None
    tracks = np.full(matches.shape + (2,), np.nan)
    for v in range(matches.shape[1]):
        seen = matches[:, v] >= 0
        tracks[seen, v] = corners[v][matches[seen, v]]
    return tracks, cameras


def _numbers(path, line, lineno, count=None, what="numbers"):
    tok = line.split()
    try:
        vals = [float(x) for x in tok]
    except ValueError:
        raise InputError(f"{path}:{lineno}: expected {what}, got {line.strip()[:60]!r}") from None
    if count is not None and len(vals) != count:
        raise InputError(f"{path}:{lineno}: expected {count} {what}, got {len(vals)}")
    if not all(math.isfinite(v) for v in vals):
        raise InputError(f"{path}:{lineno}: a number is not finite")
    return vals


def read_tracks(path):
    """A track file in the ``viff.xy`` layout: (t, m, 2) px, NaN where unseen (``-1 -1``, or
    any negative coordinate pair as VGG writes them). Blank lines and ``#`` comments are
    skipped; every track must have the same number of views."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"read_tracks: {path}: {exc.strerror or exc}") from None
    if "\0" in text:
        raise InputError(f"read_tracks: {path}:{text[:text.index(chr(0))].count(chr(10)) + 1}: a NUL byte")
    rows, width = [], None
    for lineno, line in enumerate(text.splitlines(), 1):
        body = line.split("#", 1)[0]
        if not body.strip():
            continue
        vals = _numbers(path, body, lineno)
        if len(vals) % 2 or not vals:
            raise InputError(f"{path}:{lineno}: expected pairs of numbers, got {len(vals)} numbers")
        if width is None:
            width = len(vals)
        elif len(vals) != width:
            raise InputError(f"{path}:{lineno}: {len(vals) // 2} views where the first track has {width // 2}")
        rows.append(vals)
    if not rows:
        raise InputError(f"read_tracks: {path}: no tracks")
    tracks = np.array(rows).reshape(len(rows), width // 2, 2)
    unseen = (tracks < 0).any(axis=2)
    tracks[unseen] = np.nan
    return tracks


def write_tracks(path, tracks):
    """Write tracks (t, m, 2), NaN where unseen, in the ``viff.xy`` layout (``-1 -1`` where
    unseen; coordinates must be >= 0 where seen, as pixel positions are in that format)."""
    tracks = np.asarray(tracks, dtype=np.float64)
    if tracks.ndim != 3 or tracks.shape[2] != 2:
        raise InputError(f"write_tracks: tracks must have shape (t, m, 2), got {tracks.shape}")
    seen = np.isfinite(tracks).all(axis=2)
    if np.isinf(tracks).any() or (np.isnan(tracks).any(axis=2) & ~np.isnan(tracks).all(axis=2)).any():
        raise InputError("write_tracks: an observation has one coordinate NaN or an infinite one")
    if (tracks[seen] < 0).any():
        raise InputError("write_tracks: a seen coordinate is negative (the format marks unseen by -1)")
    out = np.where(seen[..., None], tracks, -1.0).reshape(len(tracks), -1)
    with open(path, "w") as f:
        for row in out:
            f.write(" ".join(repr(float(v)) if v != -1.0 else "-1" for v in row) + "\n")


@dataclass
class BALProblem:
    """A Bundle Adjustment in the Large problem as read: ``cameras`` (c, 9) (Rodrigues
    rotation, translation, f, k1, k2), ``points`` (p, 3), ``observations`` (o, 2) px (BAL's
    frame: origin at the image centre, y up), ``camera_index`` and ``point_index`` (o,)."""

    cameras: np.ndarray
    points: np.ndarray
    observations: np.ndarray
    camera_index: np.ndarray
    point_index: np.ndarray

    def projection_matrices(self):
        """(c, 3, 4) projective cameras P = diag(-f, -f, 1) [R | t] (BAL's camera model
        without its radial distortion: P X ~ the observation, as ``bench_network_ba`` takes it)."""
        out = np.empty((len(self.cameras), 3, 4))
        for k, c in enumerate(self.cameras):
            R = _rodrigues(c[:3])
            out[k] = np.diag([-c[6], -c[6], 1.0]) @ np.hstack([R, c[3:6, None]])
        return out

    def tracks(self):
        """(p, c, 2) observations per point and camera, NaN where unseen."""
        t = np.full((len(self.points), len(self.cameras), 2), np.nan)
        t[self.point_index, self.camera_index] = self.observations
        return t


def _rodrigues(w):
    th = float(np.linalg.norm(w))
    if th < 1e-300:
        return np.eye(3)
    k = np.asarray(w, dtype=np.float64) / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * (K @ K)


def read_bal(path):
    """A Bundle Adjustment in the Large text problem (``problem-C-P-pre.txt``): a
    :class:`BALProblem`."""
    path = Path(path)
    try:
        with open(path) as f:
            head = f.readline()
            sizes = _numbers(path, head, 1, 3, "counts (cameras points observations)")
            nc, npt, no = (int(v) for v in sizes)
            if min(nc, npt, no) <= 0 or any(v != int(v) for v in sizes):
                raise InputError(f"{path}:1: counts must be positive integers, got {head.strip()!r}")
            obs = np.empty((no, 4))
            for k in range(no):
                obs[k] = _numbers(path, f.readline(), k + 2, 4, "numbers (camera point x y)")
            rest = f.read().split()
    except OSError as exc:
        raise InputError(f"read_bal: {path}: {exc.strerror or exc}") from None
    need = 9 * nc + 3 * npt
    if len(rest) != need:
        raise InputError(f"{path}: expected {need} camera and point parameters after the observations, got {len(rest)}")
    try:
        vals = np.array(rest, dtype=np.float64)
    except ValueError:
        raise InputError(f"{path}: a camera or point parameter is not a number") from None
    if not np.isfinite(vals).all() or not np.isfinite(obs).all():
        raise InputError(f"{path}: a number is not finite")
    ci, pi = obs[:, 0].astype(np.int64), obs[:, 1].astype(np.int64)
    if (ci != obs[:, 0]).any() or (pi != obs[:, 1]).any() or ci.min() < 0 or ci.max() >= nc or pi.min() < 0 \
            or pi.max() >= npt:
        bad = int(np.argmax((ci < 0) | (ci >= nc) | (pi < 0) | (pi >= npt) | (ci != obs[:, 0]) | (pi != obs[:, 1])))
        raise InputError(f"{path}:{bad + 2}: camera or point index out of range")
    return BALProblem(cameras=vals[: 9 * nc].reshape(nc, 9), points=vals[9 * nc:].reshape(npt, 3),
                      observations=obs[:, 2:].copy(), camera_index=ci, point_index=pi)


# ---------------------------------------------------------------- COLMAP text models

# model name -> (parameter count, K from the parameters); distortion is not modelled
_COLMAP_MODELS = {
    "SIMPLE_PINHOLE": (3, lambda p: (p[0], p[0], p[1], p[2])),
    "PINHOLE": (4, lambda p: (p[0], p[1], p[2], p[3])),
    "SIMPLE_RADIAL": (4, lambda p: (p[0], p[0], p[1], p[2])),
    "RADIAL": (5, lambda p: (p[0], p[0], p[1], p[2])),
    "OPENCV": (8, lambda p: (p[0], p[1], p[2], p[3])),
    "FULL_OPENCV": (12, lambda p: (p[0], p[1], p[2], p[3])),
}


def _colmap_lines(path, keep_blank=False):
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise InputError(f"read_colmap: {path}: {exc.strerror or exc}") from None
    for lineno, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("#") or (not keep_blank and not line.strip()):
            continue
        yield lineno, line


def _quat_to_R(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def read_colmap(folder):
    """A COLMAP text model (``cameras.txt``, ``images.txt``, ``points3D.txt`` in ``folder``)
    as (tracks (points, images, 2) px, NaN where unseen; cameras (images, 3, 4) = K [R | t];
    image names). Images and points are in the files' order; the camera models'
    distortion parameters are not applied (the observations are as COLMAP stores them).
    Models: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV."""
    folder = Path(folder)
    cams = {}
    f = folder / "cameras.txt"
    for lineno, line in _colmap_lines(f):
        tok = line.split()
        if len(tok) < 4:
            raise InputError(f"{f}:{lineno}: expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS")
        model = tok[1]
        if model not in _COLMAP_MODELS:
            raise InputError(f"{f}:{lineno}: camera model {model} is not supported ({', '.join(_COLMAP_MODELS)})")
        count, kfun = _COLMAP_MODELS[model]
        params = _numbers(f, " ".join(tok[4:]), lineno, count, f"{model} parameters")
        fx, fy, cx, cy = kfun(params)
        cams[tok[0]] = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    f = folder / "images.txt"
    images, names, obs = [], [], []
    # images.txt: two lines per image, its header and its POINTS2D line (X Y POINT3D_ID ...,
    # empty for an image without points): blank lines count here
    lines = list(_colmap_lines(f, keep_blank=True))
    while lines and not lines[-1][1].strip():
        lines.pop()
    if len(lines) % 2:
        lines.append((lines[-1][0] + 1, ""))
    for k in range(0, len(lines), 2):
        lineno, line = lines[k]
        tok = line.split()
        if len(tok) < 10:
            raise InputError(f"{f}:{lineno}: expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME")
        vals = _numbers(f, " ".join(tok[1:8]), lineno, 7, "numbers (QW QX QY QZ TX TY TZ)")
        if tok[8] not in cams:
            raise InputError(f"{f}:{lineno}: camera {tok[8]} is not in cameras.txt")
        P = cams[tok[8]] @ np.hstack([_quat_to_R(np.array(vals[:4])), np.array(vals[4:7])[:, None]])
        ln2, l2 = lines[k + 1]
        t2 = l2.split()
        if len(t2) % 3:
            raise InputError(f"{f}:{ln2}: expected triples X Y POINT3D_ID, got {len(t2)} entries")
        pts = [_numbers(f, " ".join(t2[i:i + 3]), ln2, 3, "numbers (X Y POINT3D_ID)") for i in range(0, len(t2), 3)]
        images.append((tok[0], P))
        names.append(" ".join(tok[9:]))
        obs.append(pts)
    index = {img_id: v for v, (img_id, _) in enumerate(images)}
    f = folder / "points3D.txt"
    tracks = []
    for lineno, line in _colmap_lines(f):
        tok = line.split()
        if len(tok) < 8 or (len(tok) - 8) % 2:
            raise InputError(f"{f}:{lineno}: expected POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)...")
        row = np.full((len(images), 2), np.nan)
        for i in range(8, len(tok), 2):
            img, idx = tok[i], int(tok[i + 1])
            if img not in index:
                raise InputError(f"{f}:{lineno}: image {img} is not in images.txt")
            v = index[img]
            if not 0 <= idx < len(obs[v]):
                raise InputError(f"{f}:{lineno}: image {img} has no point {idx}")
            row[v] = obs[v][idx][:2]
        tracks.append(row)
    cameras = np.stack([P for _, P in images]) if images else np.empty((0, 3, 4))
    return (np.array(tracks) if tracks else np.empty((0, len(images), 2))), cameras, names


def write_colmap(folder, tracks, K, R, t, names=None):
    """Write a COLMAP text model: one PINHOLE camera per image (K (m, 3, 3)), poses R (m, 3, 3)
    and t (m, 3) (x_cam = R X + t), tracks (p, m, 2) px (NaN where unseen) as the points
    (their 3D positions are written as zeros: COLMAP's files need them, the library does
    not). For tests and for handing tracks to COLMAP-based tools."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    tracks = np.asarray(tracks, dtype=np.float64)
    m = tracks.shape[1]
    names = names or [f"image{v:04d}.png" for v in range(m)]
    with open(folder / "cameras.txt", "w") as f:
        f.write("# Camera list with one line of data per camera:\n")
        for v in range(m):
            kv = [float(K[v][0, 0]), float(K[v][1, 1]), float(K[v][0, 2]), float(K[v][1, 2])]
            f.write(f"{v + 1} PINHOLE 1000 1000 " + " ".join(map(repr, kv)) + "\n")
    point2d = [[] for _ in range(m)]
    refs = []
    for p in range(len(tracks)):
        r = []
        for v in range(m):
            if np.isfinite(tracks[p, v]).all():
                r.append((v + 1, len(point2d[v])))
                point2d[v].append((float(tracks[p, v, 0]), float(tracks[p, v, 1]), p + 1))
        refs.append(r)
    with open(folder / "images.txt", "w") as f:
        f.write("# Image list with two lines of data per image:\n")
        for v in range(m):
            pose = [float(x) for x in _R_to_quat(np.asarray(R[v], dtype=np.float64))] + [float(x) for x in t[v]]
            f.write(f"{v + 1} " + " ".join(map(repr, pose)) + f" {v + 1} {names[v]}\n")
            f.write(" ".join(f"{x!r} {y!r} {pid}" for x, y, pid in point2d[v]) + "\n")
    with open(folder / "points3D.txt", "w") as f:
        f.write("# 3D point list with one line of data per point:\n")
        for p, r in enumerate(refs):
            f.write(f"{p + 1} 0 0 0 128 128 128 0 " + " ".join(f"{i} {k}" for i, k in r) + "\n")


def _R_to_quat(R):
    w = math.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return np.array([w, x, y, z])
