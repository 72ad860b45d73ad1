#!/usr/bin/env bash
# Publishes an experiment's results from a store into results/NAME/: the Markdown and CSV tables
# `g2p report` generates from the store, the experiment file, and run.txt (the experiment's config
# hash, the commit of the binary that ran it, the cells finished and the command that reproduces
# it). The prose beside them (results/NAME/README.md) is written by hand and cites these files.
# Usage: scripts/publish_results.sh STORE NAME EXPERIMENT.ini [--set KEY=VALUE ...]
#   G2P=path/to/g2p selects the binary (default build/g2p), OUT the folder (default results/NAME);
#   NAME is the experiment's name in the store.
set -euo pipefail
cd "$(dirname "$0")/.."
if (($# < 3)); then
  echo "usage: scripts/publish_results.sh STORE NAME EXPERIMENT.ini [--set KEY=VALUE ...]" >&2
  exit 2
fi
g2p=${G2P:-build/g2p}
store=$1 name=$2 ini=$3
shift 3
index="$store/$name/experiment.json"
[[ -f "$index" ]] || { echo "publish_results: $index: no such experiment in the store (g2p runs ls --store $store)" >&2; exit 1; }
out=${OUT:-results/$name}
mkdir -p "$out"
"$g2p" report "$store/$name" --format md >"$out/report.md"
"$g2p" report "$store/$name" --format csv >"$out/report.csv"
cp "$ini" "$out/experiment.ini"
/usr/bin/python3 - "$index" "$ini" "$@" >"$out/run.txt" <<'PY'
import json, sys
index, ini, sets = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3:]
cells = index["cells"]
done = sum(1 for c in cells if c["status"] == "done")
print(f"experiment: {index['name']} ({ini})")
print(f"config hash: {index['config_hash']}")
print(f"binary: g2p at {index['git']}")
print(f"cells: {done} of {len(cells)} finished")
print("reproduce: g2p run " + " ".join([ini] + sets) + f" --store STORE   # then scripts/publish_results.sh STORE {index['name']} " + " ".join([ini] + sets))
PY
echo "published $out: report.md, report.csv, experiment.ini, run.txt"
