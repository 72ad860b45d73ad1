# The experiment registry as a user drives it: g2p run on a small experiment, a rerun that does
# nothing, new seeds that run only what is new, a failing grid cell that leaves the rest complete
# and shows in the report, and kill -9 at five random moments followed by reruns ending in the
# same results as an uninterrupted run, no stage completing twice, no half-written stage left.
set -u
g2p="$1"
source "$(dirname "$0")/lib.sh"
mkdir -p "$tmp/ablations"
printf '[learner]\nchunk = 0\n' >"$tmp/ablations/broken.ini"
source "$(dirname "$0")/small_experiment.sh"
small_experiment "$tmp/small.ini" 30

"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" >"$tmp/a.txt" 2>&1 \
  && grep -q "| Target-Only |" "$tmp/a.txt" && [ -f "$tmp/a/small/report/report.html" ] \
  && ok "g2p run writes the store and the report" || { bad "g2p run"; cat "$tmp/a.txt"; }
# Every rollout's ending is in the report, one row per cell's entry, adding up to its rollouts.
/usr/bin/python3 - "$tmp/a/small/report/report.md" <<'PY' && ok "the report shows how the rollouts ended" \
  || { bad "endings table"; cat "$tmp/a/small/report/report.md"; }
import sys
text = open(sys.argv[1]).read()
assert "## How the rollouts ended" in text, text
rows = [l for l in text.split("## How the rollouts ended")[1].split("\n## ")[0].splitlines() if l.startswith("| act |")]
assert rows, text
for r in rows:
    cells = [c.strip() for c in r.strip("|").split("|")]
    assert abs(sum(float(c) for c in cells[4:8]) - 100.0) < 0.2, r
PY
# Where the hand first closed: a row per entry over its rollouts, led by the 2 scripted demos it
# trained on (the first 2 of the task's 3), every one of which closes on the bowl.
/usr/bin/python3 - "$tmp/a/small/report/report.md" <<'PY' && ok "the report shows where the hand first closes, beside the demos" \
  || { bad "first-close table"; cat "$tmp/a/small/report/report.md"; }
import sys
text = open(sys.argv[1]).read()
assert "## Where the hand first closes" in text, text
rows = [[c.strip() for c in l.strip("|").split("|")] for l in text.split("## Where the hand first closes")[1].splitlines()
        if l.startswith("| ") and "bowl_on_plate" in l]
assert rows[0][2] == "the scripted demos" and sorted(r[2] for r in rows[1:]) == ["Ours", "Target-Only"], rows
assert rows[0][1] == "2" and rows[0][4] == "2/2", rows[0]
assert all(r[4].endswith("/3") for r in rows[1:]), rows
PY
# A damaged cell result is refused by the report naming the file and what is wrong, on a copy of
# the store: a truncated file, a rollout without its success, a first close without its hand.
cp -r "$tmp/a" "$tmp/damaged"
cell=$(find "$tmp/damaged/small/cells" -name result.json | sort | head -1)
/usr/bin/python3 - "$g2p" "$tmp/damaged/small" "$cell" <<'PY' && ok "the report refuses a damaged cell result, naming the file and the field" \
  || bad "report on damaged results"
import json, shutil, subprocess, sys
g2p, experiment, cell = sys.argv[1:]
good = open(cell).read()
def refused(text, expected):
    open(cell, "w").write(text)
    r = subprocess.run([g2p, "report", experiment, "--format", "md"], capture_output=True, text=True)
    assert r.returncode != 0 and cell in r.stderr and expected in r.stderr, (expected, r.returncode, r.stderr)
refused(good[: len(good) // 2], "not JSON (truncated?)")
j = json.loads(good)
del j["metrics"]["per_rollout"][0]["success"]
refused(json.dumps(j), "metrics.per_rollout holds")
j = json.loads(good)
close = next(p for p in j["metrics"]["per_rollout"] if p.get("first_close"))
del close["first_close"]["hand"]
refused(json.dumps(j), "close event field 'hand' is missing, expected 3 numbers")
open(cell, "w").write(good)
assert subprocess.run([g2p, "report", experiment, "--format", "md"], capture_output=True).returncode == 0
PY
# Publishing: scripts/publish_results.sh writes a results folder from the store, its report what
# `g2p report` generates, run.txt naming the experiment's config hash and the binary's commit.
src=$(cd "$(dirname "$0")/../.." && pwd)
G2P="$g2p" OUT="$tmp/published" "$src/scripts/publish_results.sh" "$tmp/a" small "$tmp/small.ini" >/dev/null 2>&1
"$g2p" report "$tmp/a/small" --format md >"$tmp/report_again.md" 2>/dev/null
hash=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['config_hash'])" "$tmp/a/small/experiment.json")
cmp -s "$tmp/published/report.md" "$tmp/report_again.md" && [ -s "$tmp/published/report.csv" ] \
  && grep -q "config hash: $hash" "$tmp/published/run.txt" && grep -q "^binary: g2p at " "$tmp/published/run.txt" \
  && cmp -s "$tmp/published/experiment.ini" "$tmp/small.ini" \
  && ok "publish_results.sh writes the report g2p report generates, with the config hash and commit" \
  || { bad "publish_results"; ls "$tmp/published"; cat "$tmp/published/run.txt"; }
# Below the paper's protocol (1 seed, 3 rollouts, 30 steps): the title and every verdict say so.
head -1 "$tmp/a/small/report/report.md" | grep -q "below the paper's protocol: 1 seed of 3, 3 rollouts of 50, act trained 30 steps of its default 2000" \
  && ! grep -E "^\| act \|.*\| (reproduced|not reproduced|inconclusive) \|$" "$tmp/a/small/report/report.md" | grep -q . \
  && grep -q "(below protocol) |" "$tmp/a/small/report/report.md" \
  && ok "a report below the protocol says so in its title and its verdicts" || { bad "protocol scale"; head -3 "$tmp/a/small/report/report.md"; }
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" 2>/dev/null | grep -q "nothing to do" \
  && ok "a rerun does nothing and says so" || bad "rerun"
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --dry-run --set seeds=0,1 | grep -q "train     4 stages: 2 done, 2 to run" \
  && ok "--dry-run shows what is done and what the new seed adds" || bad "dry run"
"$g2p" run "$tmp/small.ini" --jobs 2 --threads 1 --store "$tmp/a" --dry-run \
  | grep -q "note: --jobs 2 with 1 core (--threads, shared by all jobs): 1 stage at a time" \
  && ok "--jobs beyond the cores of --threads says how many stages run at once" || bad "--jobs beyond --threads"
first=$(/usr/bin/python3 -c "import json; print(json.load(open('$tmp/a/small/experiment.json'))['config_hash'])")
mkdir -p "$tmp/a/small/slurm" && touch "$tmp/a/small/slurm/submissions.jsonl"  # records of every configuration
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --set seeds=0,1 2>"$tmp/s.err" | grep -q "4 stages ran" \
  && ok "--set seeds=0,1 runs only the new seed's train and eval stages" || bad "new seeds"
# The view of the first configuration is kept beside the new one, its cells and links intact;
# the Slurm records stay with the name.
grep -q "small: the store's view of another configuration is kept: g2p report $tmp/a/small@$first" "$tmp/s.err" \
  && grep -q "\"config_hash\": \"$first\"" "$tmp/a/small@$first/experiment.json" \
  && [ -f "$tmp/a/small@$first/cells/bowl_on_plate/act/ours/n2/seed0/eval/result.json" ] \
  && [ ! -e "$tmp/a/small@$first/cells/bowl_on_plate/act/ours/n2/seed1" ] \
  && [ -f "$tmp/a/small/slurm/submissions.jsonl" ] && [ ! -e "$tmp/a/small@$first/slurm" ] \
  && "$g2p" runs ls --store "$tmp/a" | grep -q "^small@$first .* 2/2 " \
  && "$g2p" report "$tmp/a/small@$first" | grep -q "| Target-Only |" \
  && ok "a run of another configuration keeps the earlier view as NAME@ITS_HASH" \
  || { bad "earlier view not kept"; cat "$tmp/s.err"; ls "$tmp/a"; }
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --set ablations=broken >"$tmp/f.txt" 2>&1
status=$?
[ "$status" = 1 ] && grep -q "broken/n2/seed0: failed: act key 'chunk' must be positive" "$tmp/f.txt" \
  && grep -q "act key 'chunk' must be positive" "$tmp/a/small/report/report.html" \
  && [ "$(grep -c ' done ' <("$g2p" runs show small --store "$tmp/a"))" = 2 ] \
  && ok "a failing cell exits 1, its error is in the report, the other cells are complete" \
  || { bad "failure injection (exit $status)"; cat "$tmp/f.txt"; }

# Collected mid-run (a copy of the store, so the runs below see the original), cells not run yet
# are listed as pending, without an empty error after them.
cp -r "$tmp/a" "$tmp/pending"
"$g2p" run "$tmp/small.ini" --store "$tmp/pending" --set seeds=0,1,2 --collect >"$tmp/p.txt" 2>&1
grep -qx -- "- bowl_on_plate/act/ours/n2/seed2: pending" "$tmp/pending/small/report/report.md" \
  && grep -q "4/6 cells finished" "$tmp/pending/small/report/report.md" \
  && ok "--collect mid-run reports the finished cells and lists the others as pending" \
  || { bad "collect with pending cells"; cat "$tmp/p.txt"; cat "$tmp/pending/small/report/report.md"; }

# An inference-time key (how a trained policy acts) re-runs the evaluations, not the trainings.
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --dry-run --set act.n_action_steps=5 >"$tmp/inf.txt" 2>&1
grep -q "train     2 stages: 2 done, 0 to run" "$tmp/inf.txt" && grep -q "eval      2 stages: 0 done, 2 to run" "$tmp/inf.txt" \
  && ok "an inference-time key shares the trainings and re-runs only the evaluations" \
  || { bad "inference-time key plan"; cat "$tmp/inf.txt"; }

# Lockstep rollouts are new evaluations of the same trainings (batched products round differently);
# rollout_batch = 1, the default, keeps the evaluations' hashes; 0 is refused naming the key.
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --dry-run --set rollout_batch=4 >"$tmp/rb.txt" 2>&1
grep -q "train     2 stages: 2 done, 0 to run" "$tmp/rb.txt" && grep -q "eval      2 stages: 0 done, 2 to run" "$tmp/rb.txt" \
  && "$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --dry-run --set rollout_batch=1 2>&1 | grep -q "eval      2 stages: 2 done" \
  && "$g2p" run "$tmp/small.ini" --store "$tmp/a" --dry-run --set rollout_batch=0 2>&1 | grep -q "rollout_batch must be positive" \
  && ok "rollout_batch re-runs only the evaluations; 1 keeps their hashes; 0 is refused" \
  || { bad "rollout_batch plan"; cat "$tmp/rb.txt"; }

# A multi-task experiment trains one model per method on both tasks' demos and evaluates it on each.
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/a" --dry-run --set tasks=bowl_on_plate,cheese_in_bowl \
  --set multitask=true >"$tmp/mt.txt" 2>&1
grep -q "train     2 stages" "$tmp/mt.txt" && grep -q "eval      4 stages" "$tmp/mt.txt" && grep -q "demos     2 stages" "$tmp/mt.txt" \
  && ok "multitask = true shares one training per method across the tasks and evaluates it on each" \
  || { bad "multitask plan"; cat "$tmp/mt.txt"; }

# Interrupted five times, then completed: the same results as the uninterrupted store.
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/ref" >/dev/null 2>&1
for i in 1 2 3 4 5; do
  "$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/b" >/dev/null 2>&1 &
  pid=$!
  sleep "$(/usr/bin/python3 -c "import random; random.seed($i); print(round(random.uniform(0.3, 4.0), 2))")"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
done
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/b" >/dev/null 2>&1
[ "$(metrics "$tmp/b")" = "$(metrics "$tmp/ref")" ] && [ -n "$(metrics "$tmp/ref")" ] \
  && ok "after five kill -9 and a rerun the results equal an uninterrupted run's" \
  || { bad "interrupted results differ"; diff <(metrics "$tmp/b") <(metrics "$tmp/ref"); }
dupes=$(/usr/bin/python3 -c "
import json, collections
c = collections.Counter(json.loads(l)['hash'] for l in open('$tmp/b/journal.jsonl'))
print(sum(1 for v in c.values() if v > 1))")
[ "$dupes" = 0 ] && ok "no stage completed twice" || bad "$dupes stages completed twice"
[ -z "$(find "$tmp/b/stages" -name '*.partial')" ] && ok "no half-written stage directory remains" \
  || bad "partial directories left: $(find "$tmp/b/stages" -name '*.partial')"
# A damaged stage record is never read as finished: a truncated result.json, or one deleted by
# hand, sets the stage aside (kept as .damaged) and redoes it, ending with the same results;
# a truncated cell result makes the report refuse, naming the file.
cp -r "$tmp/b" "$tmp/d"
evals=("$tmp"/d/stages/eval/*/result.json)
head -c 40 "${evals[0]}" >"$tmp/trunc" && mv "$tmp/trunc" "${evals[0]}"
rm "${evals[1]}"
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/d" >"$tmp/d.txt" 2>&1
[ "$(metrics "$tmp/d")" = "$(metrics "$tmp/ref")" ] && grep -q "result.json: not a JSON object (truncated or overwritten?): redoing the stage" "$tmp/d.txt"   && grep -q "result.json: missing (the stage's folder is there, its result is not): redoing the stage" "$tmp/d.txt"   && [ "$(find "$tmp/d/stages/eval" -maxdepth 1 -name '*.damaged' | wc -l)" = 2 ]   && ok "a truncated or deleted stage result is set aside and the stage redone, to the same results"   || { bad "damaged stage results"; cat "$tmp/d.txt"; }
cell=$(find "$tmp/d/small/cells" -path '*seed0/result.json' | head -1)
head -c 60 "$cell" >"$tmp/trunc" && mv "$tmp/trunc" "$cell"
"$g2p" report "$tmp/d/small" >"$tmp/dr.txt" 2>&1
[ $? -ne 0 ] && grep -q "$cell: the cell is done in experiment.json but its result is not JSON" "$tmp/dr.txt"   && ok "g2p report refuses a truncated cell result, naming it" || { bad "report over a damaged cell"; cat "$tmp/dr.txt"; }
# The HTML page as a browser renders it: its tables are in the rendered document.
if command -v chromium >/dev/null; then
  tables=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --dump-dom \
    "file://$tmp/a/small/report/report.html" 2>/dev/null | grep -c "<table")
  [ "${tables:-0}" -ge 2 ] && ok "the report's HTML renders in headless Chromium with its $tables tables" \
    || bad "headless Chromium rendered ${tables:-0} tables"
else
  skip "chromium is not installed (scripts/setup.sh --reference installs it)"
fi
# Table V: an analysis-only experiment reports label quality and diversity beside the paper's.
printf '[experiment]\ntasks = bowl_on_plate\nmethods =\nanalyze = true\ntable = 5\n[pretrain]\nplayers = 2\nminutes = 0.5\n[demos]\nnum = 3\n' >"$tmp/t5.ini"
"$g2p" run "$tmp/t5.ini" --store "$tmp/a" 2>/dev/null | grep -q "| hand coverage (%) | [0-9.]* | 98.800 | 91.700 |" \
  && ok "an analyze stage puts Table V beside the paper's" || bad "Table V analysis"
# The learned backbone: pretrain.backbone re-makes the game features (play and labels are kept)
# and every learner observes through it; a learner section naming another backbone is refused.
"$g2p" run "$tmp/small.ini" --store "$tmp/a" --dry-run --set pretrain.backbone=learned >"$tmp/bb.txt" 2>&1
grep -Eq "features +1 stages: 0 done, 1 to run" "$tmp/bb.txt" && grep -Eq "extract +1 stages: 1 done, 0 to run" "$tmp/bb.txt" \
  && ok "pretrain.backbone=learned keeps the play and labels and re-makes the features on" \
  || bad "pretrain.backbone dry run: $(cat "$tmp/bb.txt")"
"$g2p" run "$tmp/small.ini" --store "$tmp/a" --dry-run --set pretrain.backbone=learned --set act.backbone=embedded 2>&1 \
  | grep -q "act.backbone = embedded differs from pretrain.backbone = learned" \
  && ok "a learner backbone other than pretrain.backbone is refused" || bad "backbone conflict message"
printf '[experiment]\nrolouts = 3\n' >"$tmp/typo.ini"
"$g2p" run "$tmp/typo.ini" --dry-run 2>&1 | grep -q "typo.ini:2: unknown key 'rolouts' in \[experiment\]; did you mean 'experiment.rollouts'" \
  && ok "an unknown key names the file, line and a suggestion" || bad "unknown key message"
# g2p runs rm removes one view under the store's lock; the kept views of the name's other
# configurations stay (named), and so do the stages and the name's Slurm records.
( exec 9>"$tmp/a/.lock"; flock 9; echo "$BASHPID" >&9; exec sleep 60 ) &  # the holder is the sleep
holder=$!
for _ in $(seq 100); do [ -s "$tmp/a/.lock" ] && break; sleep 0.1; done  # the PID is written once locked
"$g2p" runs rm small --store "$tmp/a" 2>&1 | grep -q "another g2p is writing it" && [ -f "$tmp/a/small/experiment.json" ] \
  && ok "g2p runs rm is refused while the store is locked" || bad "runs rm under a held lock"
kill "$holder"; wait "$holder" 2>/dev/null
"$g2p" runs rm small --store "$tmp/a" >"$tmp/rm.txt" 2>&1 \
  && grep -Eq "kept, each removed by its own g2p runs rm NAME@HASH:( small@[0-9a-f]+)* small@$first" "$tmp/rm.txt" \
  && ! "$g2p" runs ls --store "$tmp/a" | grep -q "^small " && "$g2p" runs ls --store "$tmp/a" | grep -q "^small@$first " \
  && [ -n "$(ls "$tmp/a/stages/train")" ] \
  && [ -f "$tmp/a/small/slurm/submissions.jsonl" ] && grep -q "the Slurm records of their submissions" "$tmp/rm.txt" \
  && ok "g2p runs rm NAME removes that view, names the kept ones and keeps their Slurm records" \
  || { bad "runs rm"; cat "$tmp/rm.txt"; }
finish
