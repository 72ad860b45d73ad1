#!/usr/bin/env bash
# A Python campaign as its own ctest test: hostile_inputs (every reader fed generated malformed
# files, and the hostile-input reproductions) or kill_campaign (long-running commands killed and
# rerun). Skipped (exit 77) without h5py and numpy, which scripts/setup.sh installs.
# Usage: campaign_test.sh hostile_inputs|kill_campaign PATH/TO/g2p SOURCE_DIR
set -u
name=$1
g2p=$2
src=$3
source "$(dirname "$0")/lib.sh"
if /usr/bin/python3 -c "import h5py, numpy" 2>/dev/null; then
  /usr/bin/python3 "$src/tests/experiments/$name.py" "$g2p" "$tmp" && ok "$name" || bad "$name"
else
  skip "$name: python3-h5py / python3-numpy not installed (scripts/setup.sh)"
fi
finish
