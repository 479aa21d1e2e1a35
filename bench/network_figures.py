"""CDKS's figures on the data we have, as plots beside the numbers.

- Fig. 6: the loop-closure error and the algebraic error ||M Gamma - m|| (the report's
  algebraic_final: its L1 norm per weighted row) against the iterations of the second
  approach (alternating, CDKS §4), on a synthetic 36-view turntable (1 px): each point is a
  run of trn_network_calibrate stopped after that many iterations (the iterations are
  deterministic, so the run of k iterations is the k-th iterate).
- Fig. 7: per-triplet reprojection RMSE (px, before the final BA) of the first (sequential
  LP, when the build has GLPK) and second approaches on the same ring.
- Fig. 9: per-camera error ||alpha_j P^j H - P^j*||^2 (CDKS §5.4: every published camera
  scaled to unit norm, alpha and H minimising Eq. 23 by least squares then alternation; an
  independent numpy solver whose sum is checked against trn_network_dproj) for the VGG
  Dinosaur (trinocular calibrate's default: its ring does not close, the chain 0..35), the
  VGG Model House (the open sequence) and the synthetic ring.

The VGG Dinosaur's tracks do not close its ring (views 35 and 0 share no track), so Fig. 6
and 7 cannot be drawn on it as in the paper (whose own SIFT tracks close it).
JSON lines on stdout, a table on stderr, PNGs with matplotlib into DIR.

usage: PYTHONPATH=python python3 bench/network_figures.py [DIR] [DATA]   (default docs/figures, $TRINOCULAR_DATA)"""
import json
import os
import sys
from pathlib import Path

import numpy as np

import trinocular as trn


def unit(P):
    P = np.asarray(P, float)
    return P / np.linalg.norm(P.reshape(len(P), -1), axis=1)[:, None, None]


def per_camera_error(P, Pstar, iterations=200):
    """alpha_j, H minimising sum_j ||alpha_j P_j H - P*_j||^2 (CDKS Eq. 23), P* unit norm:
    least squares for H with alpha = 1, then alternation. Returns the per-camera errors."""
    P, Ps = unit(P), unit(Pstar)
    alpha = np.ones(len(P))

    def solve_h(alpha):
        # vec(P_j H) = (I_3 kron P_j) vec(H) row-major: (P_j H)[r, c] = sum_k P_j[r, k] H[k, c]
        A = np.zeros((12 * len(P), 16))
        b = Ps.reshape(-1)
        for j in range(len(P)):
            for r in range(3):
                for c in range(4):
                    A[12 * j + 4 * r + c, c::4] = alpha[j] * P[j, r, :]
        return np.linalg.lstsq(A, b, rcond=None)[0].reshape(4, 4)

    # the start of CDKS §5.3: the unit-norm solution of min sum_j ||P_j H - beta_j P*_j||^2
    # (linear and homogeneous in H and beta_j = 1 / alpha_j)
    m = len(P)
    A = np.zeros((12 * m, 16 + m))
    for j in range(m):
        for r in range(3):
            for c in range(4):
                A[12 * j + 4 * r + c, c:16:4] = P[j, r, :]
                A[12 * j + 4 * r + c, 16 + j] = -Ps[j, r, c]
    x = np.linalg.svd(A, full_matrices=False)[2][-1]
    H, beta = x[:16].reshape(4, 4), x[16:]
    alpha = np.where(np.abs(beta) > 1e-12, 1.0 / beta, 1.0)
    for _ in range(iterations):
        PH = P @ H
        alpha = np.einsum("jrc,jrc->j", PH, Ps) / np.einsum("jrc,jrc->j", PH, PH)
        H = solve_h(alpha)
    return ((alpha[:, None, None] * (P @ H) - Ps) ** 2).sum(axis=(1, 2))


def fig6(tracks):
    rows = []
    for k in (0, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000):
        _, rep = trn.calibrate_network(tracks, approach="alternating" if k else "none", alt_max_iterations=max(k, 1),
                                       final_ba=False)
        rows.append({"iterations": rep["alt_iterations"] if k else 0, "closure": rep["closure_final"],
                     "algebraic": rep["algebraic_final"], "converged": rep["alt_converged"]})
        if k and rep["alt_converged"]:
            break
    return rows


def triplet_rmse(tracks, C):
    m = tracks.shape[1]
    return [float(trn.network_rmse(tracks, C, views=[v, (v + 1) % m, (v + 2) % m])[0]) for v in range(m)]


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/figures")
    data = Path(sys.argv[2] if len(sys.argv) > 2 else os.environ.get("TRINOCULAR_DATA", "data"))
    P, _, tracks = trn.ring_scene(36, 2160, seed=9, noise=1.0)
    f6 = fig6(tracks)
    for r in f6:
        print(json.dumps({"bench": "network_figures", "figure": 6, **r}))
    print("Fig. 6 (synthetic 36-view ring, 1 px): " + ", ".join(
        f"{r['iterations']} it: closure {r['closure']:.2e} algebraic {r['algebraic']:.4g}" for r in f6), file=sys.stderr)
    f7 = {}
    approaches = ["alternating"] + (["lp"] if "glpk" in trn.build_features().lower() else [])
    for a in approaches:
        C, rep = trn.calibrate_network(tracks, approach=a, final_ba=False)
        f7[a] = triplet_rmse(tracks, C)
        print(json.dumps({"bench": "network_figures", "figure": 7, "approach": a, "rmse_triplets_px": f7[a],
                          "mean": float(np.mean(f7[a])), "std": float(np.std(f7[a]))}))
        print(f"Fig. 7 {a}: per-triplet RMSE mean {np.mean(f7[a]):.3f} px, std {np.std(f7[a]):.3f}, "
              f"max {np.max(f7[a]):.3f} (before BA)", file=sys.stderr)
    f9 = {}
    dino = data / "vgg-dinosaur"
    a = np.loadtxt(dino / "viff.xy")
    dt = a.reshape(len(a), a.shape[1] // 2, 2).copy()
    dt[dt < 0] = np.nan
    Cd, rep = trn.calibrate_network(dt)
    f9["dinosaur"] = (per_camera_error(Cd, np.loadtxt(dino / "dino_Ps.txt").reshape(-1, 3, 4)),
                      trn.dproj(Cd, np.loadtxt(dino / "dino_Ps.txt").reshape(-1, 3, 4)), rep["rmse_ba"])
    ht, hP = trn.model_house_tracks(data / "vgg-model-house")
    Ch, rep = trn.calibrate_network(ht, closed=False)
    f9["model house"] = (per_camera_error(Ch, hP), trn.dproj(Ch, hP), rep["rmse_ba"])
    Cs, rep = trn.calibrate_network(tracks)
    f9["synthetic ring"] = (per_camera_error(Cs, P), trn.dproj(Cs, P), rep["rmse_ba"])
    for name, (e, d, rmse) in f9.items():
        print(json.dumps({"bench": "network_figures", "figure": 9, "set": name, "per_camera": e.tolist(),
                          "sum": float(e.sum()), "dproj": d, "rmse_ba_px": rmse}))
        print(f"Fig. 9 {name}: per-camera error median {np.median(e):.2e}, max {e.max():.2e}, sum {e.sum():.3e} "
              f"(trn_network_dproj {d:.3e}); RMSE after BA {rmse:.3f} px", file=sys.stderr)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plots", file=sys.stderr)
        return
    out.mkdir(parents=True, exist_ok=True)
    it = [max(r["iterations"], 0.5) for r in f6]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    ax[0].semilogy(it, [max(r["closure"], 1e-16) for r in f6], marker="o")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("iterations (0 plotted at 0.5)")
    ax[0].set_ylabel("loop-closure error")
    ax[0].set_title("Fig. 6 left: closure (36-view ring)")
    ax[1].plot(it, [r["algebraic"] for r in f6], marker="o")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("iterations")
    ax[1].set_ylabel("||M Gamma - m||_1 / rows")
    ax[1].set_title("Fig. 6 right: algebraic error")
    fig.tight_layout()
    fig.savefig(out / "cdks_fig6.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 3.4))
    for a, r in f7.items():
        ax.plot(range(len(r)), r, marker=".", label={"lp": "first approach (LP)", "alternating": "second approach"}[a])
    ax.set_xlabel("triplet i (views i, i+1, i+2)")
    ax.set_ylabel("RMSE (px), before BA")
    ax.set_title("Fig. 7: per-triplet RMSE, synthetic 36-view ring, 1 px")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "cdks_fig7.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(1, 3, figsize=(11, 3.4))
    for k, (name, (e, d, rmse)) in enumerate(f9.items()):
        ax[k].semilogy(range(len(e)), e, marker=".")
        ax[k].set_title(f"Fig. 9: {name} (d_proj {d:.2e})")
        ax[k].set_xlabel("camera")
        ax[k].set_ylabel("||a P H - P*||^2")
    fig.tight_layout()
    fig.savefig(out / "cdks_fig9.png", dpi=110)
    plt.close(fig)
    print(f"wrote {out}/cdks_fig6.png, cdks_fig7.png, cdks_fig9.png", file=sys.stderr)


if __name__ == "__main__":
    main()
