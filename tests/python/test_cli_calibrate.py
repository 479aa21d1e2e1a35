"""`trinocular calibrate TRACKS`: the network pipeline from a viff.xy-style file; results
equal the library's, exit codes and line-numbered input errors."""
import json

import numpy as np
import pytest

import trinocular as trn
from test_cli import run


def have_glpk():
    return "glpk" in trn.build_features().lower()


@pytest.fixture(scope="module")
def ring_file(tmp_path_factory):
    P, _, tr = trn.ring_scene(36, 2160, seed=9)
    path = tmp_path_factory.mktemp("calibrate") / "ring.xy"
    np.savetxt(path, np.where(np.isnan(tr), -1.0, tr).reshape(len(tr), -1), fmt="%.17g",
               header="36 views, x y per view, -1 -1 missing")
    return path, P, tr


@pytest.mark.parametrize("approach", ["lp", "none", "alternating"])
def test_calibrate_json_matches_the_library(ring_file, approach):
    path, P, tr = ring_file
    out = run("calibrate", str(path), "--json", "--approach", approach)
    if approach == "lp" and not have_glpk():
        assert out.returncode == 1 and json.loads(out.stdout)["status"].startswith("TRN_ERR_UNSUPPORTED")
        return
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["status"] == "ok" and res["views"] == 36 and res["tracks"] == 2160 and res["loops"] == 1
    C = np.array(res["cameras"]).reshape(36, 3, 4)
    cams, rep = trn.calibrate_network(tr, approach=approach)
    np.testing.assert_allclose(C, cams, rtol=0, atol=1e-12)
    assert res["rmse_ba_px"] == pytest.approx(rep["rmse_ba"], rel=1e-9)
    assert res["rmse_ba_px"] < 0.7 and trn.dproj(C, P) < 1e-4
    assert res["approach"] == approach and res["alt_iterations"] == rep["alt_iterations"]
    assert res["alt_converged"] == (1 if approach == "alternating" else 0)
    assert res["outliers"] == rep["outliers"]
    per = res["rmse_triplets_px"]  # the quality per triplet (v, v+1, v+2)
    assert len(per) == 36 and all(0.2 <= x <= 0.9 for x in per)
    assert per[5] == pytest.approx(trn.network_rmse(tr, C, views=[5, 6, 7])[0], rel=1e-5)


def test_calibrate_default_is_alternating(ring_file):
    path, P, tr = ring_file
    out = run("calibrate", str(path), "--no-ba")
    assert out.returncode == 0, out.stderr
    assert "alternating iterations" in out.stdout and "loop-closure error" in out.stdout


def test_calibrate_text_and_open(ring_file):
    path, P, tr = ring_file
    out = run("calibrate", str(path), "--open", "--approach", "none", "--no-ba")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("36 views, 2160 tracks, 34 triplets, 0 loop(s)")
    assert "P35 =" in out.stdout


def test_calibrate_bad_input(tmp_path):
    bad = tmp_path / "bad.xy"
    bad.write_text("1 2 3 4 5 6 7 8\n1 2 3 4 5 6\n1 2 nan 4 5 6 7 8\n")
    out = run("calibrate", str(bad))
    assert out.returncode == 3
    assert f"{bad}:2:" in out.stderr and f"{bad}:3:" in out.stderr
    odd = tmp_path / "odd.xy"
    odd.write_text("1 2 3\n")
    assert run("calibrate", str(odd)).returncode == 3
    assert run("calibrate", str(tmp_path / "missing.xy")).returncode == 3
    assert run("calibrate").returncode == 2
    assert run("calibrate", str(odd), "--approach", "sdp").returncode == 2
    assert run("calibrate", str(odd), "--bogus").returncode == 2
    few = tmp_path / "few.xy"
    few.write_text("".join(f"{i} {i} {i + 1} {i} {i + 2} {i} {i} {i + 3}\n" for i in range(5)))
    out = run("calibrate", str(few), "--json", "--approach", "none")
    assert out.returncode == 1 and json.loads(out.stdout)["code"] == 11  # too few tracks per pair
    assert run("calibrate", "--help").returncode == 0


def test_calibrate_graph_matches_the_library(ring_file):
    path, P, tr = ring_file
    out = run("calibrate", str(path), "--graph", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    C = np.array(res["cameras"]).reshape(36, 3, 4)
    cams, rep, _ = trn.calibrate_graph(tr)
    np.testing.assert_allclose(C, cams, rtol=0, atol=1e-12)
    assert res["rmse_ba_px"] == pytest.approx(rep["rmse_ba"], rel=1e-9) and res["rmse_ba_px"] < 0.7
    assert res["components_calibrated"] == rep["components_calibrated"] == 1
    assert res["loops_registered"] == rep["loops_registered"] == 8


def test_calibrate_model_house_files(data_dir, tmp_path):
    """The VGG layout (house.nview-corners + house.NNN.corners) read by the command equals
    model_house_tracks, and gives the library's cameras."""
    match = data_dir / "vgg-model-house" / "house.nview-corners"
    out = run("calibrate", str(match), "--open", "--approach", "none", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["views"] == 10 and res["tracks"] == 672 and res["triplets"] == 8
    tracks, truth = trn.model_house_tracks(data_dir / "vgg-model-house")
    cams, rep = trn.calibrate_network(tracks, approach="none", closed=False)
    np.testing.assert_allclose(np.array(res["cameras"]).reshape(10, 3, 4), cams, rtol=0, atol=1e-12)
    assert res["rmse_ba_px"] == pytest.approx(rep["rmse_ba"], rel=1e-9)  # printed with 10 digits
    # a corner index out of range, a missing corner file, a bad name
    (tmp_path / "x.nview-corners").write_text("0 1 2\n5 0 0\n")
    for v in range(3):
        (tmp_path / f"x.{v:03d}.corners").write_text("1 2\n3 4\n")
    bad = run("calibrate", str(tmp_path / "x.nview-corners"))
    assert bad.returncode == 3 and "x.nview-corners:2:" in bad.stderr
    (tmp_path / "x.002.corners").unlink()
    assert run("calibrate", str(tmp_path / "x.nview-corners")).returncode == 3


@pytest.mark.parametrize("flags", [[], ["--graph"]], ids=["default", "graph"])
def test_calibrate_dinosaur(data_dir, flags):
    """`trinocular calibrate viff.xy` with no flags and with --graph gives the VGG
    Dinosaur's published cameras (d_proj <= 0.01, RMSE after BA <= 0.40 px). Its views 35 and
    0 share no track: the default says the ring does not close and calibrates the chain
    0..35 (measured d_proj 0.0052, 0.385 px); --graph builds its graph from triplets of 30
    common tracks (with 8: d_proj 1.68; measured now 0.0059, 0.385 px)."""
    root = data_dir / "vgg-dinosaur"
    out = run("calibrate", str(root / "viff.xy"), *flags, "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    C = np.array(res["cameras"]).reshape(36, 3, 4)
    published = np.loadtxt(root / "dino_Ps.txt").reshape(36, 3, 4)
    assert trn.dproj(C, published) <= 0.01
    assert res["rmse_ba_px"] <= 0.40
    if not flags:
        assert res["ring_open"] is True and res["weak_triplets"] == 2 and res["first_weak_triplet"] == 34
        assert res["weakest_tracks"] == 0 and res["chain_first"] == 0 and res["chain_views"] == 36
        assert len(res["rmse_triplets_px"]) == 34
        assert "the ring does not close" in out.stderr and "(34, 35, 0)" in out.stderr


def _save(tr, path):
    np.savetxt(path, np.where(np.isnan(tr), -1.0, tr).reshape(len(tr), -1), fmt="%.6f")


@pytest.mark.parametrize("flags", [[], ["--open"], ["--graph"]], ids=["ring", "open", "graph"])
def test_calibrate_garbage_fails(tmp_path, flags):
    """Random tracks give TRN_ERR_NO_CONSENSUS (the wrong-match removal takes ~90%
    of the observations), never cameras; exit 1 and the reason on stderr."""
    tr = np.random.default_rng(1).uniform(0, 640, size=(500, 6, 2))
    _save(tr, tmp_path / "rand.xy")
    out = run("calibrate", str(tmp_path / "rand.xy"), *flags, "--json")
    assert out.returncode == 1
    res = json.loads(out.stdout)
    assert res["code"] == 13 and "cameras" not in res and res["rejected_share"] > 0.5
    assert "do not support a calibration" in out.stderr
    with pytest.raises(trn.Error) as exc:
        if flags == ["--graph"]:
            trn.calibrate_graph(tr)
        else:
            trn.calibrate_network(tr, closed=not flags)
    assert exc.value.status == 13 and exc.value.partial is None and exc.value.report["rejected_share"] > 0.5


@pytest.mark.parametrize("case", ["glued", "empty view"])
def test_calibrate_disconnected_is_partial(tmp_path, case):
    """Two unrelated scenes in one file, or a view that sees nothing: TRN_ERR_DISCONNECTED
    (exit 1) with the partial result said to be partial: every calibrated part's cameras
    are the truth's (d_proj <= 1e-3; the graph puts each scene in its own frame), the views
    left out zero; Python raises with err.partial."""
    if case == "glued":
        P1, _, a = trn.ring_scene(6, 600, seed=1)
        P2, _, b = trn.ring_scene(6, 600, seed=2)
        tr = np.full((1200, 12, 2), np.nan)
        tr[:600, :6], tr[600:, 6:] = a, b
        parts = [(list(range(6)), P1), (list(range(6, 12)), P2)]
    else:
        P, _, tr = trn.ring_scene(8, 800, seed=3)
        tr[:, 4] = np.nan
        keep = [5, 6, 7, 0, 1, 2, 3]
        parts = [(keep, P[keep])]

    def check_parts(C):
        nonzero = np.abs(C).sum(axis=(1, 2)) > 0
        assert not nonzero.all() or case == "glued"
        done = 0
        for views, truth in parts:
            if nonzero[views].all():
                assert trn.dproj(C[views], truth) <= 1e-3
                done += 1
            else:
                assert not nonzero[views].any()
        assert done >= 1

    _save(tr, tmp_path / "t.xy")
    for flags in ([], ["--graph"]):
        out = run("calibrate", str(tmp_path / "t.xy"), *flags, "--json")
        assert out.returncode == 1, out.stderr
        res = json.loads(out.stdout)
        assert res["status"].startswith("TRN_ERR_DISCONNECTED") and res["partial"] is True
        check_parts(np.array(res["cameras"]).reshape(-1, 3, 4))
        assert "TRN_ERR_DISCONNECTED" in out.stderr
    with pytest.raises(trn.Error) as exc:
        trn.calibrate_network(tr)
    assert exc.value.status == 14 and exc.value.report["ring_open"] == 1
    check_parts(exc.value.partial[0])


def test_dinosaur_weak_graph_retried_on_the_tree(data_dir):
    """The old --graph result (triplets of 8 tracks, loops registered: d_proj 1.68 at a low
    RMSE) is refused by the consensus check (views losing most of their observations to the
    wrong-match removal: view 23, 98.7%); the graph is then calibrated again on its spanning
    forest alone, which gives the published cameras (measured: d_proj 0.0060, 0.386 px,
    loops_registered 0, the sign of the second pass)."""
    a = np.loadtxt(data_dir / "vgg-dinosaur" / "viff.xy")
    tracks = a.reshape(len(a), a.shape[1] // 2, 2).copy()
    tracks[tracks < 0] = np.nan
    published = np.loadtxt(data_dir / "vgg-dinosaur" / "dino_Ps.txt").reshape(36, 3, 4)
    C, rep, comp = trn.calibrate_graph(tracks, strong_triplet_tracks=0)
    assert rep["loops_registered"] == 0 and rep["loops"] > 0 and (comp == 0).all()
    assert trn.dproj(C, published) <= 0.01 and rep["rmse_ba"] <= 0.40
