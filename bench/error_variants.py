"""Measurement: the geometric error (PHT Eq. 15, px) of every error variant of
trinocular.estimate against bundle adjustment, in the paper's synthetic settings (Fig. 7
noise levels, Fig. 8 slabs, Fig. 10 collinear pinholes; 20 points, linear start, 10
seeds each). Each cell: mean px (mean ratio to the reference - 1), and "Nfb" when N of
the fits fell back to bundle adjustment (SAMPSON's first-order mismatch check). The reference is
the bundle adjustment, for collinear pinholes the collinear one (a numpy peer below) when
it is among the variants. JSON lines on stdout (also the worst ratio and how many scenes
are within 2%), a table on stderr (docs/estimate.md records it).

usage: PYTHONPATH=python python3 bench/error_variants.py [seeds] [variant ...]"""
import json
import sys

import numpy as np

import trinocular as trn

SETTINGS = [("fig7", f"noise {s} px", False, s, -1.0) for s in (0.25, 0.5, 1.0, 1.5, 2.0)] + \
           [("fig8", f"slab {w}", False, 1.0, w) for w in (1.0, 0.3, 0.1, 0.03, 0.01)] + \
           [("fig10", f"noise {s} px", True, s, -1.0) for s in (0.25, 0.5, 1.0, 1.5, 2.0)]

# name -> keyword arguments of trinocular.estimate ("ba collinear": the peer below)
VARIANTS = {
    "epi": dict(error="epi"),
    "tri-epi": dict(error="tri-epi", x0="centre"),
    "tri-epi matched": dict(error="tri-epi", x0="matched"),
    "ba": dict(error="geometric"),
    "ba collinear": None,
    "sampson": dict(error="sampson", x0="matched"),
    "sampson centre": dict(error="sampson", x0="centre"),
    "sampson x0=inf": dict(error="sampson", x0="infinity"),
    "sampson minimal": dict(error="sampson", params="minimal", x0="matched"),
}


def _reprojection(C, t):
    X = trn.triangulate(C, t)
    r = []
    for j in range(3):
        p = X @ C[j].T
        r += [p[:, 0] / p[:, 2] - t[:, 2 * j], p[:, 1] / p[:, 2] - t[:, 2 * j + 1]]
    return np.concatenate(r)


def collinear_ba(C0, t, iters=100):
    """A measurement peer, not library code: bundle adjustment that keeps the pinholes
    collinear (the geometric error of Eq. 15 over the collinear model's 16 minimal
    parameters, points optimally triangulated at each evaluation, Levenberg-Marquardt
    on a central-difference Jacobian). Returns the geometric error in px."""
    m = trn.Model.from_cameras(C0, collinear=True)
    chart = m.best_chart()[0]
    nf = m.normal_form(chart)
    x, H = nf.to_params("minimal", chart), nf.H

    def cams(p):
        return trn.Model.from_params(p, kind="minimal", collinear=True, chart=chart, H=H).cameras()

    r = _reprojection(cams(x), t)
    cost, lam = r @ r, 1e-3
    for _ in range(iters):
        J = np.empty((r.size, x.size))
        for i in range(x.size):
            h = 1e-7 * max(1.0, abs(x[i]))
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            J[:, i] = (_reprojection(cams(xp), t) - _reprojection(cams(xm), t)) / (2 * h)
        A, g = J.T @ J, J.T @ r
        improved = False
        for _ in range(20):
            try:
                d = np.linalg.solve(A + lam * np.diag(np.diag(A)), -g)
                rn = _reprojection(cams(x + d), t)
                cn = rn @ rn
            except (trn.Error, np.linalg.LinAlgError):
                cn = np.inf
            if cn < cost:
                improved = cost - cn > 1e-12 * cost
                x, r, cost, lam = x + d, rn, cn, max(lam / 3, 1e-12)
                break
            lam *= 4
        if not improved:
            break
    return float(np.sqrt(cost / (r.size / 2)))


def run(seeds, names):
    for k, (fig, label, collinear, noise, slab) in enumerate(SETTINGS):
        g = {name: [] for name in names}
        fallbacks = {name: 0 for name in names}
        for r in range(seeds):
            P, _, t = trn.synthetic_scene(n=20, noise=noise, slab=slab, collinear=collinear, seed=1000 * k + r)[:3]
            for name in names:
                try:
                    if VARIANTS[name] is None:  # the collinear BA peer, from the Sampson fit and from the truth
                        if not collinear:
                            raise trn.Error("non-collinear")
                        e = trn.estimate(t, init="linear", pinholes="collinear", error="sampson", x0="matched")
                        g[name].append(min(collinear_ba(e.cameras, t), collinear_ba(P, t)))
                        continue
                    e = trn.estimate(t, init="linear", pinholes="collinear" if collinear else "noncollinear",
                                     **VARIANTS[name])
                    g[name].append(trn.geometric_error(e.cameras, t))
                    fallbacks[name] += bool(getattr(e, "ba_fallback", False))
                except trn.Error:
                    g[name].append(float("nan"))
        # the reference: the collinear BA for collinear pinholes when it ran, else the BA
        ref = "ba collinear" if collinear and "ba collinear" in g else "ba"
        ba = np.array(g.get(ref, [np.nan] * seeds))
        row = {"bench": "error_variants", "figure": fig, "setting": label, "collinear": collinear, "seeds": seeds,
               "reference": ref}
        cells = []
        for name in names:
            v = np.array(g[name])
            ok = np.isfinite(v)
            both = ok & np.isfinite(ba)
            mean = float(v[ok].mean()) if ok.any() else None
            # the ratio over the seeds where both fits ran: mean error / mean BA error
            ratio = float(v[both].mean() / ba[both].mean()) if both.any() else None
            row[name] = {"mean_px": mean, "failed": int((~ok).sum()), "vs_ref": ratio,
                         "worst_vs_ref": float(np.max(v[both] / ba[both])) if both.any() else None,
                         "within_2pct": int(np.sum(v[both] <= 1.02 * ba[both])),
                         "ba_fallbacks": fallbacks[name]}
            cell = "-" if mean is None else f"{mean:6.3f} ({100 * (ratio - 1):+5.1f}%)"
            cells.append(cell + (f" {fallbacks[name]}fb" if fallbacks[name] else ""))
        print(json.dumps(row), flush=True)
        print(f"{fig:5} {label:14} " + "  ".join(f"{c:>17}" for c in cells), file=sys.stderr, flush=True)


def main():
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    names = sys.argv[2:] or list(VARIANTS)
    if "ba collinear" in names and "ba" not in names:
        names.insert(0, "ba")
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        sys.exit(f"unknown variants {unknown}; known: {list(VARIANTS)}")
    print(f"{'':20} " + "  ".join(f"{n:>17}" for n in names), file=sys.stderr)
    run(seeds, names)


if __name__ == "__main__":
    main()
