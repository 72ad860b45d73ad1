#!/usr/bin/env bash
# The g2p program's contract with a user: help, version, and exit code 2 with a message that
# names the mistake and lists what exists. Usage: cli_test.sh PATH/TO/g2p
set -u
g2p=$1
source "$(dirname "$0")/lib.sh"
check() {  # check NAME WANT_RC NEEDLE -- ARGS...
  local name=$1 want=$2 needle=$3
  shift 4
  local out rc
  out=$("$g2p" "$@" 2>&1)
  rc=$?
  if [[ $rc -ne $want || "$out" != *"$needle"* ]]; then
    bad "$name: rc=$rc (want $want), output lacks '$needle':"
    echo "$out" | head -5
  else
    ok "$name"
  fi
}
check help 0 "commands:" -- --help
check help_lists_bench 0 "bench" -- --help
check version 0 "(git " -- --version
check no_command 2 "usage:" --
check unknown_command 2 "unknown command 'bnch'; did you mean 'bench'? Available: affordance, analyze, backbone, bench" -- bnch
check unknown_global_option 2 "unknown option '--thread'" -- --thread 2 bench core
check command_help 0 "--json" -- bench --help
check unknown_option 2 "unknown option '--jsn'; did you mean '--json'?" -- bench core --jsn
check negative_seed 2 "--seed must be a non-negative integer, got '-1'" -- demos --task bowl_on_plate --num 1 --seed -1 --out "$tmp/neg.h5"
check nan_lr 2 "--lr: pretrain key 'lr' expects a finite number, got 'nan'" -- pretrain --features "$tmp/none" --out "$tmp/p.safetensors" --lr nan
echo not-a-folder >"$tmp/store_file"
check store_is_a_file 2 "--store $tmp/store_file is a file; a results store is a folder" -- run "$(dirname "$0")/../../experiments/configs/quick.ini" --store "$tmp/store_file"
check nonpositive_seconds 2 "--seconds must be positive, got -1" -- bench learners --seconds -1 --only smolvla_infer_ms
check features_labels_and_demos 2 "--demos (task replicas) and --labels/--recordings (gameplay) make different caches" -- features --labels "$tmp/l.h5" --demos "$tmp/d.h5" --out "$tmp/f"
check features_lookback_is_for_demos 2 "--lookback is for --demos: a gameplay cache takes the labels' lookback frames" -- features --labels "$tmp/l.h5" --lookback 10 --out "$tmp/f2"
check features_dr_is_for_gameplay 2 "--dr is for gameplay caches (--labels)" -- features --demos "$tmp/d.h5" --dr 2 --out "$tmp/f3"
check features_hands_is_for_gameplay 2 "--hands is for gameplay caches (--labels)" -- features --demos "$tmp/d.h5" --hands hidden --out "$tmp/f4"
check abbreviated_option 2 "unknown option '--player'; did you mean '--players'?" -- play --player 2 --minutes 0.1 --out "$tmp/abbrev"
check unknown_suite 2 "unknown bench suite 'cor'; did you mean 'core'? Available: core, data, kitchen, learners, render, sim." -- bench cor
check bench_data_needs_out 2 "bench data needs --out" -- bench data
check bench_data_existing_out 1 "must name a folder that does not exist yet" -- bench data --out /
check bench_data_decreasing_hours 1 "--hours must be positive and increasing, got 1 at position 2" -- bench data --hours 2 1 --out /nonexistent/g2p_bench
check features_bad_storage 2 "--storage must be auto, f32 or f16, got 'f8'" -- features --labels x.h5 --out /tmp/g2p_no_cache --storage f8
check features_fp16_and_storage 2 "--fp16 is --storage f16: give one of them" -- features --labels x.h5 --out /tmp/g2p_no_cache --fp16 --storage f32
check bench_out_of_data_only 2 "--out is an option of bench data only" -- bench core --out /tmp/x
check missing_suite 2 "suite" -- bench
check bad_threads 2 "--threads" -- bench core --threads -1
check usage_from_options 0 "usage: g2p eval [--threads THREADS] --task TASK [--variation VARIATION] [--operator OPERATOR] [--policy POLICY]" -- eval --help
check unknown_task 2 "unknown task 'bottle_on_cabnet'; did you mean 'bottle_on_cabinet'?" -- eval --task bottle_on_cabnet
check unknown_backbone 2 "unknown backbone 'dino'. Available: embedded, learned, npy, onnx." -- features --backbone dino --labels x.h5 --out y
check affordance_eval_needs_features 2 "--features is required for affordance eval" -- affordance eval --checkpoint x.safetensors
check learners_listed 0 "" -- learners
check unknown_learner 2 "unknown learner 'nope'" -- learners nope
check unknown_variation 2 "unknown variation of pour 'libero'" -- demos --task pour --variation libero --num 1 --out "$tmp/v.h5"
check unknown_operator 2 "unknown operator 'sloppy'" -- demos --task pour --operator sloppy --num 1 --out "$tmp/v.h5"
# Outputs never replace inputs: --record over the demos a replay reads, videos into the run it evaluates.
"$g2p" demos --task cheese_in_bowl --num 1 --seed 3 --out "$tmp/one.h5" >/dev/null 2>&1
before=$(md5sum <"$tmp/one.h5")
check record_over_replayed_demos 1 "is also an input" -- eval --task cheese_in_bowl --policy "replay:$tmp/one.h5" --rollouts 1 --record "$tmp/one.h5"
[[ "$(md5sum <"$tmp/one.h5")" == "$before" ]] && ok "the replayed demos are unchanged" || bad "the replayed demos were rewritten"
if "$g2p" features --demos "$tmp/one.h5" --out "$tmp/demo_cache" >/dev/null 2>&1; then
  check pretrain_on_demos_cache 2 "a feature cache of kind 'demos', expected one of 'gameplay'" -- pretrain --features "$tmp/demo_cache" --out "$tmp/h.safetensors"
else
  bad "features --demos on one demo"
fi
check train_negative_steps 2 "--steps must be 0 (the learner's default) or positive" -- train --learner act --demos "$tmp/one.h5" --out "$tmp/r" --steps -1
check train_heads_without_ours 2 "--affordance gives pre-trained heads to method ours" -- train --learner act --demos "$tmp/one.h5" --out "$tmp/r" --affordance "$tmp/one.h5"
printf '[experiment]\ntasks = bowl_on_plate\nseeds = 0, 0\n' >"$tmp/twice.ini"
check seeds_twice 1 "twice.ini:3: key 'experiment.seeds' names '0' twice" -- run "$tmp/twice.ini" --dry-run --store "$tmp/st"
check seeds_empty_item 1 "key 'experiment.seeds' has an empty item in '0,,1'" -- run "$tmp/twice.ini" --dry-run --store "$tmp/st" --set seeds=0,,1
check demos_twice 1 "key 'experiment.demos' names '2' twice" -- run "$tmp/twice.ini" --dry-run --store "$tmp/st" --set seeds=0 --set demos=2,2
check play_under_a_frame 2 "--minutes 0.0001 is less than one 30-Hz frame" -- play --players 1 --minutes 0.0001 --out "$tmp/pm"
printf '[experiment]\ntasks = bowl_on_plate\n' >"$tmp/one.ini"
check tune_param_unknown 1 "--param bogus.key: unknown key 'bogus.key'" -- tune "$tmp/one.ini" --param "bogus.key=lin[0,1]" --objective success_rate --store "$tmp/tst"
check run_a_folder 1 "is a folder, expected an experiment or overlay INI file" -- run "$tmp" --dry-run
check tune_param_twice 2 "--param names 'act.lr' twice; give each key one range" -- tune experiments/configs/quick.ini --param "act.lr=log[1e-5,1e-3]" --param "act.lr=log[1e-4,1e-2]" --objective success_rate
check bench_only_elsewhere 2 "--only selects workloads of bench core and bench learners; bench sim runs all of its own" -- bench sim --only bogus_key
mkdir -p "$tmp/a_folder"
check demos_out_folder 2 "--out $tmp/a_folder is a folder; this output is a file" -- demos --task pour --num 1 --out "$tmp/a_folder"
check record_folder 2 "--record $tmp/a_folder is a folder; this output is a file" -- eval --task pour --rollouts 1 --record "$tmp/a_folder"
touch "$tmp/a_file"
check out_under_a_file 1 "g2p demos: error: $tmp/a_file: cannot create directories: Not a directory" -- demos --task pour --num 1 --out "$tmp/a_file/x.h5"
check replay_other_variation 1 "holds demos of variation libero, not wide" -- eval --task cheese_in_bowl --variation wide --policy "replay:$tmp/one.h5" --rollouts 1
finish
