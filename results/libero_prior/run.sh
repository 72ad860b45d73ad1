#!/bin/bash
# How the files beside this one were made (binary g2p at commit bbb1fa5, 2 threads).
set -e
g2p play --players 6 --minutes 10 --seed 0 --out play
g2p extract --out labels.h5 play/*.h5
g2p features --labels labels.h5 --recordings play --out cache --backbone learned --dr 1 --stride 2
for t in bottle_on_cabinet cheese_in_bowl bowl_on_plate pick_place pour tool_use; do
  g2p demos --task $t --num 20 --seed 100 --out demos/$t.h5          # libero profile, consistent operator
  g2p features --demos demos/$t.h5 --out target/$t --backbone learned
done
for fit in from_mean joint; do
  g2p pretrain --features cache --out heads_$fit.safetensors --steps 1500 --batch 64 --seed 0 --subgoal-fit $fit \
    | tail -1 > pretrain_$fit.txt
  g2p affordance eval --checkpoint heads_$fit.safetensors --features cache --target target/* > affordance_eval_$fit.txt
done
