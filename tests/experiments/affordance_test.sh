#!/usr/bin/env bash
# The affordance chain as a user runs it: play → extract → features (resumable) → pretrain
# (resumable) → eval and predict; bad input. (The PyTorch and ONNX checks: reference_test.sh.)
# Usage: affordance_test.sh PATH/TO/g2p SOURCE_DIR
set -u
g2p=$1
src=$2
source "$(dirname "$0")/lib.sh"
"$g2p" play --players 2 --minutes 1 --seed 5 --out "$tmp/rec" >/dev/null 2>&1 || bad "play"
"$g2p" extract --out "$tmp/rec/labels.h5" "$tmp/rec"/kitchen_*.h5 >/dev/null 2>&1 || bad "extract"
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat" --dr 1 --stride 4 >"$tmp/f1.txt" 2>&1 \
  && grep -q "samples of embedded features \[40, 16, 16\]" "$tmp/f1.txt" && ok "features builds a cache" || bad "features"
# A rebuilt shard would be a new file (writes are atomic renames), so its inode tells.
inode_before=$(stat -c %i "$tmp/feat/features_00000.npy")
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat" --dr 1 --stride 4 >/dev/null 2>&1
[[ $(stat -c %i "$tmp/feat/features_00000.npy") == "$inode_before" ]] && ok "a finished cache is resumed, not rebuilt" || bad "resume features"
# A finished cache whose shard was deleted, truncated or replaced by another shape since: the rerun
# says so and makes the cache again from that shard, to the same contents.
md5_all() { (cd "$1" && md5sum features_*.npy targets_*.npy); }
want=$(md5_all "$tmp/feat")
last=$(ls "$tmp/feat"/features_*.npy | tail -1)
for damage in "rm $last" "truncate -s 100 $last" \
  "/usr/bin/python3 -c \"import numpy as np; np.save('$last', np.zeros((1, 40, 16, 16), np.float32))\""; do
  eval "$damage"
  "$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat" --dr 1 --stride 4 >"$tmp/err.txt" 2>&1 \
    && grep -q "is missing or damaged; the cache is made again from it" "$tmp/err.txt" && [[ "$(md5_all "$tmp/feat")" == "$want" ]] \
    && ok "a cache resumed over a damaged shard (${damage%% *}) makes it again" || { bad "damaged shard: $damage"; cat "$tmp/err.txt"; }
done
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat" --dr 2 --stride 4 >"$tmp/err.txt" 2>&1
[[ $? -ne 0 ]] && grep -q "other settings or inputs; it differs in: variants: 2 here, 1 there" "$tmp/err.txt" \
  && ok "a cache made otherwise is refused, naming the field" || { bad "settings mismatch"; cat "$tmp/err.txt"; }
# No command writes over its input: extract onto a recording, pretrain into its feature cache, a
# cache into its labels' folder, predict onto its features; each refused, the input intact.
rec0=$(ls "$tmp/rec"/kitchen_*.h5 | head -1)
sum_before=$(md5sum <"$rec0")
"$g2p" extract --out "$rec0" "$tmp/rec"/kitchen_*.h5 >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "is also an input" "$tmp/err.txt" && [[ "$(md5sum <"$rec0")" == "$sum_before" ]] \
  && ok "extract --out onto one of its recordings is refused, the recording intact" || { bad "extract over input"; cat "$tmp/err.txt"; }
"$g2p" pretrain --features "$tmp/feat" --out "$tmp/feat/ck.safetensors" --steps 2 >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "lies inside the input folder" "$tmp/err.txt" && [[ ! -e "$tmp/feat/ck.safetensors" ]] \
  && ok "pretrain --out inside its feature cache is refused" || { bad "pretrain into its cache"; cat "$tmp/err.txt"; }
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/rec" >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q "holds the input" "$tmp/err.txt" \
  && ok "features --out the labels' own folder is refused" || { bad "features into its input folder"; cat "$tmp/err.txt"; }
# Labels moved away from their recordings: the error names the missing recording and --recordings.
mkdir -p "$tmp/moved" && cp "$tmp/rec/labels.h5" "$tmp/moved/"
"$g2p" features --labels "$tmp/moved/labels.h5" --out "$tmp/feat_moved" >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "its recording kitchen_s5_p00.h5 is not in .*moved (the labels' folder; --recordings DIR" "$tmp/err.txt" \
  && "$g2p" features --labels "$tmp/moved/labels.h5" --recordings "$tmp/rec" --out "$tmp/feat_moved" --stride 8 >/dev/null 2>&1 \
  && ok "labels away from their recordings: the error says which and where; --recordings finds them" \
  || { bad "moved labels"; cat "$tmp/err.txt"; }
# The embodiment switch: plain frames without the hands are other features of the same rows, and
# the cache's identity says so (resuming it with the hands drawn is refused).
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat_plain" --stride 4 >/dev/null 2>&1
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat_nohands" --stride 4 --hands hidden >/dev/null 2>&1
/usr/bin/python3 -c '
import json, sys, numpy as np
a, b = sys.argv[1], sys.argv[2]
ia, ib = json.load(open(a + "/index.json")), json.load(open(b + "/index.json"))
assert ib["settings"]["identity"]["plain_hands"] is False
fa = np.concatenate([np.load(a + "/" + s["features"]) for s in ia["shards"]])
fb = np.concatenate([np.load(b + "/" + s["features"]) for s in ib["shards"]])
ta = np.concatenate([np.load(a + "/" + s["targets"]) for s in ia["shards"]])
tb = np.concatenate([np.load(b + "/" + s["targets"]) for s in ib["shards"]])
assert fa.shape == fb.shape and np.array_equal(ta, tb) and not np.array_equal(fa, fb)
' "$tmp/feat_plain" "$tmp/feat_nohands" 2>"$tmp/err.txt" \
  && ok "--hands hidden: the same rows, other features, recorded in the identity" || { bad "--hands hidden"; cat "$tmp/err.txt"; }
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat_nohands" --stride 4 >"$tmp/err.txt" 2>&1
[[ $? -ne 0 ]] && grep -q "differs in: plain_hands: absent here, false there" "$tmp/err.txt" \
  && ok "a hands-hidden cache resumed with the hands drawn is refused, naming the field" \
  || { bad "hands identity"; cat "$tmp/err.txt"; }
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat_x" --dr 1 --dr-hide-hands 1.5 >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q "dr-hide-hands must be a fraction" "$tmp/err.txt" && ok "--dr-hide-hands beyond 1 is a usage error" \
  || { bad "dr-hide-hands range"; cat "$tmp/err.txt"; }
# Features computed elsewhere: the embedded cache's rows written as one .npy come back identical.
"$g2p" features --labels "$tmp/rec/labels.h5" --out "$tmp/feat_plain" --stride 4 >/dev/null 2>&1
/usr/bin/python3 -c '
import json, sys, numpy as np
d = sys.argv[1]; idx = json.load(open(d + "/index.json"))
np.save(sys.argv[2], np.concatenate([np.load(d + "/" + s["features"]) for s in idx["shards"]]))
' "$tmp/feat_plain" "$tmp/elsewhere.npy"
"$g2p" features --backbone "npy:$tmp/elsewhere.npy" --labels "$tmp/rec/labels.h5" --out "$tmp/feat_npy" --stride 4 >/dev/null 2>&1
/usr/bin/python3 -c '
import json, sys, numpy as np
a, b = sys.argv[1], sys.argv[2]
ia, ib = json.load(open(a + "/index.json")), json.load(open(b + "/index.json"))
for x, y in zip(ia["shards"], ib["shards"]):
    for k in ("features", "targets"):
        assert np.array_equal(np.load(a + "/" + x[k]), np.load(b + "/" + y[k])), k
assert ib["backbone"].startswith("npy:")
' "$tmp/feat_plain" "$tmp/feat_npy" && ok "npy: features computed elsewhere make the same cache" || bad "npy backbone"
"$g2p" features --backbone "npy:$tmp/elsewhere.npy" --labels "$tmp/rec/labels.h5" --out "$tmp/feat_bad" --stride 3 >"$tmp/err.txt" 2>&1
[[ $? -ne 0 ]] && grep -q "elsewhere.npy: holds" "$tmp/err.txt" && ok "npy rows that do not match the frames are refused" || bad "npy row count"
"$g2p" pretrain --features "$tmp/feat" --out "$tmp/ck.safetensors" --steps 30 --batch 8 --eval-every 10 >"$tmp/p1.txt" 2>/dev/null \
  && [[ -s "$tmp/ck.safetensors" && $(wc -l <"$tmp/ck.safetensors.jsonl") -eq 30 ]] && ok "pretrain writes the best checkpoint and a JSONL log" || bad "pretrain"
"$g2p" pretrain --features "$tmp/feat" --out "$tmp/ck.safetensors" --steps 30 --batch 8 --eval-every 10 >"$tmp/p2.txt" 2>/dev/null \
  && grep -q "(resumed)" "$tmp/p2.txt" && [[ $(wc -l <"$tmp/ck.safetensors.jsonl") -eq 30 ]] && ok "the same pretrain again resumes (nothing left to do)" || bad "pretrain resume"
# Another run into the same output (other data, learning rate and length) is refused, saying so.
"$g2p" pretrain --features "$tmp/feat_plain" --out "$tmp/ck.safetensors" --steps 30 --lr 0.5 --batch 8 --eval-every 10 >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "holds another run" "$tmp/err.txt" && grep -q "lr: 0.5 here, 0.001 there" "$tmp/err.txt" \
  && grep -q "data_content_hash" "$tmp/err.txt" && ok "resuming another run is refused with what differs" || bad "resume mismatch: $(cat "$tmp/err.txt")"
# kill -9 after the first checkpoint, then the same command: it resumes, and the log holds every step once.
# The wait for that checkpoint is long (up to 2 min) for sanitized builds; it ends when the file appears.
"$g2p" pretrain --features "$tmp/feat" --out "$tmp/killed.safetensors" --steps 150 --batch 8 --eval-every 20 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 2400); do [[ -s "$tmp/killed.safetensors.last.safetensors" ]] && break; sleep 0.05; done
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
"$g2p" pretrain --features "$tmp/feat" --out "$tmp/killed.safetensors" --steps 150 --batch 8 --eval-every 20 >"$tmp/p3.txt" 2>/dev/null
grep -q "(resumed)" "$tmp/p3.txt" && [[ "$(/usr/bin/python3 -c 'import json,sys; print([json.loads(l)["step"] for l in open(sys.argv[1])] == list(range(1, 151)))' "$tmp/killed.safetensors.jsonl")" == True ]] \
  && ok "a killed pretrain resumes; its log holds steps 1..150 once each" || bad "killed pretrain resume"
"$g2p" affordance eval --checkpoint "$tmp/ck.safetensors" --features "$tmp/feat" --viz "$tmp/viz" --json 2>/dev/null >"$tmp/eval.json"
/usr/bin/python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
g = j["game_validation"]
assert set(g) == {"pretrained", "random_init", "episodes", "mean_subgoal"} and 0 <= g["pretrained"]["pck8"] <= 1, g
p, ci = g["pretrained"], g["pretrained"]["interval95"]
for key in ("pck8", "topk_pck8", "position_error_m"):
    assert ci["lo"][key] <= p[key] <= ci["hi"][key], (key, p[key], ci)
assert p["k"] == 3 and 0 <= p["strongest_is_nearest"] <= 1, p
assert g["mean_subgoal"]["position_error_m"] > 0, g
# The nearest-object-centroid baseline from the held-out frames rendered again: every contact row.
assert p["object_rows"] == p["rows"] > 0 and 0 <= p["object_pck8"] <= 1, p
assert ci["lo"]["object_pck8"] <= p["object_pck8"] <= ci["hi"]["object_pck8"], ci
assert len(j["overlays"]) > 0, j
' "$tmp/eval.json" && [[ -s "$tmp/viz/game_0.png" ]] && ok "affordance eval reports PCK and writes overlays" || bad "affordance eval"
"$g2p" pretrain --features "$tmp/rec" --out "$tmp/x.safetensors" >"$tmp/err.txt" 2>&1
[[ $? -ne 0 ]] && grep -q "index.json" "$tmp/err.txt" && ok "pretrain on a folder that is no cache names index.json" || bad "no cache"
"$g2p" render "$rec0" --out "$rec0" >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "is also an input" "$tmp/err.txt" && [[ "$(md5sum <"$rec0")" == "$sum_before" ]] \
  && ok "render --out onto its recording is refused" || { bad "render over input"; cat "$tmp/err.txt"; }
mkdir -p "$tmp/pd" && /usr/bin/python3 -c 'import numpy as np, sys; np.save(sys.argv[1], np.load(sys.argv[2])[:2])' \
  "$tmp/pd/heatmap.npy" "$tmp/elsewhere.npy" 2>/dev/null
"$g2p" affordance predict --checkpoint "$tmp/ck.safetensors" --features-npy "$tmp/pd/heatmap.npy" --out "$tmp/pd" >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "is also an input" "$tmp/err.txt" \
  && ok "affordance predict onto an input named like its output is refused" || { bad "predict over input"; cat "$tmp/err.txt"; }
# The prior alone, through the registry (experiments/configs/prior_smoke.ini): play → extract →
# features with and without DR → both pre-trainings → demos of six tasks → the prior stage.
"$g2p" run "$src/experiments/configs/prior_smoke.ini" --store "$tmp/runs" >"$tmp/rep.txt" 2>/dev/null \
  && grep -q "^| image centre |" "$tmp/rep.txt" && ls "$tmp/runs/stages/prior"/*/overlays/tasks_*.png >/dev/null 2>&1 \
  && ok "the prior experiment runs the chain end to end (smoke profile)" || bad "prior smoke"
/usr/bin/python3 -c '
import json, sys
p = json.load(open(sys.argv[1]))["prior"]
assert p["status"] == "done", p
r = p["result"]["rows"]
o = r["object centroid"]  # the demos and recordings carry object centroids: the row must be there
assert set(o) == {"game_pck2", "game_pck4", "game_pck8", "tasks_pck2", "tasks_pck4", "tasks_pck8"}, o
assert all(0 <= v <= 1 for v in o.values()) and o["tasks_pck8"] >= o["tasks_pck2"], o
assert "subgoal_position_error_m" in r["pre-trained, DR"] and "k" not in r["image centre"], r
assert p["result"]["order"][:3] == ["pre-trained, DR", "pre-trained, no DR", "random init"], p["result"]["order"]
' "$tmp/runs/prior_smoke/experiment.json" && grep -Eq "^\| object centroid \| [0-9]" "$tmp/rep.txt" \
  && ok "the prior reports the object-centroid bound beside the image centre" || bad "prior object-centroid row"
/usr/bin/python3 -c '
import glob, json, sys
kinds = {}
for f in glob.glob(sys.argv[1] + "/stages/*/*/result.json"):
    j = json.load(open(f))
    kinds[j["stage"]] = kinds.get(j["stage"], 0) + 1
    assert j["seconds"] > 0 and j["cpu_s"] >= 0 and j["peak_rss_mb"] > 1, j
assert kinds == {"play": 1, "extract": 1, "features": 2, "pretrain": 2, "demos": 6, "prior": 1}, kinds
' "$tmp/runs" && ok "each stage records its wall time, CPU time and peak RSS" || bad "stage figures"
"$g2p" run "$src/experiments/configs/prior_smoke.ini" --store "$tmp/runs" >"$tmp/rep2.txt" 2>/dev/null \
  && grep -q "nothing to do: all 13 stages were already done" "$tmp/rep2.txt" && grep -q "^| image centre |" "$tmp/rep2.txt" \
  && ok "the prior experiment again resumes instead of redoing" || bad "prior resume"
# The data pipeline's cost at two amounts of play, each stage a child process with its own figures.
"$g2p" bench data --hours 0.01 0.02 --player-minutes 0.3 --pretrain-steps 2 --threads 1 --out "$tmp/bench_data" --json \
  >"$tmp/bench_data.json" 2>"$tmp/bench_data.err"
/usr/bin/python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert [r["hours"] for r in j["data"]] == [0.01, 0.02] and [r["players"] for r in j["data"]] == [2, 4], j
stages = {"play", "extract", "features", "pretrain"}
for r in j["data"]:
    assert set(r["stages"]) == stages, r
    for s in r["stages"].values():
        assert s["seconds"] > 0 and s["cpu_seconds"] > 0 and s["peak_rss_bytes"] > 10**6 and s["output_bytes"] > 0, r
f = j["data"]
assert f[1]["stages"]["play"]["output_bytes"] > 1.5 * f[0]["stages"]["play"]["output_bytes"], "twice the play, twice the recordings"
assert set(j["scaling"]) == stages, j["scaling"]
' "$tmp/bench_data.json" && [[ ! -e "$tmp/bench_data" ]] \
  && ok "bench data measures each stage at two amounts of play and removes its data" || { bad "bench data"; cat "$tmp/bench_data.err"; }
finish
