"""triangulate / geometric_error through the binding: noiseless recovery, the chi-square
expectation at the true cameras, and Python-side errors for bad shapes."""
import numpy as np
import pytest

import trinocular as trn


def scene(n, noise, seed, collinear=False):
    return trn.synthetic_scene(n=n, noise=noise, seed=seed, collinear=collinear)


def test_noiseless_points_are_recovered():
    P, X, t = scene(50, 0.0, 3)[:3]
    Xh, d = trn.triangulate(P, t, return_delta=True)
    assert Xh.shape == (50, 4) and d.shape == (50,)
    Xt = X / np.linalg.norm(X, axis=1, keepdims=True)
    cos = np.abs(np.sum(Xh * Xt, axis=1))
    assert np.all(1.0 - cos < 1e-12)
    assert np.all(d < 1e-18)
    assert trn.geometric_error(P, t) < 1e-9


def test_geometric_error_is_sigma_at_the_true_cameras():
    P, _, t = scene(3000, 0.5, 11)[:3]
    rms, pv = trn.geometric_error(P, t, per_view=True)
    assert rms == pytest.approx(0.5, rel=0.03)
    assert 3 * rms**2 == pytest.approx(np.sum(pv**2), rel=1e-12)


@pytest.mark.parametrize("x0", ["centre", "infinity"])
def test_estimated_cameras_fit_about_as_well_as_the_truth(x0):
    # 1 px noise on 20 points: the fitted cameras' geometric error is within 1.5x of the
    # true cameras' (which do not minimise it on noisy data); x0 placement both ways
    P, _, t = scene(20, 1.0, 5)[:3]
    est = trn.estimate(t, init="linear", params="full", x0=x0)
    assert trn.geometric_error(est.cameras, t) < 1.5 * trn.geometric_error(P, t)


def test_unknown_x0_placement_raises():
    t = scene(20, 1.0, 5)[2]
    with pytest.raises(trn.Error, match="unknown value 'middle'"):
        trn.estimate(t, init="linear", x0="middle")


@pytest.mark.parametrize("bad", ["cameras", "triplets", "nan"])
def test_bad_input_raises(bad):
    P, _, t = scene(10, 0.0, 1)[:3]
    if bad == "cameras":
        with pytest.raises(trn.Error, match="cameras must have shape"):
            trn.triangulate(P[:2], t)
    elif bad == "triplets":
        with pytest.raises(trn.Error, match="triplets must have shape"):
            trn.geometric_error(P, t[:, :5])
    else:
        t = t.copy()
        t[2, 3] = np.nan
        with pytest.raises(trn.Error, match="status 4|non-finite|NaN"):
            trn.triangulate(P, t)


def test_bundle_adjust_is_the_lowest_geometric_error():
    P, _, t = scene(20, 1.0, 2)[:3]
    epi = trn.estimate(t, init="linear", error="epi")
    C, X, rep = trn.bundle_adjust(epi.initial_cameras, t)
    assert C.shape == (3, 3, 4) and X.shape == (20, 4)
    assert rep["rms"] == pytest.approx(trn.geometric_error(C, t), rel=1e-12)
    assert rep["rms"] <= trn.geometric_error(P, t) and rep["rms"] <= trn.geometric_error(epi.cameras, t)
    if "ceres" in trn.build_features().split():
        # the Ceres backend (libtrinocular_ceres) is there and finds the same minimum
        Cc, Xc, repc = trn.bundle_adjust(epi.initial_cameras, t, backend="ceres")
        assert repc["final_cost"] == pytest.approx(rep["final_cost"], rel=1e-8)
        assert repc["rms"] == pytest.approx(rep["rms"], rel=1e-8)
        assert Xc.shape == (20, 4)
    else:
        with pytest.raises(trn.Error, match="backend 'ceres' is not available"):
            trn.bundle_adjust(P, t, backend="ceres")
    with pytest.raises(trn.Error, match="backend 'gpu' is not available"):
        trn.bundle_adjust(P, t, backend="gpu")
    with pytest.raises(trn.Error) as err:
        trn.bundle_adjust(P, t[:6])
    assert err.value.status == 11


def test_estimate_geometric_is_bundle_adjustment():
    P, _, t = scene(20, 1.0, 4)[:3]
    ba = trn.estimate(t, init="linear", error="geometric")
    assert ba.final_rms == pytest.approx(trn.geometric_error(ba.cameras, t), rel=1e-9)
    for err in ("epi", "tri-epi"):
        other = trn.estimate(t, init="linear", error=err)
        assert ba.final_rms <= trn.geometric_error(other.cameras, t) * (1 + 1e-9)
    with pytest.raises(trn.Error, match="unknown value 'bundle'"):
        trn.estimate(t, error="bundle")


def test_degenerate_input_raises_status_7():
    P, _, t = scene(20, 0.5, 3)[:3]
    Z = P.copy()
    Z[2] = 0.0  # third camera zero
    for call in (lambda: trn.triangulate(Z, t), lambda: trn.geometric_error(Z, t),
                 lambda: trn.bundle_adjust(Z, t)):
        with pytest.raises(trn.Error) as err:
            call()
        assert err.value.status == 7
    line = np.array([[k, 2.0 * k, k, 2.0 * k, k, 2.0 * k] for k in range(20)], dtype=float)
    with pytest.raises(trn.Error) as err:
        trn.estimate(line, init="linear")
    assert err.value.status == 7


def test_linear_points_start_the_bundle_adjustment():
    """triangulate(method='linear') is the BA's start: bundle_adjust from those points is
    bitwise the default call; from the optimal points it reaches the same minimum."""
    P, X, t = trn.synthetic_scene(n=40, seed=12, noise=1.0)
    XL = trn.triangulate(P, t, method="linear")
    assert XL.shape == (40, 4)
    assert np.allclose(np.linalg.norm(XL, axis=1), 1.0, atol=1e-12)
    # exact on noiseless data
    P0, X0, t0 = trn.synthetic_scene(n=10, seed=3, noise=0.0)
    X1 = trn.triangulate(P0, t0, method="linear")
    x = np.einsum("vij,nj->nvi", P0, X1)
    assert np.max(np.abs(x[..., :2] / x[..., 2:] - t0.reshape(10, 3, 2))) < 1e-8
    C0 = P * (1 + 1e-3 * np.sin(np.arange(36)).reshape(3, 3, 4))
    XL = trn.triangulate(C0, t, method="linear")
    a = trn.bundle_adjust(C0, t)
    b = trn.bundle_adjust(C0, t, points=XL)
    assert np.array_equal(a[0], b[0]) and a[2]["final_cost"] == b[2]["final_cost"]
    c = trn.bundle_adjust(C0, t, points=trn.triangulate(C0, t))
    assert c[2]["final_cost"] == pytest.approx(a[2]["final_cost"], rel=1e-8)
    with pytest.raises(trn.Error, match="method"):
        trn.triangulate(P, t, method="dlt")
    with pytest.raises(trn.Error, match="shape"):
        trn.bundle_adjust(C0, t, points=XL[:5])
    with pytest.raises(trn.Error):
        bad = XL.copy()
        bad[3] = np.nan
        trn.bundle_adjust(C0, t, points=bad)
    with pytest.raises(trn.Error):
        trn.bundle_adjust(C0, t, points=np.zeros((40, 4)))
