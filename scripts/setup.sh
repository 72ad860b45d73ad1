#!/usr/bin/env bash
# Installs, idempotently, the Debian 12 packages game2policy builds and tests with.
# Usage: scripts/setup.sh [--reference] [--cluster] [--fuzz]
#   --reference  everything the whole test suite runs on: the Python stack the reference checks use
#                (PyTorch, h5py, numpy, onnx), the OpenMP OpenBLAS PyTorch runs best on, Chromium,
#                which the suite renders the experiment report's HTML page in, and --cluster's.
#   --cluster    Slurm and munge: the suite starts a single-node Slurm to test `--backend slurm`
#                against (no daemon is enabled or started by the install itself).
#   --fuzz       clang and its libFuzzer runtime, for scripts/fuzz.sh (the suite's replay of the
#                fuzz targets' inputs needs neither).
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config git
  libeigen3-dev          # dense math under the tensor core
  libceres-dev           # palm-pose refinement
  libnlopt-cxx-dev       # IK, derivative-free tuning
  libopencv-dev          # images, video, ONNX backbone
  libbullet-dev          # physics
  libtbb-dev             # parallel sweeps and kernels
  libboost-program-options-dev
  nlohmann-json3-dev     # JSON: safetensors headers, results, --json output
  libhdf5-dev            # recordings and datasets
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-h5py python3-numpy  # independent readers of our HDF5 files in the tests
)
reference_packages=(
  python3-torch python3-onnx libopenblas0-openmp
  chromium               # headless: the report page renders (tests), its screenshot (docs)
)
cluster_packages=(slurm-wlm munge)
fuzz_packages=(clang libclang-rt-14-dev)  # libFuzzer and the sanitizers' runtimes (scripts/fuzz.sh)
for flag in "$@"; do
  case "$flag" in
    --reference) packages+=("${reference_packages[@]}" "${cluster_packages[@]}") ;;
    --cluster) packages+=("${cluster_packages[@]}") ;;
    --fuzz) packages+=("${fuzz_packages[@]}") ;;
    *) echo "setup: unknown option '$flag' (expected --reference, --cluster or --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""; [[ $(id -u) -eq 0 ]] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages present"
fi
