"""VGG Model House, every three consecutive views: RANSAC, then Sampson (the default),
Tri-Epi, Epi and bundle adjustment; geometric error (Eq. 15, px) on the inliers and the
time of each estimate (RANSAC included, the same for all). JSON lines on stdout, a table on
stderr (docs/estimate.md records it).
usage: PYTHONPATH=python python3 bench/house.py [DATA]   (default $TRINOCULAR_DATA)"""
import json
import os
import sys
import time
from pathlib import Path

import trinocular as trn


def main(data: Path) -> None:
    for a in range(8):
        views = (a, a + 1, a + 2)
        t = trn.model_house_triplets(data / "vgg-model-house", views)
        fits, sec = {}, {}
        for err, x0 in (("sampson", "matched"), ("tri-epi", "centre"), ("epi", "centre"), ("geometric", "centre")):
            t0 = time.perf_counter()
            fits[err] = trn.estimate(t, error=err, x0=x0)
            sec[err] = time.perf_counter() - t0
        mask = fits["tri-epi"].inliers
        assert all((f.inliers == mask).all() for f in fits.values())  # one RANSAC, the same inliers
        g = {k: trn.geometric_error(f.cameras, t[mask]) for k, f in fits.items()}
        print(json.dumps({"bench": "house", "views": views, "triplets": len(t), "inliers": int(mask.sum()),
                          **{f"{k}_px": v for k, v in g.items()}, **{f"{k}_s": v for k, v in sec.items()}}))
        print(f"{views}: {len(t):4d} triplets, {int(mask.sum()):4d} inliers; Sampson {g['sampson']:.4f}  "
              f"Tri-Epi {g['tri-epi']:.4f}  Epi {g['epi']:.4f}  BA {g['geometric']:.4f}  "
              f"Sampson/BA {g['sampson'] / g['geometric']:.4f}  Tri-Epi/BA {g['tri-epi'] / g['geometric']:.3f}",
              file=sys.stderr)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TRINOCULAR_DATA", "../shared/data")))
