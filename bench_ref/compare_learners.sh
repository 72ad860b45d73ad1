#!/usr/bin/env bash
# Runs `g2p bench learners` and the PyTorch reference of its ACT, Diffusion Policy and SmolVLA workloads
# side by side at the same thread count (the inference keys on one thread on both sides). Needs `scripts/setup.sh --reference`.
# Usage: bench_ref/compare_learners.sh [THREADS] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-2}
seconds=${2:-3}
ours=$(build/g2p bench learners --json --threads "$threads" --seconds "$seconds")
torch=$(cd bench_ref && LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-openmp OPENBLAS_CORETYPE=SkylakeX \
        /usr/bin/python3 learner_workloads.py --threads "$threads" --seconds "$seconds")
/usr/bin/python3 - "$ours" "$torch" <<'PY'
import json, sys
ours, ref = json.loads(sys.argv[1]), json.loads(sys.argv[2])
print(f"{'key':28} {'g2p':>10} {'pytorch':>10} {'ratio':>7}   (threads {ours['threads']}, torch {ref['torch']})")
for k in ("act_train_sps", "act_target_only_train_sps", "diffusion_train_sps", "smolvla_train_sps"):
    print(f"{k:28} {ours[k]:10.1f} {ref[k]:10.1f} {ours[k] / ref[k]:7.2f}")
for k in ("diffusion_infer_ms", "smolvla_infer_ms", "smolvla_infer_nocache_ms"):  # lower is better: PyTorch's time over ours
    print(f"{k:28} {ours[k]:10.2f} {ref[k]:10.2f} {ref[k] / ours[k]:7.2f}")
print(f"smolvla prefix cache saves {ours['smolvla_infer_nocache_ms'] / ours['smolvla_infer_ms']:.2f}x (g2p), "
      f"{ref['smolvla_infer_nocache_ms'] / ref['smolvla_infer_ms']:.2f}x (pytorch)")
print(f"act_infer_ms {ours['act_infer_ms']:.2f}, rollout_steps_per_s {ours['rollout_steps_per_s']:.0f} (g2p only)")
PY
