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
    """The `trinocular` command: inside the package (an installed wheel), beside the library
    this package loaded (a build tree's bin/), or on PATH."""
    for local in (Path(__file__).resolve().parent / "_bin" / "trinocular",
                  Path(library_path).resolve().parent.parent / "bin" / "trinocular"):
        if local.exists():
            return str(local)
    found = shutil.which("trinocular")
    if found and sys.argv and Path(found).resolve() == Path(sys.argv[0]).resolve():
        found = None  # the console script itself (an install without the command inside)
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


_TITLES = {
    "fig7": "PHT Fig. 7: general scenes, error against image noise",
    "fig8": "PHT Fig. 8: points in a slab around the trifocal plane (1 px noise)",
    "fig10": "PHT Fig. 10: collinear pinholes, error against image noise",
}
_STYLE = {"Initial": ("s", ":"), "Epi": ("^", "--"), "Tri-Epi": ("v", "-"), "BA": ("o", "-"), "Sampson": ("D", "-.")}


def plot(rows: list, folder: Path) -> list:
    """Each figure of the experiment as PNG and SVG: the geometric error (Eq. 15, px) of every
    fit against the setting, mean over the runs with error bars of one standard deviation
    (the rows' sd_px), each fit with its own marker and line and a small horizontal offset
    so that fits at the same error (BA and Sampson) stay visible. Returns the paths written."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise InputError("experiments: --plot needs matplotlib (pip install matplotlib)") from exc
    matplotlib.rcParams["svg.fonttype"] = "none"  # text stays text in the SVG (searchable, editable)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for fig in dict.fromkeys(r["experiment"] for r in rows):
        sub = [r for r in rows if r["experiment"] == fig]
        slab = fig == "fig8"
        x = [r["slab"] if slab else r["noise_px"] for r in sub]
        f, ax = plt.subplots(figsize=(6.4, 4.2))
        for k, name in enumerate(FITS):
            off = (k - (len(FITS) - 1) / 2) * 0.035  # a fraction of the axis' step: log-offset on slabs
            xs = [v * (1 + off) if slab else v + off * 0.25 for v in x]
            y = [r[name]["geometric_px"] if r[name]["geometric_px"] is not None else float("nan") for r in sub]
            e = [r[name].get("sd_px") or 0.0 for r in sub]
            if slab:  # a log axis: the lower bar stops above zero
                e = [[min(d, 0.9 * v) if v == v else 0.0 for d, v in zip(e, y)], e]
            marker, line = _STYLE.get(name, ("o", "-"))
            failed = sum(r[name]["failed"] for r in sub)
            label = name + (" (the default error)" if name == "Sampson" else "") + \
                (f", {failed} failed fit{'s' if failed > 1 else ''}" if failed else "")
            ax.errorbar(xs, y, yerr=e, marker=marker, linestyle=line, capsize=3, markersize=5, label=label)
        ax.set_xlabel("slab half-thickness around the trifocal plane (scene units, log scale)" if slab
                      else "image noise (px, standard deviation)")
        ax.set_ylabel("geometric error, Eq. 15 (px)")
        if slab:
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylabel("geometric error, Eq. 15 (px, log scale)")
        runs = sub[0]["runs"]
        wrong = sub[0].get("wrong_matches", 0)
        ax.set_title(f"{_TITLES.get(fig, fig)}\n20 points, {runs} runs per setting"
                     + (f", {wrong} wrong matches" if wrong else "") + "; bars: 1 standard deviation",
                     fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        for ext in ("png", "svg"):
            path = folder / f"{fig}.{ext}"
            f.savefig(path, dpi=130, bbox_inches="tight")
            written.append(path)
        plt.close(f)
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
