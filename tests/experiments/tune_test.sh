# g2p tune through the registry on the probe, a closed-form objective with a known optimum
# ((x − 0.3)² + (log10 y + 2)², least at x = 0.3, y = 0.01), boxes chosen so the optimum is not the
# starting point: a local and a global NLopt algorithm land within tolerance; every evaluation is a
# stage in the store; a tune stopped early resumes from its evaluations; its best point is an
# overlay g2p run accepts; malformed parameters and records get errors naming what is wrong.
set -u
g2p="$1"
source "$(dirname "$0")/lib.sh"
printf '[experiment]\nmethods =\n[probe]\nfunction = quadratic\n' >"$tmp/probe.ini"
near() {  # near BEST.INI DX DLOG10Y: the overlay's point within tolerance of the optimum
  /usr/bin/python3 - "$@" <<'PY'
import configparser, math, sys
c = configparser.ConfigParser(); c.read(sys.argv[1])
x, y = float(c["probe"]["x"]), float(c["probe"]["y"])
ok = abs(x - 0.3) <= float(sys.argv[2]) and abs(math.log10(y) + 2) <= float(sys.argv[3])
print(f"x={x} y={y}"); sys.exit(0 if ok else 1)
PY
}
box=(--param probe.x=lin[-1,2] probe.y=log[1e-5,1] --objective probe.value)

"$g2p" tune "$tmp/probe.ini" --store "$tmp/s" "${box[@]}" --algo LN_BOBYQA --budget 60 --name local >"$tmp/local.txt" 2>&1
point=$(near "$tmp/s/tunes/local/best.ini" 0.01 0.01) \
  && ok "LN_BOBYQA lands on the optimum within 0.01 ($point)" || { bad "local tune: $point"; tail -5 "$tmp/local.txt"; }
"$g2p" tune "$tmp/probe.ini" --store "$tmp/s" "${box[@]}" --algo GN_DIRECT_L --budget 120 --name global >"$tmp/global.txt" 2>&1
point=$(near "$tmp/s/tunes/global/best.ini" 0.05 0.1) \
  && ok "GN_DIRECT_L lands near the optimum within (0.05, 0.1 decades) in 120 evaluations ($point)" \
  || { bad "global tune: $point"; tail -5 "$tmp/global.txt"; }
evaluations=$(cat "$tmp"/s/tunes/{local,global}/evaluations.jsonl | sort -u | wc -l)
stages=$(ls "$tmp/s/stages/probe" | grep -vc '\.lock$')
[ "$stages" -ge "$((evaluations - 2))" ] && [ "$stages" -le "$evaluations" ] \
  && ok "every evaluation is a stage in the results store ($stages stages for $evaluations evaluations)" \
  || bad "$stages probe stages for $evaluations evaluations"
grep -q "stopped by" "$tmp/local.txt" && [ -f "$tmp/s/tunes/local/trajectory.png" ] \
  && "$g2p" report "$tmp/s/tunes/local" | grep -q "^best: evaluation" \
  && ok "g2p report shows a tune: trajectory, best point with its interval" || bad "tune report"
"$g2p" run "$tmp/probe.ini" --store "$tmp/s" --overlay "$tmp/s/tunes/local/best.ini" --dry-run >"$tmp/overlay.txt" 2>&1 \
  && grep -Eq "probe +1 stages: 1 done" "$tmp/overlay.txt" \
  && ok "best.ini is an overlay g2p run accepts (its point is a done stage)" || { bad "best.ini overlay"; cat "$tmp/overlay.txt"; }

# Two seeds an evaluation, run side by side in one registry run (--jobs 2): a value per seed.
"$g2p" tune "$tmp/probe.ini" --store "$tmp/s" "${box[@]}" --budget 6 --seeds 0 1 --jobs 2 --name seeds >"$tmp/seeds.txt" 2>&1
/usr/bin/python3 - "$tmp/s/tunes/seeds/evaluations.jsonl" "$tmp/s/tunes/local/evaluations.jsonl" <<'PY' \
  && ok "an evaluation over two seeds runs both (--jobs 2), one value per seed, the objective their mean" \
  || { bad "two-seed tune"; tail -5 "$tmp/seeds.txt"; }
import json, sys
two = [json.loads(l) for l in open(sys.argv[1])]
one = [json.loads(l) for l in open(sys.argv[2])][:6]
assert len(two) == 6, two
for a, b in zip(two, one):  # the probe ignores the seed: each seed's value is the one-seed tune's
    assert a["values"] == b["values"] and a["per_seed"] == [b["objective"]] * 2, (a, b)
    assert abs(a["objective"] - b["objective"]) < 1e-12, (a, b)
PY
"$g2p" report "$tmp/s/tunes/seeds" >"$tmp/seeds_report.txt" 2>&1
/usr/bin/python3 - "$tmp/s/tunes/seeds/evaluations.jsonl" "$tmp/seeds_report.txt" <<'PY' \
  && ok "the tune's report sets the best point beside its start, the difference paired by seed" \
  || { bad "best against start"; cat "$tmp/seeds_report.txt"; }
import json, re, sys
evs = [json.loads(l) for l in open(sys.argv[1])]
text = open(sys.argv[2]).read()
best = min(range(len(evs)), key=lambda i: evs[i]["objective"])
assert best > 0, "the probe's first point is not its best"
assert re.search(r"^start: evaluation 1, probe\.x = ", text, re.M), text
m = re.search(r"^best − start, paired by seed: (\S+) \[", text, re.M)
want = sum(b - a for a, b in zip(evs[0]["per_seed"], evs[best]["per_seed"])) / 2
assert m and abs(float(m.group(1)) - want) <= 1e-5 * max(1, abs(want)), (m and m.group(1), want)
PY

# Stopped early (a budget of 5 here, as a kill would), then resumed: the first five come from the record.
"$g2p" tune "$tmp/probe.ini" --store "$tmp/r" "${box[@]}" --budget 5 >/dev/null 2>&1
printf '{"values": ["0.1"' >>"$tmp/r/tunes/probe/evaluations.jsonl"  # a line cut by a kill
"$g2p" tune "$tmp/probe.ini" --store "$tmp/r" "${box[@]}" --budget 60 >"$tmp/resumed.txt" 2>&1
[ "$(grep -c "(cached)" "$tmp/resumed.txt")" = 5 ] && cmp -s "$tmp/r/tunes/probe/evaluations.jsonl" "$tmp/s/tunes/local/evaluations.jsonl" \
  && ok "a stopped tune resumes from its evaluations (5 cached, a cut last line dropped) to the uninterrupted records" \
  || { bad "resume"; grep -c cached "$tmp/resumed.txt"; diff "$tmp/r/tunes/probe/evaluations.jsonl" "$tmp/s/tunes/local/evaluations.jsonl" | head; }
"$g2p" tune "$tmp/probe.ini" --store "$tmp/r" "${box[@]}" --budget 60 --maximize 2>&1 \
  | grep -q "tune.json: holds another tune (maximize: false there, true here)" \
  && ok "a different tune into the same folder is refused, naming what differs" || bad "identity check"
"$g2p" tune "$tmp/probe.ini" --store "$tmp/r" "${box[@]}" --budget 60 --set experiment.rollouts=7 2>&1 \
  | grep -q "holds another tune (experiment.rollouts = 7 here only)" \
  && ok "a tune of a differently declared experiment is refused, naming the key" || bad "declared-key identity"
# A key set to its default is how a newer g2p's new key looks to an older tune: it must still resume.
"$g2p" tune "$tmp/probe.ini" --store "$tmp/r" "${box[@]}" --budget 60 --set experiment.rollout_batch=1 >"$tmp/again.txt" 2>&1
[ "$(grep -c "(cached)" "$tmp/again.txt")" = "$(wc -l <"$tmp/r/tunes/probe/evaluations.jsonl")" ] \
  && ok "a key at its default leaves the tune's identity as it was: it resumes, every evaluation cached" \
  || { bad "resume with a default key"; tail -3 "$tmp/again.txt"; }
sed -i '2s/.*/{"values": 3}/' "$tmp/r/tunes/probe/evaluations.jsonl"
"$g2p" tune "$tmp/probe.ini" --store "$tmp/r" "${box[@]}" --budget 60 2>&1 \
  | grep -q "evaluations.jsonl:2: not an evaluation (expected" \
  && ok "a damaged evaluation record is an error naming the file and line" || bad "bad evaluations.jsonl"
refused=0
for spec in "probe.x=lin[1,0]" "probe.y=log[0,1]" "probe.x=cubic[0,1]" "x=lin[0,1]" "probe.x=lin[a,1]" "probe.x=lin[0,1"; do
  "$g2p" tune "$tmp/probe.ini" --store "$tmp/e" --param "$spec" --objective probe.value 2>&1 | grep -qF "param '$spec'" \
    && refused=$((refused + 1)) || bad "--param $spec not refused by name"
done
[ "$refused" = 6 ] && ok "malformed --param values (6 kinds) are refused, naming them"
"$g2p" tune "$tmp/probe.ini" --store "$tmp/e" --param probe.x=lin[0,1] --objective probe.value --algo LN_NOPE 2>&1 \
  | grep -q "'LN_NOPE': not an NLopt algorithm" && ok "an unknown algorithm is refused" || bad "unknown algorithm"
"$g2p" tune "$tmp/probe.ini" --store "$tmp/e" --param probe.x=lin[0,1] --objective probe.nothing 2>&1 \
  | grep -q "no number 'nothing' in its result" && ok "an objective field no stage has is an error naming the stage file" \
  || bad "unknown objective field"
finish
