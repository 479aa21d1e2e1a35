"""VGG Model House, every three consecutive views: trinocular.estimate(t) with the defaults
(the robust pipeline, Sampson), then Tri-Epi, Epi and bundle adjustment on its inliers
from its cameras; geometric error (Eq. 15, px) on those inliers and the time of each
estimate (the default's includes the robust stages). JSON lines on stdout, a table on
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
        t0 = time.perf_counter()
        d = trn.estimate(t)
        fits, sec = {"sampson": d}, {"sampson": time.perf_counter() - t0}
        mask = d.inliers
        for err, x0 in (("tri-epi", "centre"), ("epi", "centre"), ("geometric", "centre")):
            t0 = time.perf_counter()
            fits[err] = trn.estimate(t[mask], error=err, x0=x0, init="given", cameras=d.cameras)
            sec[err] = time.perf_counter() - t0
        g = {k: trn.geometric_error(f.cameras, t[mask]) for k, f in fits.items()}
        print(json.dumps({"bench": "house", "views": views, "triplets": len(t), "inliers": int(mask.sum()),
                          **{f"{k}_px": v for k, v in g.items()}, **{f"{k}_s": v for k, v in sec.items()}}))
        print(f"{views}: {len(t):4d} triplets, {int(mask.sum()):4d} inliers; Sampson {g['sampson']:.4f}  "
              f"Tri-Epi {g['tri-epi']:.4f}  Epi {g['epi']:.4f}  BA {g['geometric']:.4f}  "
              f"Sampson/BA {g['sampson'] / g['geometric']:.4f}  Tri-Epi/BA {g['tri-epi'] / g['geometric']:.3f}",
              file=sys.stderr)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get("TRINOCULAR_DATA", "data")))
