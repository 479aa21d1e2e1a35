#!/usr/bin/env python3
"""Run the kernel benchmark and its peers in one go: bench_kernels (every ISA, every entry
point, the dsyrk peer), bench_ceres (Ceres autodiff peer, when built) and the numpy peer
(the same residuals vectorised in numpy, trinocular.reference). JSON lines on stdout, the
readable tables on stderr.
usage: python3 bench/run_kernels.py [build-dir] [--quick]"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

root = Path(__file__).resolve().parents[1]
args = [a for a in sys.argv[1:] if not a.startswith("--")]
quick = "--quick" in sys.argv
build = Path(args[0]) if args else root / "build"
sys.path.insert(0, str(root / "python"))
os.environ.setdefault("TRINOCULAR_LIB", str(build / "lib" / "libtrinocular.so"))

import numpy as np  # noqa: E402

import trinocular as t  # noqa: E402
from trinocular.reference import numpy_residuals  # noqa: E402

sizes = [64, 1024, 65536] if quick else [64, 1024, 65536, 1048576]
out = subprocess.run([str(build / "bin" / "bench_kernels")] + (["--quick"] if quick else []), check=True,
                     stdout=subprocess.PIPE, text=True).stdout
sys.stdout.write(out)
ceres = build / "bin" / "bench_ceres"
if ceres.exists():
    sys.stdout.write(subprocess.run([str(ceres), "65536"], check=True, stdout=subprocess.PIPE, text=True).stdout)

P, X, tr = t.synthetic_scene(max(sizes), 1, noise=1.0)
m = t.Model.from_cameras(P)
p = m.to_params("full")
for n in sizes:
    best_np, best_c = 1e300, 1e300
    for _ in range(3):  # A B A B
        t0 = time.perf_counter()
        numpy_residuals(p, tr[:n], False)
        best_np = min(best_np, time.perf_counter() - t0)
        t0 = time.perf_counter()
        m.residuals(tr[:n])
        best_c = min(best_c, time.perf_counter() - t0)
    rec = {"bench": "peer_numpy", "n": n, "numpy_ns_per_triplet": 1e9 * best_np / n,
           "trinocular_python_ns_per_triplet": 1e9 * best_c / n, "ratio": best_np / best_c, "isa": t.kernel_isa()}
    print(json.dumps(rec))
    print(f"numpy residuals n={n}: {rec['numpy_ns_per_triplet']:.1f} ns/triplet; trinocular through Python "
          f"{rec['trinocular_python_ns_per_triplet']:.1f} ns/triplet ({rec['ratio']:.1f}x)", file=sys.stderr)
