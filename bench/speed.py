#!/usr/bin/env python3
"""Figures in one run: runs bench_ba, bench_network_ba, bench_many and
bench_scaling of a build, passes their JSON lines through to stdout, and prints on stderr
the ratios against the plain Ceres program (bench/ceres_ba.cc) next to the issue's targets,
each marked met or NOT MET. docs/speed.md records a run.

usage: python3 bench/speed.py [build-dir] [--quick]
  --quick: n = 20 and 1000 only, scaling to 10^5, one round each (a smoke run; the
  figures of record use the defaults: 3 rounds, n up to 10^5, scaling to 10^6)."""
import json
import subprocess
import sys
from pathlib import Path


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.stderr.write(out.stderr)
        raise SystemExit(f"speed.py: {' '.join(map(str, cmd))} exited {out.returncode}")
    rows = []
    for line in out.stdout.splitlines():
        if line.startswith("{"):
            print(line)
            rows.append(json.loads(line))
    return rows


def main(argv):
    quick = "--quick" in argv
    args = [a for a in argv if not a.startswith("--")]
    bindir = Path(args[0] if args else "build") / "bin"
    rounds = ["--rounds", "1" if quick else "3"]
    ba = run([bindir / "bench_ba", *rounds, *(["20", "1000"] if quick else [])])
    net = run([bindir / "bench_network_ba", *rounds])
    many = run([bindir / "bench_many", "24", "300", "1" if quick else "3"])
    scale = run([bindir / "bench_scaling", *(["1000", "10000", "100000"] if quick else [])])

    checks = []

    def check(name, value, target, higher=True):
        ok = value >= target if higher else value <= target
        checks.append((name, value, ("> =" if higher else "<=").replace(" ", "") + f" {target:g}",
                       "met" if ok else "NOT MET"))

    for r in ba:
        if r["bench"] == "ba_ratio":
            check(f"own BA vs Ceres DENSE_SCHUR, n = {r['n']}", r["ceres_over_own"], 2.0)
            if "ceres_over_own_paired" in r:
                check(f"  the same, paired median of the rounds", r["ceres_over_own_paired"], 2.0)
            check(f"  final cost rel. difference, n = {r['n']}", abs(r["final_cost_rel_diff"]), 1e-9, False)
        elif r["bench"] == "fit_ratio":
            check(f"point-free fit vs Ceres BA, n = {r['n']}", r["ceres_over_fit"], 5.0 if r["n"] < 1000 else 10.0)
            if "ceres_over_fit_paired" in r:
                check(f"  the same, paired median of the rounds", r["ceres_over_fit_paired"],
                      5.0 if r["n"] < 1000 else 10.0)
            check(f"  its geometric error over BA's - 1, n = {r['n']}", r["geometric_rel_to_ba"], 0.01, False)
        elif r["bench"] == "backend_ratio":
            check(f"backend='ceres' over plain Ceres, n = {r['n']}", r["backend_over_ceres"], 1.5, False)
    for r in net:
        if r["bench"] == "network_ba_ratio":
            check(f"network BA vs Ceres SPARSE_SCHUR, {r['problem']}", r["ceres_sparse_over_own"], 2.0)
    for r in many:
        check("estimate_many, 2 threads over 1 (24 x 300)", r["speedup"], 1.6)
        check("  identical results (1 = yes)", r["identical"], 1)
    per = {(r["solver"], r["n"]): r["ns_per_iteration_triplet"] for r in scale}
    for solver in ("ba", "fit"):
        ns = sorted(n for s, n in per if s == solver)
        if len(ns) >= 2:
            check(f"{solver}: ns/iteration/triplet at n = {ns[-1]} over n = {ns[0]} (linear: ~1)",
                  per[(solver, ns[-1])] / per[(solver, ns[0])], 1.5, False)
    width = max(len(c[0]) for c in checks)
    sys.stderr.write(f"\n{'figure':<{width}}  {'measured':>10}  {'target':>8}  result\n")
    for name, value, target, verdict in checks:
        sys.stderr.write(f"{name:<{width}}  {value:>10.3g}  {target:>8}  {verdict}\n")


if __name__ == "__main__":
    main(sys.argv[1:])
