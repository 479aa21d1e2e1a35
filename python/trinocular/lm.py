"""A generic Levenberg–Marquardt solver (trinocular/lm.h) for Python callbacks. The
estimator never goes through Python."""
from __future__ import annotations

import ctypes

import numpy as np

from . import _lib
from ._lib import InputError, NumericalError, check, int_arg, lib

__all__ = ["lm_solve"]

_OPTION_NAMES = ("max_iterations", "function_tolerance", "gradient_tolerance", "parameter_tolerance",
                 "initial_damping", "diagonal_scaling", "min_diagonal", "max_diagonal")


def lm_solve(fun, x0, jac=None, **options):
    """Minimise 1/2 sum fun(x)^2 from x0.

    ``fun(x) -> (m,)`` residuals; ``jac(x) -> (m, n)`` its Jacobian (default: central
    differences). Options as in ``trn_lm_options``: max_iterations (100),
    function_tolerance (1e-10), gradient_tolerance (1e-12), parameter_tolerance (1e-10),
    initial_damping (1e-4), diagonal_scaling (True), min_diagonal, max_diagonal.
    Returns a dict: x, cost, and the report fields (initial_cost, iterations, termination
    as a string, ...). An exception raised by a callback is re-raised after the solver
    stops (the point that raised it counts as rejected).
    """
    x = np.array(x0, dtype=np.float64).ravel().copy()
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise InputError("lm_solve: x0 must be a non-empty array of finite numbers")
    r0 = np.asarray(fun(x.copy()), dtype=np.float64).ravel()
    m, n = r0.size, x.size
    if m == 0:
        raise InputError("lm_solve: fun returned no residuals")
    errors = []

    def numeric_jac(xx):
        J = np.empty((m, n))
        for k in range(n):
            h = 1e-7 * max(1.0, abs(xx[k]))
            xp, xm = xx.copy(), xx.copy()
            xp[k] += h
            xm[k] -= h
            J[:, k] = (np.asarray(fun(xp), dtype=np.float64).ravel() - np.asarray(fun(xm), dtype=np.float64).ravel()) / (2 * h)
        return J

    jacobian = jac if jac is not None else numeric_jac

    def evaluate(user, px, pr, pj):
        try:
            xx = np.ctypeslib.as_array(px, shape=(n,)).copy()
            r = np.asarray(fun(xx), dtype=np.float64).ravel()
            if r.shape != (m,):
                raise InputError(f"lm_solve: fun returned shape {r.shape}, expected ({m},)")
            np.ctypeslib.as_array(pr, shape=(m,))[:] = r
            if pj:
                J = np.asarray(jacobian(xx), dtype=np.float64)
                if J.shape != (m, n):
                    raise InputError(f"lm_solve: jac returned shape {J.shape}, expected ({m}, {n})")
                np.ctypeslib.as_array(pj, shape=(m * n,))[:] = J.ravel()
            return 0
        except Exception as exc:  # noqa: BLE001 - re-raised after the solver returns
            errors.append(exc)
            return 2

    opts = _lib.LMOptions()
    lib.trn_lm_options_init(ctypes.byref(opts))
    for key, value in options.items():
        if key not in _OPTION_NAMES:
            raise InputError(f"lm_solve: unknown option {key!r}")
        if key == "max_iterations":
            setattr(opts, key, int_arg(value, "lm_solve: max_iterations"))
        elif key == "diagonal_scaling":
            setattr(opts, key, int(bool(value)))
        else:
            setattr(opts, key, float(value))
    cb = _lib.LM_EVALUATE(evaluate)
    prob = _lib.LMProblem(n, m, cb, _lib.LM_FUSED(), _lib.LM_ITERATION(), None)
    size = lib.trn_lm_workspace_size(ctypes.byref(prob))
    if size == 0:
        raise InputError("lm_solve: the problem is too large for the dense solver")
    ws = np.empty(size)
    rep = _lib.LMReport()
    check(lib.trn_lm_solve(ctypes.byref(prob), ctypes.byref(opts), x, ws, size, ctypes.byref(rep)), "lm_solve")
    if errors:
        raise errors[0]
    if not np.isfinite(rep.final_cost):
        raise NumericalError("lm_solve: the residuals are not finite at x0 (termination: numerical failure); "
                             "nothing was minimised")
    out = {name: getattr(rep, name) for name, _ in _lib.LMReport._fields_}
    out["termination"] = lib.trn_lm_termination_string(rep.termination).decode()
    out["x"] = x
    out["cost"] = rep.final_cost
    return out
