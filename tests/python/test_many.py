"""estimate_many (trn_estimate_many: a C thread pool, the GIL released) and the Dask recipe
(trinocular.estimate_files) on a local distributed cluster of processes. Oracles: the same
call on one thread (bitwise), estimate() on each set alone (to LM's stop), and the counts of
a Python thread that must run while the C pool does."""
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import trinocular as trn


def _sets(count, n=120, seed=300):
    return [trn.synthetic_scene(n=n, seed=seed + i, noise=1.0)[-1] for i in range(count)]


def test_results_do_not_depend_on_threads(tmp_path):
    sets = _sets(6)
    one = trn.estimate_many(sets, threads=1)
    for threads in (2, 3, None):
        other = trn.estimate_many(sets, threads=threads)
        assert len(other) == len(sets)
        for a, b in zip(one, other):
            assert np.array_equal(a.cameras, b.cameras)
            assert a.report["final_cost"] == b.report["final_cost"]
            assert np.array_equal(a.inliers, b.inliers)
    for s, a in zip(sets, one):
        alone = trn.estimate_many([s], threads=1)[0]  # each set as alone: bitwise
        assert np.array_equal(alone.cameras, a.cameras)
    # estimate() itself runs with OpenBLAS as the process has it, whose threads round
    # otherwise (seen: final RMS 1.4% apart after another RANSAC path); with OpenBLAS on one
    # thread, as the pool holds it, estimate() gives every set's result bitwise. A child
    # process with OPENBLAS_NUM_THREADS=1, so that this one's BLAS state is left alone.
    np.savez(tmp_path / "sets.npz", *sets)
    code = (
        "import sys, numpy as np; sys.path.insert(0, sys.argv[1]); import trinocular as trn\n"
        "d = np.load(sys.argv[2]); sets = [d[f'arr_{i}'] for i in range(len(d.files))]\n"
        "np.save(sys.argv[3], np.stack([trn.estimate(s).cameras for s in sets]))\n")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code, str(Path(trn.__file__).parents[1]), str(tmp_path / "sets.npz"),
                          str(tmp_path / "cams.npy")], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    alone = np.load(tmp_path / "cams.npy")
    for e, a in zip(alone, one):
        assert np.array_equal(e, a.cameras)


def test_keywords_reach_every_set():
    sets = _sets(3)
    P = trn.estimate(sets[0]).cameras
    many = trn.estimate_many(sets[:1] * 2, init="given", cameras=P, error="tri-epi", params="minimal", threads=2)
    alone = trn.estimate(sets[0], init="given", cameras=P, error="tri-epi", params="minimal")
    for m in many:
        assert m.final_rms == pytest.approx(alone.final_rms, rel=1e-6)
        assert m.charts >= 1


def test_gil_released():
    """A Python thread counts while estimate_many runs on another: with the GIL held for
    the whole C call it could not count at all."""
    sets = _sets(8, n=300)
    counts, started, done = [0], threading.Event(), threading.Event()
    marks = {}

    def run():
        started.set()
        marks["before"] = counts[0]
        trn.estimate_many(sets, threads=1)
        marks["after"] = counts[0]
        done.set()

    th = threading.Thread(target=run)
    th.start()
    started.wait()
    while not done.is_set():
        counts[0] += 1
    th.join()
    assert marks["after"] - marks["before"] > 1000, marks


def test_errors():
    sets = _sets(2)
    bad = sets[0][:3]  # too few triplets
    with pytest.raises(trn.Error) as info:
        trn.estimate_many([sets[0], bad, sets[1]])
    assert info.value.index == 1 and info.value.status == 11
    out = trn.estimate_many([sets[0], bad, sets[1]], on_error="none")
    assert out[1] is None and out[0] is not None and out[2] is not None
    out = trn.estimate_many([sets[0], bad], on_error="return")
    assert isinstance(out[1], trn.Error) and out[1].status == 11
    assert trn.estimate_many([]) == []
    with pytest.raises(trn.Error, match="threads"):
        trn.estimate_many(sets, threads=0)
    with pytest.raises(trn.Error, match="threads"):
        trn.estimate_many(sets, threads=1.5)
    with pytest.raises(trn.Error, match="on_error"):
        trn.estimate_many(sets, on_error="ignore")
    with pytest.raises(trn.Error, match="unknown keyword"):
        trn.estimate_many(sets, treads=2)
    with pytest.raises(trn.Error, match="unknown value"):
        trn.estimate_many(sets, error="bogus")
    with pytest.raises(trn.Error):
        trn.estimate_many([np.zeros((10, 5))])
    with pytest.raises(trn.Error):
        nan = sets[0].copy()
        nan[2, 3] = np.nan
        trn.estimate_many([nan])


def test_read_triplets(tmp_path):
    t = _sets(1)[0]
    p = tmp_path / "a.txt"
    np.savetxt(p, t, header="x1 y1 x2 y2 x3 y3")
    assert np.allclose(trn.read_triplets(p), t, rtol=1e-15, atol=0)
    (tmp_path / "bad.txt").write_text("1 2 3\n")
    with pytest.raises(trn.Error, match="six"):
        trn.read_triplets(tmp_path / "bad.txt")
    with pytest.raises(trn.Error):
        trn.read_triplets(tmp_path / "missing.txt")


def test_estimate_files_on_a_local_cluster(tmp_path):
    """The Dask recipe on a LocalCluster of two worker processes: every file's result as
    estimate_many gives it in this process; an unreadable file and a too-small one carry
    their message."""
    from distributed import Client, LocalCluster

    sets = _sets(5)
    paths = []
    for i, s in enumerate(sets):
        p = tmp_path / f"set{i}.txt"
        np.savetxt(p, s, fmt="%.17g")
        paths.append(p)
    (tmp_path / "short.txt").write_text("1 2 3 4 5 6\n2 3 4 5 6 7\n")
    paths += [tmp_path / "missing.txt", tmp_path / "short.txt"]
    local = trn.estimate_many([trn.read_triplets(p) for p in paths[:5]], threads=1)
    environ = dict(os.environ)  # distributed sets OPENBLAS_NUM_THREADS=1 (and more) in this process
    try:
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as client:
            out = trn.estimate_files(paths, client=client, files_per_task=2, threads=1)
    finally:
        os.environ.clear()
        os.environ.update(environ)
    assert [o["path"] for o in out] == [str(p) for p in paths]
    for o, e in zip(out[:5], local):
        assert o["error"] is None
        assert np.array_equal(o["cameras"], e.cameras)
        assert o["final_rms"] == e.final_rms
    assert out[5]["cameras"] is None and "missing.txt" in out[5]["error"]
    assert out[6]["cameras"] is None and "TRN_ERR_TOO_FEW_POINTS" in out[6]["error"]
    with pytest.raises(trn.Error, match="files_per_task"):
        trn.estimate_files(paths, files_per_task=0)
