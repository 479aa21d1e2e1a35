"""Arguments checked in Python before C sees them: a test per bad argument that
used to pass through (wrapped by ctypes, taken as numbers, or reported as the wrong thing),
and the Error subclasses by status family."""
import ctypes

import numpy as np
import pytest

import trinocular as trn
from trinocular import _lib


@pytest.fixture(scope="module")
def scene():
    return trn.synthetic_scene(n=30, seed=2, noise=0.5)[:3]


@pytest.mark.parametrize("loss", [("huber", -1), ("cauchy", float("nan")), ("huber", 0), ("cauchy", float("inf")),
                                  ("huber", True)])
def test_loss_scale_refused(scene, loss):
    _, _, t = scene
    with pytest.raises(trn.InputError, match="loss scale"):
        trn.estimate(t, loss=loss)
    m = trn.Model.from_cameras(scene[0])
    with pytest.raises(trn.InputError, match="loss scale"):
        m.normal_equations(t, loss=loss)


def test_loss_scale_refused_in_c(scene):
    """The C library refuses it too (it was OK with a 'numerical failure' termination)."""
    _, _, t = scene
    o = _lib.EstimateOptions()
    trn._clib.trn_estimate_options_init(ctypes.byref(o))
    o.loss, o.loss_scale, o.init = 1, -1.0, 0  # huber, linear start
    res = _lib.EstimateResult()
    tt = np.ascontiguousarray(t)
    st = trn._clib.trn_estimate(len(t), tt.reshape(-1), 6, ctypes.byref(o), ctypes.byref(res))
    assert st == 2  # TRN_ERR_INVALID_ARGUMENT


@pytest.mark.parametrize("value", [2**32, 2**31, -1, 1.5, True, "200"])
def test_max_iterations_range(scene, value):
    _, _, t = scene
    with pytest.raises(trn.InputError, match="max_iterations"):
        trn.estimate(t, max_iterations=value)


def test_max_iterations_integral_float_accepted(scene):
    _, _, t = scene
    assert trn.estimate(t, max_iterations=50.0, init="linear").report["iterations"] <= 50


@pytest.mark.parametrize("seed", [-1, 2**64, 0.5, True])
def test_seed_range(scene, seed):
    _, _, t = scene
    with pytest.raises(trn.InputError, match="seed"):
        trn.estimate(t, seed=seed)
    with pytest.raises(trn.InputError, match="seed"):
        trn.synthetic_scene(n=10, seed=seed)
    with pytest.raises(trn.InputError, match="seed"):
        trn.ring_scene(12, 100, seed=seed)


def test_seed_top_of_range(scene):
    _, _, t = scene
    trn.synthetic_scene(n=10, seed=2**64 - 1)  # uint64_t: the largest is fine


def test_bool_arrays_refused(scene):
    P, _, t = scene
    with pytest.raises(trn.InputError, match="bool arrays are refused"):
        trn.estimate(np.ones((30, 6), dtype=bool))
    m = trn.Model.from_cameras(P)
    with pytest.raises(trn.InputError, match="bool"):
        m.epipolar_distances(t > 100)


def test_lm_solve_nan_raises():
    with pytest.raises(trn.NumericalError, match="not finite at x0"):
        trn.lm_solve(lambda x: np.array([np.nan, x[0]]), [1.0])
    with pytest.raises(trn.InputError, match="max_iterations"):
        trn.lm_solve(lambda x: x - 1.0, [0.0], max_iterations=2**32)


def test_overflow_is_range_not_nonfinite(scene):
    P, _, t = scene
    m = trn.Model.from_cameras(P)
    big = t.copy()
    big[0] = 1e300
    with pytest.raises(trn.NumericalError) as exc:
        m.trinocular_distances(big)
    assert exc.value.status == 8 and "RANGE" in str(exc.value)
    with pytest.raises(trn.InputError) as exc:
        m.trinocular_distances(np.where(np.arange(6) == 0, np.inf, t[:1]))
    assert exc.value.status == 4


def test_error_families():
    assert issubclass(trn.InputError, trn.Error) and issubclass(trn.DegenerateError, trn.Error)
    assert issubclass(trn.OutOfMemoryError, MemoryError)
    for status, cls in [(1, trn.InputError), (4, trn.InputError), (7, trn.DegenerateError), (8, trn.NumericalError),
                        (9, trn.NumericalError), (10, trn.UnsupportedError), (11, trn.InputError),
                        (12, trn.OutOfMemoryError), (13, trn.DegenerateError), (14, trn.DegenerateError)]:
        with pytest.raises(cls) as exc:
            _lib.check(status, "x")
        assert exc.value.status == status
    rng = np.random.default_rng(5)
    with pytest.raises(trn.DegenerateError) as exc:  # garbage: no consensus
        trn.estimate(rng.uniform(0, 640, size=(40, 6)))
    assert exc.value.status == 13
    with pytest.raises(trn.InputError) as exc:
        trn.estimate(np.zeros((3, 6)))
    assert exc.value.status == 11


def test_allocation_failure_is_ours(monkeypatch):
    """An allocation that fails surfaces as trinocular.OutOfMemoryError (also a MemoryError),
    not as numpy's bare MemoryError. The failure is simulated: a real one of that size is
    refused by the kernel here, but under ASan (MAP_NORESERVE) it succeeds and is then
    written, which exhausts the machine."""
    import trinocular.network as net

    def refuse(*args, **kwargs):
        raise MemoryError("Unable to allocate 16.0 PiB for an array")

    monkeypatch.setattr(net.np, "empty", refuse)
    with pytest.raises(trn.OutOfMemoryError) as exc:
        trn.ring_scene(12, 100)
    assert exc.value.status == 12 and isinstance(exc.value, MemoryError) and "ring_scene" in str(exc.value)


def _misaligned(a):
    """a's float64 values in a buffer that starts 4 bytes off an 8-byte boundary (what an
    array unpickled from a Dask worker's buffer, or np.frombuffer at an offset, can be)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    out = np.frombuffer(bytearray(a.nbytes + 4), dtype=np.float64, count=a.size, offset=4).reshape(a.shape)
    out[...] = a
    assert not out.flags.aligned
    return out


def test_misaligned_arrays_are_copied_aligned():
    """An unaligned float64 array (UBSan's misaligned load in a Dask worker, which aborted it)
    gives the results of the aligned one, through the common conversion; the declared
    argument types refuse an unaligned one that bypasses it."""
    import ctypes

    P, X, tr = trn.synthetic_scene(n=30, seed=3, noise=1.0)
    a = trn.estimate(tr)
    b = trn.estimate(_misaligned(tr))
    assert np.array_equal(a.cameras, b.cameras)
    Pn, Xn, tracks = trn.ring_scene(24, 600, seed=2)
    assert np.array_equal(trn.geometric_error(P, tr), trn.geometric_error(_misaligned(P), _misaligned(tr)))
    r1 = trn.calibrate_cluster(tracks)
    r2 = trn.calibrate_cluster(_misaligned(tracks))
    assert np.array_equal(r1[0], r2[0]) and r1[1] == r2[1]
    with pytest.raises(ctypes.ArgumentError, match="ALIGNED"):
        trn._lib.lib.trn_geometric_error(_misaligned(P).reshape(-1), 30, np.ascontiguousarray(tr).reshape(-1), 6,
                                          ctypes.byref(ctypes.c_double()), None)
