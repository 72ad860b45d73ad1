#!/usr/bin/env bash
# The fuzz targets without libFuzzer: each target's seed files (written by g2p's own writers) and
# every input fuzzing kept (tests/fuzz/regressions/TARGET/: crashes found and fixed) are read as
# the commands read them: each seed must be read (a refused seed exercises nothing past the first
# check) and each kept input read or refused with g2p's own error.
# Usage: replay_test.sh PATH/TO/fuzz_replay SOURCE_DIR
set -u
replay=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$replay" seeds "$tmp" || exit 1
status=0
for dir in "$tmp"/*/; do
  target=$(basename "$dir")
  "$replay" accept "$target" "$dir" || status=1  # every seed read, not refused
  [ -d "$src/tests/fuzz/regressions/$target" ] && { "$replay" run "$target" "$src/tests/fuzz/regressions/$target" || status=1; }
done
exit $status
