#!/usr/bin/env bash
# Sets up (idempotently: Debian packages only) and builds game2policy into build/ (Release).
# Extra arguments go to CMake's configure step, e.g. scripts/build.sh -DG2P_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir=${G2P_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${G2P_BUILD_TYPE:-Release}" "$@" >/dev/null
# Two cores and 24 GiB: two compile jobs fit comfortably.
cmake --build "$build_dir" --parallel "$(nproc)"
