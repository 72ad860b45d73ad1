# The small experiment the registry tests run (one task, two methods, seconds per stage), and the
# metrics its cells hold. Sourced after lib.sh.

# small_experiment FILE ACT_STEPS: writes the experiment, ACT trained for ACT_STEPS steps.
small_experiment() {
  cat >"$1" <<INI
[experiment]
tasks = bowl_on_plate
learners = act
methods = target_only, ours
demos = 2
seeds = 0
rollouts = 3
table = 3
[pretrain]
players = 2
minutes = 0.5
stride = 4
dr = 0
steps = 20
batch = 8
[demos]
num = 3
[act]
steps = $2
batch = 8
save_every = 5
INI
}

# metrics STORE: every cell's metrics (not the timings, which differ run to run), one line per cell.
metrics() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys, pathlib
for p in sorted(pathlib.Path(sys.argv[1]).glob("small/cells/**/result.json")):
    r = json.load(open(p))
    print(r["path"], r["status"], json.dumps(r.get("metrics"), sort_keys=True), r["config_hash"])
PY
}
