"""Robustness and registration measurements (docs/network.md):

- wrong matches: a 36-view ring (seed 0, 0.5 px) with a fraction f of the observations
  replaced by uniform image points, both pipelines (the ring with the alternating approach,
  the graph of triplets), with the defaults ("on": gamma by RANSAC at 2 px, wrong matches
  removed at 4 px before the final BA) and without ("off");
- several loops: the graph pipeline with registration_loops 0 (the spanning tree) and 8
  (CDKS Prop. 2 per loop, Eq. 15-16 between loops) on 12- and 36-view rings and on the Model
  House with its views shuffled (when TRINOCULAR_DATA points at the data).

JSON lines on stdout, the tables on stderr.

usage: PYTHONPATH=python python3 bench/network_robustness.py"""
import json
import os
import pathlib
import sys

import numpy as np

import trinocular as t


def emit(record):
    print(json.dumps(record), flush=True)


def wrong_matches():
    print("| wrong matches | RANSAC + removal | pipeline | removed | RMSE before BA | after BA | d_proj after BA |",
          file=sys.stderr)
    print("|---|---|---|---|---|---|---|", file=sys.stderr)
    for frac in (0.0, 0.1, 0.2):
        P, _, tr = t.ring_scene(36, 2160, seed=0, noise=0.5, outliers=frac)
        seen = int(np.sum(~np.isnan(tr[:, :, 0])))
        for on in (False, True):
            thr = dict(gamma_ransac_threshold=2.0 if on else 0.0, outlier_threshold=4.0 if on else 0.0)
            for pipeline in ("ring", "graph"):
                try:
                    if pipeline == "ring":
                        cams, rep = t.calibrate_network(tr, **thr)
                    else:
                        cams, rep, _ = t.calibrate_graph(tr, **thr)
                    rec = dict(experiment="wrong_matches", fraction=frac, robust=on, pipeline=pipeline,
                               observations=seen, removed=rep["outliers"], rmse_px=rep["rmse"],
                               rmse_ba_px=rep["rmse_ba"], dproj=t.dproj(cams, P))
                    print(f"| {frac:.0%} | {'on' if on else 'off'} | {pipeline} | {rep['outliers']} of {seen} | "
                          f"{rep['rmse']:.4g} px | {rep['rmse_ba']:.4g} px | {rec['dproj']:.1e} |", file=sys.stderr)
                except t.Error as e:
                    rec = dict(experiment="wrong_matches", fraction=frac, robust=on, pipeline=pipeline,
                               error=str(e))
                    print(f"| {frac:.0%} | {'on' if on else 'off'} | {pipeline} | {e} | | | |", file=sys.stderr)
                emit(rec)


def several_loops():
    print("\n| data | loops (registered) | RMSE before BA | d_proj before BA | after BA | d_proj after BA |",
          file=sys.stderr)
    print("|---|---|---|---|---|---|", file=sys.stderr)
    cases = [(f"{m}-view ring, seed {seed}",) + t.ring_scene(m, 60 * m, seed=seed, noise=0.5)[::2]
             for m, seed in ((12, 0), (36, 0), (36, 1))]
    data = os.environ.get("TRINOCULAR_DATA")
    if data and (pathlib.Path(data) / "vgg-model-house").is_dir():
        tracks, truth = t.model_house_tracks(pathlib.Path(data) / "vgg-model-house")
        perm = np.random.default_rng(0).permutation(10)
        cases.append(("Model House, views shuffled", truth[perm], tracks[:, perm]))
    for name, P, tr in cases:
        for loops in (0, 8):
            c0, r0, _ = t.calibrate_graph(tr, final_ba=False, registration_loops=loops)
            c1, r1, _ = t.calibrate_graph(tr, registration_loops=loops)
            rec = dict(experiment="several_loops", data=name, registration_loops=loops, loops=r0["loops"],
                       registered=r0["loops_registered"], rmse_px=r0["rmse"], dproj_before_ba=t.dproj(c0, P),
                       rmse_ba_px=r1["rmse_ba"], dproj=t.dproj(c1, P))
            emit(rec)
            print(f"| {name} | {r0['loops']} ({r0['loops_registered']}) | {r0['rmse']:.3f} px | "
                  f"{rec['dproj_before_ba']:.1e} | {r1['rmse_ba']:.4f} px | {rec['dproj']:.1e} |", file=sys.stderr)


if __name__ == "__main__":
    wrong_matches()
    several_loops()
