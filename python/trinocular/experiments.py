"""The paper's synthetic experiments (PHT Fig. 7, 8, 10): runs the C implementation
(`trinocular experiment --json`, built beside the library this package loaded, or on
PATH), prints the tables, and with --plot DIR writes one PNG per figure when matplotlib
is installed.

Every fit goes through trinocular.estimate's default path (the robust pipeline that starts
from the paper's six-point solver); "Initial" is that six-point RANSAC model, "left_out"
the triplets the default fit left out; --outliers F replaces a fraction F of the triplets
by wrong matches first (errors are measured on the true inliers).

usage: python -m trinocular.experiments [--runs N] [--outliers F] [--json] [--plot DIR]"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

from ._lib import Error, InputError, library_path

FITS = ("Initial", "Epi", "Tri-Epi", "BA", "Sampson")


def command() -> str:
    local = Path(library_path).resolve().parent.parent / "bin" / "trinocular"
    if local.exists():
        return str(local)
    found = shutil.which("trinocular")
    if not found:
        raise InputError("experiments: the trinocular command is neither beside the library nor on PATH")
    return found


def run(runs: int = 10, outliers: float = 0.0) -> list:
    """The experiment rows (one dict per setting, as `trinocular experiment --json` prints)."""
    out = subprocess.run([command(), "experiment", "--runs", str(int(runs)), "--outliers", repr(float(outliers)),
                          "--json"], capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise InputError(f"experiments: trinocular experiment failed ({out.returncode}): {out.stderr.strip()}")
    return [json.loads(line) for line in out.stdout.splitlines() if line.strip()]


def plot(rows: list, folder: Path) -> list:
    """One PNG per figure (geometric error against the setting, one line per fit)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise InputError("experiments: --plot needs matplotlib (pip install matplotlib)") from exc
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for fig in dict.fromkeys(r["experiment"] for r in rows):
        sub = [r for r in rows if r["experiment"] == fig]
        x = [r["slab"] if fig == "fig8" else r["noise_px"] for r in sub]
        f, ax = plt.subplots(figsize=(5, 3.5))
        for name in FITS:
            ax.plot(x, [r[name]["geometric_px"] for r in sub], marker="o", label=name)
        ax.set_xlabel("slab thickness" if fig == "fig8" else "noise (px)")
        ax.set_ylabel("geometric error (px)")
        if fig == "fig8":
            ax.set_xscale("log")
        ax.set_title(fig)
        ax.legend()
        path = folder / f"{fig}.png"
        f.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(f)
        written.append(path)
    return written


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m trinocular.experiments", description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--outliers", type=float, default=0.0)
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", type=Path)
    a = p.parse_args(argv)
    try:
        rows = run(a.runs, a.outliers)
        for r in rows:
            if a.json:
                print(json.dumps(r))
            else:
                print(f"{r['experiment']:6} {r['setting']:14} " +
                      "  ".join(f"{n} {r[n]['geometric_px']:.3f}" for n in FITS) + f"  left out {r['left_out']:.1f}")
        if a.plot:
            for path in plot(rows, a.plot):
                print(f"wrote {path}", file=sys.stderr)
    except Error as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
