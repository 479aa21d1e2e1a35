"""Measurement: what trinocular.estimate(triplets) gives with no options (the
robust default), against bundle adjustment from the true cameras on the true inliers.

Synthetic scenes of the paper's settings (PHT Fig. 7 noise levels, Fig. 8 slabs, Fig. 10
collinear pinholes), n = 20 and 100, clean and with 20 % / 40 % wrong matches (half a
point swapped with another triplet's in one image, half a uniform random point there).
Each row: the geometric error of Eq. 15 on the true inliers, default over BA from the
truth (mean and worst over the seeds), the share of true inliers kept (worst), wrong
matches kept, failures; and the same for init='linear' (all triplets, no robustness).
JSON lines on stdout, a table on stderr.

usage: PYTHONPATH=python python3 bench/default_path.py [seeds] [n ...]"""
import json
import sys

import numpy as np

import trinocular as trn

SETTINGS = [("fig7", f"noise {s} px", False, s, -1.0) for s in (0.5, 1.0, 2.0)] + \
           [("fig8", f"slab {w}", False, 1.0, w) for w in (0.3, 0.03)] + \
           [("fig10", f"collinear {s} px", True, s, -1.0) for s in (0.5, 1.0, 2.0)]
OUTLIERS = (0.0, 0.2, 0.4)


def contaminate(t, frac, rng, width=500.0):
    """Wrong matches in a fraction of the rows: (triplets, truth mask)."""
    t = t.copy()
    n = t.shape[0]
    bad = rng.permutation(n)[: int(round(frac * n))]
    for i, k in enumerate(bad):
        j = rng.integers(3)
        if i % 2 == 0:  # another triplet's point in image j
            other = (k + 1 + rng.integers(n - 1)) % n
            t[k, 2 * j:2 * j + 2] = t[other, 2 * j:2 * j + 2]
        else:
            t[k, 2 * j:2 * j + 2] = rng.uniform(0, width, 2)
    truth = np.ones(n, bool)
    truth[bad] = False
    return t, truth


def ba_truth(P, t):
    return trn.geometric_error(trn.bundle_adjust(P, t)[0], t)


def measure(t, truth, P, **kw):
    try:
        e = trn.estimate(t, **kw)
    except trn.Error as exc:
        return None, str(exc)
    g = trn.geometric_error(e.cameras, t[truth])
    keep = float(np.mean(e.inliers[truth]))
    wrong = int(np.sum(e.inliers & ~truth))
    return (g, keep, wrong, e.ransac.get("winner", -1)), None


def run(seeds, sizes):
    for n in sizes:
        for k, (fig, label, collinear, noise, slab) in enumerate(SETTINGS):
            for frac in OUTLIERS:
                rows = {"default": [], "linear": []}
                fails = {"default": 0, "linear": 0}
                for r in range(seeds):
                    P, _, t = trn.synthetic_scene(n=n, noise=noise, slab=slab, collinear=collinear,
                                                  seed=7000 + 100 * k + r)[:3]
                    t, truth = contaminate(t, frac, np.random.default_rng(r + int(100 * frac)))
                    ref = ba_truth(P, t[truth])
                    for name, kw in (("default", {}), ("linear", {"init": "linear"})):
                        if name == "linear" and frac > 0:
                            continue
                        m, err = measure(t, truth, P, **kw)
                        if m is None:
                            fails[name] += 1
                            continue
                        rows[name].append((m[0] / ref, m[1], m[2]))
                out = {"bench": "default_path", "n": n, "figure": fig, "setting": label, "outliers": frac,
                       "seeds": seeds}
                for name, v in rows.items():
                    if not v and not fails[name]:
                        continue
                    a = np.array(v) if v else np.zeros((0, 3))
                    out[name] = {"ratio_mean": float(a[:, 0].mean()) if v else None,
                                 "ratio_worst": float(a[:, 0].max()) if v else None,
                                 "kept_worst": float(a[:, 1].min()) if v else None,
                                 "wrong_kept_max": int(a[:, 2].max()) if v else None, "failed": fails[name]}
                print(json.dumps(out), flush=True)
                d = out["default"]
                lin = out.get("linear")
                msg = (f"n={n:4d} {fig:5} {label:15} out {int(100 * frac):2d}%: default {d['ratio_mean']:.4f} "
                       f"(worst {d['ratio_worst']:.4f}) kept >= {100 * d['kept_worst']:.1f}% wrong <= "
                       f"{d['wrong_kept_max']} failed {d['failed']}") if d["ratio_mean"] else f"failed {d['failed']}"
                if lin and lin["ratio_mean"]:
                    msg += f" | linear {lin['ratio_mean']:.4f} (worst {lin['ratio_worst']:.4f})"
                print(msg, file=sys.stderr, flush=True)


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    sizes = [int(a) for a in sys.argv[2:]] or [20, 100]
    run(seeds, sizes)


if __name__ == "__main__":
    main()
