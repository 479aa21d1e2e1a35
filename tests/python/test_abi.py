"""The ABI as data (trinocular/abi.h) against the headers, and the Python mirrors against it:
the package takes its enum values from the library and refuses a library whose structs differ
from its ctypes mirrors."""
import ctypes
import re
from pathlib import Path

import trinocular as trn
from trinocular import _lib

INCLUDE = Path(__file__).resolve().parents[2] / "include" / "trinocular"


def _uncommented(p):
    s = re.sub(r"/\*.*?\*/", "", p.read_text(), flags=re.S)
    return re.sub(r"//[^\n]*", "", s)


def header_enums():
    """{constant: literal value or None} of every enum of the public headers."""
    out = {}
    for p in sorted(INCLUDE.glob("*.h")):
        s = _uncommented(p)
        bodies = [m.group(1) for m in re.finditer(r"typedef enum\s*\w*\s*\{(.*?)\}\s*\w+\s*;", s, flags=re.S)]
        bodies += [m.group(1) for m in re.finditer(r"^\s*enum\s*\{(.*?)\}\s*;", s, flags=re.S | re.M)]
        for body in bodies:
            for item in body.split(","):
                m = re.match(r"\s*(TRN_[A-Z0-9_]+)\s*(?:=\s*(-?\d+))?\s*$", item)
                if m:
                    out[m.group(1)] = int(m.group(2)) if m.group(2) else None
    return out


def header_structs():
    """{struct: [field, ...]} of every typedef'd struct of the public headers."""
    out = {}
    for p in sorted(INCLUDE.glob("*.h")):
        for m in re.finditer(r"typedef struct (trn_\w+)\s*\{(.*?)\}\s*(trn_\w+)\s*;", _uncommented(p), flags=re.S):
            fields = []
            for decl in m.group(2).split(";"):
                decl = " ".join(decl.split())
                if not decl:
                    continue
                fp = re.search(r"\(\s*\*\s*(\w+)\s*\)", decl)
                if fp:
                    fields.append(fp.group(1))
                    continue
                parts = re.sub(r"\[[^\]]*\]", "", decl).split(",")
                fields.append(parts[0].split()[-1].lstrip("*"))
                fields += [q.strip().lstrip("*") for q in parts[1:]]
            out[m.group(3)] = fields
    return out


def test_the_header_parsers_read_something():
    enums, structs = header_enums(), header_structs()
    assert len(enums) >= 60 and enums["TRN_ERR_DISCONNECTED"] == 14 and enums["TRN_X0_MOTION_AUTO"] == -1
    assert len(structs) >= 19 and structs["trn_model"] == ["pi", "H", "collinear"]


def test_every_enum_constant_from_the_library():
    for name, literal in header_enums().items():
        value = _lib.enum(name)
        if literal is not None:
            assert value == literal, name
    v = ctypes.c_int()
    assert _lib.lib.trn_abi_enum(b"TRN_NOT_A_CONSTANT", ctypes.byref(v)) == 2  # TRN_ERR_INVALID_ARGUMENT
    assert _lib.lib.trn_abi_enum(None, ctypes.byref(v)) == 1


def test_every_struct_layout_from_the_library():
    for name, fields in header_structs().items():
        size, count = ctypes.c_size_t(), ctypes.c_size_t()
        assert _lib.lib.trn_abi_struct(name.encode(), ctypes.byref(size), ctypes.byref(count)) == 0, name
        assert count.value == len(fields), name
        got, end = [], 0
        for k in range(count.value):
            f, off, fs = ctypes.c_char_p(), ctypes.c_size_t(), ctypes.c_size_t()
            assert _lib.lib.trn_abi_field(name.encode(), k, ctypes.byref(f), ctypes.byref(off), ctypes.byref(fs)) == 0
            got.append(f.value.decode())
            assert off.value >= end and fs.value > 0  # in declaration order, not overlapping
            end = off.value + fs.value
        assert got == fields and end <= size.value, name
        f, off, fs = ctypes.c_char_p(), ctypes.c_size_t(), ctypes.c_size_t()
        assert _lib.lib.trn_abi_field(name.encode(), count.value, ctypes.byref(f), ctypes.byref(off),
                                      ctypes.byref(fs)) == 2


def test_every_public_struct_has_a_mirror_that_agrees():
    mirrored = {c for c, _ in _lib.mirrors()}
    assert mirrored == set(header_structs())
    assert _lib.abi_mismatches() == []


def test_a_mismatched_mirror_is_named():
    """A mirror with a field missing is reported by name (the package then refuses to load)."""
    class Short(ctypes.Structure):
        """Mirror of the C struct trn_lm_options."""
        _fields_ = [("max_iterations", ctypes.c_int), ("function_tolerance", ctypes.c_double)]

    _lib.Short = Short
    try:
        bad = _lib.abi_mismatches()
    finally:
        del _lib.Short
    assert any(b.startswith("trn_lm_options: ") and "bytes in C" in b for b in bad)
    assert any("2 in the mirror" in b for b in bad)


def test_python_enums_are_the_library_values():
    import importlib
    estimate, model, network = (importlib.import_module(f"trinocular.{m}") for m in ("estimate", "model", "network"))
    assert estimate._X0["matched"] == _lib.enum("TRN_X0_MATCHED")
    assert estimate._X0_MOTION["auto"] == _lib.enum("TRN_X0_MOTION_AUTO")
    assert model._ERRORS["sampson"] == _lib.enum("TRN_ERROR_SAMPSON")
    assert network._APPROACHES["alternating"] == _lib.enum("TRN_NETWORK_ALTERNATING")
    assert _lib.error_class(_lib.enum("TRN_ERR_DEGENERATE")) is trn.DegenerateError


def test_python_defaults_are_the_library_defaults():
    """The keyword defaults of the option-backed functions are read from the C *_init
    functions (never typed in Python): each equals the C default it stands for."""
    import importlib
    import inspect
    est, net = importlib.import_module("trinocular.estimate"), importlib.import_module("trinocular.network")

    def c(cls, init):
        o = cls()
        getattr(_lib.lib, init)(ctypes.byref(o))
        return o

    N = c(_lib.NetworkOptions, "trn_network_options_init")
    G = c(_lib.TripletGraphOptions, "trn_triplet_graph_options_init")
    E = c(_lib.EstimateOptions, "trn_estimate_options_init")
    d = {f: {k: p.default for k, p in inspect.signature(f).parameters.items()}
         for f in (net.calibrate_network, net.calibrate_graph, est.estimate, est.ransac, net.loop_alternating)}
    cn, cg, e = d[net.calibrate_network], d[net.calibrate_graph], d[est.estimate]
    for name in ("max_correspondences", "lp_epsilon", "lp_max_iterations", "alt_k", "alt_max_iterations",
                 "fundamental_threshold", "gamma_ransac_threshold", "outlier_threshold"):
        assert cn[name] == getattr(N, name), name
    assert _lib.enum("TRN_NETWORK_" + cn["approach"].upper()) == N.approach and cn["closed"] == bool(N.closed)
    for name in ("min_pair_tracks", "min_pair_inliers", "min_triplet_tracks", "noise", "registration_loops",
                 "strong_triplet_tracks", "outlier_threshold"):
        assert cg[name] == getattr(G, name), name
    assert e["max_iterations"] == E.lm.max_iterations and e["seed"] == E.ransac.seed
    assert est._ERRORS[e["error"]] == E.error and est._X0[e["x0"]] == E.x0
    assert est._X0_MOTION[e["x0_motion"]] == E.x0_motion and est._INITS[e["init"]] == E.init
    assert d[est.ransac]["max_iterations"] == est._RANSAC.max_iterations
    assert d[net.loop_alternating]["K"] == net._ALT.K
    # estimate_many takes estimate's own defaults
    assert e["error"] == "sampson" and e["x0"] == "matched" and e["max_iterations"] == 200
