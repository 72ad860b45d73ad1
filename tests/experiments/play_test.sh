#!/usr/bin/env bash
# `g2p play` as specified: recordings an independent h5py reader validates against the
# schema, byte-identical for any --threads, with grasps on valid objects and hands in view.
# Usage: play_test.sh PATH/TO/g2p SOURCE_DIR
set -u
g2p=$1
src=$2
source "$(dirname "$0")/lib.sh"

"$g2p" play --players 2 --minutes 1 --seed 0 --out "$tmp/a" --threads 1 >/dev/null 2>&1 || bad "play exits 0"
"$g2p" play --players 2 --minutes 1 --seed 0 --out "$tmp/b" --threads 2 >/dev/null 2>&1 || bad "play exits 0 (2 threads)"
n=$(ls "$tmp/a"/*.h5 2>/dev/null | wc -l)
[[ $n -eq 2 ]] && ok "one recording per session" || bad "one recording per session (got $n)"
same=1
for f in "$tmp/a"/*.h5; do cmp -s "$f" "$tmp/b/$(basename "$f")" || same=0; done
[[ $same -eq 1 ]] && ok "byte-identical for --threads 1 and 2" || bad "byte-identical for --threads 1 and 2"
if /usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null; then
  /usr/bin/python3 "$src/tests/reference/check_recording.py" "$tmp/a"/*.h5 && ok "h5py validates the schema" || bad "h5py validates the schema"
  /usr/bin/python3 - "$tmp/a" <<'PY' && ok "plausible play: grasps on objects, hands in view, truth filled" || bad "plausible play"
import glob, sys
import h5py, numpy as np
for p in glob.glob(sys.argv[1] + "/*.h5"):
    f = h5py.File(p, "r")
    ev = f["events"][()]
    n = len(f["objects/names"])
    assert len(ev) >= 4 and np.all((ev["object"] >= 0) & (ev["object"] < n)), "grasps on valid objects"
    assert (ev["kind"] == 0).sum() >= 2, "at least two grasps a minute"
    for side in ("left", "right"):
        assert f[f"hands/{side}/tracked"][()].mean() > 0.6, f"{side} hand tracked most of the time"
    assert len(f["truth/contacts"]) == (ev["kind"] == 0).sum(), "a true contact per grasp"
    assert f["truth/hands/right/palm"].shape == (len(f["time"]), 7)
    assert len(f["progress/done"]) >= 2 and len(f["game/en"]) >= 2
PY
else
  skip "h5py checks: python3-h5py not installed"
fi
"$g2p" inspect "$tmp/a"/*.h5 | grep -q "subtasks done" && ok "inspect summarises" || bad "inspect summarises"
# A video is written whole or not at all: into place only when complete; a full disk is an error
# that leaves the good file that was there.
rec=$(ls "$tmp/a"/*.h5 | head -1)
"$g2p" render "$rec" --out "$tmp/v.mp4" --to 1 >/dev/null 2>&1 && [[ -s "$tmp/v.mp4" ]] && grep -q moov "$tmp/v.mp4" \
  && [[ -z "$(ls "$tmp" | grep '\.tmp\.')" ]] && ok "render writes a whole mp4 and no temporary" || bad "render mp4"
mkdir -p "$tmp/small_disk"
if mount -t tmpfs -o size=600k tmpfs "$tmp/small_disk" 2>/dev/null; then
  cp "$tmp/v.mp4" "$tmp/small_disk/v.mp4"
  before=$(md5sum <"$tmp/small_disk/v.mp4")
  "$g2p" render "$rec" --out "$tmp/small_disk/v.mp4" >"$tmp/full.txt" 2>&1
  rc=$?
  [[ $rc -ne 0 && "$(md5sum <"$tmp/small_disk/v.mp4")" == "$before" ]] && grep -q "small_disk/v.mp4" "$tmp/full.txt" \
    && [[ -z "$(ls "$tmp/small_disk" | grep '\.tmp\.')" ]] \
    && ok "render onto a full disk fails naming the file and keeps the video that was there" \
    || { bad "render onto a full disk (rc $rc)"; cat "$tmp/full.txt"; }
  umount "$tmp/small_disk"
else
  skip "a full disk: this machine does not allow mounting a small tmpfs"
fi
finish
