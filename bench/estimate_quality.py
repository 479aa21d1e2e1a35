"""Geometric error (PHT Eq. 15) of trinocular.estimate's fits: EPI / TRI_EPI x FULL /
MINIMAL from the linear start, 20 scenes of 20 points with 1 px noise, both pinhole
kinds. JSON lines on stdout, a table on stderr (docs/estimate.md records it).
usage: PYTHONPATH=python python3 bench/estimate_quality.py [seeds]"""
import json
import sys

import numpy as np

import trinocular as trn


def main(seeds: int = 20) -> None:
    for collinear in (False, True):
        rows = {}
        for s in range(seeds):
            P, _, t = trn.synthetic_scene(n=20, noise=1.0, seed=s, collinear=collinear)[:3]
            start = None
            for params in ("full", "minimal"):
                for err in ("epi", "tri-epi"):
                    try:
                        e = trn.estimate(t, init="linear", params=params, error=err)
                        g = trn.geometric_error(e.cameras, t)
                        start = trn.geometric_error(e.initial_cameras, t)
                    except trn.Error:
                        g = float("nan")
                    rows.setdefault(f"{err} {params}", []).append(g)
            rows.setdefault("start", []).append(float("nan") if start is None else start)
        for name, v in rows.items():
            v = np.array(v)
            ok = v[np.isfinite(v)]
            out = {"bench": "estimate_quality", "collinear": collinear, "fit": name, "seeds": seeds,
                   "refused": int(np.sum(~np.isfinite(v))), "median_px": float(np.median(ok)),
                   "mean_px": float(ok.mean()), "max_px": float(ok.max())}
            print(json.dumps(out))
            print(f"collinear={collinear!s:5} {name:16} refused {out['refused']:2}  median {out['median_px']:.3f}"
                  f"  mean {out['mean_px']:.3f}  max {out['max_px']:.3f}", file=sys.stderr)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
