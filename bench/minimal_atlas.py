"""MINIMAL over its atlas of charts against FULL (docs/estimate.md): on EPI,
which does not see x0, both minimise the same function from the same linear start, so
their final costs must agree; per scene the relative difference, iterations and MINIMAL's
charts. Then TRI_EPI and SAMPSON: geometric error (Eq. 15) and iterations of both.
1 px noise, function tolerance 1e-14 and 1000 iterations for EPI (the C test's setting),
the estimator's defaults (200 iterations) for the others. JSON lines on stdout, a summary
on stderr.
usage: PYTHONPATH=python python3 bench/minimal_atlas.py [seeds] [n]"""
import json
import sys

import numpy as np

import trinocular as trn


def epi(seeds: int, n: int, collinear: bool) -> None:
    rel, its, charts, odd = [], {"full": [], "minimal": []}, [], []
    for s in range(seeds):
        _, _, t = trn.synthetic_scene(n=n, noise=1.0, seed=s, collinear=collinear)[:3]
        cost = {}
        for params in ("full", "minimal"):
            e = trn.estimate(t, init="linear", params=params, error="epi", x0="centre",
                             pinholes="collinear" if collinear else "noncollinear",
                             function_tolerance=1e-14, max_iterations=1000)
            cost[params] = e.report["final_cost"]
            its[params].append(e.report["iterations"])
            if params == "minimal":
                charts.append(e.charts)
        r = (cost["minimal"] - cost["full"]) / cost["full"]
        rel.append(r)
        if abs(r) > 1e-9:
            odd.append({"seed": s, "full": cost["full"], "minimal": cost["minimal"]})
    rel = np.abs(rel)
    out = {"bench": "minimal_atlas_epi", "n": n, "collinear": collinear, "seeds": seeds,
           "agree_1e-9": int(np.sum(rel <= 1e-9)), "worst_agreeing_rel": float(rel[rel <= 1e-9].max()),
           "full_iterations_mean": float(np.mean(its["full"])), "full_iterations_max": int(np.max(its["full"])),
           "minimal_iterations_mean": float(np.mean(its["minimal"])),
           "minimal_iterations_max": int(np.max(its["minimal"])), "charts_max": int(np.max(charts)),
           "recharted": int(np.sum(np.array(charts) > 1)), "disagree": odd}
    print(json.dumps(out))
    print(f"EPI n={n} collinear={collinear!s:5}: {out['agree_1e-9']}/{seeds} agree (worst {out['worst_agreeing_rel']:.1e}); "
          f"iterations FULL {out['full_iterations_mean']:.1f} (max {out['full_iterations_max']}), MINIMAL "
          f"{out['minimal_iterations_mean']:.1f} (max {out['minimal_iterations_max']}); re-charted {out['recharted']}, "
          f"charts <= {out['charts_max']}; disagreeing {odd}", file=sys.stderr)


def others(seeds: int, n: int, collinear: bool) -> None:
    for err in ("tri-epi", "sampson"):
        for params in ("full", "minimal"):
            g, its, conv = [], [], 0
            for s in range(seeds):
                _, _, t = trn.synthetic_scene(n=n, noise=1.0, seed=s, collinear=collinear)[:3]
                try:
                    e = trn.estimate(t, init="linear", params=params, error=err, x0="centre",
                                     pinholes="collinear" if collinear else "noncollinear")
                except trn.Error:
                    continue
                g.append(trn.geometric_error(e.cameras, t))
                its.append(e.report["iterations"])
                conv += e.report["termination"].startswith("converged")
            out = {"bench": "minimal_atlas_fit", "error": err, "params": params, "n": n, "collinear": collinear,
                   "seeds": seeds, "fitted": len(g), "converged": conv, "geometric_px_mean": float(np.mean(g)),
                   "iterations_mean": float(np.mean(its))}
            print(json.dumps(out))
            print(f"{err:8} {params:8} n={n} collinear={collinear!s:5}: geometric {out['geometric_px_mean']:.4f} px, "
                  f"{out['iterations_mean']:.1f} iterations, converged {conv}/{len(g)} of {seeds}", file=sys.stderr)


def main(seeds: int = 100, n: int = 20) -> None:
    for collinear in (False, True):
        epi(seeds, n, collinear)
    for collinear in (False, True):
        others(min(seeds, 20), n, collinear)


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
