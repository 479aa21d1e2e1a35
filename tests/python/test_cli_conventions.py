"""The `trinocular` command's conventions: --help on stdout with exit 0 and
--version for every subcommand, failures on stderr, a failed write is an error exit,
mutually exclusive flags refused, progress lines only where asked, NUL bytes refused."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import trinocular as trn

BIN = Path(trn.library_path).resolve().parent.parent / "bin" / "trinocular"
COMMANDS = ["demo", "estimate", "calibrate", "experiment", "version", "isa"]


def run(*args, stdin=None, stdout=subprocess.PIPE):
    assert BIN.exists(), f"the trinocular command is not built at {BIN}"
    return subprocess.run([str(BIN), *args], input=stdin, stdout=stdout, stderr=subprocess.PIPE, text=True,
                          timeout=300)


@pytest.fixture(scope="module")
def triplets(tmp_path_factory):
    _, _, t = trn.synthetic_scene(n=40, noise=0.5, seed=8)[:3]
    path = tmp_path_factory.mktemp("conv") / "t.txt"
    np.savetxt(path, t)
    return path


@pytest.mark.parametrize("cmd", COMMANDS)
def test_every_command_answers_help_and_version(cmd):
    for flag in ("--help", "-h"):
        out = run(cmd, flag)
        assert out.returncode == 0 and out.stdout.startswith(f"usage: trinocular {cmd}") and out.stderr == ""
    out = run(cmd, "--version")
    assert out.returncode == 0 and out.stdout.startswith(f"trinocular {trn.version()}")


def test_top_level_help_names_graph_and_sampson():
    out = run("help")
    assert out.returncode == 0 and "--graph" in out.stdout and "Sampson" in out.stdout
    assert "4 the output could not be written" in out.stdout


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
def test_a_failed_write_is_an_error(triplets):
    with open("/dev/full", "w") as full:
        out = run("estimate", str(triplets), stdout=full)
    assert out.returncode == 4 and "could not be written" in out.stderr
    with open("/dev/full", "w") as full:
        out = run("version", stdout=full)
    assert out.returncode == 4


def test_exclusive_flags_refused(triplets, data_dir):
    out = run("estimate", str(triplets), "--ransac", "2", "--no-ransac")
    assert out.returncode == 2 and "exclude each other" in out.stderr
    out = run("calibrate", str(data_dir / "vgg-dinosaur" / "viff.xy"), "--open", "--graph")
    assert out.returncode == 2 and "--graph takes neither" in out.stderr
    out = run("calibrate", str(data_dir / "vgg-dinosaur" / "viff.xy"), "--graph", "--approach", "lp")
    assert out.returncode == 2


def test_unknown_options_exit_2():
    for args in (("demo", "--bogus"), ("experiment", "--bogus"), ("isa", "--bogus"), ("version", "--bogus")):
        out = run(*args)
        assert out.returncode == 2 and out.stdout == "" and out.stderr


def test_failures_go_to_stderr(tmp_path):
    missing = tmp_path / "absent.txt"
    out = run("calibrate", str(missing))
    assert out.returncode == 3 and out.stdout == "" and "No such file or directory" in out.stderr
    out = run("estimate", str(missing))
    assert out.returncode == 3 and out.stdout == "" and "No such file or directory" in out.stderr
    (tmp_path / "few.txt").write_text("1 2 3 4 5 6\n")
    out = run("estimate", str(tmp_path / "few.txt"))
    assert out.returncode == 1 and out.stdout == "" and "TOO_FEW_POINTS" in out.stderr


def test_a_nul_byte_is_refused(tmp_path, triplets):
    text = triplets.read_text()
    bad = tmp_path / "nul.txt"
    bad.write_bytes(b"\0" + text.encode())
    out = run("estimate", str(bad))
    assert out.returncode == 3 and f"{bad}:1: a NUL byte" in out.stderr


def test_progress_only_where_asked(tmp_path):
    """Not a terminal: no progress line unless --progress; --quiet silences it."""
    _, _, t = trn.synthetic_scene(n=100000, noise=0.5, seed=3)[:3]
    path = tmp_path / "big.txt"
    np.savetxt(path, t)
    fast = ("--json", "--no-ransac", "--error", "epi")  # the cheapest fit: the sanitizer builds run this too
    quiet = run("estimate", str(path), *fast)
    assert quiet.returncode == 0 and "[estimate]" not in quiet.stderr
    loud = run("estimate", str(path), *fast, "--progress")
    assert loud.returncode == 0 and "[estimate] 100000 triplets read" in loud.stderr
    assert loud.stdout == quiet.stdout  # the result does not depend on it
    silent = run("estimate", str(path), *fast, "--progress", "--quiet")
    assert "[estimate]" not in silent.stderr


def test_calibrate_reads_both_vgg_namings(data_dir, tmp_path):
    """The CLI reads what trinocular.read_vgg reads: 1-based DIR/nview-corners with '*' for
    unseen (Wadham) and 0-based PREFIX.nview-corners (Corridor)."""
    import json
    out = run("calibrate", str(data_dir / "vgg-wadham-college" / "nview-corners"), "--open", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    tracks, P = trn.read_vgg(data_dir / "vgg-wadham-college")
    assert (res["views"], res["tracks"]) == tracks.shape[1::-1]
    # at the published cameras' own RMS (0.19 px, data/README.md)
    assert res["rmse_ba_px"] < 0.2
    out = run("calibrate", str(data_dir / "vgg-corridor" / "bt.nview-corners"), "--open", "--json")
    assert out.returncode == 0 and json.loads(out.stdout)["views"] == 11
    out = run("calibrate", str(tmp_path / "nview-corners"))
    assert out.returncode == 3 and "No such file or directory" in out.stderr


def _bal_text(tracks):
    """A BAL problem whose observations are the tracks (cameras and points as zeros)."""
    n, m = tracks.shape[:2]
    seen = np.argwhere(np.isfinite(tracks).all(axis=2))
    lines = [f"{m} {n} {len(seen)}"]
    lines += [f"{v} {p} {float(tracks[p, v, 0])!r} {float(tracks[p, v, 1])!r}" for p, v in seen[np.lexsort((seen[:, 0], seen[:, 1]))]]
    lines += ["0"] * (9 * m + 3 * n)
    return "\n".join(lines) + "\n"


def test_calibrate_reads_colmap_and_bal(tmp_path):
    """`trinocular calibrate DIR` (a COLMAP text model) and `calibrate problem.txt` (BAL) read
    the tracks trinocular.io reads, and calibrate them as the viff.xy layout does."""
    import json
    _, _, tracks = trn.ring_scene(12, 400, seed=3)
    m = tracks.shape[1]
    trn.write_colmap(tmp_path / "colmap", tracks, np.stack([np.eye(3)] * m), np.stack([np.eye(3)] * m),
                     np.zeros((m, 3)))
    back = trn.read_colmap(tmp_path / "colmap")[0]
    assert np.array_equal(np.isnan(back), np.isnan(tracks))
    (tmp_path / "problem.txt").write_text(_bal_text(tracks))
    b = trn.read_bal(tmp_path / "problem.txt")
    assert np.array_equal(np.isnan(b.tracks()), np.isnan(tracks))
    trn.write_tracks(tmp_path / "t.xy", tracks)
    res = {}
    for name, path in (("colmap", tmp_path / "colmap"), ("bal", tmp_path / "problem.txt"), ("viff", tmp_path / "t.xy")):
        out = run("calibrate", str(path), "--json")
        assert out.returncode == 0, (name, out.stderr)
        res[name] = json.loads(out.stdout)
        assert (res[name]["views"], res[name]["tracks"]) == (12, 400)
    # the same tracks: the same calibration
    assert res["colmap"]["rmse_ba_px"] == pytest.approx(res["viff"]["rmse_ba_px"], rel=1e-9)
    assert res["bal"]["rmse_ba_px"] == pytest.approx(res["viff"]["rmse_ba_px"], rel=1e-9)
    assert res["viff"]["rmse_ba_px"] < 0.65  # 0.5 px noise per coordinate: measured 0.601


def test_calibrate_reader_errors_name_file_and_line(tmp_path):
    (tmp_path / "p.txt").write_text("3 2 2\n0 0 1.0 2.0\n0 5 1.0 2.0\n")
    out = run("calibrate", str(tmp_path / "p.txt"))
    assert out.returncode == 3 and f"{tmp_path / 'p.txt'}:3: expected an observation" in out.stderr
    d = tmp_path / "model"
    d.mkdir()
    (d / "images.txt").write_text("1 1 0 0 0 0 0 0 1 a.png\n1.0 2.0 -1\n2 1 0 0 0 0 0 0 1 b.png\n\n"
                                  "3 1 0 0 0 0 0 0 1 c.png\n\n")
    (d / "points3D.txt").write_text("1 0 0 0 1 1 1 0 1 0 2 0\n")
    out = run("calibrate", str(d))
    assert out.returncode == 3 and f"{d / 'points3D.txt'}:1: image 2 has no such point" in out.stderr
