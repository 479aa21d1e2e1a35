#!/usr/bin/env python3
"""Network calibration at scale: synthetic turntables (trinocular.ring_scene, 50
tracks per view over runs of consecutive views, 0.5 px) of 36 to 1000 views, calibrated with
the defaults (calibrate_network, calibrate_graph), against the optimum: the bundle adjustment
started from the true cameras (own, and Ceres SPARSE_SCHUR through backend='ceres').

One JSON line per run on stdout: views, tracks, method, status, seconds (and the stages'),
iterations, the bundle adjustment's own RMSE at its end (px; `rmse_ba`: the minimised cost,
the figure to compare with the optimum's), the RMSE of DLT-triangulated points (`rmse_px`:
not invariant to the projective frame, so two camera sets at one minimum can differ there)
and d_proj (CDKS Eq. 23) against the true cameras; then one `network_scale_ratio` line per
size with ours over the optimum's; a table on stderr. Each run in its own process with a time limit (--limit, default 600 s),
so that one that does not end is recorded as such.

usage: python3 bench/network_scale.py [--views 36,100,200,500,1000] [--limit S] [--methods network,graph]
                                      [--scene ring|orbits|grid]
--scene orbits: two interleaved orbits (a ladder of views: loops beyond the ring), for the
graph pipeline; --scene grid: four orbits at four heights (a dome, a grid of views wrapped
round the azimuths), for the graph pipeline.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

CHILD = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
import trinocular as trn
m, method, scene = int(sys.argv[2]), sys.argv[3], sys.argv[4]


# Two interleaved orbits (views 2k and 2k + 1: orbit A at radius 4, orbit B at radius 5.5 and
# height -0.8, the same azimuths): every track runs over 4-8 consecutive azimuths and is seen
# from both orbits there, so the graph has loops beyond the ring (a ladder).
def two_orbits(m, seed=1, noise=0.5):
    M = m // 2
    PA = trn.ring_scene(M, 1, seed=seed)[0]
    PB = trn.ring_scene(M, 1, seed=seed, radius=5.5, height=-0.8)[0]
    P = np.empty((2 * M, 3, 4))
    P[0::2], P[1::2] = PA, PB
    rng = np.random.default_rng(seed)
    n = 25 * 2 * M
    d = rng.normal(size=(n, 3))
    X = np.c_[d / np.linalg.norm(d, axis=1)[:, None] * np.cbrt(rng.uniform(size=n))[:, None], np.ones(n)]
    t = np.full((n, 2 * M, 2), np.nan)
    for i in range(n):
        start, length = rng.integers(M), rng.integers(4, 9)
        for k in range(length):
            for v in (2 * ((start + k) % M), 2 * ((start + k) % M) + 1):
                q = P[v] @ X[i]
                t[i, v] = q[:2] / q[2] + noise * rng.normal(size=2)
    return P, X, t


if scene == "orbits":
    P, X, t = two_orbits(m)
    m, n = P.shape[0], t.shape[0]
elif scene == "grid":  # a dome of four orbits (trinocular.grid_scene): a grid of views
    P, X, t = trn.grid_scene(m // 4)
    m, n = P.shape[0], t.shape[0]
else:
    n = 50 * m
    P, X, t = trn.ring_scene(m, n, seed=1)
row = {"bench": "network_scale", "scene": scene, "views": m, "tracks": n, "method": method}
t0 = time.perf_counter()
try:
    if method == "network":
        C, rep = trn.calibrate_network(t)[:2]
        row["rmse_ba"] = rep["rmse_ba"]
    elif method == "graph":
        C, rep = trn.calibrate_graph(t)[:2]
        row["rmse_ba"] = rep["rmse_ba"]
    elif method == "optimum":
        C, _, rep = trn.network_bundle_adjust(t, P, max_iterations=500)
        row["rmse_ba"] = rep["rmse_final"]
    elif method == "optimum_ceres":
        C, _, rep = trn.network_bundle_adjust(t, P, max_iterations=500, backend="ceres")
        row["rmse_ba"] = rep["rmse_final"]
    row["seconds"] = time.perf_counter() - t0
    row["status"] = "ok"
    row["rmse_px"] = trn.network_rmse(t, C)[0]
    row["dproj"] = trn.dproj(C, P)
    if isinstance(rep, dict):
        for k, v in rep.items():
            if k.startswith("seconds") or k in ("alt_iterations", "ba_iterations", "iterations", "loops", "outliers",
                                                "loops_registered", "termination", "segments", "segment_stride",
                                                "segment_ba_iterations", "sparse", "ring_order", "adjusted_first"):
                row[k] = v
except trn.Error as exc:
    row["seconds"] = time.perf_counter() - t0
    row["status"] = str(exc)
print(json.dumps(row))
"""


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--views", default="36,100,200,500,1000")
    p.add_argument("--limit", type=float, default=600.0)
    p.add_argument("--methods", default="network,graph,optimum,optimum_ceres")
    p.add_argument("--scene", default="ring", choices=["ring", "orbits", "grid"])
    a = p.parse_args(argv)
    python_dir = str(HERE.parent / "python")
    rows = []
    for m in [int(v) for v in a.views.split(",")]:
        for method in a.methods.split(","):
            t0 = time.perf_counter()
            try:
                out = subprocess.run([sys.executable, "-c", CHILD, python_dir, str(m), method, a.scene], capture_output=True,
                                     text=True, timeout=a.limit, env=dict(os.environ))
                line = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
                row = json.loads(line[-1]) if line else {"bench": "network_scale", "views": m, "method": method,
                                                         "status": f"exit {out.returncode}: {out.stderr[-200:]}"}
            except subprocess.TimeoutExpired:
                row = {"bench": "network_scale", "views": m, "tracks": 50 * m, "method": method,
                       "status": f"not done in {a.limit:g} s", "seconds": time.perf_counter() - t0}
            print(json.dumps(row), flush=True)
            rows.append(row)
        by = {r["method"]: r for r in rows if r["views"] == m and r.get("status") == "ok"}
        if "optimum" in by:
            o = by["optimum"]
            for method in ("network", "graph"):
                if method in by:
                    print(json.dumps({"bench": "network_scale_ratio", "views": m, "method": method,
                                      "rmse_ba_over_optimum": by[method]["rmse_ba"] / o["rmse_ba"],
                                      "dproj_over_optimum": by[method]["dproj"] / o["dproj"],
                                      "seconds": by[method]["seconds"]}), flush=True)
    sys.stderr.write(f"\n{'views':>6} {'method':>14} {'seconds':>9} {'BA RMSE':>9} {'DLT RMSE':>9} {'d_proj':>10}  status\n")
    for r in rows:
        sys.stderr.write(f"{r['views']:>6} {r['method']:>14} {r.get('seconds', float('nan')):>9.2f} "
                         f"{r.get('rmse_ba', float('nan')):>9.5f} {r.get('rmse_px', float('nan')):>9.4f} "
                         f"{r.get('dproj', float('nan')):>10.3g}  "
                         f"{r['status'][:60]}\n")


if __name__ == "__main__":
    main(sys.argv[1:])
