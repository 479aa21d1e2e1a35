#!/usr/bin/env bash
# Quick start, step 2: run every test of a build: the Check suites and the
# external-consumer test through ctest, then the pytest suite against the same
# library. Usage: scripts/test.sh [build-dir]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(cd "${1:-build}" && pwd)

# The real data the tests read ships in data/ (a copy of what arrived in ../shared/data)
# unless told otherwise.
if [ -z "${TRINOCULAR_DATA:-}" ]; then
  export TRINOCULAR_DATA=$(cd data && pwd)
fi

ctest --test-dir "$build" --output-on-failure -j2

export TRINOCULAR_LIB="$build/lib/libtrinocular.so"
preload=""
if grep -q '^TRN_SANITIZE:BOOL=ON' "$build/CMakeCache.txt"; then
  # An ASan-instrumented library inside an uninstrumented python needs the
  # runtime preloaded; Python's own allocations are not ours to leak-check.
  cc=$(sed -n 's/^CMAKE_C_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
  preload=$("$cc" -print-file-name=libasan.so)
  export ASAN_OPTIONS=detect_leaks=0
fi
LD_PRELOAD="$preload" python3 -m pytest -q -ra tests/python
