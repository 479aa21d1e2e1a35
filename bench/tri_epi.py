"""The paper's trinocular-epipolar error through the default call (docs/estimate.md, "Tri-Epi
through the default call"): estimate(t, error='tri-epi', **kw) against bundle adjustment
through its default, estimate(t, error='geometric', **kw), by the geometric error (Eq. 15) of
each one's cameras on the triplets both kept as inliers.

  families [x0_motion]   the paper's settings (Fig. 7, Fig. 10, slabs 0.3 and 0.1 around the
                         trifocal plane), 20 scenes of 20 points, 1 px: the mean, median and
                         largest ratio per setting
  real [x0_motion]       12 real triplets (Corridor, Merton College I, Wadham College, Model
                         House): the ratio per triplet
  optimum                Tri-Epi started at the optimum: from BA's own cameras on BA's inliers
                         (init='given'), the geometric error of where it stops over BA's, per
                         family (20 scenes) and per real triplet: no start can do better than
                         the Tri-Epi minimum nearest BA, so this bounds what any start reaches
  house | corridor [init=linear]
                         the Table 2 / Table 4 stand-ins: per triple of views, Tri-Epi and Epi
                         with the model pinholes='auto' picks and with collinear pinholes,
                         Sampson and BA, RMS px on BA's inliers (init=linear: all triplets)

JSON lines on stdout, a table on stderr.
usage: PYTHONPATH=python python3 bench/tri_epi.py families|real|optimum|house|corridor [option=value] [data folder]"""
import json
import os
import sys
from pathlib import Path

import numpy as np

import trinocular as trn

REAL = [("vgg-corridor", v) for v in ((0, 5, 10), (0, 2, 4), (3, 6, 9), (6, 8, 10), (0, 1, 2))] + \
       [("vgg-merton-college-i", (0, 1, 2))] + \
       [("vgg-wadham-college", v) for v in ((0, 1, 2), (1, 2, 3), (2, 3, 4), (0, 2, 4))] + \
       [("vgg-model-house", v) for v in ((0, 1, 2), (2, 3, 4))]
TABLES = {"house": [("vgg-model-house", (a, a + 1, a + 2)) for a in range(8)],
          "corridor": [("vgg-corridor", v) for v in ((0, 5, 10), (0, 2, 4), (3, 6, 9), (6, 8, 10), (0, 1, 2),
                                                       (2, 6, 10), (4, 7, 10))]}


def ratio(t, tri_kw):
    ba = trn.estimate(t, error="geometric")
    tri = trn.estimate(t, error="tri-epi", **tri_kw)
    keep = ba.inliers & tri.inliers
    return trn.geometric_error(tri.cameras, t[keep]) / trn.geometric_error(ba.cameras, t[keep])


def scene(family, seed):
    kw = dict(n=20, seed=seed, noise=1.0)
    if family == "fig10":
        kw["collinear"] = True
    if family.startswith("slab"):
        kw["slab"] = float(family[4:])
    return trn.synthetic_scene(**kw)[2]


def families(kw):
    for family in ("fig7", "fig10", "slab0.3", "slab0.1"):
        r = np.array([ratio(scene(family, seed), kw) for seed in range(20)])
        row = {"family": family, "scenes": len(r), "mean": r.mean(), "median": float(np.median(r)), "max": r.max(), **kw}
        print(json.dumps(row), flush=True)
        print(f"{family:8s} mean {r.mean():.4f} median {np.median(r):.4f} max {r.max():.3f}", file=sys.stderr)


def real(root, kw):
    for name, views in REAL:
        r = ratio(trn.vgg_triplets(root / name, views)[0], kw)
        print(json.dumps({"set": name, "views": views, "ratio": r, **kw}), flush=True)
        print(f"{name:22s} {views}: {r:.3f}", file=sys.stderr)


def table(root, which, kw):
    cols = [("Tri-Epi", dict(error="tri-epi")), ("Tri-Epi collinear", dict(error="tri-epi", pinholes="collinear")),
            ("Epi", dict(error="epi")), ("Epi collinear", dict(error="epi", pinholes="collinear")), ("Sampson", {})]
    print("| triple | triplets / BA inliers | " + " | ".join(c for c, _ in cols) + " | BA |", file=sys.stderr)
    rows = []
    for name, views in TABLES[which]:
        t = trn.vgg_triplets(root / name, views)[0]
        ba = trn.estimate(t, error="geometric", **kw)
        keep = ba.inliers
        row = {}
        for col, ckw in cols:
            try:
                row[col] = trn.geometric_error(trn.estimate(t, **ckw, **kw).cameras, t[keep])
            except trn.Error:
                row[col] = None  # refused (reported as such)
        row["BA"] = trn.geometric_error(ba.cameras, t[keep])
        rows.append(row)
        print(json.dumps({"set": name, "views": views, "triplets": len(t), "inliers": int(keep.sum()), **row, **kw}),
              flush=True)
        cells = " | ".join("refused" if row[c] is None else f"{row[c]:.3f}" for c in [*(c for c, _ in cols), "BA"])
        print(f"| {views} | {len(t)} / {keep.sum()} | {cells} |", file=sys.stderr)
    names = [*(c for c, _ in cols), "BA"]
    over = [np.nanmean([np.nan if r[c] is None else r[c] / r["BA"] for r in rows]) for c in names]
    print("| mean / BA | | " + " | ".join(f"{v:.3f}" for v in over) + " |", file=sys.stderr)


def from_optimum(root, kw):
    def one(t):
        ba = trn.estimate(t, error="geometric")
        keep = ba.inliers
        tri = trn.estimate(t[keep], error="tri-epi", init="given", cameras=ba.cameras, **kw)
        return trn.geometric_error(tri.cameras, t[keep]) / trn.geometric_error(ba.cameras, t[keep])

    for family in ("fig7", "fig10", "slab0.3", "slab0.1"):
        r = np.array([one(scene(family, seed)) for seed in range(20)])
        print(json.dumps({"start": "optimum", "family": family, "scenes": len(r), "mean": r.mean(),
                          "median": float(np.median(r)), "max": r.max(), **kw}), flush=True)
        print(f"{family:8s} from the optimum: mean {r.mean():.4f} median {np.median(r):.4f} max {r.max():.3f}",
              file=sys.stderr)
    for name, views in REAL:
        r = one(trn.vgg_triplets(root / name, views)[0])
        print(json.dumps({"start": "optimum", "set": name, "views": views, "ratio": r, **kw}), flush=True)
        print(f"{name:22s} {views} from the optimum: {r:.3f}", file=sys.stderr)


def main(argv):
    if not argv or argv[0] not in ("families", "real", "optimum", "house", "corridor"):
        print(__doc__, file=sys.stderr)
        return 2
    kw = dict(a.split("=", 1) for a in argv[1:] if "=" in a)
    rest = [a for a in argv[1:] if "=" not in a]
    root = Path(rest[0] if rest else os.environ.get("TRINOCULAR_DATA") or Path(__file__).resolve().parents[1] / "data")
    if argv[0] == "families":
        families(kw)
    elif argv[0] == "real":
        real(root, kw)
    elif argv[0] == "optimum":
        from_optimum(root, kw)
    else:
        table(root, argv[0], kw)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
