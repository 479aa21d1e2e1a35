#!/usr/bin/env bash
# The Python sdist with the C sources inside (python/csrc/, removed again afterwards):
# scripts/sdist.sh [OUTDIR]   (default python/dist). `pip install trinocular-*.tar.gz`
# then builds the library from csrc/ (python/pyproject.toml, if.from-sdist).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/python/dist}
rm -rf "$root/python/csrc"
mkdir -p "$root/python/csrc"
trap 'rm -rf "$root/python/csrc"' EXIT
cp -r "$root/CMakeLists.txt" "$root/cmake" "$root/include" "$root/src" "$root/kernels" "$root/python/csrc/"
[ -f "$root/LICENSE" ] && cp "$root/LICENSE" "$root/python/csrc/"
python3 -m build --sdist --outdir "$out" "$root/python"
