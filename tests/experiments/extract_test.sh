#!/usr/bin/env bash
# `g2p extract` on fresh play: labels an independent numpy reader recomputes (Eq. 1, Eq. 2,
# the validity mask), and malformed input refused with no labels file left behind.
# Usage: extract_test.sh PATH/TO/g2p SOURCE_DIR
set -u
g2p=$1
src=$2
source "$(dirname "$0")/lib.sh"
"$g2p" play --players 2 --minutes 1 --seed 3 --out "$tmp/rec" >/dev/null 2>&1 || bad "play"
"$g2p" extract --out "$tmp/labels.h5" "$tmp/rec"/*.h5 >"$tmp/out.txt" 2>&1 && ok "extract exits 0" || bad "extract exits 0"
grep -q "against /truth: interval recall" "$tmp/out.txt" && ok "reports label quality against /truth" || bad "reports label quality"
if /usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null; then
  /usr/bin/python3 "$src/tests/reference/check_labels.py" "$tmp/labels.h5" "$tmp/rec" && ok "Eq. 1 and Eq. 2 recomputed independently" || bad "independent recomputation"
  # The audit's one-to-one columns recompute extract's own interval scores from the files.
  /usr/bin/python3 "$src/scripts/grasp_audit.py" "$tmp/labels.h5:$tmp/rec" >"$tmp/audit.txt" 2>&1
  want=$(sed -n 's/.*interval recall \([0-9.]*\), precision \([0-9.]*\);.*/\2 \1/p' "$tmp/out.txt")
  got=$(awk '$1 == "pooled" {print $8, $9}' "$tmp/audit.txt")
  [[ -n "$want" && "$want" == "$got" ]] && ok "grasp audit: its one-to-one rule gives extract's scores ($got)" \
    || bad "grasp audit one-to-one ($got) vs extract ($want)"
else
  skip "recomputation: python3-h5py not installed"
fi
cp "$tmp/rec/kitchen_s3_p00.h5" "$tmp/cut.h5" && truncate -s 100000 "$tmp/cut.h5"
"$g2p" extract --out "$tmp/bad.h5" "$tmp/cut.h5" >"$tmp/err.txt" 2>&1
rc=$?
[[ $rc -ne 0 && ! -e "$tmp/bad.h5" ]] && grep -q "cut.h5" "$tmp/err.txt" && ok "a truncated recording: error naming it, no labels file" || bad "truncated recording refused (rc=$rc)"
"$g2p" extract --thresholds median --out "$tmp/x.h5" "$tmp/rec"/*.h5 >/dev/null 2>&1
[[ $? -eq 2 ]] && ok "unknown --thresholds is a usage error" || bad "unknown --thresholds"
"$g2p" analyze "$tmp/rec"/*.h5 >"$tmp/table.txt" 2>/dev/null && grep -q "occupancy entropy" "$tmp/table.txt" && grep -q "contact PCK@2" "$tmp/table.txt" \
  && ok "analyze prints Table V" || bad "analyze prints Table V"
"$g2p" analyze --json "$tmp/rec"/*.h5 2>/dev/null | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)["gameplay"]
assert j["recordings"] == 2 and 0 <= j["hand_coverage_percent"] <= 100 and j["manual_labels"] == 0, j
assert 0 <= j["diversity"]["occupancy_entropy"] <= 1, j
' && ok "analyze --json holds the rows" || bad "analyze --json"
"$g2p" analyze --demos "$tmp/labels.h5" >"$tmp/err.txt" 2>&1
[[ $? -eq 1 ]] && grep -q "labels.h5: /data" "$tmp/err.txt" && ok "a labels file is not a demos file" || bad "analyze --demos on a non-demos file"
finish
