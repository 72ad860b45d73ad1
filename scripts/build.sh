#!/usr/bin/env bash
# Sets up (idempotently: Debian packages only) and builds game2policy into build/ (Release).
# Usage: scripts/build.sh [--reference] [CMAKE_ARGS...]
#   --reference  also installs what the test suite's reference checks run on (PyTorch, ONNX):
#                the README's test command passes it, so no check is skipped.
# Other arguments go to CMake's configure step, e.g. scripts/build.sh -DG2P_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
setup_args=()
if [[ "${1:-}" == "--reference" ]]; then
  setup_args+=(--reference)
  shift
fi
bash scripts/setup.sh "${setup_args[@]}"
build_dir=${G2P_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${G2P_BUILD_TYPE:-Release}" "$@" >/dev/null
# Two cores and 24 GiB: two compile jobs fit comfortably.
cmake --build "$build_dir" --parallel "$(nproc)"
