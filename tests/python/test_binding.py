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
    missing = sorted(set(prototypes()) - declared)
    assert not missing, f"public C functions without a binding: {missing}"
