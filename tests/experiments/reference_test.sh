#!/usr/bin/env bash
# One reference check against an independent implementation, as its own ctest test so the log
# names it: `heads_parity` (our heads vs PyTorch's on a PyTorch checkpoint) or `onnx_backbone`
# (the onnx backbone vs NumPy on a tiny ONNX model) or `unet_parity` (Diffusion Policy's UNet vs
# PyTorch's transcription of the original, on PyTorch's weights) or `vla_parity` (the SmolVLA-like
# model vs its PyTorch transcription). Reports skipped (exit 77) when the Python
# stack it needs is missing; the README's test command installs it, so CI skips nothing.
# Usage: reference_test.sh heads_parity|onnx_backbone|unet_parity|vla_parity PATH/TO/g2p|PROGRAM SOURCE_DIR
set -u
check=$1
g2p=$2
src=$3
source "$(dirname "$0")/lib.sh"
# reference CHECK_SCRIPT "MODULES" "what passing shows" "name" ARGS...: runs a Python check, or skips
# naming the package when its modules are missing.
reference() {
  local script=$1 modules=$2 shows=$3 name=$4
  shift 4
  if /usr/bin/python3 -c "import $modules" 2>/dev/null; then
    /usr/bin/python3 "$src/tests/reference/$script" "$@" && ok "$shows" || bad "$name"
  else
    skip "$name: python3-${modules%%,*} not installed (scripts/setup.sh --reference)"
  fi
}
case $check in
  heads_parity) reference check_heads_parity.py "torch, numpy" "predict matches PyTorch on a PyTorch checkpoint" \
    "PyTorch parity" "$g2p" "$src" "$tmp" ;;
  unet_parity)  # $2 is the unet_parity program here
    reference check_unet_parity.py torch "Diffusion Policy's UNet matches PyTorch's on PyTorch's weights" \
      "UNet parity" "$g2p" "$src" "$tmp" ;;
  vla_parity)  # $2 is the vla_parity program here
    reference check_vla_parity.py torch "the SmolVLA-like model matches its PyTorch transcription on PyTorch's weights" \
      "SmolVLA parity" "$g2p" "$src" "$tmp" ;;
  onnx_backbone) reference check_onnx_backbone.py "onnx, h5py, numpy" "the onnx backbone equals NumPy on a tiny ONNX model" \
    "onnx backbone" "$g2p" "$tmp" ;;
  *) bad "unknown reference check '$check'" ;;
esac
finish
