# The registry's Slurm backend against a real Slurm: a single-node cluster started here (munged,
# slurmctld, slurmd; no cgroups, proctrack/linuxproc, 2 CPUs), a small experiment run through
# `g2p run --backend slurm` and compared with the same experiment run by the local backend; then
# one array task cancelled mid-run, a re-submission that submits only what is missing, and the
# store completing. Also, without Slurm: a stage process that gets SIGTERM leaves its stage
# incomplete with no temporary directory. Stops every daemon it started.
set -u
g2p="$1"
source "$(dirname "$0")/lib.sh"
source "$(dirname "$0")/small_experiment.sh"
small_experiment "$tmp/small.ini" 60
# Every stage's result.json values but its timings and the training config's hash, which holds
# the pre-training checkpoint's path (so the store's).
stage_results() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys, pathlib
for p in sorted(pathlib.Path(sys.argv[1]).glob("stages/*/*/result.json")):
    r = json.load(open(p))
    res = {k: v for k, v in r["result"].items() if k not in ("seconds", "samples_per_s", "policy_config_hash")}
    print(p.parent.parent.name, p.parent.name, json.dumps(res, sort_keys=True))
PY
}
now() { date +%s.%N; }

# ---- SIGTERM, without Slurm: a stage interrupted as Slurm's time-limit warning or scancel does ----
# Ten minutes of play: seconds of work, so the signal comes mid-stage.
long=(--set pretrain.minutes=10)
play=$("$g2p" run "$tmp/small.ini" "${long[@]}" --store "$tmp/sig" --backend slurm --dry-run | grep -o 'play/[0-9a-f]*' | head -1)
SLURM_CPUS_PER_TASK=1 "$g2p" run "$tmp/small.ini" "${long[@]}" --store "$tmp/sig" --stage "$play" 2>"$tmp/sig.txt" &
pid=$!
for _ in $(seq 100); do [ -d "$tmp/sig/stages/$play.partial" ] && break; sleep 0.05; done
sleep 0.5
kill -TERM "$pid"
wait "$pid"
status=$?
[ "$status" = 143 ] && [ ! -e "$tmp/sig/stages/$play" ] && [ -z "$(find "$tmp/sig/stages" -name '*.partial*')" ] \
  && grep -q "terminated by signal 15; left incomplete (its temporary directory removed)" "$tmp/sig.txt" \
  && ok "SIGTERM leaves a stage incomplete, its temporary directory removed, exit 143" \
  || { bad "SIGTERM handling (exit $status)"; cat "$tmp/sig.txt"; find "$tmp/sig"; }
grep -q "on 1 threads" "$tmp/sig.txt" && ok "a stage process takes its threads from SLURM_CPUS_PER_TASK" \
  || bad "SLURM_CPUS_PER_TASK: $(head -2 "$tmp/sig.txt")"
"$g2p" run "$tmp/small.ini" --store "$tmp/sig" --stage play/0000000000000000 2>&1 \
  | grep -q "small.ini: its plan has no stage 'play/0000000000000000'" \
  && ok "an unknown --stage names the experiment and what was expected" || bad "unknown stage message"

mkdir -p "$tmp/bad/small/slurm"
printf '{"job": "7", "stages": ["play/00"]}\n{"job": 8}\n' >"$tmp/bad/small/slurm/submissions.jsonl"
"$g2p" run "$tmp/small.ini" --store "$tmp/bad" --status 2>&1 \
  | grep -q "bad/small/slurm/submissions.jsonl:2: not a submission record (expected {\"job\": …, \"stages\": \[…\]})" \
  && ok "a damaged submission record is an error naming the file, the line and what was expected" \
  || bad "bad submissions.jsonl: $("$g2p" run "$tmp/small.ini" --store "$tmp/bad" --status 2>&1)"

# ---- A real single-node Slurm ----
if [ "$(id -u)" != 0 ]; then
  skip "Slurm: the daemons need root (run the suite as root)"
  finish
fi
for d in munged slurmctld slurmd sbatch; do
  command -v "$d" >/dev/null || [ -x "/usr/sbin/$d" ] || { skip "Slurm: $d is not installed (scripts/setup.sh --cluster installs it)"; finish; }
done
PATH="$PATH:/usr/sbin"
cluster="$tmp/cluster"
mkdir -p "$cluster"/{munge,state,spool,log}
stop_daemons() {
  scancel --full --quiet --user "$(id -un)" 2>/dev/null  # no task outlives the cluster
  for _ in $(seq 30); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.5; done
  for p in slurmd slurmctld; do [ -f "$cluster/$p.pid" ] && kill "$(cat "$cluster/$p.pid")" 2>/dev/null; done
  [ -f "$cluster/munge/pid" ] && kill "$(cat "$cluster/munge/pid")" 2>/dev/null
  sleep 1
}
trap 'stop_daemons; rm -rf "$tmp"' EXIT
trap 'exit 1' TERM INT  # so that EXIT's cleanup runs when ctest times the test out
port() { /usr/bin/python3 -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])"; }
node=$(hostname -s)
head -c 1024 /dev/urandom >"$cluster/munge/key" && chmod 600 "$cluster/munge/key"
munged --force --key-file="$cluster/munge/key" --socket="$cluster/munge/sock" --pid-file="$cluster/munge/pid" \
  --log-file="$cluster/munge/log" --seed-file="$cluster/munge/seed"
cat >"$cluster/slurm.conf" <<EOF
ClusterName=g2ptest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$(port)
SlurmdPort=$(port)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$cluster/munge/sock
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=3600
MaxArraySize=2
KillWait=10
PlugStackConfig=/dev/null
NodeName=$node NodeAddr=127.0.0.1 CPUs=2 RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$cluster/slurm.conf"
slurmctld -f "$SLURM_CONF" && slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 0.5; done
if sinfo -h -o %T 2>/dev/null | grep -q idle; then
  ok "a single-node Slurm is up (munged, slurmctld, slurmd on ports of its own)"
else
  bad "Slurm did not come up"
  tail -n 20 "$cluster"/log/*.log "$cluster/munge/log"
  finish
fi
drain() {  # waits for the queue to empty (at most five minutes)
  for _ in $(seq 600); do [ -z "$(squeue -h 2>/dev/null)" ] && return 0; sleep 0.5; done
  return 1
}

# The reference: the local backend, its two jobs on one thread each like the tasks below.
t0=$(now)
"$g2p" run "$tmp/small.ini" --jobs 2 --store "$tmp/local" >"$tmp/local.txt" 2>&1 || { bad "local run"; cat "$tmp/local.txt"; }
t_local=$(echo "$(now) - $t0" | bc)

"$g2p" run "$tmp/small.ini" --backend slurm --dry-run --store "$tmp/slurm" --cpus-per-task 1 --max-running 2 \
  --time 00:30:00 >"$tmp/dry.txt"
grep -q "#SBATCH --array=0-0%2" "$tmp/dry.txt" && grep -q "#SBATCH --dependency=afterany:<job of 0[0-9]-demos>" "$tmp/dry.txt" \
  && grep -q "#SBATCH --signal=B:USR1@120" "$tmp/dry.txt" && grep -q "#SBATCH --time=00:30:00" "$tmp/dry.txt" \
  && grep -q "dependency=afterany" "$tmp/dry.txt" && [ -z "$(squeue -h)" ] && [ ! -e "$tmp/slurm/small/slurm/submissions.jsonl" ] \
  && ok "--dry-run prints the sbatch scripts (arrays, throttle, dependencies, time-limit warning) and submits nothing" \
  || { bad "slurm dry run"; cat "$tmp/dry.txt"; }

t0=$(now)
"$g2p" run "$tmp/small.ini" --backend slurm --store "$tmp/slurm" --cpus-per-task 1 >"$tmp/submit.txt" 2>&1
grep -q "9 stages: 0 done, 0 queued or running in Slurm, 9 to submit" "$tmp/submit.txt" \
  && ok "g2p run --backend slurm submits the stage graph as job arrays" || { bad "submission"; cat "$tmp/submit.txt"; }
drain || bad "the Slurm run did not finish in five minutes"
t_slurm=$(echo "$(now) - $t0" | bc)
[ "$(metrics "$tmp/slurm")" = "$(metrics "$tmp/local")" ] && [ "$(metrics "$tmp/local" | grep -c ' done ')" = 2 ] \
  && ok "the Slurm backend's store equals the local backend's (every cell's metrics and config hash)" \
  || { bad "Slurm and local stores differ"; diff <(metrics "$tmp/slurm") <(metrics "$tmp/local"); tail -n 30 "$tmp"/slurm/small/slurm/logs/*; }
[ "$(stage_results "$tmp/slurm")" = "$(stage_results "$tmp/local")" ] && [ "$(stage_results "$tmp/local" | wc -l)" = 9 ] \
  && ok "and every stage's result.json holds the same values (timings aside)" \
  || { bad "stage results differ"; diff <(stage_results "$tmp/slurm") <(stage_results "$tmp/local"); }
[ -f "$tmp/slurm/small/report/report.html" ] && ok "the last job wrote the experiment's report" || bad "no report from the report job"
"$g2p" run "$tmp/small.ini" --store "$tmp/slurm" --status >"$tmp/status.txt"
grep -Eq "^  train +2 +0 +0 +0 +0$" "$tmp/status.txt" && ok "--status: every stage done" || { bad "status after the run"; cat "$tmp/status.txt"; }
stages=$(ls "$tmp"/slurm/small/slurm/logs/*_*.log | wc -l)

# Arrays beyond the cluster's MaxArraySize (2 here) are split: two more seeds' 4 trainings and 4
# evaluations go as four arrays of two, each evaluation waiting on its own training's part.
"$g2p" run "$tmp/small.ini" --set seeds=0,1,2 --backend slurm --store "$tmp/slurm" --cpus-per-task 1 >"$tmp/split.txt" 2>&1
split=$(ls -d "$tmp"/slurm/small/slurm/submit-* | tail -1)
grep -q "8 to submit as 4 job arrays" "$tmp/split.txt" && [ "$(grep -l -- "--array=0-1$" "$split"/*.sbatch | wc -l)" = 4 ] \
  && ok "an array beyond MaxArraySize is split into parts the dependencies follow" \
  || { bad "array split"; cat "$tmp/split.txt"; }
"$g2p" run "$tmp/small.ini" --set seeds=0,1,2 --backend slurm --store "$tmp/slurm" --cpus-per-task 1 >"$tmp/again.txt" 2>&1
status=$?
[ "$status" = 0 ] && grep -q "queued or running in Slurm, 0 to submit" "$tmp/again.txt" && ! grep -q "^report:" "$tmp/again.txt" \
  && ok "submitting again while everything is queued submits nothing and leaves the report to the report job" \
  || { bad "resubmission of a queued sweep (exit $status)"; cat "$tmp/again.txt"; }
drain
"$g2p" run "$tmp/small.ini" --set seeds=0,1,2 --store "$tmp/slurm" --status >"$tmp/status3.txt"
grep -Eq "^  eval +6 +0 +0 +0 +0$" "$tmp/status3.txt" && ok "and all of them ran" || { bad "split status"; cat "$tmp/status3.txt"; }

# A second submission while the first is queued: what is queued is not submitted again, and a new
# stage needing a queued one waits on that very array task (here: new evaluations of new trainings).
"$g2p" run "$tmp/small.ini" --set act.steps=70 --backend slurm --store "$tmp/slurm" --cpus-per-task 1 >"$tmp/first.txt" 2>&1
"$g2p" run "$tmp/small.ini" --set act.steps=70 --set rollouts=4 --backend slurm --store "$tmp/slurm" \
  --cpus-per-task 1 >"$tmp/second.txt" 2>&1
second=$(ls -d "$tmp"/slurm/small/slurm/submit-* | tail -1)
grep -q "5 done, 2 queued or running in Slurm, 2 to submit" "$tmp/second.txt" \
  && grep -Eq "^#SBATCH --dependency=afterany:([0-9]+)_0:\1_1$" "$second"/*-eval.sbatch \
  && ok "a submission beside a queued one leaves it out and waits on its array tasks" \
  || { bad "overlapping submissions"; cat "$tmp/first.txt" "$tmp/second.txt" "$second"/*.sbatch; }
drain
"$g2p" run "$tmp/small.ini" --set act.steps=70 --set rollouts=4 --store "$tmp/slurm" --status >"$tmp/status2.txt"
grep -Eq "^  eval +2 +0 +0 +0 +0$" "$tmp/status2.txt" && ok "the waiting evaluations ran once their trainings were done" \
  || { bad "status after overlapping submissions"; cat "$tmp/status2.txt"; }
echo "overhead: local $t_local s, Slurm $t_slurm s for $stages stages (critical path: 6 stages)"

# Cancel one training mid-run: it and the evaluation behind it do not complete, the rest does.
t0=$(now)
"$g2p" run "$tmp/small.ini" --backend slurm --store "$tmp/cut" --cpus-per-task 1 >/dev/null 2>&1
victim=""
for _ in $(seq 600); do
  victim=$(squeue -h -o "%i %j %T" | awk '$2 ~ /-train$/ && $3 == "RUNNING" {print $1; exit}')
  [ -n "$victim" ] && break
  sleep 0.2
done
sleep 1
[ -n "$victim" ] && scancel "$victim"
drain
"$g2p" run "$tmp/small.ini" --store "$tmp/cut" --status >"$tmp/cut_status.txt"
done_stages=$(find "$tmp/cut/stages" -mindepth 2 -maxdepth 2 -type d ! -name '*.partial' | wc -l)
[ -n "$victim" ] && grep -q "CANCELLED" "$tmp/cut_status.txt" && grep -q "logs/$victim.log" "$tmp/cut_status.txt" \
  && ok "--status shows the cancelled task ($victim) with Slurm's state and its log" \
  || { bad "status after scancel of '$victim'"; cat "$tmp/cut_status.txt"; }
"$g2p" run "$tmp/small.ini" --backend slurm --store "$tmp/cut" --cpus-per-task 1 >"$tmp/resubmit.txt" 2>&1
left=$((9 - done_stages))
grep -q "9 stages: $done_stages done, 0 queued or running in Slurm, $left to submit" "$tmp/resubmit.txt" && [ "$left" -ge 1 ] && [ "$left" -le 2 ] \
  && [ "$(grep -c "^  [0-9]*-" "$tmp/resubmit.txt")" -le 2 ] \
  && ok "the re-submission submits only the $left missing stages (the cancelled training and what depends on it)" \
  || { bad "re-submission ($done_stages done)"; cat "$tmp/resubmit.txt"; }
drain
[ "$(metrics "$tmp/cut")" = "$(metrics "$tmp/local")" ] \
  && ok "after the cancel and the re-submission the store completes, equal to the local backend's" \
  || { bad "the interrupted Slurm store differs"; diff <(metrics "$tmp/cut") <(metrics "$tmp/local"); }
"$g2p" run "$tmp/small.ini" --backend slurm --store "$tmp/cut" 2>&1 | grep -q "0 to submit" \
  && ok "a complete store submits nothing" || bad "resubmission of a complete store"

# One failed task does not take its array's siblings down with it: two more seeds' trainings (the
# play, pre-training and demos are done), two to an array; one is cancelled while its sibling runs;
# the sibling's evaluation still runs, the cancelled one's is "not run", not a failure of its own.
more=(--set seeds=3,4)
"$g2p" run "$tmp/small.ini" "${more[@]}" --backend slurm --store "$tmp/cut" --cpus-per-task 1 >/dev/null 2>&1
victim=""
for _ in $(seq 600); do
  running=$(squeue -h -r -o "%i %j %T" | awk '$2 ~ /-train$/ && $3 == "RUNNING" {print $1}')
  victim=$(echo "$running" | head -1)
  [ "$(echo "$running" | grep -c "^${victim%_*}_")" = 2 ] && break
  victim=""
  sleep 0.2
done
[ -n "$victim" ] && scancel "$victim"
drain
"$g2p" run "$tmp/small.ini" "${more[@]}" --store "$tmp/cut" --status >"$tmp/iso_status.txt"
[ -n "$victim" ] && grep -Eq "^  train +3 +0 +0 +1 +0$" "$tmp/iso_status.txt" && grep -Eq "^  eval +3 +0 +0 +0 +1$" "$tmp/iso_status.txt" \
  && ok "a cancelled training ($victim) blocks only its own evaluation, not its array siblings'" \
  || { bad "failure isolation (victim '$victim')"; cat "$tmp/iso_status.txt"; tail -n 5 "$tmp"/cut/small/slurm/logs/*; }

# Slurm's warning before the time limit (USR1 to the batch script, sent here by hand): the task
# stops its training at a checkpoint and requeues itself, and the training resumes to the same result.
longer=(--set act.steps=150)
"$g2p" run "$tmp/small.ini" "${longer[@]}" --jobs 2 --store "$tmp/local150" >/dev/null 2>&1
"$g2p" run "$tmp/small.ini" "${longer[@]}" --backend slurm --store "$tmp/rq" --cpus-per-task 1 >/dev/null 2>&1
victim=""
for _ in $(seq 600); do
  victim=$(squeue -h -o "%i %j %T" | awk '$2 ~ /-train$/ && $3 == "RUNNING" {print $1; exit}')
  [ -n "$victim" ] && [ -n "$(find "$tmp/rq/stages/train" -path '*.partial/last.safetensors' 2>/dev/null)" ] && break
  sleep 0.2
done
[ -n "$victim" ] && scancel --signal=USR1 --batch "$victim"
# Slurm holds a requeued job back for a while (its BeginTime); the test lets it start at once.
for _ in $(seq 100); do
  scontrol -o show job "$victim" 2>/dev/null | grep -q "JobState=PENDING" && { scontrol update JobId="$victim" StartTime=now; break; }
  sleep 0.2
done
drain
restarts=$(scontrol -o show job "$victim" 2>/dev/null | grep -o 'Restarts=[0-9]*' | head -1)
[ -n "$victim" ] && [ "$restarts" = "Restarts=1" ] && [ "$(metrics "$tmp/local150" | grep -c ' done ')" = 2 ] \
  && [ "$(metrics "$tmp/rq")" = "$(metrics "$tmp/local150")" ] \
  && ok "warned of its time limit, a training task requeues itself and resumes to the uninterrupted result" \
  || { bad "requeue of '$victim' ($restarts)"; diff <(metrics "$tmp/rq") <(metrics "$tmp/local150")
         scontrol -o show job | awk '{ for (i = 1; i <= NF; i++) if ($i ~ /^(JobId|ArrayJobId|ArrayTaskId|JobName|JobState|Reason|Restarts|Dependency|ExitCode)=/) printf "%s ", $i; print "" }'
         tail -n 15 "$tmp"/rq/small/slurm/logs/*; grep -i "requeue\|depend" "$cluster/log/slurmctld.log" | tail -n 20; }
finish
