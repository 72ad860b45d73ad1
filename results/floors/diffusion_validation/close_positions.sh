#!/usr/bin/env bash
# Where each policy's hand closes against where the bottle stood: 30 recorded rollouts of each
# validation policy on seeds 2000-2029, read by scripts/grasp_at_close.py beside the 50 demos
# they trained on. STORE is the store diffusion_validation.ini ran into; the training folders are
# those of each variant's report (stages/train/HASH).
set -euo pipefail
store=${1:?usage: close_positions.sh STORE}
for run in embedded:007e0b7c1e2b23d3 learned:036f8f92624d6f9e privileged_state:2208f09bdffb0522 \
  learned_16000:33c6fd40dd0b0b11; do
  g2p eval --task bottle_on_cabinet --policy "$store/stages/train/${run#*:}" --rollouts 30 --seed 2000 \
    --record "/tmp/close_${run%%:*}.h5" >/dev/null
done
# The embedded policy again on seeds 0-29, the demos' own task instances (the demos used seeds from 0).
g2p eval --task bottle_on_cabinet --policy "$store/stages/train/007e0b7c1e2b23d3" --rollouts 30 --seed 0 \
  --record /tmp/close_embedded_demo_seeds.h5 >/dev/null
scripts/grasp_at_close.py --quiet "$store/stages/demos/20f2454857ab4833/demos.h5" /tmp/close_embedded.h5 \
  /tmp/close_learned.h5 /tmp/close_privileged_state.h5 /tmp/close_learned_16000.h5 /tmp/close_embedded_demo_seeds.h5
