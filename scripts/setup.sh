#!/usr/bin/env bash
# Quick start, step 1: install the dependencies, build trinocular into build/,
# install the Python package (a wheel carrying the library), and run the main job,
# `trinocular demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}

scripts/install-deps.sh
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2
python3 -m pip install -q --disable-pip-version-check ./python   # builds the wheel: the library inside
"$build"/bin/trinocular demo
