"""The trinocular model (PHT §3, §4, Appendix III): three cameras as retinal bases in
the paper's frame, fundamental matrices, epipolar and trinocular distances, the
convergence test of image points, and the full / minimal parameterisations.

Conventions (see ``include/trinocular/model.h`` and ``docs/model.md``): view indices
are 1-based as in the paper; chart columns are 1-based too (the paper's superscripts,
chart (3, 3, 3) is Eq. 8 / Eq. 14); triplets are rows ``x1 y1 x2 y2 x3 y3`` in pixels;
epipolar distances come in the order Epi12 Epi13 Epi23 Epi21 Epi31 Epi32, trinocular
ones Tr1 Tr2 Tr3 (collinear: Tr1A Tr1B Tr2A Tr2B Tr3A Tr3B); distances are signed.
"""
from __future__ import annotations

import ctypes
from enum import IntEnum

import numpy as np

from . import _lib
from ._lib import Error, InputError, check, int_arg, lib, positive_arg
from .geometry import DEFAULT_TOLERANCE, _real_array, _tolerance, _vector

__all__ = ["Model", "Params", "Convergence", "param_count", "param_map", "point_line_distance", "kernel_isa",
           "kernel_isa_list", "kernel_isa_available", "force_isa"]

# the Python names of the C enums; the values are the library's (trn_abi_enum)
_KINDS = {"full": _lib.enum("TRN_PARAMS_FULL"), "minimal": _lib.enum("TRN_PARAMS_MINIMAL")}
_ERRORS = {"tri-epi": _lib.enum("TRN_ERROR_TRI_EPI"), "epi": _lib.enum("TRN_ERROR_EPI"),
           "sampson": _lib.enum("TRN_ERROR_SAMPSON")}
_LOSSES = {"huber": _lib.enum("TRN_LOSS_HUBER"), "cauchy": _lib.enum("TRN_LOSS_CAUCHY")}


def _loss_arg(loss, where: str):
    """(trn_loss code, scale) of a ``('huber' | 'cauchy', scale)`` pair; InputError otherwise."""
    try:
        name, scale = loss
        code = _LOSSES[name]
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{where}loss must be None, ('huber', s) or ('cauchy', s), got {loss!r}") from None
    return code, positive_arg(scale, f"{where}the loss scale")


def _error(kind: str) -> int:
    try:
        return _ERRORS[kind]
    except (KeyError, TypeError):
        raise InputError(f"kind must be 'tri-epi', 'epi' or 'sampson', got {kind!r}") from None


def kernel_isa() -> str:
    """The instruction set the residual kernels run on ("scalar", "sse2", "avx2", "avx512", "neon")."""
    return lib.trn_kernel_isa().decode()


def kernel_isa_list() -> list:
    """The instruction sets compiled into the loaded library."""
    return lib.trn_kernel_isa_list().decode().split()


def kernel_isa_available(name: str) -> bool:
    """Is the ISA compiled in and runnable on this machine?"""
    return bool(lib.trn_kernel_isa_available(str(name).encode()))


def force_isa(name: str) -> None:
    """Run the kernels on ``name`` from now on ("auto" for the best); Error if unavailable."""
    st = lib.trn_kernel_force_isa(str(name).encode())
    if st != 0:
        raise InputError(f"force_isa({name!r}): {_lib.status_string(st)}; this machine runs: "
                    + " ".join(n for n in kernel_isa_list() if kernel_isa_available(n)), st)


def param_map(kind: str, collinear: bool, chart=(3, 3, 3)) -> np.ndarray:
    """Indices in the full (27,) vector of each parameter of ``kind`` (1-based chart)."""
    k = _kind(kind)
    out = (ctypes.c_int * 27)()
    n = lib.trn_param_map(k, int(bool(collinear)), _chart_c(chart) if k == 1 else None, out)
    if n < 0:
        raise InputError(f"param_map: bad arguments kind={kind!r} chart={chart!r}")
    return np.array(out[:n])


class Convergence(IntEnum):
    """Outcome of :meth:`Model.convergence` (PHT Prop. 3 / Prop. 4)."""

    CONVERGENT = 0
    EPIPOLAR = 1  # an epipolar constraint fails: two rays are skew
    TRIFOCAL_PLANE = 2  # epipolar constraints hold; rays in the trifocal plane, no common point
    BASELINE_PLANE = 3  # collinear: epipolar constraints hold; rays in a plane through the baseline

    @property
    def description(self) -> str:
        return lib.trn_convergence_string(int(self)).decode()


def _kind(kind: str) -> int:
    try:
        return _KINDS[kind]
    except (KeyError, TypeError):
        raise InputError(f"kind must be 'full' or 'minimal', got {kind!r}") from None


def param_count(kind: str, collinear: bool) -> int:
    """Length of a parameter vector: 27 (full), 18 (minimal), 16 (minimal, collinear)."""
    return lib.trn_param_count(_kind(kind), int(bool(collinear)))


def _chart_c(chart) -> ctypes.Array:
    try:
        cols = [int(c) for c in chart]
    except (TypeError, ValueError):
        raise InputError(f"chart must be three column indices in 1..3, got {chart!r}") from None
    if len(cols) != 3 or any(c not in (1, 2, 3) for c in cols):
        raise InputError(f"chart must be three column indices in 1..3, got {chart!r}")
    return (ctypes.c_int * 3)(*[c - 1 for c in cols])


def point_line_distance(u, line) -> float:
    """Signed distance of the homogeneous image point u (3,) to the line (3,)."""
    u, line = _vector(u, 3, "u"), _vector(line, 3, "line")
    out = ctypes.c_double()
    check(lib.trn_point_line_distance(u, line, ctypes.byref(out)), "point_line_distance")
    return out.value


def _triplets(triplets) -> np.ndarray:
    t = _real_array(triplets, "triplets")
    if t.ndim == 1 and t.shape == (6,):
        t = t[None, :]
    if t.ndim != 2 or t.shape[1] != 6:
        raise InputError(f"triplets must have shape (n, 6) = x1 y1 x2 y2 x3 y3, got {t.shape}")
    return np.ascontiguousarray(t)


class Params(np.ndarray):
    """A parameter vector from :meth:`Model.to_params`: the numbers, as any float array, and
    what :meth:`Model.from_params` needs to give the same model back: ``kind``,
    ``collinear``, ``chart`` (1-based, minimal kind; None for full) and ``H`` (the frame of the
    model the numbers were taken from: for the minimal kind, its normal form's). Arithmetic
    and slicing give plain arrays; only the vector itself carries them."""

    def __new__(cls, values, kind, collinear, chart, H):
        obj = np.asarray(values, dtype=float).view(cls)
        obj.kind, obj.collinear, obj.chart, obj.H = kind, bool(collinear), chart, np.array(H, dtype=float)
        return obj

    def __array_finalize__(self, obj):
        for name in ("kind", "collinear", "chart", "H"):
            setattr(self, name, getattr(obj, name, None))

    def __array_wrap__(self, out, context=None, return_scalar=False):  # results of ufuncs: plain arrays
        out = np.asarray(out)
        return out[()] if return_scalar else out

    def __getitem__(self, key):
        return np.asarray(self)[key]


class Model:
    """Three cameras in the paper's frame: ``pi`` (3, 4, 3) retinal bases, ``H`` (4, 4)
    the homography from the caller's frame to the model's, ``collinear`` (bool), and
    ``chart`` (the 1-based chart of the minimal form, or None if none is usable)."""

    def __init__(self, c_model: _lib.Model, chart=None):
        self._m = c_model
        self.chart = tuple(chart) if chart is not None else None

    # ----------------------------------------------------------- construction
    @classmethod
    def from_cameras(cls, P, x0=None, collinear=None, x3=None, collinear_tol: float = 1e-8) -> "Model":
        """Model of three 3x4 projection matrices ``P`` (3, 3, 4).

        ``x0`` (4,) places x0 in the caller's frame (default: where it projects at infinity
        in all three images, PHT §4.1); ``x3`` likewise for collinear pinholes.
        ``collinear``: None decides with ``collinear_tol``; True/False forces it.
        """
        P = _real_array(P, "P")
        if P.shape != (3, 3, 4):
            raise InputError(f"P must have shape (3, 3, 4), got {P.shape}")
        opts = _lib.ModelOptions()
        lib.trn_model_options_init(ctypes.byref(opts))
        opts.collinear_tol = _tolerance(collinear_tol)
        opts.collinear = -1 if collinear is None else int(bool(collinear))
        keep = []
        for name, value in (("x0", x0), ("x3", x3)):
            if value is not None:
                v = _vector(value, 4, name)
                keep.append(v)
                setattr(opts, name, v.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        m = _lib.Model()
        check(lib.trn_model_from_cameras(np.ascontiguousarray(P).reshape(36), ctypes.byref(opts),
                                         ctypes.byref(m)), "Model.from_cameras")
        model = cls(m)
        model.chart = model._best_chart_or_none()
        return model

    @classmethod
    def from_params(cls, params, kind: str = "minimal", collinear: bool | None = None, chart=None,
                    H=None) -> "Model":
        """Inverse of :meth:`to_params`: ``Model.from_params(m.to_params(kind), kind)`` is the
        model ``m`` (for the minimal kind, its normal form: the same cameras up to the frame,
        the same distances). ``collinear``, ``chart`` (1-based, minimal kind) and ``H`` (4, 4)
        default to what a :class:`Params` vector carries, otherwise to False, (3, 3, 3) and
        the identity; given, they override it (a vector of another kind or pinhole layout is
        refused)."""
        carried = isinstance(params, Params)
        if carried and params.kind != kind:
            raise InputError(f"from_params: the vector is of kind {params.kind!r}, not {kind!r}")
        if carried and collinear is not None and bool(collinear) != params.collinear:
            raise InputError(f"from_params: the vector is of collinear={params.collinear}, not {bool(collinear)}")
        if collinear is None:
            collinear = params.collinear if carried else False
        if chart is None:
            chart = params.chart if carried and params.chart is not None else (3, 3, 3)
        if H is None and carried:
            H = params.H
        k = _kind(kind)
        n = lib.trn_param_count(k, int(bool(collinear)))
        p = _real_array(params, "params")
        if p.shape != (n,):
            raise InputError(f"params for kind={kind!r}, collinear={bool(collinear)} must have shape ({n},), got {p.shape}")
        ch = _chart_c(chart)
        Hp = None
        if H is not None:
            Ha = _real_array(H, "H")
            if Ha.shape != (4, 4):
                raise InputError(f"H must have shape (4, 4), got {Ha.shape}")
            Hc = np.ascontiguousarray(Ha).reshape(16)
            Hp = Hc.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        m = _lib.Model()
        check(lib.trn_model_from_params(k, int(bool(collinear)), ch, np.ascontiguousarray(p), Hp,
                                        ctypes.byref(m)), "Model.from_params")
        return cls(m, chart=tuple(chart) if k == 1 else None)

    # ----------------------------------------------------------- attributes
    @property
    def pi(self) -> np.ndarray:
        return np.array(self._m.pi[:]).reshape(3, 4, 3)

    @property
    def H(self) -> np.ndarray:
        return np.array(self._m.H[:]).reshape(4, 4)

    @property
    def collinear(self) -> bool:
        return bool(self._m.collinear)

    @property
    def x0(self) -> np.ndarray:
        """The place of x0 in the caller's frame (unit (4,))."""
        return self._x0_x3()[0]

    @property
    def x3(self) -> np.ndarray:
        """The place of x3 in the caller's frame (unit (4,); used by collinear models)."""
        return self._x0_x3()[1]

    def _x0_x3(self):
        a, b = np.empty(4), np.empty(4)
        check(lib.trn_model_x0(ctypes.byref(self._m), a, b), "Model.x0")
        return a, b

    def cameras(self) -> np.ndarray:
        """The cameras (3, 3, 4) in the caller's frame, each unit Frobenius norm."""
        out = np.empty(36)
        check(lib.trn_model_cameras(ctypes.byref(self._m), out), "Model.cameras")
        return out.reshape(3, 3, 4)

    def fundamental(self, i: int, j: int) -> np.ndarray:
        """F_ij (3, 3) with u_i^T F_ij u_j = 0, 1-based views (Prop. 5 / 6)."""
        out = np.empty(9)
        check(lib.trn_model_fundamental(ctypes.byref(self._m), int_arg(i, "i", 1, 3), int_arg(j, "j", 1, 3), out),
              "Model.fundamental")
        return out.reshape(3, 3)

    def epipolar_line(self, i: int, j: int, uj) -> np.ndarray:
        """E_ij(u_j) = F_ij u_j, the line (3,) of image i."""
        uj = _vector(uj, 3, "uj")
        out = np.empty(3)
        check(lib.trn_model_epipolar_line(ctypes.byref(self._m), int_arg(i, "i", 1, 3), int_arg(j, "j", 1, 3), uj, out),
              "Model.epipolar_line")
        return out

    def trinocular_lines(self, u1, u2, u3) -> np.ndarray:
        """Trinocular lines (3, 3) (collinear (6, 3)) of homogeneous image points (Eq. 9 / 13)."""
        u = np.concatenate([_vector(x, 3, n) for x, n in ((u1, "u1"), (u2, "u2"), (u3, "u3"))])
        out = np.empty(18)
        count = ctypes.c_int()
        check(lib.trn_model_trinocular_lines(ctypes.byref(self._m), u, out, ctypes.byref(count)),
              "Model.trinocular_lines")
        return out[: 3 * count.value].reshape(count.value, 3)

    def _distances(self, triplets, want_epi: bool):
        t = _triplets(triplets)
        n = t.shape[0]
        ntri = lib.trn_model_trinocular_count(ctypes.byref(self._m))
        epi, tri = np.empty((n, 6)), np.empty((n, ntri))
        if n:
            dp = ctypes.POINTER(ctypes.c_double)
            ep = epi.ctypes.data_as(dp) if want_epi else None
            tp = None if want_epi else tri.ctypes.data_as(dp)
            check(lib.trn_model_distances(ctypes.byref(self._m), n, t.reshape(-1), 6, ep, 6, tp, ntri),
                  "Model.distances")
        return epi if want_epi else tri

    def epipolar_distances(self, triplets) -> np.ndarray:
        """(n, 6) signed distances Epi12 Epi13 Epi23 Epi21 Epi31 Epi32 of pixel triplets (n, 6)."""
        return self._distances(triplets, True)

    def trinocular_distances(self, triplets) -> np.ndarray:
        """(n, 3) signed distances Tr1 Tr2 Tr3, or (n, 6) Tr1A Tr1B Tr2A Tr2B Tr3A Tr3B (collinear)."""
        return self._distances(triplets, False)

    def convergence(self, triplet, tol: float = DEFAULT_TOLERANCE) -> Convergence:
        """Why the visual rays of a pixel triplet (6,) do or do not converge (Prop. 3 / 4)."""
        t = _triplets(triplet)
        if t.shape[0] != 1:
            raise InputError(f"convergence takes one triplet (6,), got {t.shape[0]} rows")
        x1, y1, x2, y2, x3, y3 = t[0]
        u = np.array([x1, y1, 1.0, x2, y2, 1.0, x3, y3, 1.0])
        out = ctypes.c_int()
        check(lib.trn_model_converges(ctypes.byref(self._m), u, _tolerance(tol), ctypes.byref(out)),
              "Model.convergence")
        return Convergence(out.value)

    def converges(self, triplet, tol: float = DEFAULT_TOLERANCE) -> bool:
        """Do the visual rays of a pixel triplet (6,) meet in one point (Prop. 3 / 4)?"""
        return self.convergence(triplet, tol) == Convergence.CONVERGENT

    # ----------------------------------------------------------- parameterisations
    def chart_quality(self, chart) -> float:
        """Quality in [0, 1] of a 1-based chart for the minimal form."""
        q = ctypes.c_double()
        check(lib.trn_model_chart_quality(ctypes.byref(self._m), _chart_c(chart), ctypes.byref(q)),
              "Model.chart_quality")
        return q.value

    def best_chart(self):
        """(chart, quality): the best of the 27 charts; raises Error if none is usable."""
        ch, q = (ctypes.c_int * 3)(), ctypes.c_double()
        check(lib.trn_model_best_chart(ctypes.byref(self._m), ch, ctypes.byref(q)), "Model.best_chart")
        return tuple(c + 1 for c in ch), q.value

    def _best_chart_or_none(self):
        ch, q = (ctypes.c_int * 3)(), ctypes.c_double()
        st = lib.trn_model_best_chart(ctypes.byref(self._m), ch, ctypes.byref(q))
        return tuple(c + 1 for c in ch) if st == 0 else None

    def general_configuration(self, tol: float = DEFAULT_TOLERANCE):
        """(bool, margin): Lemma 4 / Lemma 5 general configuration."""
        g, margin = ctypes.c_int(), ctypes.c_double()
        check(lib.trn_model_general_configuration(ctypes.byref(self._m), _tolerance(tol), ctypes.byref(g),
                                                  ctypes.byref(margin)), "Model.general_configuration")
        return bool(g.value), margin.value

    def _chart_or_raise(self, chart):
        chart = self.chart if chart is None else chart
        if chart is None:
            raise InputError("no chart of this model reaches the quality needed for the minimal form", 7)
        return chart

    def normal_form(self, chart=None) -> "Model":
        """The model moved to the normal form of Eq. 8 / Eq. 14 (PHT Prop. 7 / 8) for a chart
        (default: ``self.chart``); same cameras, x0 (x3) moved."""
        chart = self._chart_or_raise(chart)
        out = _lib.Model()
        check(lib.trn_model_normal_form(ctypes.byref(self._m), _chart_c(chart), ctypes.byref(out)),
              "Model.normal_form")
        return Model(out, chart=chart)

    def to_params(self, kind: str = "minimal", chart=None) -> "Params":
        """Parameter vector (27,) full, or (18,) / (16,) minimal for ``chart`` (default
        ``self.chart``): a :class:`Params`, which carries the kind, the pinholes' layout, the
        chart and the frame so that :meth:`from_params` gives the model back."""
        k = _kind(kind)
        used = tuple(self._chart_or_raise(chart)) if k == 1 else None
        ch = _chart_c(used) if k == 1 else None
        out = np.empty(lib.trn_param_count(k, self._m.collinear))
        check(lib.trn_model_to_params(ctypes.byref(self._m), k, ch, out), "Model.to_params")
        H = self.normal_form(used).H if k == 1 else self.H
        return Params(out, kind, self.collinear, used, H)

    # ----------------------------------------------------------- kernels
    def _params_args(self, params, chart):
        k = _kind(params)
        ch = None
        if k == 1:
            ch = _chart_c(self._chart_or_raise(chart))
        return k, ch

    def residuals(self, triplets, kind: str = "tri-epi", params: str = "full", jacobian: bool = False,
                  chart=None):
        """Residuals (n, k) of pixel triplets (n, 6): 6 epipolar then 3 (collinear 6)
        trinocular distances for ``kind='tri-epi'``, the 6 epipolar ones for ``'epi'``, the 3
        whitened first-order residuals for ``'sampson'`` (|r|^2 ~ the triplet's squared
        geometric distance; residual.h, res_sampson).
        With ``jacobian=True`` also J (n*k, p) with respect to the ``params`` ('full': 27;
        'minimal': 18 / 16 for ``chart``, default ``self.chart``)."""
        e = _error(kind)
        t = _triplets(triplets)
        n = t.shape[0]
        k = lib.trn_residual_count(ctypes.byref(self._m), e)
        r = np.empty((n, k))
        if not jacobian:
            if n:
                check(lib.trn_residuals(ctypes.byref(self._m), e, n, t.reshape(-1), 6, r.reshape(-1), k),
                      "Model.residuals")
            return r
        pk, ch = self._params_args(params, chart)
        p = lib.trn_param_count(pk, self._m.collinear)
        J = np.empty((n * k, p))
        if n:
            check(lib.trn_residuals_jacobian(ctypes.byref(self._m), e, pk, ch, n, t.reshape(-1), 6, r.reshape(-1),
                                             J.reshape(-1)), "Model.residuals")
        return r, J

    def sampson_correct(self, triplets) -> np.ndarray:
        """First-order corrected triplets (n, 6): each row moved to where, to first order,
        it corresponds exactly (trn_sampson_correct); |u - u'| is the norm of its
        'sampson' residuals."""
        t = _triplets(triplets)
        out = np.empty_like(t)
        if t.shape[0]:
            check(lib.trn_sampson_correct(ctypes.byref(self._m), t.shape[0], t.reshape(-1), 6, out.reshape(-1), 6),
                  "Model.sampson_correct")
        return out

    def residuals_f32(self, triplets, kind: str = "tri-epi") -> np.ndarray:
        """float32 residuals (n, k) of float32 triplets (for scoring many models); not 'sampson'."""
        e = _error(kind)
        if e == _ERRORS["sampson"]:
            raise InputError("residuals_f32: kind 'sampson' has no float32 kernel; use 'tri-epi' or 'epi'")
        t = _triplets(triplets).astype(np.float32)
        n = t.shape[0]
        k = lib.trn_residual_count(ctypes.byref(self._m), e)
        r = np.empty((n, k), dtype=np.float32)
        if n:
            check(lib.trn_residuals_f32(ctypes.byref(self._m), e, n, t.reshape(-1), 6, r.reshape(-1), k),
                  "Model.residuals_f32")
        return r

    def normal_equations(self, triplets, kind: str = "tri-epi", params: str = "full", loss=None, chart=None,
                         cost_only: bool = False):
        """(cost, JtJ (p, p), Jtr (p,)) with cost = 1/2 sum rho(r^2), accumulated without storing J;
        ``loss`` None, ('huber', scale) or ('cauchy', scale) in px (IRLS weights). For
        kind='sampson' JtJ is that of the projected Jacobian (residual.h), Jtr the exact
        gradient. ``cost_only``: the cost alone (trn_normal_cost), at the price of the residuals."""
        opts = _lib.NormalOptions()
        lib.trn_normal_options_init(ctypes.byref(opts))
        opts.error = _error(kind)
        pk, ch = self._params_args(params, chart)
        opts.params = pk
        if ch is not None:
            opts.chart[:] = ch[:]
        if loss is not None:
            opts.loss, opts.loss_scale = _loss_arg(loss, "")
        t = _triplets(triplets)
        if cost_only:
            cost = ctypes.c_double()
            check(lib.trn_normal_cost(ctypes.byref(self._m), t.shape[0], t.reshape(-1), 6, ctypes.byref(opts),
                                      ctypes.byref(cost)), "Model.normal_equations")
            return cost.value
        p = lib.trn_param_count(pk, self._m.collinear)
        cost, JtJ, Jtr = ctypes.c_double(), np.empty((p, p)), np.empty(p)
        check(lib.trn_normal_equations(ctypes.byref(self._m), t.shape[0], t.reshape(-1), 6, ctypes.byref(opts),
                                       ctypes.byref(cost), JtJ.reshape(-1), Jtr), "Model.normal_equations")
        return cost.value, JtJ, Jtr

    def __repr__(self) -> str:
        return f"Model(collinear={self.collinear}, chart={self.chart})"
