"""Line geometry of P^3 (PHT §2): Plücker vectors, join matrices, the minors
T0..T3, the six configurations of three lines and their convergence.

All arrays are float64; inputs are converted (``np.asarray(x, dtype=float64)``)
and checked for shape; NaN/Inf and degenerate inputs raise :class:`trinocular.Error`
carrying the C status. Tolerances are relative (see ``include/trinocular/geometry.h``,
"Tolerances").
"""
from __future__ import annotations

import ctypes
from enum import IntEnum

import numpy as np

from ._lib import Error, InputError, check, int_arg, lib, seed_arg

__all__ = [
    "LineConfig",
    "DEFAULT_TOLERANCE",
    "plucker",
    "bilinear",
    "is_line",
    "lines_coplanar",
    "join_matrix",
    "plane_through_line_point",
    "point_on_line",
    "ray",
    "line_minors",
    "classify_lines",
    "lines_converge",
    "line_config_example",
    "join_system_converges",
    "reduced_minor",
    "reduced_minors_converge",
    "fundamental_quadrics",
    "ambiguous_ray_triples",
    "line_config_string",
    "transversal_family_string",
]

DEFAULT_TOLERANCE: float = lib.trn_default_tolerance()


class LineConfig(IntEnum):
    """Configurations of three lines, PHT Lemma 1 (0: two lines are the same)."""

    NOT_DISTINCT = 0
    CONCURRENT = 1
    FLAT_PENCIL = 2
    TRIANGLE = 3
    TWO_PAIRS_COPLANAR = 4
    ONE_PAIR_COPLANAR = 5
    PAIRWISE_SKEW = 6


def _vector(x, n: int, name: str) -> np.ndarray:
    a = _real_array(x, name)
    if a.shape != (n,):
        raise InputError(f"{name} must have shape ({n},), got {a.shape}")
    return np.ascontiguousarray(a)


def _real_array(x, name: str) -> np.ndarray:
    try:
        a = np.asarray(x)
    except Exception as exc:  # ragged lists and the like
        raise InputError(f"{name} is not an array: {exc}") from exc
    if a.dtype.kind not in "iuf":
        raise InputError(f"{name} must be real numbers, got dtype {a.dtype}"
                         + (" (bool arrays are refused: they are masks, not coordinates)" if a.dtype.kind == "b" else ""))
    # native float64 on 8-byte boundaries: an array unpickled from a buffer (a Dask worker's,
    # np.frombuffer at an offset) can start anywhere, and C reads doubles aligned
    return np.require(a, dtype=np.float64, requirements=["ALIGNED"])


def _tolerance(tol) -> float:
    try:
        return float(tol)
    except (TypeError, ValueError) as exc:
        raise InputError(f"tol must be a number, got {tol!r}") from exc


def plucker(x, y) -> np.ndarray:
    """Plücker vector (6,) of the line x ∨ y through two points (4,) of P^3 (PHT Eq. 1).

    Not normalised: u = x4 y[:3] - y4 x[:3], v = x[:3] × y[:3].
    """
    x, y = _vector(x, 4, "x"), _vector(y, 4, "y")
    out = np.empty(6)
    check(lib.trn_plucker(x, y, out), "plucker")
    return out


def bilinear(l, m) -> float:
    """The bilinear form (l|m) = a·d + b·c of two 6-vectors l = (a; b), m = (c; d)."""
    l, m = _vector(l, 6, "l"), _vector(m, 6, "m")
    out = ctypes.c_double()
    check(lib.trn_bilinear(l, m, ctypes.byref(out)), "bilinear")
    return out.value


def is_line(xi, tol: float = DEFAULT_TOLERANCE) -> bool:
    """Klein test: |(xi|xi)| <= tol ‖xi‖² for a non-zero 6-vector."""
    xi = _vector(xi, 6, "xi")
    out = ctypes.c_int()
    check(lib.trn_is_line(xi, _tolerance(tol), ctypes.byref(out)), "is_line")
    return bool(out.value)


def lines_coplanar(l, m, tol: float = DEFAULT_TOLERANCE) -> bool:
    """Do two lines intersect: |(l|m)| <= tol ‖l‖ ‖m‖?"""
    l, m = _vector(l, 6, "l"), _vector(m, 6, "m")
    out = ctypes.c_int()
    check(lib.trn_lines_coplanar(l, m, _tolerance(tol), ctypes.byref(out)), "lines_coplanar")
    return bool(out.value)


def join_matrix(xi) -> np.ndarray:
    """The 4x4 join matrix [xi∨] = [[u]×, v; -v^T, 0] of a line (PHT Eq. 2)."""
    xi = _vector(xi, 6, "xi")
    out = np.empty(16)
    check(lib.trn_join_matrix(xi, out), "join_matrix")
    return out.reshape(4, 4)


def plane_through_line_point(xi, x) -> np.ndarray:
    """The plane (4,) xi ∨ x = [xi∨] x through a line and a point not on it."""
    xi, x = _vector(xi, 6, "xi"), _vector(x, 4, "x")
    out = np.empty(4)
    check(lib.trn_plane_through_line_point(xi, x, out), "plane_through_line_point")
    return out


def point_on_line(xi, x, tol: float = DEFAULT_TOLERANCE) -> bool:
    """Does the point x (4,) lie on the line xi (6,): ‖[xi∨] x‖ <= tol ‖xi‖ ‖x‖?"""
    xi, x = _vector(xi, 6, "xi"), _vector(x, 4, "x")
    out = ctypes.c_int()
    check(lib.trn_point_on_line(xi, x, _tolerance(tol), ctypes.byref(out)), "point_on_line")
    return bool(out.value)


def ray(c, Pi, u) -> np.ndarray:
    """The visual ray c ∨ (Pi u), (6,), of the image point u (3,) of the camera with
    pinhole c (4,) and retinal basis Pi (4, 3) (PHT §3.3)."""
    c, u = _vector(c, 4, "c"), _vector(u, 3, "u")
    P = _real_array(Pi, "Pi")
    if P.shape != (4, 3):
        raise InputError(f"Pi must have shape (4, 3), got {P.shape}")
    out = np.empty(6)
    check(lib.trn_ray(c, np.ascontiguousarray(P).reshape(12), u, out), "ray")
    return out


def line_minors(xi1, xi2, xi3) -> np.ndarray:
    """The minors (T0, T1, T2, T3) = (D456, D234, D315, D126) of [xi1 xi2 xi3] (PHT Eq. 3).

    Each argument is a line (6,) or a batch of lines (n, 6); (6,) arguments are
    broadcast against the batch. Returns (4,) for three single lines, else (n, 4).
    """
    arrs = [_real_array(a, name) for a, name in ((xi1, "xi1"), (xi2, "xi2"), (xi3, "xi3"))]
    n = None
    for a, name in zip(arrs, ("xi1", "xi2", "xi3")):
        if a.ndim == 1 and a.shape == (6,):
            continue
        if a.ndim == 2 and a.shape[1] == 6:
            if n is not None and a.shape[0] != n:
                raise InputError(f"line_minors: batch sizes differ ({n} and {a.shape[0]} in {name})")
            n = a.shape[0]
            continue
        raise InputError(f"{name} must have shape (6,) or (n, 6), got {a.shape}")
    if n is None:
        out = np.empty(4)
        a, b, c = (np.ascontiguousarray(x) for x in arrs)
        check(lib.trn_line_minors(a, b, c, out), "line_minors")
        return out
    out = np.empty((n, 4))
    if n == 0:
        return out
    args = []
    for a in arrs:
        a = np.ascontiguousarray(a)
        args += [a.reshape(-1), 0 if a.ndim == 1 else 6]
    check(lib.trn_line_minors_batch(n, *args, out.reshape(-1), 4), "line_minors")
    return out


def classify_lines(xi1, xi2, xi3, tol: float = DEFAULT_TOLERANCE) -> int:
    """Configuration of three lines, 1..6 as in PHT Lemma 1, 0 when two are the same line.

    Returns a :class:`LineConfig` (an ``int``).
    """
    a, b, c = (_vector(x, 6, n) for x, n in ((xi1, "xi1"), (xi2, "xi2"), (xi3, "xi3")))
    out = ctypes.c_int()
    check(lib.trn_classify_lines(a, b, c, _tolerance(tol), ctypes.byref(out)), "classify_lines")
    return LineConfig(out.value)


def lines_converge(xi1, xi2, xi3, tol: float = DEFAULT_TOLERANCE):
    """Do three distinct lines meet in one point (PHT Prop. 2)?

    Returns ``(True, point)`` with the unit common point (4,), or ``(False, None)``.
    Raises :class:`trinocular.Error` when two of the lines are the same line.
    """
    a, b, c = (_vector(x, 6, n) for x, n in ((xi1, "xi1"), (xi2, "xi2"), (xi3, "xi3")))
    conv = ctypes.c_int()
    point = np.empty(4)
    check(lib.trn_lines_converge(a, b, c, _tolerance(tol), ctypes.byref(conv), point), "lines_converge")
    return (True, point) if conv.value else (False, None)


def line_config_example(config: int, seed: int = 0):
    """Three lines (3, 6) in the configuration ``config`` (0..6) of PHT Lemma 1, from a seed."""
    out = np.empty((3, 6))
    check(lib.trn_line_config_example(int_arg(config, "config", -2**31, 2**31 - 1), seed_arg(seed), out[0], out[1],
                                      out[2]),
          "line_config_example")
    return out


def line_config_string(config: int) -> str:
    """Description of a configuration of Lemma 1."""
    return lib.trn_line_config_string(int(config)).decode()


def transversal_family_string(config: int) -> str:
    """The family of transversals of a configuration (PHT Lemma 2)."""
    return lib.trn_transversal_family_string(int(config)).decode()


def _three_lines(xi1, xi2, xi3):
    return tuple(_vector(x, 6, n) for x, n in ((xi1, "xi1"), (xi2, "xi2"), (xi3, "xi3")))


def _index(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be an integer, got {value!r}")
    return int(value)


def join_system_converges(xi1, xi2, xi3, tol: float = DEFAULT_TOLERANCE):
    """Do three lines meet in a point, by the 12x4 join-matrix system of PHT Eq. 19?

    The smallest singular value s4 of the stacked join matrices of the unit lines gives
    the residual s4 / sqrt(3) in [0, 1] (a sine); the lines meet when it is <= tol.
    Unlike :func:`lines_converge` (Prop. 2) two equal lines are allowed.
    Returns ``(True, point)`` with the unit common point (4,), or ``(False, None)``.
    Raises :class:`trinocular.Error` when the three are the same line.
    """
    a, b, c = _three_lines(xi1, xi2, xi3)
    conv = ctypes.c_int()
    point = np.empty(4)
    res = ctypes.c_double()
    check(lib.trn_join_system_converges(a, b, c, _tolerance(tol), ctypes.byref(conv), point,
                                        ctypes.byref(res)), "join_system_converges")
    return (True, point) if conv.value else (False, None)


def reduced_minor(xi1, xi2, xi3, i: int, j: int, k: int, l: int) -> float:
    """The reduced minor A_ijkl of PHT Eq. 20 of the lines λ = xi1, μ = xi2, ν = xi3.

    Rows i != j of [λ∨], k of [μ∨], l of [ν∨], each in 0..3 (row r is the plane
    through the line and the fundamental point x_r; row 0 is the matrix's fourth row).
    A_ijkl = Det[λ̄_i; λ̄_j; μ̄_k; ν̄_l] / (λ | x_i ∨ x_j), which is Eq. 20 for
    (i, j) = (1, 2) and the same value for every pair (see ``trn_reduced_minor``).
    Eq. 21: A_1211 = -D234, A_1222 = -D315, ...
    """
    a, b, c = _three_lines(xi1, xi2, xi3)
    out = ctypes.c_double()
    idx = [_index(v, n) for v, n in ((i, "i"), (j, "j"), (k, "k"), (l, "l"))]
    check(lib.trn_reduced_minor(a, b, c, *idx, ctypes.byref(out)), "reduced_minor")
    return out.value


def reduced_minors_converge(xi1, xi2, xi3, pair=None, tol: float = DEFAULT_TOLERANCE):
    """Do three distinct lines meet, by Prop. B of PHT (Appendix II)?

    Tests A_jkjj = A_jkjk = A_jkkj = A_jkkk = 0 for the pair ``(j, k)``, 0 <= j < k <= 3,
    or for the best-conditioned pair when ``pair`` is None. Returns ``(converge, (j, k))``.
    Raises :class:`trinocular.Error` when two lines are the same line or the line x_j x_k
    meets xi2 or xi3 (the hypothesis of Prop. B).
    """
    a, b, c = _three_lines(xi1, xi2, xi3)
    if pair is None:
        j, k = -1, -1
    else:
        try:
            j, k = pair
        except (TypeError, ValueError) as exc:
            raise InputError(f"pair must be two integers (j, k), got {pair!r}") from exc
        j, k = _index(j, "pair[0]"), _index(k, "pair[1]")
    conv = ctypes.c_int()
    used = (ctypes.c_int * 2)()
    check(lib.trn_reduced_minors_converge(a, b, c, j, k, _tolerance(tol), ctypes.byref(conv), used),
          "reduced_minors_converge")
    return bool(conv.value), (used[0], used[1])


def fundamental_quadrics(c1, c2, c3) -> np.ndarray:
    """Orthonormal basis (3, 6) of the quadrics through x0..x3 and the points c1, c2, c3
    (PHT Eq. 23): rows of coefficients (a, b, c, d, e, f) of
    a x1x2 + b x1x3 + c x1x4 + d x2x3 + e x2x4 + f x3x4 = 0."""
    p = [_vector(x, 4, n) for x, n in ((c1, "c1"), (c2, "c2"), (c3, "c3"))]
    out = np.empty(18)
    check(lib.trn_fundamental_quadrics(*p, out), "fundamental_quadrics")
    return out.reshape(3, 6)


def ambiguous_ray_triples(c1, c2, c3, n: int, seed: int = 0) -> np.ndarray:
    """``n`` triples (n, 3, 6) of pairwise skew unit rays through the pinholes c1, c2, c3
    (4,) that satisfy T0 = T1 = T2 = T3 = 0 (PHT Prop. A): each triple lies in one ruling
    of a random ruled quadric through the pinholes and the fundamental points."""
    p = [_vector(x, 4, name) for x, name in ((c1, "c1"), (c2, "c2"), (c3, "c3"))]
    n = _index(n, "n")
    if n < 0:
        raise InputError(f"n must be >= 0, got {n}")
    if not 0 <= seed < 2**64:
        raise InputError(f"seed must be in [0, 2**64), got {seed}")
    out = np.empty((n, 3, 6))
    check(lib.trn_ambiguous_ray_triples(*p, n, seed_arg(seed), out.reshape(-1) if n else np.empty(1)),
          "ambiguous_ray_triples")
    return out
