#!/usr/bin/env bash
# The task replicas as a user drives them: `g2p demos` writes a file h5py reads in the
# robomimic layout; `g2p eval` scores scripted, zero and replayed policies, the same for any
# --threads; bad arguments are usage errors naming what exists.
# Usage: robot_test.sh PATH/TO/g2p SOURCE_DIR
set -u
g2p=$1
src=$2
source "$(dirname "$0")/lib.sh"
"$g2p" demos --task bowl_on_plate --num 4 --seed 3 --out "$tmp/demos.h5" >"$tmp/out.txt" 2>&1 && ok "demos exits 0" || bad "demos exits 0"
if /usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null; then
  /usr/bin/python3 "$src/tests/reference/check_demos.py" "$tmp/demos.h5" 4 && ok "h5py reads the robomimic layout" || bad "demos layout"
else
  skip "layout check: python3-h5py not installed"
fi
"$g2p" eval --task bowl_on_plate --policy "replay:$tmp/demos.h5" --rollouts 4 --json 2>/dev/null >"$tmp/replay.json"
/usr/bin/python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["success_rate"] == 1.0, j' "$tmp/replay.json" \
  && ok "replaying the demos reproduces their success" || bad "replay"
"$g2p" eval --task cheese_in_bowl --policy zero --rollouts 3 --json 2>/dev/null \
  | /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); assert j["success_rate"] == 0 and j["rollouts"] == 3, j' \
  && ok "a zero policy scores 0" || bad "zero policy"
# --record: every rollout into a demos file, in rollout order whatever thread finished first (a
# stale partial from a killed eval started over), successes and failures alike; replaying the
# recording ends each rollout as the recorded eval did.
echo "not hdf5" >"$tmp/rec.h5.partial"
"$g2p" --threads 2 eval --task cheese_in_bowl --rollouts 3 --seed 7 --record "$tmp/rec.h5" --json 2>/dev/null >"$tmp/rec.json"
"$g2p" --threads 2 eval --task cheese_in_bowl --policy zero --rollouts 2 --record "$tmp/made/rec0.h5" --json 2>/dev/null >"$tmp/rec0.json"
"$g2p" eval --task cheese_in_bowl --policy "replay:$tmp/rec.h5" --rollouts 3 --json 2>/dev/null >"$tmp/rerec.json"
/usr/bin/python3 - "$tmp" <<'PY' && ok "--record writes the rollouts as demos; replaying them ends them alike" || bad "--record"
import json, sys, h5py, numpy as np
tmp = sys.argv[1]
rec, zero, again = (json.load(open(f"{tmp}/{n}.json")) for n in ("rec", "rec0", "rerec"))
with h5py.File(f"{tmp}/rec.h5") as f:
    args = json.loads(f["data"].attrs["env_args"])
    assert args["task"] == "cheese_in_bowl" and args["recorded_policy"] == "scripted" and args["rollouts"] == 3, args
    assert [int(f[f"data/demo_{i}"].attrs["seed"]) for i in range(3)] == [7, 8, 9]
    assert "demo_3" not in f["data"]
    steps = [int(f[f"data/demo_{i}"].attrs["num_samples"]) for i in range(3)]
    assert steps == [r["steps"] for r in rec["per_rollout"]], (steps, rec["per_rollout"])
    assert all(f[f"data/demo_{i}/rewards"][-1] == 1 for i in range(3))
    assert f["data/demo_0/obs/agentview_rgb"].shape == (steps[0], 128, 128, 3)
with h5py.File(f"{tmp}/made/rec0.h5") as f:  # failures are kept: rewards never 1, the horizon's length
    assert all(f[f"data/demo_{i}/rewards"][()].max() == 0 for i in range(2))
    assert int(f["data/demo_0"].attrs["num_samples"]) == zero["horizon"]
strip = lambda j: [(r["seed"], r["success"], r["steps"], r["outcome"]) for r in j["per_rollout"]]
assert strip(again) == strip(rec), (strip(again), strip(rec))
PY
[[ ! -e "$tmp/rec.h5.partial" ]] && ok "a recording leaves no partial file" || bad "recording partial left"
# scripts/grasp_at_close.py reads a recording: the scripted grasps close on the cheese box, aligned
# with its short side, turn with it and close where it stands across that side (y: r near 1; along
# its long side, x, the operator's grasp point varies by millimetres); against itself as the memory, each grasp's
# nearest layout is its own (r 1); a policy that never closes is said so.
/usr/bin/python3 "$src/scripts/grasp_at_close.py" --quiet --memory "$tmp/rec.h5" "$tmp/rec.h5" "$tmp/made/rec0.h5" \
  >"$tmp/grasps.txt" 2>&1
grep -q "rec.h5: object 2, 3/3 demos closed, 3 succeeded; .*yaw error median [0-9]°" "$tmp/grasps.txt" \
  && grep -q "rec.h5: successes by yaw error: under 10° 3/3, 10-30° 0/0, 30° and more 0/0" "$tmp/grasps.txt" \
  && grep -q "rec.h5: turn against the object's yaw at the first step: r +\(0.9[0-9]\|1.00\) .*, slope +[01]\." "$tmp/grasps.txt" \
  && grep -q "rec.h5: turn against the turn of the nearest-layout demo of .*rec.h5: r +1.00" "$tmp/grasps.txt" \
  && grep -q "rec.h5: hand at the close against the object at the first step: x r .*; y r +\(0.9[0-9]\|1.00\) .*, slope +[01]\.[0-9]*, residual [0-9.]* mm$" "$tmp/grasps.txt" \
  && grep -q "rec0.h5: no demo closed the gripper" "$tmp/grasps.txt" \
  && ok "grasp_at_close.py tells where the hand closed" || { bad "grasp_at_close.py"; cat "$tmp/grasps.txt"; }
# `g2p analyze --first-close` against scripts/grasp_at_close.py, an oracle written apart from it:
# the same object, closes, slopes, correlations and spreads on the same files; and an eval's live
# events (its JSON's per_rollout first_close) are the ones its recording gives back, number for number.
"$g2p" analyze --first-close --json "$tmp/rec.h5" "$tmp/demos.h5" "$tmp/made/rec0.h5" >"$tmp/closes.json" 2>"$tmp/err.txt"
/usr/bin/python3 "$src/scripts/grasp_at_close.py" --quiet "$tmp/rec.h5" "$tmp/demos.h5" >"$tmp/oracle.txt" 2>&1
/usr/bin/python3 - "$tmp" <<'PY' && ok "analyze --first-close agrees with grasp_at_close.py; eval's live events are the recorded ones" \
  || { bad "analyze --first-close"; cat "$tmp/err.txt" "$tmp/oracle.txt"; }
import json, re, sys
tmp = sys.argv[1]
ours = {f["file"]: f for f in json.load(open(f"{tmp}/closes.json"))}
oracle = open(f"{tmp}/oracle.txt").read()
for name in ("rec.h5", "demos.h5"):
    f = ours[f"{tmp}/{name}"]
    head = re.search(rf"{re.escape(tmp)}/{name}: object (\d+), (\d+)/(\d+) demos closed", oracle)
    assert head and int(head[1]) == f["object"] and int(head[2]) == f["summary"]["closed"], (head, f["summary"])
    line = re.search(rf"{re.escape(tmp)}/{name}: hand at the close against the object at the first step: (.*)", oracle)[1]
    for axis, part in zip("xy", line.split("; ")):
        got = f["summary"][axis]
        residual = float(re.search(r"residual ([0-9.]+) mm", part)[1])
        assert abs(got["residual"] - residual) <= 0.051, (name, axis, got, part)
        if "undetermined" in part:
            assert got["r"] is None, (name, axis, got, part)
            continue
        r, slope = float(re.search(r"r ([-+][0-9.]+)", part)[1]), float(re.search(r"slope ([-+][0-9.]+)", part)[1])
        assert abs(got["r"] - r) <= 0.0051 and abs(got["slope"] - slope) <= 0.0051, (name, axis, got, part)
assert ours[f"{tmp}/made/rec0.h5"]["summary"]["closed"] == 0
live = [r["first_close"] for r in json.load(open(f"{tmp}/rec.json"))["per_rollout"]]
recorded = [d["first_close"] for d in ours[f"{tmp}/rec.h5"]["demos"]]
assert live == recorded and all(e is not None for e in live), (live, recorded)
assert all(r["first_close"] is None for r in json.load(open(f"{tmp}/rec0.json"))["per_rollout"])
PY
"$g2p" analyze --first-close --demos "$tmp/rec.h5" >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q -- "--first-close reads FILES" "$tmp/err.txt" && ok "analyze --first-close with --demos is a usage error" \
  || bad "analyze --first-close --demos"
"$g2p" analyze --first-close --object 9 "$tmp/rec.h5" >"$tmp/err.txt" 2>&1
[[ $? -ne 0 ]] && grep -q "rec.h5 demo_0: states of width .* hold no object 9" "$tmp/err.txt" \
  && ok "analyze --first-close names an object the states do not hold" || { bad "analyze --first-close --object 9"; cat "$tmp/err.txt"; }
"$g2p" eval --task cheese_in_bowl --policy zero --rollouts 2 --batch 2 --record "$tmp/recb.h5" >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q -- "--record" "$tmp/err.txt" && [[ ! -e "$tmp/recb.h5" ]] \
  && ok "--record with --batch is a usage error" || bad "--record --batch"
# Outcomes: the scripted demonstrator's rollouts hold the cheese and succeed; a zero policy
# grasps nothing; the counts add up to the rollouts and the text output lists them.
"$g2p" eval --task cheese_in_bowl --rollouts 3 --json 2>/dev/null >"$tmp/scripted.json"
"$g2p" eval --task cheese_in_bowl --policy zero --rollouts 2 --json 2>/dev/null >"$tmp/zero.json"
/usr/bin/python3 - "$tmp/scripted.json" "$tmp/zero.json" <<'PY' && ok "eval reports each rollout's outcome" || bad "outcomes"
import json, sys
s, z = (json.load(open(p)) for p in sys.argv[1:])
assert s["outcomes"] == {"success": 3, "held_target": 0, "held_other": 0, "no_grasp": 0}, s["outcomes"]
assert [r["outcome"] for r in z["per_rollout"]] == ["no_grasp"] * 2, z["per_rollout"]
assert sum(z["outcomes"].values()) == z["rollouts"], z
PY
"$g2p" eval --task cheese_in_bowl --policy zero --rollouts 2 2>/dev/null \
  | grep -qx "outcomes: success 0, held_target 0, held_other 0, no_grasp 2" \
  && ok "eval's summary line counts the outcomes" || bad "outcomes line"
"$g2p" --threads 1 eval --task bottle_on_cabinet --rollouts 4 --json 2>/dev/null >"$tmp/t1.json"
"$g2p" --threads 2 eval --task bottle_on_cabinet --rollouts 4 --json 2>/dev/null >"$tmp/t2.json"
cmp -s "$tmp/t1.json" "$tmp/t2.json" && grep -q '"mean_steps_to_success"' "$tmp/t1.json" \
  && ok "same seed, same outcome for any --threads" || bad "thread invariance"
"$g2p" eval --task bowl_on_plates --rollouts 1 >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q "bowl_on_plate" "$tmp/err.txt" && ok "an unknown task names the tasks" || bad "unknown task"
"$g2p" eval --task bowl_on_plate --policy "replay:$tmp/missing.h5" --rollouts 1 >"$tmp/err.txt" 2>&1
[[ $? -ne 0 ]] && grep -q "missing.h5" "$tmp/err.txt" && ok "a missing replay file is named" || bad "missing replay file"
"$g2p" eval --task bowl_on_plate --rollouts 1 --video "$tmp/videos" >/dev/null 2>&1 && [[ -s "$tmp/videos/bowl_on_plate_0.mp4" ]] \
  && ok "--video writes an mp4 per rollout" || bad "--video"
[[ "$(head -c 8 "$tmp/videos/bowl_on_plate_0.mp4" | tail -c 4)" == "ftyp" ]] && ok "the video is an MPEG-4 file" || bad "mp4 header"
# Images and videos are written by a module loaded on first use (experiments/media/files.h): the
# program links neither imgcodecs nor videoio, runs without the module, and names it when it is needed.
readelf -d "$g2p" | grep -qE "opencv_(imgcodecs|videoio)" && bad "g2p links imgcodecs or videoio" \
  || ok "g2p links neither imgcodecs nor videoio"
G2P_MEDIA_MODULE="$tmp/absent.so" "$g2p" eval --task bowl_on_plate --rollouts 1 >/dev/null 2>&1 \
  && ok "a command writing no picture runs without the media module" || bad "eval needs the media module"
G2P_MEDIA_MODULE="$tmp/absent.so" "$g2p" eval --task bowl_on_plate --rollouts 1 --video "$tmp/novideo" >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "cannot load libg2p_media.so" "$tmp/err.txt" && grep -q "absent.so" "$tmp/err.txt" \
  && ok "a missing media module is named with where it was looked for" || { bad "missing media module"; cat "$tmp/err.txt"; }
# Two demos files train one multi-task model, each demo under its own task's instruction.
"$g2p" demos --task cheese_in_bowl --num 2 --seed 4 --out "$tmp/cheese.h5" >/dev/null 2>&1
"$g2p" train --learner smolvla --demos "$tmp/demos.h5" "$tmp/cheese.h5" --out "$tmp/vla" --steps 2 \
  --set batch=4 --set width=32 --set layers=2 >"$tmp/mt.txt" 2>&1 \
  && grep -q "task = bowl_on_plate+cheese_in_bowl" "$tmp/vla/config.ini" && grep -q "vocabulary = .*cheese" "$tmp/vla/config.ini" \
  && "$g2p" eval --task cheese_in_bowl --policy "$tmp/vla" --rollouts 1 >/dev/null 2>&1 \
  && ok "train --demos A B trains one multi-task model that eval runs on either task" \
  || { bad "multi-task train"; cat "$tmp/mt.txt"; }
"$g2p" eval --task cheese_in_bowl --policy "$tmp/vla" --rollouts 1 --json --instruction "put the bowl on the plate" 2>/dev/null \
  | /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); assert j["instruction"] == "put the bowl on the plate", j' \
  && "$g2p" eval --task cheese_in_bowl --rollouts 1 --instruction "x" >"$tmp/err.txt" 2>&1; [[ $? -eq 2 ]] \
  && grep -q "instruction is for a learned policy" "$tmp/err.txt" \
  && ok "eval --instruction tells a learned policy another instruction (and is refused for a scripted one)" \
  || bad "eval --instruction"
# A trained policy's inference-time keys are set at evaluation; its training keys are not.
"$g2p" train --learner act --demos "$tmp/demos.h5" --out "$tmp/act" --steps 2 --set batch=4 >"$tmp/act.txt" 2>&1
# Two trainings that differ only in their seed hold the same keys; eval names each by its run,
# the one g2p train printed.
"$g2p" train --learner act --demos "$tmp/demos.h5" --out "$tmp/act_seed1" --steps 2 --set batch=4 --seed 1 \
  >"$tmp/act1.txt" 2>&1
"$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 1 --json >"$tmp/run0.json" 2>/dev/null
"$g2p" eval --task bowl_on_plate --policy "$tmp/act_seed1" --rollouts 1 --json >"$tmp/run1.json" 2>/dev/null
/usr/bin/python3 - "$tmp" <<'PY' && ok "eval names a policy by the training run that made it" || bad "eval's policy run"
import json, re, sys
tmp = sys.argv[1]
runs = [json.load(open(f"{tmp}/run{i}.json")) for i in (0, 1)]
printed = [re.search(r"\(run ([0-9a-f]{16})\)", open(f"{tmp}/{n}.txt").read()).group(1) for n in ("act", "act1")]
assert [r["policy_run"] for r in runs] == printed, (runs, printed)
assert printed[0] != printed[1] and runs[0]["config_hash"] != runs[1]["config_hash"], runs
PY
"$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 1 --set n_action_steps=1 >"$tmp/inf.txt" 2>&1 \
  && ok "eval --set changes a trained policy's inference-time key" || { bad "eval --set n_action_steps"; cat "$tmp/inf.txt"; }
"$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 1 --set chunk=5 >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "\-\-set: act key 'chunk' is fixed by training; an evaluation can set only n_action_steps" "$tmp/err.txt" \
  && ok "eval --set refuses a training key, naming those it can set" || { bad "eval --set chunk"; cat "$tmp/err.txt"; }
"$g2p" eval --task bowl_on_plate --rollouts 1 --set n_action_steps=1 >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "applies to a trained policy, not to 'scripted'" "$tmp/err.txt" \
  && ok "eval --set on a scripted policy is refused" || { bad "eval --set scripted"; cat "$tmp/err.txt"; }
# Rollouts in lockstep (--batch): a learner that acts one by one gives the same rollouts; Diffusion
# Policy's batched sampling runs; nonsense is refused.
per_rollout() { /usr/bin/python3 -c 'import json,sys; print(json.dumps(json.load(sys.stdin)["per_rollout"]))'; }
"$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 3 --json 2>/dev/null | per_rollout >"$tmp/one.json"
"$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 3 --batch 2 --json 2>/dev/null | per_rollout >"$tmp/two.json"
[[ -s "$tmp/one.json" ]] && cmp -s "$tmp/one.json" "$tmp/two.json" \
  && ok "eval --batch 2 (ACT, acting one by one) gives the rollouts of --batch 1" || { bad "eval --batch"; cat "$tmp/one.json" "$tmp/two.json"; }
"$g2p" train --learner diffusion --demos "$tmp/demos.h5" --out "$tmp/dp" --steps 2 --set batch=4 --set down_dims=16,32 \
  --set warmup=1 >/dev/null 2>&1
"$g2p" eval --task bowl_on_plate --policy "$tmp/dp" --rollouts 3 --json >"$tmp/dp1.json" 2>/dev/null
"$g2p" eval --task bowl_on_plate --policy "$tmp/dp" --rollouts 3 --batch 3 --json >"$tmp/dp3.json" 2>/dev/null
/usr/bin/python3 - "$tmp/dp1.json" "$tmp/dp3.json" <<'PY' \
  && ok "eval --batch 3 samples a Diffusion Policy's sequences together: the same rollouts, its own config hash" \
  || bad "diffusion eval --batch"
import json, sys
one, three = (json.load(open(f)) for f in sys.argv[1:])
# The same rollouts: outcomes and steps alike, the hand's first close at the same step and place
# to a micrometre (batched products round differently in the last digits).
closes = [(a.pop("first_close"), b.pop("first_close")) for a, b in zip(one["per_rollout"], three["per_rollout"])]
assert len(three["per_rollout"]) == 3 and one["per_rollout"] == three["per_rollout"], (one, three)
for a, b in closes:
    assert (a is None) == (b is None), closes
    if a:
        assert a["step"] == b["step"] and max(abs(x - y) for x, y in zip(a["hand"], b["hand"])) < 1e-6, closes
assert one["config_hash"] != three["config_hash"], "batched rollouts round differently: another hash"
PY
"$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 2 --batch 0 >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q "\-\-batch must be positive" "$tmp/err.txt" \
  && "$g2p" eval --task bowl_on_plate --policy "$tmp/act" --rollouts 1 --batch 2 --video "$tmp/v2" >"$tmp/err.txt" 2>&1; [[ $? -eq 2 ]] \
  && grep -q "drop --batch" "$tmp/err.txt" && ok "eval refuses --batch 0 and --batch with --video" || { bad "eval --batch refusals"; cat "$tmp/err.txt"; }

# A demos cache from the demos' start (--lookback), and scripts/feature_probe.py on it: one
# unturned first frame per demo, every pooling and the constant reported.
"$g2p" demos --task cheese_in_bowl --num 6 --seed 10 --out "$tmp/cheese6.h5" >/dev/null 2>&1
"$g2p" features --demos "$tmp/cheese6.h5" --lookback 200 --out "$tmp/fc200" >/dev/null 2>&1 \
  && "$g2p" features --demos "$tmp/cheese6.h5" --out "$tmp/fc30" >/dev/null 2>&1 \
  && "$g2p" features --demos "$tmp/cheese6.h5" --lookback 5 --out "$tmp/fc5" >/dev/null 2>&1 \
  && /usr/bin/python3 - "$tmp/fc200" "$tmp/fc30" "$tmp/fc5" <<'PY' && ok "features --lookback sets how far before each grasp a demo is cached" || bad "features --lookback"
import sys, numpy as np
t200, t30, t5 = (np.load(f"{d}/targets_00000.npy") for d in sys.argv[1:])
for e in np.unique(t200[:, 13]):
    assert t200[t200[:, 13] == e, 14].min() == 0, e  # from the demo's start
    f5 = t5[t5[:, 13] == e, 14]
    assert f5.min() > 0 and f5.max() - f5.min() <= 5, (e, f5)  # only the last 5 steps before the grasp
assert len(t5) < len(t30) <= len(t200)
PY
"$g2p" features --demos "$tmp/cheese6.h5" --lookback -1 --out "$tmp/fcbad" >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q -- "--lookback must be" "$tmp/err.txt" && ok "a negative --lookback is a usage error" || bad "--lookback -1"
/usr/bin/python3 "$src/scripts/feature_probe.py" "$tmp/fc200" "$tmp/cheese6.h5" --folds 3 >"$tmp/probe.txt" 2>&1 \
  && grep -q "object 2, 6 frames of 6 demos, 3-fold by demo, yaw symmetry 2, each demo's first frame" "$tmp/probe.txt" \
  && [ "$(grep -c "yaw error median" "$tmp/probe.txt")" = 5 ] \
  && ok "feature_probe.py probes a demos cache" || { bad "feature_probe.py"; cat "$tmp/probe.txt"; }
# g2p probe, the same probe in the program (its arithmetic is tests/experiments/feature_probe_test.cc's):
# the same object, frames and demos as the script on the same cache, every pooling and the constant.
"$g2p" probe "$tmp/fc200" "$tmp/cheese6.h5" --folds 3 >"$tmp/gprobe.txt" 2>&1 \
  && grep -q "object 2, 6 frames of 6 demos, 3-fold by demo, yaw symmetry 2, each demo's first frame" "$tmp/gprobe.txt" \
  && [ "$(grep -c "yaw error median" "$tmp/gprobe.txt")" = 5 ] \
  && "$g2p" probe "$tmp/fc200" "$tmp/cheese6.h5" --folds 3 --target position --json 2>/dev/null \
     | /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); assert j["unit"] == "mm" and len(j["lines"]) == 5 and j["lines"][-1]["pooling"] == "constant", j' \
  && ok "g2p probe probes a demos cache as the script does" || { bad "g2p probe"; cat "$tmp/gprobe.txt"; }
"$g2p" probe "$tmp/fc200" "$tmp/cheese6.h5" --target colour >"$tmp/err.txt" 2>&1
[[ $? -eq 2 ]] && grep -q -- "--target must be yaw or position" "$tmp/err.txt" \
  && "$g2p" probe "$tmp/fc200" "$tmp/demos.h5" --folds 3 >"$tmp/err.txt" 2>&1; [[ $? -ne 0 ]] \
  && grep -q "is not in .*demos.h5" "$tmp/err.txt" && ok "g2p probe refuses an unknown target and another file's demos" \
  || { bad "g2p probe refusals"; cat "$tmp/err.txt"; }
# Its arithmetic, on a synthetic cache whose features hold (cos 2θ, sin 2θ) of the object and its
# place on the table: a few degrees and millimetres off; on features of noise it does no better
# than the constant.
/usr/bin/python3 - "$src/scripts/feature_probe.py" "$tmp/synthetic" <<'PY' && ok "feature_probe.py reads the yaw and the place where the features hold them, and only there" || bad "feature_probe.py synthetic"
import json, os, re, subprocess, sys
import h5py, numpy as np
script, root = sys.argv[1:]
rng = np.random.default_rng(0)
n = 30
theta = np.radians(rng.uniform(45, 135, n))
place = np.c_[rng.uniform(0.45, 0.55, n), rng.uniform(-0.05, 0.05, n)]
def make(name, informative, target="yaw"):
    d = os.path.join(root, name); os.makedirs(d, exist_ok=True)
    with h5py.File(os.path.join(d, "fake.h5"), "w") as f:
        for i in range(n):
            g = f.create_group(f"data/demo_{i}")
            q = [np.cos(theta[i] / 2 - np.pi / 4), 0, 0, np.sin(theta[i] / 2 - np.pi / 4)]  # y axis at θ
            g["states"] = np.tile(np.r_[np.zeros(8), place[i], 0.1, q], (4, 1))
            g["actions"] = np.zeros((4, 7)); g["rewards"] = np.zeros(4)
            g["obs/ee_pos"] = np.zeros((4, 3)); g["obs/ee_ori"] = np.tile([np.pi, 0, 0], (4, 1))
    f = rng.normal(0, 1, (n, 4, 16, 16)).astype(np.float32)
    if informative:
        f[:, 0] += 3 * np.cos(2 * theta)[:, None, None]; f[:, 1] += 3 * np.sin(2 * theta)[:, None, None]
        f[:, 2] += 60 * (place[:, 0] - 0.5)[:, None, None]; f[:, 3] += 60 * place[:, 1][:, None, None]
    t = np.zeros((n, 16), np.float32); t[:, 13] = np.arange(n)
    np.save(os.path.join(d, "features_00000.npy"), f); np.save(os.path.join(d, "targets_00000.npy"), t)
    json.dump({"backbone": "synthetic", "settings": {"kind": "demos"},
               "episodes": [f"fake.h5/demo_{i}" for i in range(n)],
               "shards": [{"features": "features_00000.npy", "targets": "targets_00000.npy"}]},
              open(os.path.join(d, "index.json"), "w"))
    out = subprocess.run([sys.executable, script, d, os.path.join(d, "fake.h5"), "--object", "0", "--target", target],
                         capture_output=True, text=True, check=True).stdout
    what = "yaw" if target == "yaw" else "position"
    return {m[0].strip(): float(m[1]) for m in re.findall(rf"  (\S+(?: \S+)?) +\d+ dims: {what} error median +([\d.]+)", out)}, out
good, out = make("informative", True)
assert good["mean"] < 5 and good["constant"] > 10, out
noise, out = make("noise", False)
assert min(noise["mean"], noise["grid 4x4"]) > 0.6 * noise["constant"], out
good, out = make("informative_place", True, "position")
assert good["mean"] < 5 and good["constant"] > 15, out  # mm
noise, out = make("noise_place", False, "position")
assert min(noise["mean"], noise["grid 4x4"]) > 0.6 * noise["constant"], out
PY
finish
