"""Real-data measurement: trinocular.estimate(triplets) with no options on every
triple of consecutive views of the VGG sets with published cameras (Model House, Corridor,
Merton College I, Wadham College, and Wadham's sparse triples (2, 3, 4) and (0, 2, 4)),
clean and with 25 % of the triplets replaced by wrong matches (one image's point swapped
with another triplet's). The reference: bundle adjustment from the published cameras on
the triplets they explain (first-order distance within 3.58 sigma of their noise, sigma
from the median). Each row: the geometric error (Eq. 15, px) of the default on that clean
set over the reference's, the share of the clean set it keeps, wrong matches it keeps,
the winner (0 sampled, 1 plane-and-parallax, 2 linear). JSON lines on stdout, a table on
stderr.

usage: PYTHONPATH=python python3 bench/real_triplets.py [data folder]   (default $TRINOCULAR_DATA or data/)"""
import json
import os
import sys
from pathlib import Path

import numpy as np

import trinocular as trn

SETS = ["vgg-model-house", "vgg-corridor", "vgg-merton-college-i", "vgg-wadham-college"]
EXTRA = {"vgg-wadham-college": [(2, 3, 4), (0, 2, 4)]}


def triples(root, name):
    views = len(trn.vgg_dataset(root / name)[0])
    out = [(a, a + 1, a + 2) for a in range(views - 2)]
    return out + [v for v in EXTRA.get(name, []) if v not in out]


def sampson_sq(C, t):
    return (np.asarray(trn.Model.from_cameras(C).residuals(t, kind="sampson")).reshape(len(t), -1) ** 2).sum(1)


def reference(P, t):
    """(clean mask, reference error px, reference cameras)"""
    C = trn.bundle_adjust(P, t)[0]
    s = sampson_sq(C, t)
    sigma = np.sqrt(np.median(s) / 2.366)
    clean = s <= (3.58 * sigma) ** 2
    C = trn.bundle_adjust(P, t[clean])[0]
    return clean, trn.geometric_error(C, t[clean]), C


def inject(t, frac, seed):
    rng = np.random.default_rng(seed)
    t = t.copy()
    n = len(t)
    bad = rng.permutation(n)[: int(round(frac * n))]
    for k in bad:
        j = rng.integers(3)
        other = (k + 1 + rng.integers(n - 1)) % n
        t[k, 2 * j:2 * j + 2] = t[other, 2 * j:2 * j + 2]
    wrong = np.zeros(n, bool)
    wrong[bad] = True
    return t, wrong


def run(root):
    for name in SETS:
        for views in triples(root, name):
            t, P = trn.vgg_triplets(root / name, views)
            if len(t) < 8:
                continue
            clean, ref, _ = reference(P, t)
            for frac in (0.0, 0.25):
                u, wrong = inject(t, frac, 1000 + views[0])
                keep = clean & ~wrong  # the untouched explained triplets
                # BA from the published cameras on exactly the set the default is measured on
                ref_k = trn.geometric_error(trn.bundle_adjust(P, t[keep])[0], t[keep]) if frac else ref
                row = {"bench": "real_triplets", "set": name, "views": list(views), "n": len(t),
                       "clean": int(keep.sum()), "wrong_injected": int(wrong.sum()), "ba_px": ref_k}
                try:
                    e = trn.estimate(u)
                    g = trn.geometric_error(e.cameras, u[keep])
                    # the fit against BA from the published cameras on the set it chose
                    own = u[e.inliers]
                    ref_own = trn.geometric_error(trn.bundle_adjust(P, own)[0], own)
                    row.update(ratio_own=trn.geometric_error(e.cameras, own) / ref_own)
                    row.update(ratio=g / ref_k, kept=float(e.inliers[keep].mean()),
                               wrong_kept=int((e.inliers & wrong).sum()), winner=e.ransac["winner"],
                               noise_px=e.ransac["noise"], threshold_px=e.ransac["threshold"])
                except trn.Error as exc:
                    row.update(error=str(exc))
                print(json.dumps(row), flush=True)
                msg = (f"{name:22} {str(views):10} n={len(t):4d} wrong {int(100 * frac):2d}%: "
                       + (f"own set {row['ratio_own']:.4f} clean set {row['ratio']:.4f} kept {100 * row['kept']:5.1f}% wrong kept {row['wrong_kept']} "
                          f"BA {ref_k:.3f} px winner {row['winner']}" if "ratio" in row else row["error"]))
                print(msg, file=sys.stderr, flush=True)


def main():
    root = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TRINOCULAR_DATA", "data"))
    run(root)


if __name__ == "__main__":
    main()
