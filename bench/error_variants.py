"""Issue 9's measurement: the geometric error (PHT Eq. 15, px) of every error variant of
trinocular.estimate against bundle adjustment, in the paper's synthetic settings (Fig. 7
noise levels, Fig. 8 slabs, Fig. 10 collinear pinholes; 20 points, linear start, 10
seeds each). JSON lines on stdout, a table on stderr (docs/estimate.md records it).

usage: PYTHONPATH=python python3 bench/error_variants.py [seeds] [variant ...]"""
import json
import sys

import numpy as np

import trinocular as trn

SETTINGS = [("fig7", f"noise {s} px", False, s, -1.0) for s in (0.25, 0.5, 1.0, 1.5, 2.0)] + \
           [("fig8", f"slab {w}", False, 1.0, w) for w in (1.0, 0.3, 0.1, 0.03, 0.01)] + \
           [("fig10", f"noise {s} px", True, s, -1.0) for s in (0.25, 0.5, 1.0, 1.5, 2.0)]

# name -> keyword arguments of trinocular.estimate
VARIANTS = {
    "epi": dict(error="epi"),
    "tri-epi": dict(error="tri-epi"),
    "ba": dict(error="geometric"),
    "sampson": dict(error="sampson"),
    "sampson x0=inf": dict(error="sampson", x0="infinity"),
    "sampson minimal": dict(error="sampson", params="minimal"),
}


def run(seeds, names):
    for k, (fig, label, collinear, noise, slab) in enumerate(SETTINGS):
        g = {name: [] for name in names}
        for r in range(seeds):
            P, _, t = trn.synthetic_scene(n=20, noise=noise, slab=slab, collinear=collinear, seed=1000 * k + r)[:3]
            for name in names:
                try:
                    e = trn.estimate(t, init="linear", pinholes="collinear" if collinear else "noncollinear",
                                     **VARIANTS[name])
                    g[name].append(trn.geometric_error(e.cameras, t))
                except trn.Error:
                    g[name].append(float("nan"))
        ba = np.array(g.get("ba", [np.nan] * seeds))
        row = {"bench": "error_variants", "figure": fig, "setting": label, "collinear": collinear, "seeds": seeds}
        cells = []
        for name in names:
            v = np.array(g[name])
            ok = np.isfinite(v)
            both = ok & np.isfinite(ba)
            mean = float(v[ok].mean()) if ok.any() else None
            # the ratio over the seeds where both fits ran: mean error / mean BA error
            ratio = float(v[both].mean() / ba[both].mean()) if both.any() else None
            row[name] = {"mean_px": mean, "failed": int((~ok).sum()), "vs_ba": ratio,
                         "worst_vs_ba": float(np.max(v[both] / ba[both])) if both.any() else None}
            cells.append("-" if mean is None else f"{mean:6.3f} ({100 * (ratio - 1):+5.1f}%)")
        print(json.dumps(row), flush=True)
        print(f"{fig:5} {label:14} " + "  ".join(f"{c:>17}" for c in cells), file=sys.stderr, flush=True)


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    names = sys.argv[2:] or list(VARIANTS)
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        sys.exit(f"unknown variants {unknown}; known: {list(VARIANTS)}")
    print(f"{'':20} " + "  ".join(f"{n:>17}" for n in names), file=sys.stderr)
    run(seeds, names)


if __name__ == "__main__":
    main()
