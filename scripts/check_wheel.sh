#!/usr/bin/env bash
# The package as a user installs it (issue 22): in fresh virtual environments with only
# numpy, `pip install ./python` and the sdist of scripts/sdist.sh, each then used from /
# with no TRINOCULAR_LIB: the library and the command come from inside the package.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
check() { # venv
  (cd / && env -u TRINOCULAR_LIB -u PYTHONPATH "$1/bin/python" - <<'PY'
import trinocular as t, numpy as np
from pathlib import Path
lib = Path(t.library_path)
assert lib.parent == Path(t.__file__).parent, f"the library is not the package's own: {lib}"
P, _, x = t.synthetic_scene(n=40, seed=1, noise=0.5)[:3]
e = t.estimate(x)
assert t.geometric_error(e.cameras, x) < 1.0
print("trinocular", t.version(), "from", lib, "features:", t.build_features())
PY
  )
  (cd / && env -u TRINOCULAR_LIB "$1/bin/python" -m trinocular version)
  (cd / && env -u TRINOCULAR_LIB "$1/bin/trinocular" isa > /dev/null)
}
echo "--- pip install ./python"
python3 -m venv "$work/wheel"
"$work/wheel/bin/pip" install -q --disable-pip-version-check "$root/python"
check "$work/wheel"
echo "--- the sdist (scripts/sdist.sh): C sources inside"
"$work/wheel/bin/pip" install -q --disable-pip-version-check build
PATH="$work/wheel/bin:$PATH" "$root/scripts/sdist.sh" "$work/dist"
sdist=$(ls "$work"/dist/trinocular-*.tar.gz)
tar -tzf "$sdist" > "$work/sdist.list"
grep -q "csrc/kernels/residual_body.h" "$work/sdist.list" || { echo "the sdist has no C sources" >&2; exit 1; }
python3 -m venv "$work/sdist"
"$work/sdist/bin/pip" install -q --disable-pip-version-check "$sdist"
check "$work/sdist"
echo "check_wheel: the wheel and the sdist install and run"
