"""The ctypes declarations must match the C prototypes of the public headers:
a missing or extra argtype is undefined behaviour that no other test reliably sees."""
import ctypes
import re
from pathlib import Path

from trinocular import _lib

HEADERS = Path(__file__).resolve().parents[2] / "include" / "trinocular"
PROTO = re.compile(r"TRN_API\s+([^;(]*?)\b(trn_\w+)\s*\(([^)]*)\)\s*;", re.S)


def prototypes():
    out = {}
    for h in sorted(HEADERS.glob("*.h")):
        for ret, name, params in PROTO.findall(h.read_text()):
            params = " ".join(params.split())
            n = 0 if params in ("", "void") else params.count(",") + 1
            out[name] = (ret.strip(), n, params)
    return out


def test_every_declared_function_matches_its_prototype():
    protos = prototypes()
    assert len(protos) >= 20
    declared = _lib.declared
    assert declared, "no function declared"
    for name, fn in declared.items():
        assert name in protos, f"{name} is declared in the binding but not in include/"
        ret, n, params = protos[name]
        assert fn.argtypes is not None, f"{name} has no argtypes"
        assert len(fn.argtypes) == n, f"{name}: {len(fn.argtypes)} argtypes for ({params})"
        if ret.endswith("*") and "char" in ret:
            assert fn.restype is ctypes.c_char_p, name
        elif ret in ("trn_status", "int"):
            assert fn.restype is ctypes.c_int, name
        elif ret == "double":
            assert fn.restype is ctypes.c_double, name


def test_every_public_function_is_bound():
    declared = set(_lib.declared)
    expected = set(prototypes())
    # the *_ceres functions live in libtrinocular_ceres, built (and then bound) only with Ceres
    if "ceres" not in _lib.lib.trn_build_features().decode().split():
        expected -= {"trn_bundle_adjust_ceres", "trn_network_bundle_adjust_ceres"}
    missing = sorted(expected - declared)
    assert not missing, f"public C functions without a binding: {missing}"


STRUCT = re.compile(r"typedef\s+struct\s+(trn_\w+)\s*\{(.*?)\}\s*\1\s*;", re.S)


def struct_fields():
    out = {}
    for h in sorted(HEADERS.glob("*.h")):
        text = re.sub(r"/\*.*?\*/", "", h.read_text(), flags=re.S)
        for name, body in STRUCT.findall(text):
            fields = []
            for decl in body.split(";"):
                decl = decl.strip()
                if decl:
                    fields.append(re.search(r"(\w+)\s*(\[[^\]]*\])*$", decl).group(1))
            out[name] = fields
    return out


def test_every_mirrored_struct_has_the_c_fields_in_order():
    # a ctypes Structure shorter than its C struct lets C read past it
    structs = struct_fields()
    mirrors = [c for c in vars(_lib).values()
               if isinstance(c, type) and issubclass(c, ctypes.Structure) and c.__doc__
               and c.__doc__.startswith("Mirror of the C struct")]
    assert len(mirrors) >= 10
    for cls in mirrors:
        cname = cls.__doc__.split()[5].rstrip(".")
        assert cname in structs, f"{cls.__name__}: no struct {cname} in include/"
        assert [f[0] for f in cls._fields_] == structs[cname], f"{cls.__name__} vs {cname}"
