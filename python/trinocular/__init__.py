"""trinocular: three-view geometry (Ponce, Hebert, Trager, "Trinocular Geometry
Revisited") and network calibration (Courchay, Dalalyan, Keriven, Sturm) — a thin
ctypes binding over the C library libtrinocular. numpy in, numpy out, float64.
"""
from ._lib import Error, InputError, DegenerateError, NumericalError, UnsupportedError, OutOfMemoryError
from ._lib import lib as _clib, library_path
from ._lib import status_string
from .geometry import *  # noqa: F401,F403
from .geometry import __all__ as _geometry_all
from .model import *  # noqa: F401,F403
from .model import __all__ as _model_all
from .scene import synthetic_scene
from .lm import lm_solve
from .estimate import six_point, linear_cameras, ransac, estimate, estimate_many, Estimate
from .cluster import read_triplets, estimate_files, calibrate_graph_on
from .triangulate import triangulate, geometric_error, bundle_adjust
from .io import read_vgg, read_tracks, write_tracks, read_bal, BALProblem, read_colmap, write_colmap
from .data import model_house, model_house_triplets, model_house_tracks, vgg_dataset, vgg_triplets
from .opencv import triplets_from_matches, opencv_cameras, estimate_from_opencv
from .network import fundamental, ring_scene, grid_scene, calibrate_network, network_bundle_adjust, dproj, cycle_basis, triplet_graph, calibrate_graph, graph_clusters, calibrate_cluster, register_clusters, Clusters, loop_linear_system, loop_closure_error, loop_alternating, network_rmse


def version() -> str:
    """Version of the loaded C library, "MAJOR.MINOR.PATCH"."""
    return _clib.trn_version_string().decode()


def build_features() -> str:
    """Optional features compiled into the loaded library, e.g. "lapacke ceres glpk"."""
    return _clib.trn_build_features().decode()


__version__ = version()
__all__ = ["Error", "InputError", "DegenerateError", "NumericalError", "UnsupportedError", "OutOfMemoryError", "read_vgg", "read_tracks", "write_tracks", "read_bal", "BALProblem", "read_colmap", "write_colmap", "version", "build_features", "library_path", "status_string", *_geometry_all, *_model_all, "synthetic_scene", "lm_solve", "linear_cameras", "six_point", "ransac", "estimate", "estimate_many", "Estimate", "read_triplets", "estimate_files", "calibrate_graph_on", "triangulate", "geometric_error", "bundle_adjust", "model_house", "model_house_triplets", "model_house_tracks", "vgg_dataset", "vgg_triplets", "fundamental", "ring_scene", "grid_scene", "calibrate_network", "network_bundle_adjust", "dproj", "cycle_basis", "triplet_graph", "calibrate_graph", "graph_clusters", "calibrate_cluster", "register_clusters", "Clusters", "loop_linear_system", "loop_closure_error", "loop_alternating", "network_rmse", "triplets_from_matches", "opencv_cameras", "estimate_from_opencv"]


def _out_of_memory_as_ours(fn):
    """fn with numpy's (or Python's) MemoryError raised as trinocular.OutOfMemoryError
    (status TRN_ERR_NO_MEMORY, still a MemoryError), as the C library's own is."""
    import functools

    @functools.wraps(fn)
    def call(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except OutOfMemoryError:
            raise
        except MemoryError as exc:
            raise OutOfMemoryError(f"{fn.__name__}: out of memory ({exc})", 12) from exc
    return call


def _wrap_public():
    import inspect
    g = globals()
    for name in __all__:
        obj = g.get(name)
        if inspect.isfunction(obj) and name not in ("version", "build_features", "status_string"):
            g[name] = _out_of_memory_as_ours(obj)


_wrap_public()
