#!/usr/bin/env python3
"""Traces the graph pipeline's clusters on a ring (docs/network.md, "Why the graph's clusters
fail at 1000 views"): each cluster calibrated alone (``graph_clusters``, ``calibrate_cluster``),
then against the true cameras and against each other.

One JSON line per cluster (``graph_cluster``: its views, RMSE px, bundle-adjustment iterations,
and ``truth_median`` / ``truth_max``: ‖C_i H - P_i‖ of its unit-norm cameras after the change of
frame H fitted to the true ones), one per link of clusters sharing 3 or more cameras
(``graph_link``: ``fit`` the RMS of ‖C_a H - C_b‖ after their own change of frame, in the
clusters' frames whitened by their cameras, ``fit_points`` whitened by their points, and the
condition numbers of both H), then a summary line (``graph_trace``).

usage: TRINOCULAR_LIB=build/lib/libtrinocular.so PYTHONPATH=python \\
       python3 bench/graph_clusters_trace.py [--views 1000] [--cluster-views 20] [--threads 2]
"""
import argparse
import json
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import trinocular as trn


def change_of_frame(A, B):
    """H with A_i H ~ B_i (each (L, 3, 4), unit-normalised): the null vector of the stacked
    linear system in (H, the L scales); returns H and each camera's ‖A_i H - B_i‖."""
    L = len(A)
    A = A / np.linalg.norm(A.reshape(L, -1), axis=1)[:, None, None]
    B = B / np.linalg.norm(B.reshape(L, -1), axis=1)[:, None, None]
    M = np.zeros((12 * L, 16 + L))
    for i in range(L):
        for r in range(3):
            for c in range(4):
                M[12 * i + 4 * r + c, 4 * np.arange(4) + c] = A[i, r]
                M[12 * i + 4 * r + c, 16 + i] = -B[i, r, c]
    H = np.linalg.svd(M)[2][-1][:16].reshape(4, 4)
    err = np.empty(L)
    for i in range(L):
        a = A[i] @ H
        a /= np.linalg.norm(a)
        err[i] = min(np.linalg.norm(a - B[i]), np.linalg.norm(a + B[i]))
    return H, err


def view_normalisation(t):
    """Per view the similarity centring its points at sqrt(2) mean distance (as the C side)."""
    S = np.tile(np.eye(3), (t.shape[1], 1, 1))
    for v in range(t.shape[1]):
        x = t[:, v][~np.isnan(t[:, v, 0])]
        c = x.mean(0)
        s = np.sqrt(2) / np.sqrt(((x - c) ** 2).sum(1).mean())
        S[v] = [[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1]]
    return S


def whitened(C, ok, sub, S, by_points):
    """The cluster's cameras (views normalised) with its frame whitened by its cameras or by
    the DLT points of its tracks (M = sum X X^T; C M^(1/2))."""
    C = np.array([S[i] @ C[i] for i in range(len(C))])
    C[ok] /= np.linalg.norm(C[ok].reshape(ok.sum(), -1), axis=1)[:, None, None]
    if by_points:
        seen = ~np.isnan(sub[:, :, 0]) & ok[None, :]
        M = np.zeros((4, 4))
        for j in np.where(seen.sum(1) >= 2)[0]:
            rows = []
            for i in np.where(seen[j])[0]:
                x = S[i] @ np.r_[sub[j, i], 1.0]
                rows += [x[0] * C[i][2] - C[i][0], x[1] * C[i][2] - C[i][1]]
            X = np.linalg.svd(np.array(rows))[2][-1]
            M += np.outer(X, X)
        w, U = np.linalg.eigh(M)
        W = U @ np.diag(np.sqrt(w)) @ U.T
    else:
        _, s, vt = np.linalg.svd(C[ok].reshape(-1, 4))
        W = vt.T / s
    C[ok] = C[ok] @ W
    return C


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--views", type=int, default=1000)
    p.add_argument("--cluster-views", type=int, default=20)
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    P, _, t = trn.ring_scene(a.views, 50 * a.views, seed=1)
    t0 = time.perf_counter()
    cl = trn.graph_clusters(t, cluster_views=a.cluster_views)

    def one(k):
        try:
            return trn.calibrate_cluster(cl.tracks(k), cluster_views=a.cluster_views)
        except trn.Error as exc:
            return exc

    with ThreadPoolExecutor(a.threads) as ex:
        res = list(ex.map(one, range(len(cl))))
    seconds = time.perf_counter() - t0
    S = view_normalisation(t)
    frames, truth = {}, {}
    for k, r in enumerate(res):
        V = np.asarray(cl.views[k])
        row = {"bench": "graph_cluster", "cluster": k, "views": [int(V.min()), int(V.max())]}
        if isinstance(r, trn.Error):
            row["status"] = str(r)
            print(json.dumps(row))
            continue
        C, rmse, its = r
        ok = np.abs(C).reshape(len(C), -1).sum(1) > 0
        _, e = change_of_frame(C[ok], P[V[ok]])
        truth[k] = float(np.median(e))
        row.update(status="ok", rmse=rmse, iterations=its, truth_median=float(np.median(e)), truth_max=float(e.max()))
        print(json.dumps(row))
        sub = t[:, V]
        frames[k] = (V, ok, whitened(C, ok, sub, S[V], False), whitened(C, ok, sub, S[V], True))
    links = []
    keys = sorted(frames)
    for i, ka in enumerate(keys):
        for kb in keys[i + 1:]:
            Va, oka, ca, pa = frames[ka]
            Vb, okb, cb, pb = frames[kb]
            ia = {int(v): j for j, v in enumerate(Va) if oka[j]}
            ib = {int(v): j for j, v in enumerate(Vb) if okb[j]}
            shared = sorted(set(ia) & set(ib))
            if len(shared) < 3:
                continue
            ja, jb = [ia[v] for v in shared], [ib[v] for v in shared]
            Hc, ec = change_of_frame(ca[ja], cb[jb])
            Hp, ep = change_of_frame(pa[ja], pb[jb])
            link = {"bench": "graph_link", "a": ka, "b": kb, "shared": len(shared),
                    "fit": float(np.sqrt(np.mean(ec ** 2))), "fit_points": float(np.sqrt(np.mean(ep ** 2))),
                    "cond": float(np.linalg.cond(Hc)), "cond_points": float(np.linalg.cond(Hp))}
            links.append(link)
            print(json.dumps(link))
    fit = np.array([x["fit"] for x in links])
    fitp = np.array([x["fit_points"] for x in links])
    print(json.dumps({"bench": "graph_trace", "views": a.views, "clusters": len(cl), "seconds_clusters": seconds,
                      "failed": sum(isinstance(r, trn.Error) for r in res),
                      "truth_median_over_1e-2": int((np.array(list(truth.values())) > 1e-2).sum()),
                      "links": len(links), "fit_median": float(np.median(fit)),
                      "fit_points_median": float(np.median(fitp)),
                      "fit_points_over_100x_median": int((fitp > 100 * np.median(fitp)).sum()),
                      "cond_median": float(np.median([x["cond"] for x in links])),
                      "cond_points_median": float(np.median([x["cond_points"] for x in links]))}))


if __name__ == "__main__":
    main()
