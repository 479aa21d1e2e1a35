"""The house's mechanical rules, read from the sources (docs/design-notes.md, "Layers"):
functions in src/ are cut into named stages of at most 120 lines; kernels/ knows nothing above
trinocular/common.h (its own dispatch header trinocular/isa.h aside); the residual API lives in
src/residual/."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_LINES = 120


def _functions(path):
    """(name, first line, length) of every function defined at file scope: a body opens with a
    '{' alone in column 0 and closes with '}' in column 0 (the project's format)."""
    lines = path.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i] == "{":
            j = i - 1
            while j >= 0 and lines[j] and not re.match(r"[A-Za-z_]", lines[j]):
                j -= 1
            m = re.search(r"(\w+)\s*\(", lines[j]) if j >= 0 else None
            k = i + 1
            while k < len(lines) and lines[k] != "}":
                k += 1
            out.append((m.group(1) if m else "?", j + 1, k - j + 1))
            i = k
        i += 1
    return out


def test_the_function_scanner_sees_functions():
    """The scanner finds the functions of a file it is given (so that an empty answer below
    means short functions, not a scanner that reads nothing)."""
    found = {name: length for name, _, length in _functions(ROOT / "src" / "lm" / "lm.c")}
    assert "trn_lm_solve" in found and 40 < found["trn_lm_solve"] <= MAX_LINES
    assert len(found) >= 10


def test_no_function_in_src_over_120_lines():
    files = sorted(ROOT.glob("src/**/*.c")) + sorted(ROOT.glob("src/**/*.cc"))
    assert len(files) > 40
    long = [f"{p.relative_to(ROOT)}:{line} {name} ({n} lines)"
            for p in files for name, line, n in _functions(p) if n > MAX_LINES]
    assert not long, "cut into named stages: " + "; ".join(long)


def test_kernels_include_nothing_above_common():
    allowed = {"trinocular/common.h", "trinocular/isa.h"}
    local = {p.name for p in (ROOT / "kernels").iterdir()}
    bad = []
    for p in sorted((ROOT / "kernels").iterdir()):
        for inc in re.findall(r'^#include\s+"([^"]+)"', p.read_text(), re.M):
            if inc not in allowed and inc not in local:
                bad.append(f"{p.name}: {inc}")
        if re.search(r"\btrn_model\w*", p.read_text()):
            bad.append(f"{p.name}: names the model")
    assert not bad, bad
    isa = (ROOT / "include" / "trinocular" / "isa.h").read_text()
    assert re.findall(r'^#include\s+"([^"]+)"', isa, re.M) == ["trinocular/common.h"]


def test_the_residual_api_is_its_own_layer():
    assert (ROOT / "src" / "residual" / "api.c").is_file() and not (ROOT / "kernels" / "api.c").exists()
    api = (ROOT / "src" / "residual" / "api.c").read_text()
    assert "trn_model_to_params" in api
