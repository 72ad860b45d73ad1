#!/usr/bin/env bash
# Runs `g2p bench learners` and the PyTorch reference of its ACT, Diffusion Policy and SmolVLA workloads
# side by side at the same thread count (the inference keys on one thread on both sides). Needs `scripts/setup.sh --reference`.
# Usage: bench_ref/compare_learners.sh [THREADS] [SECONDS] [ROUNDS]
# Each learner's workloads run on our side and then at once on PyTorch's, learner by learner, ROUNDS
# times over: on a shared machine whose speed drifts by tens of per cent within minutes, the two sides
# of one ratio are then measured seconds apart, not minutes. With ROUNDS > 1 the table gives the
# medians and the range of the rounds' own ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-2}
seconds=${2:-3}
rounds=${3:-1}
g2p=${G2P:-build/g2p}  # the binary measured (G2P=path: another build, for a before/after)
runs=$(mktemp)
trap 'rm -f "$runs"' EXIT
for ((r = 0; r < rounds; ++r)); do
  for learner in act diffusion smolvla rollout; do
    echo "ours $r $("$g2p" bench learners --json --threads "$threads" --seconds "$seconds" --only "$learner")" >>"$runs"
    [ "$learner" = rollout ] && continue  # ours only
    echo "torch $r $(cd bench_ref && LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-openmp OPENBLAS_CORETYPE=SkylakeX \
      /usr/bin/python3 learner_workloads.py --threads "$threads" --seconds "$seconds" --only "$learner")" >>"$runs"
  done
done
/usr/bin/python3 - "$runs" "$threads" <<'PY'
import json, statistics, sys
values = {}  # (side, key) -> [value per round]
for line in open(sys.argv[1]):
    side, r, text = line.split(" ", 2)
    for k, v in json.loads(text).items():
        if isinstance(v, (int, float)) and k != "threads":
            values.setdefault((side, k), {})[int(r)] = v
        elif k == "torch":
            torch_version = v
med = lambda side, k: statistics.median(values[(side, k)].values())
rounds = max(len(v) for v in values.values())
print(f"{'key':28} {'g2p':>10} {'pytorch':>10} {'ratio':>7}" + ("   rounds' ratios" if rounds > 1 else "")
      + f"   (threads {sys.argv[2]}, torch {torch_version}, {rounds} round(s), medians)")
def row(k, faster):  # faster(ours, torch): how many times faster ours is
    o, t = values[("ours", k)], values[("torch", k)]
    per = sorted(faster(o[r], t[r]) for r in o if r in t)
    spread = f"   {per[0]:.2f}–{per[-1]:.2f}" if len(per) > 1 else ""
    print(f"{k:28} {med('ours', k):10.2f} {med('torch', k):10.2f} {faster(med('ours', k), med('torch', k)):7.2f}{spread}")
for k in ("act_train_sps", "act_target_only_train_sps", "diffusion_train_sps", "smolvla_train_sps"):
    row(k, lambda o, t: o / t)
for k in ("diffusion_infer_ms", "smolvla_infer_ms", "smolvla_infer_nocache_ms"):  # lower is better: PyTorch's time over ours
    row(k, lambda o, t: t / o)
print(f"smolvla prefix cache saves {med('ours', 'smolvla_infer_nocache_ms') / med('ours', 'smolvla_infer_ms'):.2f}x (g2p), "
      f"{med('torch', 'smolvla_infer_nocache_ms') / med('torch', 'smolvla_infer_ms'):.2f}x (pytorch)")
print(f"act_infer_ms {med('ours', 'act_infer_ms'):.2f}, rollout_steps_per_s {med('ours', 'rollout_steps_per_s'):.0f} (g2p only)")
fractions = sorted(k for side, k in values if side == "ours" and k.endswith("_of_gemm"))
if fractions:  # builds that count their GEMMs' FLOPs (GemmCount)
    print(f"gemm_gflops {med('ours', 'gemm_gflops'):.0f}; training steps' GEMM FLOP rate as a fraction of it: "
          + ", ".join(f"{k.removesuffix('_of_gemm')} {med('ours', k):.2f}" for k in fractions))
PY
