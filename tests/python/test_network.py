"""The network pipeline through the binding (CDKS). Oracles: the true cameras of the
synthetic ring (d_proj), numpy's epipolar residuals."""
import numpy as np
import pytest

import trinocular as t


def have_glpk():
    return "glpk" in t.build_features().lower()


def test_fundamental_noiseless():
    P, X, tr = t.ring_scene(8, 200, seed=3, noise=0.0)
    both = ~np.isnan(tr[:, 0, 0]) & ~np.isnan(tr[:, 1, 0])
    F = t.fundamental(tr[both, 0], tr[both, 1])
    h = lambda x: np.c_[x, np.ones(len(x))]
    r = np.einsum("ni,ij,nj->n", h(tr[both, 0]), F, h(tr[both, 1]))
    assert np.abs(r).max() <= 1e-9
    with pytest.raises(t.Error, match="TRN_ERR_TOO_FEW_POINTS"):
        t.fundamental(tr[both, 0][:7], tr[both, 1][:7])
    with pytest.raises(t.Error, match="shape"):
        t.fundamental(np.zeros((8, 3)), np.zeros((8, 3)))


@pytest.mark.parametrize("approach", ["none", "lp"])
def test_calibrate_noiseless(approach):
    P, X, tr = t.ring_scene(36, 2000, seed=4, noise=0.0)
    if approach == "lp" and not have_glpk():
        with pytest.raises(t.Error, match="TRN_ERR_UNSUPPORTED"):
            t.calibrate_network(tr, approach=approach)
        return
    cams, rep = t.calibrate_network(tr, approach=approach)
    assert cams.shape == (36, 3, 4)
    assert t.dproj(cams, P) <= 1e-18
    assert rep["rmse"] <= 1e-6 and rep["triplets"] == 36


def test_calibrate_noisy_ring():
    P, X, tr = t.ring_scene(36, 2000, seed=5, noise=0.5)
    cams, rep = t.calibrate_network(tr, approach="none")
    assert rep["rmse"] <= 0.8
    assert t.dproj(cams, P) <= 5e-3
    if have_glpk():
        cams, rep = t.calibrate_network(tr, approach="lp")
        assert rep["closure_final"] <= 1e-5 < rep["closure_initial"]
        assert rep["rmse"] <= 0.8


def test_calibrate_errors():
    P, X, tr = t.ring_scene(8, 400, seed=6)
    with pytest.raises(t.Error, match="shape"):
        t.calibrate_network(tr[:, :, 0])
    with pytest.raises(t.Error, match="unknown value"):
        t.calibrate_network(tr, approach="alternating")
    bad = tr.copy()
    i = np.argwhere(~np.isnan(bad[:, :, 0]))[0]
    bad[i[0], i[1], 1] = np.nan
    with pytest.raises(t.Error, match="TRN_ERR_NONFINITE"):
        t.calibrate_network(bad, approach="none")
    with pytest.raises(t.Error, match="TRN_ERR_INVALID_ARGUMENT"):
        t.calibrate_network(tr[:, :3], approach="none")
    with pytest.raises(t.Error, match="unknown option"):
        t.ring_scene(8, 10, bogus=1)
    with pytest.raises(t.Error, match="shape"):
        t.dproj(P, P[:, :2])


def test_model_house_sequence(data_dir):
    """Real data: the ten Model House views as an open sequence. Measured: 0.74 px before
    and 0.625 px after the final bundle adjustment, the optimum that the adjustment reaches
    from the ground-truth cameras; d_proj 1.3e-5."""
    tracks, truth = t.model_house_tracks(data_dir / "vgg-model-house")
    assert tracks.shape == (672, 10, 2)
    cams, rep = t.calibrate_network(tracks, approach="none", closed=False)
    assert rep["triplets"] == 8 and rep["loops"] == 0
    assert rep["rmse"] <= 0.8
    _, _, gt = t.network_bundle_adjust(tracks, truth)
    assert rep["rmse_ba"] == pytest.approx(gt["rmse_final"], rel=1e-6)
    assert rep["rmse_ba"] <= 0.63
    assert t.dproj(cams, truth) <= 2e-5
    if "ceres" in t.build_features().split():  # the Ceres backend: the same minimum on real data
        _, Xc, gc = t.network_bundle_adjust(tracks, truth, backend="ceres")
        assert gc["rmse_final"] == pytest.approx(gt["rmse_final"], rel=1e-6)
        assert gc["observations"] == gt["observations"] and Xc.shape == (672, 4)
    else:
        with pytest.raises(t.Error, match="backend 'ceres' is not available"):
            t.network_bundle_adjust(tracks, truth, backend="ceres")


def test_cycle_basis_and_triplet_graph(data_dir):
    comp, cycles = t.cycle_basis(6, [(0, 1), (1, 2), (2, 0), (2, 3), (4, 5)])
    assert comp.tolist() == [0, 0, 0, 0, 1, 1] and len(cycles) == 1 and sorted(cycles[0]) == [0, 1, 2]
    with pytest.raises(t.Error, match="TRN_ERR_INVALID_ARGUMENT"):
        t.cycle_basis(3, [(0, 5)])
    # the Model House: ten views, one component; every loop walks between adjacent triplets
    tracks, _ = t.model_house_tracks(data_dir / "vgg-model-house")
    g = t.triplet_graph(tracks)
    assert g["n_components"] == 1 and len(g["triplets"]) >= 8
    assert len(g["loops"]) == g["edges"] - len(g["triplets"]) + g["n_components"]
    kept = [{frozenset((b, j)), frozenset((b, k))} for b, j, k in g["triplets"]]
    for loop in g["loops"]:
        for a, b in zip(loop, np.roll(loop, -1)):
            assert kept[a] & kept[b]


def test_model_house_any_order(data_dir):
    """Real data through the graph of triplets, with the views in a shuffled order (no
    sequence assumed): after the final BA the optimum BA reaches from the ground truth.
    Measured: 1.81 px from the spanning-tree registration, 0.6246 px after BA, d_proj 1.1e-5."""
    tracks, truth = t.model_house_tracks(data_dir / "vgg-model-house")
    perm = np.random.default_rng(0).permutation(10)
    cams, rep, comp = t.calibrate_graph(tracks[:, perm])
    assert (comp == comp[0]).all() and comp[0] >= 0 and rep["triplets"] >= 8 and rep["loops"] > 0
    _, _, gt = t.network_bundle_adjust(tracks, truth)
    assert rep["rmse_ba"] == pytest.approx(gt["rmse_final"], rel=1e-6)
    assert t.dproj(cams, truth[perm]) <= 2e-5
    with pytest.raises(t.Error, match="shape"):
        t.calibrate_graph(tracks[:, :, 0])
