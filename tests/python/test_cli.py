"""`trinocular estimate FILE`: results, JSON, exit codes and line-numbered input errors.
The command is the one built beside the library this binding loaded."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import trinocular as trn

BIN = Path(trn.library_path).resolve().parent.parent / "bin" / "trinocular"


def run(*args, stdin=None):
    assert BIN.exists(), f"the trinocular command is not built at {BIN}"
    env = dict(os.environ)
    return subprocess.run([str(BIN), *args], input=stdin, capture_output=True, text=True, env=env, timeout=120)


@pytest.fixture(scope="module")
def triplet_file(tmp_path_factory):
    P, _, t = trn.synthetic_scene(n=40, noise=0.5, seed=8)[:3]
    path = tmp_path_factory.mktemp("cli") / "triplets.txt"
    np.savetxt(path, t, header="x1 y1 x2 y2 x3 y3")
    return path, P, t


def test_estimate_json_matches_the_library(triplet_file):
    path, P, t = triplet_file
    out = run("estimate", str(path), "--json", "--no-ransac", "--error", "epi")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["status"] == "ok" and res["n"] == 40 and res["inliers"] == 40
    C = np.array(res["cameras"]).reshape(3, 3, 4)
    est = trn.estimate(t, init="linear", error="epi")
    np.testing.assert_allclose(C, est.cameras, rtol=0, atol=1e-12)
    assert res["geometric_error_px"] == pytest.approx(trn.geometric_error(C, t), rel=1e-9)
    assert list(res["table"]) == ["Epi12", "Epi13", "Tr1", "Epi23", "Epi21", "Tr2", "Epi31", "Epi32", "Tr3"]
    assert res["charts"] == 0
    # the minimal parameterisation: the same epipolar minimum, over the atlas's charts
    out = run("estimate", str(path), "--json", "--no-ransac", "--error", "epi", "--params", "minimal")
    assert out.returncode == 0, out.stderr
    res_min = json.loads(out.stdout)
    assert res_min["charts"] >= 1
    assert res_min["lm"]["final_cost"] == pytest.approx(res["lm"]["final_cost"], rel=1e-8)


def test_estimate_x0_motion(triplet_file):
    # --x0-motion is the library's x0_motion: the same cameras; free needs --params full
    path, _, t = triplet_file
    for motion in ("held", "free", "auto"):
        out = run("estimate", str(path), "--json", "--no-ransac", "--error", "tri-epi", "--x0-motion", motion)
        assert out.returncode == 0, out.stderr
        C = np.array(json.loads(out.stdout)["cameras"]).reshape(3, 3, 4)
        est = trn.estimate(t, init="linear", error="tri-epi", x0_motion=motion)
        np.testing.assert_allclose(C, est.cameras, rtol=0, atol=1e-12)
    bad = run("estimate", str(path), "--error", "tri-epi", "--params", "minimal", "--x0-motion", "free")
    assert bad.returncode == 2 and "needs --params full" in bad.stderr
    assert run("estimate", str(path), "--x0-motion", "sideways").returncode == 2


def test_estimate_text_and_stdin(triplet_file):
    path, _, _ = triplet_file
    out = run("estimate", "-", "--error", "geometric", stdin=path.read_text())
    assert out.returncode == 0, out.stderr
    assert "geometric error (Eq. 15)" in out.stdout and "P3 =" in out.stdout


def test_malformed_lines_are_reported_and_nothing_is_estimated(tmp_path, triplet_file):
    _, _, t = triplet_file
    lines = [" ".join(f"{v:.6f}" for v in row) for row in t[:12]]
    lines[4] = "1 2 3 4 5"           # five numbers
    lines[7] = "1 2 3 4 5 six"       # not a number
    lines.insert(2, "   # a comment line")
    lines.append("1 2 3 4 5 nan")    # not finite
    bad = tmp_path / "bad.txt"
    bad.write_text("\n".join(lines) + "\n")
    out = run("estimate", str(bad), "--json")
    assert out.returncode == 3
    assert out.stdout == ""
    for lineno in (6, 9, 14):
        assert f"bad.txt:{lineno}: expected six finite numbers" in out.stderr
    assert "3 bad line(s)" in out.stderr


@pytest.mark.parametrize("args, code", [
    (["estimate"], 2),
    (["estimate", "x.txt", "--error", "bundle"], 2),
    (["estimate", "x.txt", "--ransac", "-1"], 2),
    (["estimate", "/nonexistent/triplets.txt"], 3),
])
def test_usage_and_open_errors(args, code):
    out = run(*args)
    assert out.returncode == code, out.stderr
    assert out.stderr


def test_too_few_triplets_fail_with_the_status(tmp_path):
    f = tmp_path / "five.txt"
    f.write_text("\n".join("1 2 3 4 5 6" for _ in range(5)) + "\n")
    out = run("estimate", str(f), "--json")
    assert out.returncode == 1
    assert json.loads(out.stdout)["code"] == 11


def test_experiment_tables():
    out = run("experiment", "--runs", "3", "--json")
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    assert [r["experiment"] for r in rows] == ["fig7"] * 5 + ["fig8"] * 5 + ["fig10"] * 5
    for r in rows:
        g = {k: r[k]["geometric_px"] for k in ("Initial", "Epi", "Tri-Epi", "BA", "Sampson")}
        # every fit runs through the default path; with collinear pinholes EPI cannot fix
        # the cameras (the paper's Fig. 10) and the robust default may refuse it
        # (TRN_ERR_NO_CONSENSUS): only those may fail
        assert all(r[k]["failed"] == 0 for k in g if not (k == "Epi" and r["experiment"] == "fig10")), r
        assert r["left_out"] >= 0 and r["wrong_matches"] == 0, r
        # BA minimises the geometric error from the same start (5% slack: one local minimum
        # at 2 px noise was measured 2% above Epi)
        # (Epi may have failed every run of a Fig. 10 setting: no figure then)
        assert g["BA"] <= 1.05 * min(v for v in (g["Epi"], g["Tri-Epi"]) if v is not None), r
        # Sampson close to BA except in the thinnest slab (the start decides) and
        # for collinear pinholes (BA there has two more degrees of freedom)
        if r["experiment"] != "fig10" and r["setting"] != "slab 0.01":
            assert g["Sampson"] <= 1.02 * g["BA"], r
    # the paper's Fig. 7 finding: Tri-Epi slightly better than Epi (summed over the noise
    # levels; measured 4.39 px against 4.67 on 3 runs, 4.63 against 4.75 on 10), bundle
    # adjustment the most accurate, Tri-Epi within 15% of it at every level (measured at
    # most 7.3% on 3 runs)
    fig7 = [r for r in rows if r["experiment"] == "fig7"]
    px = lambda rs, k: [r[k]["geometric_px"] for r in rs]
    assert sum(px(fig7, "Tri-Epi")) <= 1.02 * sum(px(fig7, "Epi")), fig7
    assert all(tri <= 1.15 * ba for tri, ba in zip(px(fig7, "Tri-Epi"), px(fig7, "BA"))), fig7
    # Fig. 8: Epi degrades towards the trifocal plane (measured 0.99 px at slab 1.0, 24 px at
    # 0.01) where Tri-Epi stays bounded (1.0-1.5 px, at most 1.9x BA): PHT's "independent of
    # the distance" holds for BA only, Tri-Epi's error grows 1.3-1.9x (docs/estimate.md)
    fig8 = {r["setting"]: r for r in rows if r["experiment"] == "fig8"}
    assert fig8["slab 0.01"]["Epi"]["geometric_px"] >= 3.0 * fig8["slab 0.01"]["Tri-Epi"]["geometric_px"], fig8
    assert fig8["slab 0.01"]["Epi"]["geometric_px"] >= 2.0 * fig8["slab 1.0"]["Epi"]["geometric_px"], fig8
    assert all(r["Tri-Epi"]["geometric_px"] <= 2.5 * r["BA"]["geometric_px"] for r in fig8.values()), fig8
    # the paper's finding for collinear pinholes (Fig. 10): Epi fails, Tri-Epi does not
    # (an EPI fit refused counts as failed)
    fig10 = [r for r in rows if r["experiment"] == "fig10"]
    epi_ok = [r for r in fig10 if r["Epi"]["geometric_px"] is not None]
    failed = sum(r["Epi"]["failed"] for r in fig10)
    assert failed >= len(fig10) * 3 // 2 or \
        sum(r["Tri-Epi"]["geometric_px"] for r in epi_ok) < 0.7 * sum(r["Epi"]["geometric_px"] for r in epi_ok)


def test_experiment_with_outliers():
    # 20% wrong matches: the default path leaves out about that many triplets, and its
    # Sampson fit stays within 10% of BA's on the true inliers (both through the default)
    out = run("experiment", "--runs", "2", "--outliers", "0.2", "--json")
    assert out.returncode == 0, out.stderr
    rows = [json.loads(line) for line in out.stdout.splitlines()]
    for r in rows:
        assert r["wrong_matches"] == 4
        # (with collinear pinholes a swapped point can stay on its epipolar lines: 2 seen)
        assert 1.5 <= r["left_out"] <= 6.0, r
        if r["experiment"] == "fig7":
            assert r["Sampson"]["geometric_px"] <= 1.1 * r["BA"]["geometric_px"], r
    assert run("experiment", "--outliers", "0.9").returncode == 2


def test_experiment_usage():
    assert run("experiment", "--runs", "0").returncode == 2


def test_python_experiments_module_plots(tmp_path):
    # matplotlib is installed by scripts/install-deps.sh (and so in CI); a developer
    # machine without it reports a loud skip, CI fails. Under the sanitizer run (ASan
    # preloaded into python) matplotlib's own C++ extension aborts in ASan's __cxa_throw
    # interceptor before any of our code runs: skipped there, run by every other CI job.
    if "libasan" in os.environ.get("LD_PRELOAD", ""):
        pytest.skip("matplotlib's C++ extension cannot load under a preloaded ASan runtime")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("matplotlib is not installed: scripts/install-deps.sh installs it")
        pytest.skip("matplotlib is not installed: the plots cannot be tested here")
    from trinocular import experiments
    rows = experiments.run(runs=1)
    assert len(rows) == 15
    assert all(r[f]["sd_px"] >= 0.0 for r in rows for f in experiments.FITS if r[f]["geometric_px"] is not None)
    written = experiments.plot(rows, tmp_path)
    assert [p.name for p in written] == ["fig7.png", "fig7.svg", "fig8.png", "fig8.svg", "fig10.png", "fig10.svg"]
    for p in written:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000
        else:  # titled, labelled with units, every fit in the legend
            svg = p.read_text()
            assert "<svg" in svg and "(px" in svg and "PHT Fig." in svg
            for name in experiments.FITS:
                assert name in svg


def test_python_dash_m_trinocular_runs_the_command(triplet_file):
    import sys
    path = triplet_file[0]
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[2] / "python")
    out = subprocess.run([sys.executable, "-m", "trinocular", "estimate", str(path), "--json", "--no-ransac"],
                         capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["n"] == 40
    bad = subprocess.run([sys.executable, "-m", "trinocular", "nonsense"], capture_output=True, text=True, env=env,
                         timeout=60)
    assert bad.returncode == 2 and "unknown command" in bad.stderr
