"""The first-order (Sampson) error through the Python bindings: kind='sampson' residuals,
their Jacobian against central differences, the corrections, the estimator's default
error against bundle adjustment, and the errors raised on bad input."""
import numpy as np
import pytest

import trinocular as trn


@pytest.mark.parametrize("collinear", [False, True])
def test_noiseless_and_first_order(collinear):
    P, _, t0 = trn.synthetic_scene(n=50, seed=4, collinear=collinear)[:3]
    m = trn.Model.from_cameras(P)
    r = m.residuals(t0, kind="sampson")
    assert r.shape == (50, 3)
    assert np.abs(r).max() < 1e-8  # px, exactly corresponding triplets
    # small noise: |r|^2 matches the optimal triangulation's squared distance (3 points)
    _, _, t = trn.synthetic_scene(n=50, seed=4, collinear=collinear, noise=0.005)[:3]
    s = (m.residuals(t, kind="sampson") ** 2).sum(axis=1)
    g = np.array([3 * trn.geometric_error(P, t[k:k + 1]) ** 2 for k in range(50)])
    assert np.median(np.abs(s / g - 1)) < 1e-3
    assert np.max(np.abs(s / g - 1)) < 0.05


def test_jacobian_central_differences():
    P, _, t = trn.synthetic_scene(n=9, seed=8, noise=1.0)[:3]
    m = trn.Model.from_cameras(P)
    r, J = m.residuals(t, kind="sampson", jacobian=True)
    assert J.shape == (27, 27)
    x = m.to_params("full")
    Jfd = np.empty_like(J)
    for i in range(27):
        h = 1e-6 * max(abs(x[i]), 1e-3 * np.abs(x).max())
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        rp = trn.Model.from_params(xp, kind="full", H=m.H).residuals(t, kind="sampson")
        rm = trn.Model.from_params(xm, kind="full", H=m.H).residuals(t, kind="sampson")
        Jfd[:, i] = ((rp - rm) / (2 * h)).reshape(-1)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(J).max()
    # the fused normal equations: the gradient J^T r; J^T J of the projected Jacobian
    # (residual.h: without the rotation of r), the sum of the triplets' own
    cost, JtJ, Jtr = m.normal_equations(t, kind="sampson")
    assert cost == pytest.approx(0.5 * (r ** 2).sum(), rel=1e-12)
    assert np.abs(Jtr - J.T @ r.reshape(-1)).max() <= 1e-11 * np.abs(Jtr).max()
    each = sum(m.normal_equations(t[k:k + 1], kind="sampson")[1] for k in range(len(t)))
    assert np.abs(JtJ - each).max() <= 1e-12 * np.abs(JtJ).max()
    # on noisy triplets it is not the exact J's (the rotation's curvature is gone) ...
    assert np.abs(JtJ - J.T @ J).max() > 1e-6 * np.abs(JtJ).max()
    # ... and on exactly corresponding ones (r = 0) it is
    t0 = trn.synthetic_scene(n=9, seed=8, noise=0.0)[2]
    _, J0 = m.residuals(t0, kind="sampson", jacobian=True)
    JtJ0 = m.normal_equations(t0, kind="sampson")[1]
    assert np.abs(JtJ0 - J0.T @ J0).max() <= 1e-6 * np.abs(JtJ0).max()
    # the cost alone, as the normal equations' (other losses: test_normal_cost)
    assert m.normal_equations(t, kind="sampson", cost_only=True) == pytest.approx(cost, rel=1e-12)


@pytest.mark.parametrize("kind", ["tri-epi", "epi", "sampson"])
@pytest.mark.parametrize("loss", [None, ("huber", 1.5), ("cauchy", 1.5)])
def test_normal_cost(kind, loss):
    P, _, t = trn.synthetic_scene(n=37, seed=3, noise=2.0)[:3]
    m = trn.Model.from_cameras(P)
    cost = m.normal_equations(t, kind=kind, loss=loss)[0]
    assert m.normal_equations(t, kind=kind, loss=loss, cost_only=True) == pytest.approx(cost, rel=1e-12)


def test_sampson_correct():
    P, _, t = trn.synthetic_scene(n=100, seed=2, noise=0.1)[:3]
    m = trn.Model.from_cameras(P)
    r = m.residuals(t, kind="sampson")
    c = m.sampson_correct(t)
    assert c.shape == t.shape
    assert np.allclose(np.linalg.norm(t - c, axis=1), np.linalg.norm(r, axis=1), rtol=1e-9, atol=0)
    after = m.residuals(c, kind="sampson")
    assert np.linalg.norm(after) < 1e-3 * np.linalg.norm(r)
    assert m.sampson_correct(np.empty((0, 6))).shape == (0, 6)


def test_default_error_is_sampson_and_matches_ba():
    for seed in range(3):
        P, _, t = trn.synthetic_scene(n=20, seed=seed, noise=1.0)[:3]
        e = trn.estimate(t, init="linear", pinholes="noncollinear")
        b = trn.estimate(t, init="linear", pinholes="noncollinear", error="geometric")
        gs, gb = trn.geometric_error(e.cameras, t), trn.geometric_error(b.cameras, t)
        assert gs <= 1.01 * gb, (seed, gs, gb)
        # the default is the first-order error: final_rms is its RMS per image point
        rs = trn.Model.from_cameras(e.cameras).residuals(t, kind="sampson")
        assert e.final_rms == pytest.approx(np.sqrt((rs ** 2).sum() / 60), rel=0.02)
        assert 0.0 <= e.first_order_mismatch < 0.01 and not e.ba_fallback
    assert b.first_order_mismatch == -1.0 and not b.ba_fallback
    # a thin slab where the first-order fit fails: the mismatch says so, BA's result returns
    _, _, ts = trn.synthetic_scene(n=20, seed=304, slab=0.03, noise=1.0)[:3]
    f = trn.estimate(ts, init="linear", pinholes="noncollinear")
    assert f.ba_fallback and f.first_order_mismatch > 0.05
    fb = trn.estimate(ts, init="linear", pinholes="noncollinear", error="geometric")
    assert trn.geometric_error(f.cameras, ts) == pytest.approx(trn.geometric_error(fb.cameras, ts), rel=1e-9)
    # the paper's error stays available under its own name
    tri = trn.estimate(t, init="linear", error="tri-epi", x0="centre")
    assert np.isfinite(tri.final_rms)


def test_bad_input():
    P, _, t = trn.synthetic_scene(n=10, seed=1, noise=1.0)[:3]
    m = trn.Model.from_cameras(P)
    with pytest.raises(trn.Error, match="sampson"):
        m.residuals_f32(t, kind="sampson")
    with pytest.raises(trn.Error, match="kind"):
        m.residuals(t, kind="samson")
    bad = t.copy()
    bad[3, 2] = np.nan
    with pytest.raises(trn.Error, match="NONFINITE"):
        m.residuals(bad, kind="sampson")
    with pytest.raises(trn.Error, match="NONFINITE"):
        m.sampson_correct(bad)
    with pytest.raises(trn.Error):
        m.sampson_correct(t[:, :5])
    with pytest.raises(trn.Error, match="unknown value"):
        trn.estimate(t, x0="nowhere")
