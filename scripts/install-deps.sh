#!/usr/bin/env bash
# Install every build and test dependency of trinocular: Debian packages (apt-get)
# and Python packages (pip). Optional backends (Ceres, GLPK, CHOLMOD) are installed too;
# pass --minimal to leave them out.
set -euo pipefail

packages=(build-essential cmake ninja-build pkg-config check liblapacke-dev libopenblas-dev clang libclang-rt-dev valgrind
          gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user doxygen python3-venv)
if [ "${1:-}" != "--minimal" ]; then
  packages+=(libceres-dev libglpk-dev libsuitesparse-dev)
fi

sudo=""
if [ "$(id -u)" != 0 ]; then
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: apt-get install ${missing[*]}"
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# matplotlib: the experiment plots; opencv-python-headless: the OpenCV example (examples/python)
python3 -m pip install -q --disable-pip-version-check numpy pytest matplotlib opencv-python-headless "dask[distributed]"
echo "install-deps: done"
