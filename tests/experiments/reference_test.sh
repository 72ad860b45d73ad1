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
case $check in
  heads_parity)
    if /usr/bin/python3 -c 'import torch, numpy' 2>/dev/null; then
      /usr/bin/python3 "$src/tests/reference/check_heads_parity.py" "$g2p" "$src" "$tmp" \
        && ok "predict matches PyTorch on a PyTorch checkpoint" || bad "PyTorch parity"
    else
      skip "PyTorch parity: python3-torch not installed (scripts/setup.sh --reference)"
    fi ;;
  unet_parity)  # $2 is the unet_parity program here
    if /usr/bin/python3 -c 'import torch' 2>/dev/null; then
      /usr/bin/python3 "$src/tests/reference/check_unet_parity.py" "$g2p" "$src" "$tmp" \
        && ok "Diffusion Policy's UNet matches PyTorch's on PyTorch's weights" || bad "UNet parity"
    else
      skip "UNet parity: python3-torch not installed (scripts/setup.sh --reference)"
    fi ;;
  vla_parity)  # $2 is the vla_parity program here
    if /usr/bin/python3 -c 'import torch' 2>/dev/null; then
      /usr/bin/python3 "$src/tests/reference/check_vla_parity.py" "$g2p" "$src" "$tmp" \
        && ok "the SmolVLA-like model matches its PyTorch transcription on PyTorch's weights" || bad "SmolVLA parity"
    else
      skip "SmolVLA parity: python3-torch not installed (scripts/setup.sh --reference)"
    fi ;;
  onnx_backbone)
    if /usr/bin/python3 -c 'import onnx, h5py, numpy' 2>/dev/null; then
      /usr/bin/python3 "$src/tests/reference/check_onnx_backbone.py" "$g2p" "$tmp" \
        && ok "the onnx backbone equals NumPy on a tiny ONNX model" || bad "onnx backbone"
    else
      skip "onnx backbone: python3-onnx not installed (scripts/setup.sh --reference)"
    fi ;;
  *) bad "unknown reference check '$check'" ;;
esac
finish
