"""Past one machine (docs/parallel.md): many files of triplets estimated on a Dask cluster,
and a large view graph calibrated by clusters on one (:func:`calibrate_graph_on`).

Each file holds one set of pixel triplets in the text format of ``trinocular estimate
FILE`` (six numbers a row, ``#`` comments). The files are cut into partitions of
``files_per_task``; each task reads its files and calls :func:`trinocular.estimate_many` on
them (the C thread pool, the GIL released, ``threads`` C threads in the task), so a
cluster of P worker processes with T threads each runs P x T fits at once. Results come
back as plain dicts (picklable, no C structs), in the order of ``paths``.

Dask is imported only when these functions are called: ``pip install "dask[distributed]"``.
"""
from __future__ import annotations

import numpy as np

from ._lib import Error, InputError

__all__ = ["read_triplets", "estimate_files", "calibrate_graph_on"]


def read_triplets(path) -> np.ndarray:
    """The triplets (n, 6) of a file in ``trinocular estimate``'s format; Error when a row
    does not have six finite numbers."""
    try:
        t = np.loadtxt(path, comments="#", ndmin=2, dtype=np.float64)
    except (OSError, ValueError) as exc:
        raise InputError(f"read_triplets: {path}: {exc}") from None
    if t.size and (t.shape[1] != 6 or not np.all(np.isfinite(t))):
        raise InputError(f"read_triplets: {path}: rows of six finite numbers expected, got shape {t.shape}")
    return t.reshape(-1, 6)


def _summary(path, est, error):
    if est is None:
        return {"path": str(path), "error": error, "cameras": None, "inliers": None, "final_rms": None,
                "report": None}
    return {"path": str(path), "error": None, "cameras": est.cameras, "inliers": est.inliers,
            "final_rms": est.final_rms, "report": est.report}


def _estimate_partition(paths, threads, kwargs):
    """One task: read its files, estimate them together (estimate_many), summarise."""
    from .estimate import estimate_many

    paths = list(paths)
    sets, out = {}, [None] * len(paths)
    for i, p in enumerate(paths):
        try:
            sets[i] = read_triplets(p)
        except Error as exc:
            out[i] = _summary(p, None, str(exc))
    todo = sorted(sets)
    ests = estimate_many([sets[i] for i in todo], threads=threads, on_error="return", **kwargs) if todo else []
    for i, e in zip(todo, ests):
        out[i] = _summary(paths[i], None, str(e)) if isinstance(e, Error) else _summary(paths[i], e, None)
    return out


def estimate_files(paths, client=None, files_per_task: int = 8, threads=None, **estimate_kwargs) -> list:
    """Estimate the triplets of every file in ``paths`` on Dask: a list of dicts (path,
    error, cameras, inliers, final_rms, report), one per file, in order; a file that cannot
    be read or estimated has its message in ``error`` and None elsewhere.

    client: a ``distributed.Client`` (its cluster runs the tasks), or None for Dask's
    default scheduler. files_per_task: the files one task estimates together
    (estimate_many's sets). threads: C threads per task (None: the worker's cores; give 1
    when the workers already have a thread per core). estimate_kwargs: estimate()'s."""
    try:
        import dask.bag as db
    except ImportError:
        raise InputError('estimate_files needs Dask: pip install "dask[distributed]"') from None
    if isinstance(files_per_task, bool) or not isinstance(files_per_task, (int, np.integer)) or files_per_task < 1:
        raise InputError(f"estimate_files: files_per_task must be a positive int, got {files_per_task!r}")
    paths = [str(p) for p in paths]
    if not paths:
        return []
    bag = db.from_sequence(paths, partition_size=int(files_per_task))
    tasks = bag.map_partitions(_estimate_partition, threads, dict(estimate_kwargs))
    if client is not None:
        return list(client.compute(tasks).result())
    return list(tasks.compute())


def _calibrate_clusters(subs, final_ba, options):
    """One task: calibrate_cluster on each of its clusters' tracks."""
    from .network import calibrate_cluster

    return [calibrate_cluster(sub, final_ba=final_ba, **options) for sub in subs]


def calibrate_graph_on(tracks, client=None, final_ba=True, clusters_per_task: int = 1, **graph_options):
    """A large view graph calibrated by its overlapping clusters, the clusters on Dask: the
    cameras ``calibrate_graph(tracks, ring_order=False, **graph_options)`` gives by clusters,
    bitwise, and its report (a graph whose views form a closed band, a turntable, is better
    calibrated by ``calibrate_graph``'s default, as a ring on the caller: docs/network.md).

    On the caller (the client): the clusters (:func:`trinocular.graph_clusters`) and each one's
    sub-problem (``Clusters.tracks``, the only data a task receives: a few hundred tracks over
    ``cluster_views`` views); on the workers: :func:`trinocular.calibrate_cluster`,
    ``clusters_per_task`` clusters a task; back on the caller: the registration and the final
    bundle adjustment on every observation (:func:`trinocular.register_clusters`, the library's
    own BA: 22x faster than Ceres SPARSE_SCHUR on a 1000-view ring, docs/network.md).

    client: a ``distributed.Client``, or None for Dask's default scheduler. graph_options:
    ``calibrate_graph``'s keywords (``threads``, the C threads a cluster's calibration may
    use, is left to the worker). Raises what ``calibrate_graph`` raises for the clusters path
    (Error TRN_ERR_DISCONNECTED when the views do not make two clusters of one connected graph;
    ``calibrate_graph`` then calibrates them whole)."""
    try:
        import dask.bag as db
    except ImportError:
        raise InputError('calibrate_graph_on needs Dask: pip install "dask[distributed]"') from None
    from .network import graph_clusters, register_clusters, _tracks3

    if isinstance(clusters_per_task, bool) or not isinstance(clusters_per_task, (int, np.integer)) or \
            clusters_per_task < 1:
        raise InputError(f"calibrate_graph_on: clusters_per_task must be a positive int, got {clusters_per_task!r}")
    t = _tracks3(tracks)
    options = dict(graph_options)
    cl = graph_clusters(t, **options)
    subs = [cl.tracks(k) for k in range(len(cl))]
    if client is not None:  # the sub-problems scattered, not embedded in the task graph
        chunks = [subs[i:i + int(clusters_per_task)] for i in range(0, len(subs), int(clusters_per_task))]
        data = client.scatter(chunks)  # held until gathered: a released scatter is forgotten mid-run
        futures = client.map(_calibrate_clusters, data, final_ba=final_ba, options=options, pure=False)
        results = [r for part in client.gather(futures) for r in part]
        del futures, data
    else:
        bag = db.from_sequence(subs, partition_size=int(clusters_per_task))
        results = list(bag.map_partitions(_calibrate_clusters, final_ba, options).compute())
    return register_clusters(t, cl, results, final_ba=final_ba, **options)
