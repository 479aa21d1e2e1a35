"""pytest suite for the residual kernels through trinocular.Model. The oracle for the
Jacobian is the complex-step derivative of an independent numpy implementation of the
distances (fundamental matrices and trinocular lines built from the rows, MATH.md)."""
import numpy as np
import pytest

import trinocular as t
from trinocular.reference import numpy_residuals

rng = np.random.default_rng(11)


@pytest.mark.parametrize("collinear", [False, True])
def test_residuals_match_distances_and_numpy(collinear):
    P, X, tr = t.synthetic_scene(101, 5, collinear=collinear, noise=1.0)
    m = t.Model.from_cameras(P)
    r = m.residuals(tr)
    assert r.shape == (101, 12 if collinear else 9)
    ref = np.c_[m.epipolar_distances(tr), m.trinocular_distances(tr)]
    np.testing.assert_allclose(r, ref, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(r, numpy_residuals(m.to_params("full"), tr, collinear), rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(m.residuals(tr, kind="epi"), r[:, :6])


@pytest.mark.parametrize("collinear", [False, True])
def test_jacobian_complex_step(collinear):
    P, X, tr = t.synthetic_scene(7, 6, collinear=collinear, noise=1.0)
    m = t.Model.from_cameras(P)
    p = m.to_params("full")
    r, J = m.residuals(tr, jacobian=True)
    k = r.shape[1]
    assert J.shape == (7 * k, 27)
    h = 1e-30
    Jc = np.empty_like(J)
    for c in range(27):
        pc = p.astype(complex)
        pc[c] += 1j * h
        Jc[:, c] = numpy_residuals(pc, tr, collinear).imag.ravel() / h
    scale = np.abs(Jc).max(axis=0) + 1e-300
    assert (np.abs(J - Jc) / scale).max() < 1e-8
    # minimal: the columns of param_map, at the normal form
    n = m.normal_form()
    rm, Jm = n.residuals(tr, jacobian=True, params="minimal")
    _, Jf = n.residuals(tr, jacobian=True)
    np.testing.assert_array_equal(Jm, Jf[:, t.param_map("minimal", collinear, n.chart)])


@pytest.mark.parametrize("loss", [None, ("huber", 1.0), ("cauchy", 2.0)])
def test_normal_equations(loss):
    P, X, tr = t.synthetic_scene(64, 8, noise=2.0)
    m = t.Model.from_cameras(P)
    r, J = m.residuals(tr, jacobian=True)
    rr = r.ravel()
    if loss is None:
        w, rho = np.ones_like(rr), rr ** 2
    elif loss[0] == "huber":
        d = loss[1]
        w, rho = np.minimum(1, d / np.abs(rr)), np.where(np.abs(rr) <= d, rr ** 2, 2 * d * np.abs(rr) - d * d)
    else:
        d = loss[1]
        w, rho = 1 / (1 + rr ** 2 / d ** 2), d * d * np.log1p(rr ** 2 / d ** 2)
    cost, JtJ, Jtr = m.normal_equations(tr, loss=loss)
    assert cost == pytest.approx(0.5 * rho.sum(), rel=1e-12)
    np.testing.assert_allclose(JtJ, (J.T * w) @ J, rtol=0, atol=1e-12 * np.abs(JtJ).max())
    np.testing.assert_allclose(Jtr, J.T @ (w * rr), rtol=0, atol=1e-11 * np.abs(Jtr).max())
    np.testing.assert_array_equal(JtJ, JtJ.T)
    c2, A, b = m.normal_equations(tr, params="minimal", loss=loss)
    idx = t.param_map("minimal", False, m.chart)
    np.testing.assert_array_equal(A, JtJ[np.ix_(idx, idx)])
    np.testing.assert_array_equal(b, Jtr[idx])


def test_isa_control_and_f32():
    names = t.kernel_isa_list()
    assert "scalar" in names
    start = t.kernel_isa()
    P, X, tr = t.synthetic_scene(300, 9, noise=1.0)
    m = t.Model.from_cameras(P)
    t.force_isa("scalar")
    ref = m.residuals(tr)
    try:
        for name in names:
            if not t.kernel_isa_available(name):
                with pytest.raises(t.Error):
                    t.force_isa(name)
                continue
            t.force_isa(name)
            assert t.kernel_isa() == name
            np.testing.assert_allclose(m.residuals(tr), ref, rtol=1e-9, atol=1e-9)
            rf = m.residuals_f32(tr)
            assert rf.dtype == np.float32
            err = np.abs(rf - m.residuals(tr.astype(np.float32))) / np.maximum(np.abs(ref), 1)
            # see tests/test_kernels.c::test_float32_residuals for why not 1e-5
            assert err[:, :6].max() < 5e-4 and err[:, 6:].max() < 2e-2 and np.median(err) < 1e-4
        with pytest.raises(t.Error) as err:
            t.force_isa("vax")
        assert err.value.status == 10 and "UNSUPPORTED" in str(err.value)
    finally:
        t.force_isa(start)


def test_kernel_errors():
    P, X, tr = t.synthetic_scene(10, 1)
    m = t.Model.from_cameras(P)
    for bad in (lambda: m.residuals(tr, kind="bundle"), lambda: m.residuals(tr[:, :5]),
                lambda: m.residuals(tr, jacobian=True, params="half"),
                lambda: m.normal_equations(tr, loss=("tukey", 1.0)),
                lambda: m.normal_equations(tr, loss=("huber", 0.0)),
                lambda: m.normal_equations(tr, loss="huber")):
        with pytest.raises(t.Error):
            bad()
    bad = tr.copy()
    bad[3, 2] = np.nan
    with pytest.raises(t.Error) as err:
        m.residuals(bad)
    assert err.value.status == 4
    assert m.residuals(np.empty((0, 6))).shape == (0, 9)
    cost, A, b = m.normal_equations(np.empty((0, 6)))
    assert cost == 0 and not A.any() and not b.any()
