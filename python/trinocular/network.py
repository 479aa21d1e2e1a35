"""Calibrating a network of uncalibrated cameras from its graph of triplets (Courchay,
Dalalyan, Keriven, Sturm; see ``include/trinocular/network.h``).

Conventions: ``F[a, b]`` satisfies x_a^T F x_b = 0; cameras are (3, 4) arrays in a
projective frame, pixel coordinates; tracks are (t, m, 2) arrays with NaN where a view
does not see a track.
"""
from __future__ import annotations

import ctypes

import numpy as np

from . import _lib
from ._lib import status_string
from ._lib import Error, InputError, int_arg, seed_arg, FundamentalOptions, backend_function, TripletGraphOptions, NetworkBAReport, NetworkOptions, NetworkReport, RingSceneOptions, LoopAlternatingOptions, LoopAlternatingReport, GraphClusters, check, lib
from .geometry import _real_array

__all__ = ["fundamental", "ring_scene", "calibrate_network", "network_bundle_adjust", "dproj", "cycle_basis",
           "triplet_graph", "calibrate_graph", "graph_clusters", "calibrate_cluster", "register_clusters"]

_APPROACHES = {k: _lib.enum("TRN_NETWORK_" + k.upper()) for k in ("none", "lp", "alternating")}


_NET = _lib.c_defaults(NetworkOptions, lib.trn_network_options_init)
_GRAPH = _lib.c_defaults(TripletGraphOptions, lib.trn_triplet_graph_options_init)
_FUND = _lib.c_defaults(FundamentalOptions, lib.trn_fundamental_options_init)
_RING = _lib.c_defaults(RingSceneOptions, lib.trn_ring_scene_options_init)
_ALT = _lib.c_defaults(LoopAlternatingOptions, lib.trn_loop_alternating_options_init)
_REGISTRATIONS = {"svd": _lib.enum("TRN_REGISTRATION_SVD"), "chain": _lib.enum("TRN_REGISTRATION_CHAIN")}


def _points2(x, name: str) -> np.ndarray:
    a = _real_array(x, name)
    if a.ndim != 2 or a.shape[1] != 2:
        raise InputError(f"{name} must have shape (n, 2), got {a.shape}")
    return np.ascontiguousarray(a)


def fundamental(x1, x2, ransac_threshold: float | None = _FUND.threshold, refine: bool = bool(_FUND.refine),
                seed: int = _FUND.seed,
                return_inliers: bool = False):
    """F (3, 3) with x1^T F x2 = 0 from n >= 8 pixel pairs (n, 2) (``trn_fundamental_estimate``):
    the normalised eight-point algorithm inside RANSAC with the Sampson-distance threshold
    ``ransac_threshold`` (px; None: no RANSAC, every pair an inlier), refined by LM on the
    Sampson error when ``refine``. Unit Frobenius norm. With ``return_inliers``, returns
    ``(F, inliers)`` with a boolean mask (n,)."""
    a, b = _points2(x1, "x1"), _points2(x2, "x2")
    if a.shape != b.shape:
        raise InputError(f"x1 and x2 must have the same shape, got {a.shape} and {b.shape}")
    o = FundamentalOptions()
    lib.trn_fundamental_options_init(ctypes.byref(o))
    if ransac_threshold is None:
        o.max_iterations = 0
    else:
        o.threshold = float(ransac_threshold)
    o.refine = int(bool(refine))
    if not 0 <= seed < 2**64:
        raise InputError(f"seed must be in [0, 2**64), got {seed}")
    o.seed = seed_arg(seed)
    n = a.shape[0]
    F = np.empty(9)
    flags = (ctypes.c_ubyte * max(n, 1))()
    count = ctypes.c_size_t()
    check(lib.trn_fundamental_estimate(n, a.reshape(-1) if a.size else np.empty(1), 2,
                                       b.reshape(-1) if b.size else np.empty(1),
                                       2, ctypes.byref(o), F, flags,
                                       ctypes.byref(count), None), "fundamental")
    F = F.reshape(3, 3)
    if return_inliers:
        return F, np.frombuffer(flags, dtype=np.uint8)[:n].astype(bool)
    return F


def ring_scene(m: int = 36, n: int = 2000, seed: int = 0, noise: float = _RING.noise, closed: bool = bool(_RING.closed),
               **options):
    """A synthetic turntable: cameras (m, 3, 4) on a circle, points (n, 4) in the unit
    ball, tracks (n, m, 2) over runs of consecutive views (NaN elsewhere), noise in px.
    Other options: radius, height, focal, width, height_px, min_length, max_length, outliers
    (a fraction of the observations replaced by uniform image points)."""
    o = RingSceneOptions()
    lib.trn_ring_scene_options_init(ctypes.byref(o))
    o.noise = float(noise)
    o.closed = int(bool(closed))
    for key, value in options.items():
        if key not in dict(RingSceneOptions._fields_):
            raise InputError(f"ring_scene: unknown option {key!r}")
        setattr(o, key, value)
    if not 0 <= seed < 2**64:
        raise InputError(f"seed must be in [0, 2**64), got {seed}")
    m, n = int_arg(m, "m", 0, 2**62), int_arg(n, "n", 0, 2**62)  # size_t
    if m < 3 or n < 1:
        raise InputError(f"ring_scene needs m >= 3 views and n >= 1 tracks, got m = {m}, n = {n}")
    P = np.empty((m, 3, 4))
    X = np.empty((n, 4))
    t = np.empty((n, m, 2))
    check(lib.trn_network_ring_scene(ctypes.byref(o), seed_arg(seed), m, n,
                                     P.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                     X.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), t.reshape(-1)),
          "ring_scene")
    return P, X, t


def grid_scene(M: int = 50, layers: int = 4, seed: int = 1, noise: float = 0.5, tracks_per_view: int = 50):
    """A synthetic dome: ``layers`` orbits of M views each (``ring_scene`` cameras at radii
    4 + 0.5 l and heights -0.9 + 0.7 l), view ``layers * k + l`` at azimuth k on layer l;
    every track runs over 4-8 consecutive azimuths (wrapping round) and 2-3 adjacent layers,
    so the view graph is a grid wrapped round the azimuths, with loops in both directions
    (not a band: docs/network.md, "At scale"). About ``tracks_per_view`` observations of 3-24
    views per view. Returns (cameras (layers M, 3, 4), points (n, 4), tracks (n, layers M, 2)),
    noise in px, NaN where a track is not seen."""
    M, L = int_arg(M, "M", 0, 2**31), int_arg(layers, "layers", 0, 64)
    if M < 3 or L < 2:
        raise InputError(f"grid_scene needs M >= 3 views per orbit and layers >= 2, got M = {M}, layers = {L}")
    rows = [ring_scene(M, 1, seed=seed, radius=4.0 + 0.5 * l, height=-0.9 + 0.7 * l)[0] for l in range(L)]
    P = np.empty((L * M, 3, 4))
    for l in range(L):
        P[l::L] = rows[l]
    rng = np.random.default_rng(seed)
    n = max(1, int(tracks_per_view) * L * M // 3)
    d = rng.normal(size=(n, 3))
    X = np.c_[d / np.linalg.norm(d, axis=1)[:, None] * np.cbrt(rng.uniform(size=n))[:, None], np.ones(n)]
    t = np.full((n, L * M, 2), np.nan)
    for i in range(n):
        start, length = rng.integers(M), rng.integers(4, 9)
        l0, depth = rng.integers(L - 1), rng.integers(2, 4)
        for k in range(length):
            for l in range(l0, min(L, l0 + depth)):
                v = L * ((start + k) % M) + l
                q = P[v] @ X[i]
                t[i, v] = q[:2] / q[2] + noise * rng.normal(size=2)
    return P, X, t


def _check_partial(status, what, partial, report):
    """check(), and for TRN_ERR_DISCONNECTED (14: a partial result) or TRN_ERR_NO_CONSENSUS
    (13: refused) an Error that carries what the C call wrote: ``err.partial`` (the
    function's return value for the part it calibrated; None when refused) and
    ``err.report``."""
    if status in (_lib.NO_CONSENSUS, _lib.DISCONNECTED):
        err = Error(f"{what}: {status_string(status)}", status)
        err.partial = partial if status == _lib.DISCONNECTED else None
        err.report = report
        raise err
    check(status, what)


def _default_final_ba() -> int:
    """The C default of the final bundle adjustment's iterations (TRN_NETWORK_FINAL_BA)."""
    o = NetworkOptions()
    lib.trn_network_options_init(ctypes.byref(o))
    return o.final_ba


def calibrate_network(tracks, approach: str = _lib.name_of(_APPROACHES, _NET.approach),
                      closed: bool = bool(_NET.closed),
                      max_correspondences: int = _NET.max_correspondences, lp_epsilon: float = _NET.lp_epsilon,
                      lp_max_iterations: int = _NET.lp_max_iterations, lp_step_bound: float = _NET.lp_step_bound,
                      weighted: bool = bool(_NET.weighted), final_ba: bool | int = True,
                      fundamental_threshold: float = _NET.fundamental_threshold,
                      registration: str = _lib.name_of(_REGISTRATIONS, _NET.registration), alt_k: float = _NET.alt_k,
                      alt_max_iterations: int = _NET.alt_max_iterations,
                      gamma_ransac_threshold: float = _NET.gamma_ransac_threshold,
                      outlier_threshold: float = _NET.outlier_threshold,
                      segment_views: int | None = None, segment_threshold: int | None = None,
                      threads: int | None = None):
    """Cameras (m, 3, 4) of an ordered sequence (or ring, ``closed``) of views from tracks
    (t, m, 2), NaN where missing (``trn_network_calibrate``).

    ``approach``: ``'alternating'`` (alternating linear minimisation under the loop
    constraints, CDKS §4, Algorithm 1, with ``alt_k`` its K in (1, 20)), ``'lp'``
    (sequential LP on the linearised loop constraints, CDKS §3; needs a build with GLPK) or
    ``'none'`` (least-squares gammas and registration only). ``gamma_ransac_threshold`` (px,
    > 0) fits each triplet's gamma by RANSAC on four correspondences first; ``outlier_threshold``
    (px, > 0) removes wrong matches before the final bundle adjustment. ``final_ba``: True
    for the C default (``TRN_NETWORK_FINAL_BA``, 200), False or 0 for none, or an iteration cap.
    A closed ring of more than ``segment_threshold`` views (None: the C default, 0: never) is
    calibrated by overlapping segments of ``segment_views`` views on ``threads`` threads
    (None: the cores; the cameras do not depend on it), registered around the ring, then
    bundle adjusted whole (report: ``segments``). Returns ``(cameras, report)`` with
    ``report`` a dict of the C report's fields.
    """
    t = _real_array(tracks, "tracks")
    if t.ndim != 3 or t.shape[2] != 2:
        raise InputError(f"tracks must have shape (t, m, 2), got {t.shape}")
    if approach not in _APPROACHES:
        raise InputError(f"unknown value {approach!r} for approach; expected one of {sorted(_APPROACHES)}")
    o = NetworkOptions()
    lib.trn_network_options_init(ctypes.byref(o))
    o.approach = _APPROACHES[approach]
    o.closed = int(bool(closed))
    o.max_correspondences = int_arg(max_correspondences, "max_correspondences")
    o.lp_epsilon = float(lp_epsilon)
    o.lp_max_iterations = int_arg(lp_max_iterations, "lp_max_iterations")
    o.lp_step_bound = float(lp_step_bound)
    o.weighted = int(bool(weighted))
    if final_ba is False:
        o.final_ba = 0
    elif final_ba is not True:
        o.final_ba = int_arg(final_ba, "final_ba")
    o.fundamental_threshold = float(fundamental_threshold)
    if registration not in _REGISTRATIONS:
        raise InputError(f"unknown value {registration!r} for registration; expected 'svd' or 'chain'")
    o.registration = _REGISTRATIONS[registration]
    o.alt_k = float(alt_k)
    o.alt_max_iterations = int_arg(alt_max_iterations, "alt_max_iterations")
    o.gamma_ransac_threshold = float(gamma_ransac_threshold)
    o.outlier_threshold = float(outlier_threshold)
    if segment_views is not None:
        o.segment_views = int_arg(segment_views, "segment_views")
    if segment_threshold is not None:
        o.segment_threshold = int_arg(segment_threshold, "segment_threshold")
    if threads is not None:
        o.threads = int_arg(threads, "threads")
    n, m = t.shape[0], t.shape[1]
    P = np.empty((m, 3, 4))
    rep = NetworkReport()
    tt = np.ascontiguousarray(t).reshape(-1)
    st = lib.trn_network_calibrate(m, n, tt if tt.size else np.empty(1), ctypes.byref(o), P.reshape(-1),
                                   ctypes.byref(rep))
    report = {name: getattr(rep, name) for name, _ in NetworkReport._fields_}
    _check_partial(st, "calibrate_network", (P, report), report)
    return P, report


def network_bundle_adjust(tracks, cameras, max_iterations: int = 50, backend: str = "own"):
    """Projective bundle adjustment (``trn_network_bundle_adjust``) of cameras (m, 3, 4)
    over tracks (t, m, 2). Returns ``(cameras, points (t, 4), report dict)``. backend:
    'own' or 'ceres' (``trn_network_bundle_adjust_ceres`` in libtrinocular_ceres, built
    when Ceres is found; the same minimum)."""
    fn = backend_function("trn_network_bundle_adjust", backend, "network_bundle_adjust")
    t = _real_array(tracks, "tracks")
    P = _real_array(cameras, "cameras")
    if t.ndim != 3 or t.shape[2] != 2:
        raise InputError(f"tracks must have shape (t, m, 2), got {t.shape}")
    if P.shape != (t.shape[1], 3, 4):
        raise InputError(f"cameras must have shape ({t.shape[1]}, 3, 4), got {P.shape}")
    out = np.ascontiguousarray(P).copy()
    X = np.empty((t.shape[0], 4))
    rep = NetworkBAReport()
    tt = np.ascontiguousarray(t).reshape(-1)
    check(fn(t.shape[1], t.shape[0], tt if tt.size else np.empty(1), out.reshape(-1),
             X.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), int_arg(max_iterations, "max_iterations"), ctypes.byref(rep)),
          "network_bundle_adjust")
    return out, X, {name: getattr(rep, name) for name, _ in NetworkBAReport._fields_}


def dproj(P, P_true) -> float:
    """d_proj of CDKS Eq. 23 between two camera sets (m, 3, 4), each camera scaled to unit norm."""
    a, b = _real_array(P, "P"), _real_array(P_true, "P_true")
    if a.ndim != 3 or a.shape[1:] != (3, 4) or a.shape != b.shape:
        raise InputError(f"P and P_true must both have shape (m, 3, 4), got {a.shape} and {b.shape}")
    d = ctypes.c_double()
    check(lib.trn_network_dproj(a.shape[0], np.ascontiguousarray(a).reshape(-1),
                                np.ascontiguousarray(b).reshape(-1), ctypes.byref(d)), "dproj")
    return d.value


def loop_closure_error(F, gamma) -> float:
    """Loop-closure error of a loop of n triplets (``trn_loop_closure_error``, CDKS Fig. 6): F (n, 3, 3)
    the shared fundamental matrices (node v's F^{ik}), gamma (n, 4)."""
    Fa, g = _loop_arrays(F, gamma)
    e = ctypes.c_double()
    check(lib.trn_loop_closure_error(Fa.shape[0], Fa.reshape(-1), g.reshape(-1), ctypes.byref(e)),
          "loop_closure_error")
    return e.value


def _loop_arrays(F, gamma):
    Fa = np.ascontiguousarray(_real_array(F, "F"))
    g = np.ascontiguousarray(_real_array(gamma, "gamma"))
    if Fa.ndim != 3 or Fa.shape[1:] != (3, 3):
        raise InputError(f"F must have shape (n, 3, 3), got {Fa.shape}")
    if g.shape != (Fa.shape[0], 4):
        raise InputError(f"gamma must have shape ({Fa.shape[0]}, 4), got {g.shape}")
    return Fa, g


def loop_linear_system(F, gamma, nodes):
    """The loop constraints in the 4-vectors of four nodes of a loop, the others held at gamma
    (``trn_loop_linear_system``, CDKS Prop. 4-5). Returns ``(C (15, 16), d (15,), solution (16,),
    null_vector (16,))``: every ``solution + t null_vector`` closes the loop; the 16 unknowns
    are the four nodes' gammas in increasing node order."""
    Fa, g = _loop_arrays(F, gamma)
    nd = [int(v) for v in nodes]
    if len(nd) != 4:
        raise InputError(f"nodes must hold 4 node indices, got {len(nd)}")
    C, d, sol, nul = np.empty(240), np.empty(15), np.empty(16), np.empty(16)
    check(lib.trn_loop_linear_system(Fa.shape[0], Fa.reshape(-1), g.reshape(-1), (ctypes.c_int * 4)(*nd), C, d,
                                     sol, nul), "loop_linear_system")
    return C.reshape(15, 16), d, sol, nul


def loop_alternating(F, gamma, node, M, m, w=None, K: float = _ALT.K, max_iterations: int = _ALT.max_iterations):
    """Alternating linear minimisation under the loop constraints (``trn_loop_alternating``,
    CDKS §4, Algorithm 1): F (n, 3, 3) and gamma (n, 4) of a loop as in ``loop_closure_error``;
    the triplets' rows M (R, 4), m (R,), their node (R,) and weights w (R,) or None. Returns
    ``(gamma (n, 4), report dict)``."""
    Fa, g = _loop_arrays(F, gamma)
    Ma = np.ascontiguousarray(_real_array(M, "M"))
    ma = np.ascontiguousarray(_real_array(m, "m"))
    R = Ma.shape[0] if Ma.ndim == 2 else -1
    if Ma.ndim != 2 or Ma.shape[1] != 4 or ma.shape != (R,):
        raise InputError(f"M must have shape (R, 4) and m (R,), got {Ma.shape} and {ma.shape}")
    nd = np.asarray(node)
    if nd.shape != (R,) or not np.issubdtype(nd.dtype, np.integer):
        raise InputError(f"node must hold R = {R} integers, got shape {nd.shape} of {nd.dtype}")
    nd = np.ascontiguousarray(nd, dtype=np.intc)
    wa = None
    if w is not None:
        wa = np.ascontiguousarray(_real_array(w, "w"))
        if wa.shape != (R,):
            raise InputError(f"w must have shape ({R},), got {wa.shape}")
    o = LoopAlternatingOptions()
    lib.trn_loop_alternating_options_init(ctypes.byref(o))
    o.K = float(K)
    o.max_iterations = int_arg(max_iterations, "max_iterations")
    out = g.copy()
    rep = LoopAlternatingReport()
    check(lib.trn_loop_alternating(Fa.shape[0], Fa.reshape(-1), R, nd.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                                   Ma.reshape(-1) if R else np.empty(1),
                                   ma if R else np.empty(1),
                                   None if wa is None else wa.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                                   ctypes.byref(o),
                                   out.reshape(-1), ctypes.byref(rep)), "loop_alternating")
    return out, {name: getattr(rep, name) for name, _ in LoopAlternatingReport._fields_}


def network_rmse(tracks, cameras, views=None):
    """Reprojection RMSE (px) of tracks (t, m, 2) over a subset of the views (``trn_network_rmse``):
    each track seen twice or more there is triangulated from those observations only. ``views``
    None for all of them, or e.g. a triplet's three views. Returns ``(rmse, observations)``."""
    t = _real_array(tracks, "tracks")
    if t.ndim != 3 or t.shape[2] != 2:
        raise InputError(f"tracks must have shape (t, m, 2), got {t.shape}")
    P = np.ascontiguousarray(_real_array(cameras, "cameras"))
    if P.shape != (t.shape[1], 3, 4):
        raise InputError(f"cameras must have shape ({t.shape[1]}, 3, 4), got {P.shape}")
    vs = [] if views is None else [int(v) for v in views]
    r, count = ctypes.c_double(), ctypes.c_size_t()
    tt = np.ascontiguousarray(t).reshape(-1)
    check(lib.trn_network_rmse(t.shape[1], t.shape[0], tt if tt.size else np.empty(1), P.reshape(-1), len(vs),
                               (ctypes.c_int * max(len(vs), 1))(*vs), ctypes.byref(r), ctypes.byref(count)),
          "network_rmse")
    return r.value, count.value


def _graph_options(min_pair_tracks, min_pair_inliers, min_triplet_tracks, noise) -> TripletGraphOptions:
    o = TripletGraphOptions()
    lib.trn_triplet_graph_options_init(ctypes.byref(o))
    o.min_pair_tracks = int_arg(min_pair_tracks, "min_pair_tracks")
    o.min_pair_inliers = int_arg(min_pair_inliers, "min_pair_inliers")
    o.min_triplet_tracks, o.noise = int_arg(min_triplet_tracks, "min_triplet_tracks"), float(noise)
    return o


def cycle_basis(n_nodes: int, edges):
    """Components (n_nodes,) and a cycle basis (list of node arrays) of an undirected graph
    with edges (e, 2) (``trn_graph_cycle_basis``: fundamental cycles of a BFS forest)."""
    e = np.ascontiguousarray(np.asarray(edges, dtype=np.int64).reshape(-1, 2).astype(np.int32))
    n = int_arg(n_nodes, "n_nodes")
    if n < 0:
        raise InputError(f"n_nodes must be >= 0, got {n}")
    comp = (ctypes.c_int * max(n, 1))()
    nc, length, ncy = ctypes.c_size_t(), ctypes.c_size_t(), ctypes.c_size_t()
    ep = e.ctypes.data_as(ctypes.POINTER(ctypes.c_int)) if len(e) else None
    check(lib.trn_graph_cycle_basis(n, len(e), ep, comp, ctypes.byref(nc), None, 0, ctypes.byref(length),
                                    ctypes.byref(ncy)), "cycle_basis")
    buf = (ctypes.c_int * max(length.value, 1))()
    check(lib.trn_graph_cycle_basis(n, len(e), ep, None, None, buf, length.value, ctypes.byref(length), None),
          "cycle_basis")
    flat = np.frombuffer(buf, dtype=np.int32)[:length.value]
    cycles, cur = [], []
    for x in flat:
        if x == -1:
            cycles.append(np.array(cur, dtype=np.int64))
            cur = []
        else:
            cur.append(int(x))
    return np.frombuffer(comp, dtype=np.int32)[:n].astype(np.int64), cycles


def triplet_graph(tracks, min_pair_tracks: int = _GRAPH.min_pair_tracks,
                  min_pair_inliers: int = _GRAPH.min_pair_inliers,
                  min_triplet_tracks: int = _GRAPH.min_triplet_tracks, noise: float = _GRAPH.noise):
    """The graph of triplets of tracks (t, m, 2) (``trn_triplet_graph_build``): a dict with
    ``pairs`` (known F's), ``triplets`` (T, 3) views (base, j, k), ``correspondences`` (T,),
    ``components`` (T,), ``edges`` (count), ``loops`` (list of triplet-index arrays)."""
    t = _real_array(tracks, "tracks")
    if t.ndim != 3 or t.shape[2] != 2:
        raise InputError(f"tracks must have shape (t, m, 2), got {t.shape}")
    o = _graph_options(min_pair_tracks, min_pair_inliers, min_triplet_tracks, noise)
    g = ctypes.c_void_p()
    tt = np.ascontiguousarray(t).reshape(-1)
    check(lib.trn_triplet_graph_build(t.shape[1], t.shape[0], tt if tt.size else np.empty(1), ctypes.byref(o),
                                      ctypes.byref(g)), "triplet_graph")
    try:
        c = [ctypes.c_size_t() for _ in range(5)]
        check(lib.trn_triplet_graph_counts(g, *[ctypes.byref(x) for x in c]), "triplet_graph")
        pairs, T, E, C, L = (x.value for x in c)
        tri = np.empty((T, 3), dtype=np.int64)
        corr = np.empty(T, dtype=np.int64)
        comp = np.empty(T, dtype=np.int64)
        v = (ctypes.c_int * 3)()
        k, cc = ctypes.c_size_t(), ctypes.c_int()
        for i in range(T):
            check(lib.trn_triplet_graph_triplet(g, i, v, ctypes.byref(k), ctypes.byref(cc)), "triplet_graph")
            tri[i], corr[i], comp[i] = list(v), k.value, cc.value
        loops = []
        for i in range(L):
            check(lib.trn_triplet_graph_loop(g, i, None, 0, ctypes.byref(k)), "triplet_graph")
            buf = (ctypes.c_int * max(k.value, 1))()
            check(lib.trn_triplet_graph_loop(g, i, buf, k.value, ctypes.byref(k)), "triplet_graph")
            loops.append(np.frombuffer(buf, dtype=np.int32)[:k.value].astype(np.int64))
    finally:
        lib.trn_triplet_graph_free(g)
    return {"pairs": pairs, "triplets": tri, "correspondences": corr, "components": comp, "edges": E,
            "n_components": C, "loops": loops}


def _graph_options_all(min_pair_tracks: int = _GRAPH.min_pair_tracks, min_pair_inliers: int = _GRAPH.min_pair_inliers,
                       min_triplet_tracks: int = _GRAPH.min_triplet_tracks, noise: float = _GRAPH.noise,
                       registration_loops: int = _GRAPH.registration_loops,
                       gamma_ransac_threshold: float = _GRAPH.gamma_ransac_threshold,
                       outlier_threshold: float = _GRAPH.outlier_threshold,
                       strong_triplet_tracks: int = _GRAPH.strong_triplet_tracks, cluster_views: int | None = None,
                       cluster_threshold: int | None = None, threads: int | None = None,
                       ring_order: bool | None = None) -> TripletGraphOptions:
    """calibrate_graph's keywords as the C options (None: the C default)."""
    o = _graph_options(min_pair_tracks, min_pair_inliers, min_triplet_tracks, noise)
    o.registration_loops = int_arg(registration_loops, "registration_loops")
    o.gamma_ransac_threshold = float(gamma_ransac_threshold)
    o.outlier_threshold = float(outlier_threshold)
    o.strong_triplet_tracks = int_arg(strong_triplet_tracks, "strong_triplet_tracks")
    for name, value in (("cluster_views", cluster_views), ("cluster_threshold", cluster_threshold),
                        ("threads", threads)):
        if value is not None:
            setattr(o, name, int_arg(value, name))
    if ring_order is not None:
        if not isinstance(ring_order, (bool, np.bool_)) and ring_order not in (0, 1):
            raise InputError(f"ring_order must be True or False, got {ring_order!r}")
        o.ring_order = int(bool(ring_order))
    return o


def _tracks3(tracks) -> np.ndarray:
    t = _real_array(tracks, "tracks")
    if t.ndim != 3 or t.shape[2] != 2:
        raise InputError(f"tracks must have shape (t, m, 2), got {t.shape}")
    return t


def _final_ba(final_ba) -> int:
    return _default_final_ba() if final_ba is True else 0 if final_ba is False else int_arg(final_ba, "final_ba")


def calibrate_graph(tracks, final_ba: bool | int = True, min_pair_tracks: int = _GRAPH.min_pair_tracks,
                    min_pair_inliers: int = _GRAPH.min_pair_inliers,
                    min_triplet_tracks: int = _GRAPH.min_triplet_tracks, noise: float = _GRAPH.noise,
                    registration_loops: int = _GRAPH.registration_loops,
                    gamma_ransac_threshold: float = _GRAPH.gamma_ransac_threshold,
                    outlier_threshold: float = _GRAPH.outlier_threshold,
                    strong_triplet_tracks: int = _GRAPH.strong_triplet_tracks, cluster_views: int | None = None,
                    cluster_threshold: int | None = None, threads: int | None = None,
                    ring_order: bool | None = None):
    """Cameras (m, 3, 4) of any set of views from tracks (t, m, 2) through the graph of
    triplets (``trn_network_calibrate_graph``): no view order needed; the graph is built
    from triplets of ``strong_triplet_tracks`` common tracks first (``min_triplet_tracks``
    where that leaves more components; trinocular/network.h); ``registration_loops``
    loops are registered (CDKS Prop. 2, joined by Eq. 15-16), 0 for the spanning tree only.
    A connected graph of more than ``cluster_threshold`` views (None: the C default, 120; 0:
    never) whose views form a closed band (a turntable or interleaved orbits, in any order) is
    calibrated as a ring in the band's order (``ring_order``, None: the C default, True; report:
    ``ring_order`` 1, the ring's ``segments``); otherwise it goes by overlapping clusters of ``cluster_views`` (20) on ``threads`` threads
    (None: the cores), registered all at once (report: ``segments``; the same steps one by one,
    for other machines: :func:`graph_clusters`, :func:`calibrate_cluster`,
    :func:`register_clusters`, and ``trinocular.cluster.calibrate_graph_on``). Returns
    ``(cameras, report, view_component)``; views outside the calibrated component have
    zero cameras and component -1."""
    t = _tracks3(tracks)
    o = _graph_options_all(min_pair_tracks, min_pair_inliers, min_triplet_tracks, noise, registration_loops,
                           gamma_ransac_threshold, outlier_threshold, strong_triplet_tracks, cluster_views,
                           cluster_threshold, threads, ring_order)
    n, m = t.shape[0], t.shape[1]
    P = np.empty((m, 3, 4))
    rep = NetworkReport()
    comp = (ctypes.c_int * max(m, 1))()
    tt = np.ascontiguousarray(t).reshape(-1)
    st = lib.trn_network_calibrate_graph(m, n, tt if tt.size else np.empty(1), ctypes.byref(o),
                                         _final_ba(final_ba), P.reshape(-1), ctypes.byref(rep), comp)
    report = {name: getattr(rep, name) for name, _ in NetworkReport._fields_}
    result = (P, report, np.frombuffer(comp, dtype=np.int32)[:m].astype(np.int64))
    _check_partial(st, "calibrate_graph", result, report)
    return result


class Clusters:
    """The overlapping clusters of a large graph (``trn_graph_clusters``, trinocular/network.h):
    ``views[k]`` the views of cluster k (breadth-first order), ``inner[k]`` its inner-half flags,
    ``tracks(k)`` its sub-problem. Plain arrays once made: picklable (a Dask client may keep it
    and send only each cluster's ``tracks(k)`` to a worker)."""

    def __init__(self, m: int, views, inner, source=None):
        self.m = int(m)
        self.views = [np.asarray(v, dtype=np.int64) for v in views]
        self.inner = [np.asarray(f, dtype=bool) for f in inner]
        self._tracks = source  # the tracks the clusters were made from (not pickled)

    def __len__(self):
        return len(self.views)

    def __getstate__(self):
        return {"m": self.m, "views": self.views, "inner": self.inner}

    def __setstate__(self, state):
        self.__init__(state["m"], state["views"], state["inner"])

    def _struct(self):
        """The C struct over arrays kept alive in the returned tuple."""
        sizes = [len(v) for v in self.views]
        first = np.concatenate([[0], np.cumsum(sizes)]).astype(np.uintp)
        views = (np.concatenate(self.views) if self.views else np.empty(0)).astype(np.uintp)
        inner = (np.concatenate(self.inner) if self.inner else np.empty(0)).astype(np.uint8)
        views, inner = np.ascontiguousarray(views), np.ascontiguousarray(inner)
        c = GraphClusters()
        c.count = len(self.views)
        c.first = first.ctypes.data_as(ctypes.POINTER(ctypes.c_size_t))
        c.views = views.ctypes.data_as(ctypes.POINTER(ctypes.c_size_t))
        c.inner = inner.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte))
        return c, (first, views, inner)

    def tracks(self, k: int, tracks=None) -> np.ndarray:
        """Cluster k's sub-problem (``trn_graph_cluster_tracks``): the tracks two or more of its
        views see, restricted to its views, (t_k, L, 2); ``tracks`` defaults to those the
        clusters were made from."""
        t = self._tracks if tracks is None else _tracks3(tracks)
        if t is None:
            raise InputError("Clusters.tracks: give the tracks (these clusters were unpickled)")
        if t.shape[1] != self.m:
            raise InputError(f"Clusters.tracks: tracks of {t.shape[1]} views for clusters of {self.m}")
        k = int_arg(k, "k")
        if not 0 <= k < len(self.views):
            raise InputError(f"Clusters.tracks: cluster {k} of {len(self.views)}")
        c, keep = self._struct()
        tt = np.ascontiguousarray(t).reshape(-1)
        count = ctypes.c_size_t()
        check(lib.trn_graph_cluster_tracks(self.m, t.shape[0], tt if tt.size else np.empty(1), ctypes.byref(c), k,
                                           ctypes.byref(count), None), "Clusters.tracks")
        L = len(self.views[k])
        sub = np.empty((count.value, L, 2))
        check(lib.trn_graph_cluster_tracks(self.m, t.shape[0], tt if tt.size else np.empty(1), ctypes.byref(c), k,
                                           ctypes.byref(count),
                                           sub.ctypes.data_as(ctypes.POINTER(ctypes.c_double))), "Clusters.tracks")
        return sub


def graph_clusters(tracks, cluster_views: int | None = None, min_pair_tracks: int = _GRAPH.min_pair_tracks,
                   **graph_options) -> Clusters:
    """The overlapping clusters ``calibrate_graph`` makes of a large graph
    (``trn_graph_clusters_make``): balls of ``cluster_views`` (None: 20) views over the views
    sharing ``min_pair_tracks`` tracks (``calibrate_graph``'s other keywords are accepted and
    not used). Error (TRN_ERR_DISCONNECTED) when the views are not one connected graph or make
    fewer than two clusters."""
    t = _tracks3(tracks)
    o = _graph_options_all(min_pair_tracks=min_pair_tracks, cluster_views=cluster_views, **graph_options)
    c = GraphClusters()
    tt = np.ascontiguousarray(t).reshape(-1)
    check(lib.trn_graph_clusters_make(t.shape[1], t.shape[0], tt if tt.size else np.empty(1), ctypes.byref(o),
                                      ctypes.byref(c)), "graph_clusters")
    try:
        first = np.ctypeslib.as_array(c.first, shape=(c.count + 1,)).astype(np.int64)
        views = np.ctypeslib.as_array(c.views, shape=(int(first[-1]),)).astype(np.int64)
        inner = np.ctypeslib.as_array(c.inner, shape=(int(first[-1]),)).astype(bool)
    finally:
        lib.trn_graph_clusters_free(ctypes.byref(c))
    return Clusters(t.shape[1], np.split(views, first[1:-1]), np.split(inner, first[1:-1]), source=t)


def calibrate_cluster(sub_tracks, final_ba: bool | int = True, **graph_options):
    """One cluster calibrated alone, as ``calibrate_graph`` calibrates each
    (``trn_graph_cluster_calibrate``): its tracks (t_k, L, 2) (``Clusters.tracks``) as a graph of
    their own, its largest component kept, bundle adjusted to its minimum. ``graph_options``:
    ``calibrate_graph``'s. Returns ``(cameras (L, 3, 4) in the cluster's frame, zero for the views
    it left out; rmse px; iterations)``: plain arrays, to send back from a worker."""
    t = _tracks3(sub_tracks)
    o = _graph_options_all(**graph_options)
    n, L = t.shape[0], t.shape[1]
    P = np.zeros((L, 3, 4))
    rmse, it = ctypes.c_double(), ctypes.c_int()
    tt = np.ascontiguousarray(t).reshape(-1)
    check(lib.trn_graph_cluster_calibrate(L, n, tt if tt.size else np.empty(1), ctypes.byref(o), _final_ba(final_ba),
                                          P.reshape(-1), ctypes.byref(rmse), ctypes.byref(it)), "calibrate_cluster")
    return P, rmse.value, it.value


def register_clusters(tracks, clusters: Clusters, results, final_ba: bool | int = True, **graph_options):
    """Every cluster's cameras into one frame, then the finish (``trn_graph_clusters_register``:
    the links from shared views, the frames registered at once, each view's camera from the
    clusters it is inner to; then the bundle adjustment, the wrong-match removal and the final
    bundle adjustment). ``results[k]``: ``calibrate_cluster``'s for cluster k. With the options
    ``calibrate_graph`` used, the cameras are its, bitwise. Returns ``(cameras (m, 3, 4), report)``."""
    t = _tracks3(tracks)
    if not isinstance(clusters, Clusters):
        raise InputError("register_clusters: clusters must come from graph_clusters")
    if t.shape[1] != clusters.m:
        raise InputError(f"register_clusters: tracks of {t.shape[1]} views for clusters of {clusters.m}")
    results = list(results)
    if len(results) != len(clusters):
        raise InputError(f"register_clusters: {len(results)} results for {len(clusters)} clusters")
    cams, rmse, its = [], np.empty(len(results)), (ctypes.c_int * max(len(results), 1))()
    for k, r in enumerate(results):
        try:
            P, e, i = r
        except (TypeError, ValueError):
            raise InputError(f"register_clusters: result {k} is not (cameras, rmse, iterations)") from None
        P = np.asarray(P, dtype=np.float64)
        if P.shape != (len(clusters.views[k]), 3, 4):
            raise InputError(f"register_clusters: result {k} has cameras of shape {P.shape}, "
                             f"expected ({len(clusters.views[k])}, 3, 4)")
        cams.append(P.reshape(-1))
        rmse[k], its[k] = float(e), int(i)
    o = _graph_options_all(**graph_options)
    c, keep = clusters._struct()
    C = np.ascontiguousarray(np.concatenate(cams)) if cams else np.empty(1)
    out = np.empty((clusters.m, 3, 4))
    rep = NetworkReport()
    tt = np.ascontiguousarray(t).reshape(-1)
    st = lib.trn_graph_clusters_register(clusters.m, t.shape[0], tt if tt.size else np.empty(1), ctypes.byref(c), C,
                                         rmse if rmse.size else np.empty(1), its, ctypes.byref(o), _final_ba(final_ba),
                                         out.reshape(-1), ctypes.byref(rep))
    report = {name: getattr(rep, name) for name, _ in NetworkReport._fields_}
    _check_partial(st, "register_clusters", (out, report), report)
    return out, report
