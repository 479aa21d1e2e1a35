"""VGG Model House, every three consecutive views: RANSAC, then Tri-Epi, Epi and bundle
adjustment; geometric error (Eq. 15, px) on the inliers. JSON lines on stdout, a table on
stderr (docs/estimate.md records it).
usage: PYTHONPATH=python python3 bench/house.py [DATA]   (default $TRINOCULAR_DATA)"""
import json
import os
import sys
from pathlib import Path

import trinocular as trn


def main(data: Path) -> None:
    for a in range(8):
        views = (a, a + 1, a + 2)
        t = trn.model_house_triplets(data / "vgg-model-house", views)
        fits = {err: trn.estimate(t, error=err) for err in ("tri-epi", "epi", "geometric")}
        mask = fits["tri-epi"].inliers
        g = {k: trn.geometric_error(f.cameras, t[mask]) for k, f in fits.items()}
        print(json.dumps({"bench": "house", "views": views, "triplets": len(t), "inliers": int(mask.sum()),
                          **{f"{k}_px": v for k, v in g.items()}}))
        print(f"{views}: {len(t):4d} triplets, {int(mask.sum()):4d} inliers; Tri-Epi {g['tri-epi']:.4f}  "
              f"Epi {g['epi']:.4f}  BA {g['geometric']:.4f}  Tri-Epi/BA {g['tri-epi'] / g['geometric']:.3f}",
              file=sys.stderr)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TRINOCULAR_DATA", "../shared/data")))
