#!/usr/bin/env bash
# Runs `g2p bench core` and the PyTorch reference side by side at the same thread count and
# prints both and their ratios. Needs `scripts/setup.sh --reference` (PyTorch, OpenMP OpenBLAS).
# Usage: bench_ref/compare_core.sh [THREADS] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-2}
seconds=${2:-3}
ours=$(build/g2p bench core --json --threads "$threads" --seconds "$seconds")
# PyTorch at its best here: the OpenMP OpenBLAS with its AVX-512 kernels.
torch=$(LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-openmp OPENBLAS_CORETYPE=SkylakeX \
        /usr/bin/python3 bench_ref/core_workloads.py --threads "$threads" --seconds "$seconds")
/usr/bin/python3 - "$ours" "$torch" <<'PY'
import json, sys
ours, ref = json.loads(sys.argv[1]), json.loads(sys.argv[2])
print(f"{'key':24} {'g2p':>10} {'pytorch':>10} {'ratio':>7}   (threads {ours['threads']}, torch {ref['torch']})")
for k in ("heads_train_sps", "heads_infer_sps", "transformer_train_sps", "gemm_gflops"):
    print(f"{k:24} {ours[k]:10.1f} {ref[k]:10.1f} {ours[k] / ref[k]:7.2f}")
# The heads' contact branch computes conv2 over the upsampled map by its taps (heads.cc): the
# reference in that same order too, so the ratio is of implementations, not of algebra.
for k in ("heads_train_sps", "heads_infer_sps"):
    same = k.replace("_sps", "_same_algebra_sps")
    print(f"{k + ', same algebra':24} {ours[k]:10.1f} {ref[same]:10.1f} {ours[k] / ref[same]:7.2f}")
PY
