"""pytest for trinocular.lm_solve (generic Python callbacks) and linear_cameras."""
import numpy as np
import pytest

import trinocular as t

BARD_Y = np.array([0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39, 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39])


def bard(x):
    u = np.arange(1, 16.0)
    v = 16 - u
    w = np.minimum(u, v)
    return BARD_Y - (x[0] + u / (v * x[1] + w * x[2]))


def test_rosenbrock_analytic_and_numeric_jacobian():
    f = lambda x: np.array([10 * (x[1] - x[0] ** 2), 1 - x[0]])
    jac = lambda x: np.array([[-20 * x[0], 10.0], [-1.0, 0.0]])
    for j in (jac, None):
        res = t.lm_solve(f, [-1.2, 1.0], jac=j, max_iterations=500)
        np.testing.assert_allclose(res["x"], [1.0, 1.0], atol=1e-7)
        assert res["cost"] < 1e-14
        assert res["termination"].startswith("converged")
        assert res["initial_cost"] == pytest.approx(0.5 * (4.4 ** 2 + 2.2 ** 2))


def test_bard_published_minimum():
    res = t.lm_solve(bard, [1.0, 1.0, 1.0], function_tolerance=1e-15, gradient_tolerance=1e-20)
    assert 2 * res["cost"] == pytest.approx(8.21487730657897e-3, rel=1e-8)  # MGH: F = 8.21487e-3


def test_callback_errors_and_bad_arguments():
    def boom(x):
        if x[0] > 0.5:
            raise RuntimeError("boom")
        return np.array([x[0] - 1.0])

    with pytest.raises(RuntimeError, match="boom"):
        t.lm_solve(boom, [0.0])
    with pytest.raises(t.Error):
        t.lm_solve(lambda x: x, [np.nan])
    with pytest.raises(t.Error):
        t.lm_solve(lambda x: x, [1.0], speed=3)
    with pytest.raises(t.Error):
        t.lm_solve(lambda x: np.array([]), [1.0])


def test_linear_cameras():
    for collinear in (False, True):
        P, X, tr = t.synthetic_scene(20, 4, collinear=collinear)
        L = t.linear_cameras(tr)
        assert L.shape == (3, 3, 4)
        m = t.Model.from_cameras(L, collinear=collinear)
        assert np.abs(m.residuals(tr)).max() < 1e-8
    with pytest.raises(t.Error) as err:
        t.linear_cameras(tr[:6])
    assert err.value.status == 11


def test_six_point():
    for seed in range(10):
        P, X, tr = t.synthetic_scene(6, seed, noise=1.0 if seed % 2 else 0.0)
        sols = t.six_point(tr)
        assert 1 <= len(sols) <= 3
        for C in sols:
            m = t.Model.from_cameras(C)
            assert np.abs(m.residuals(tr)).max() < 1e-7  # minimal: exact on noisy data too
    P, X, tr = t.synthetic_scene(6, 3)
    bad = tr.copy()
    bad[2, 2:4] = 0.5 * (bad[0, 2:4] + bad[1, 2:4])  # three collinear points in view 2
    with pytest.raises(t.Error) as err:
        t.six_point(bad)
    assert err.value.status == 7
    with pytest.raises(t.Error):
        t.six_point(tr[:5])


def test_ransac():
    P, X, tr = t.synthetic_scene(150, 2, noise=0.5)
    rng = np.random.default_rng(0)
    out = rng.random(150) < 0.25
    tr[out, 4:6] = rng.uniform(0, 500, size=(out.sum(), 2))
    C, inl, rep = t.ransac(tr, threshold=2.0, seed=3)
    assert C.shape == (3, 3, 4) and inl.dtype == bool
    assert (inl & out).sum() <= 0.03 * out.sum() + 1
    assert (inl & ~out).sum() >= 0.8 * (~out).sum()
    assert rep["inliers"] == inl.sum()
    C2, inl2, _ = t.ransac(tr, threshold=2.0, seed=3)
    np.testing.assert_array_equal(C, C2)
    with pytest.raises(t.Error):
        t.ransac(tr[:5])


def test_estimate():
    P, X, tr = t.synthetic_scene(60, 4, noise=1.0)
    est = t.estimate(tr, init="linear")
    assert est.cameras.shape == (3, 3, 4) and not est.collinear
    assert list(est.table) == ["Epi12", "Epi13", "Tr1", "Epi23", "Epi21", "Tr2", "Epi31", "Epi32", "Tr3"]
    assert est.final_rms <= est.initial_rms
    assert est.report["final_cost"] <= est.report["initial_cost"]
    assert est.inliers.all()
    # with RANSAC (the default), 0.5 px noise and 20% outliers: no outlier is used
    P, X, tr = t.synthetic_scene(60, 4, noise=0.5)
    bad = tr.copy()
    bad[::5, 4:6] += [60.0, -45.0]
    est2 = t.estimate(bad, seed=1)
    assert not est2.inliers[::5].any() and est2.inliers.sum() >= 30
    np.testing.assert_allclose(np.abs(est2.model.epipolar_distances(bad[est2.inliers])).mean(),
                               np.mean([v for k, v in est2.table.items() if k.startswith("Epi")]), rtol=1e-7)
    with pytest.raises(t.Error):
        t.estimate(tr, error="bundle")
    with pytest.raises(t.Error) as err:
        t.estimate(tr[:5])
    assert err.value.status == 11


def test_estimate_epi_minimal_reaches_full():
    # the epipolar error does not see x0: MINIMAL (over its atlas of charts) and FULL reach
    # the same cost from the same linear start (C: test_estimate_epi_full_equals_minimal)
    P, X, tr = t.synthetic_scene(20, 4, noise=1.0)
    fits = {p: t.estimate(tr, error="epi", params=p, init="linear", x0="centre") for p in ("full", "minimal")}
    full, minimal = fits["full"].report["final_cost"], fits["minimal"].report["final_cost"]
    assert abs(minimal - full) <= 1e-9 * full
    assert fits["full"].charts == 0 and fits["minimal"].charts >= 1
    assert fits["minimal"].report["termination"].startswith("converged")
