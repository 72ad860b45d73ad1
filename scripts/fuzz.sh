#!/usr/bin/env bash
# Coverage-guided fuzzing of the readers (tests/fuzz, docs/reliability.md): builds the libFuzzer
# targets with clang into build-fuzz/ (ASan + UBSan), writes their seeds with g2p's own writers,
# runs each target for SECONDS and prints, per target, the executions, the coverage (edges and
# features) and the findings. A finding's input is kept in build-fuzz/findings/TARGET/; once its
# cause is fixed, copy it into tests/fuzz/regressions/TARGET/, which the suite replays
# (`fuzz.replay`) with any compiler. Needs clang and libclang-rt-14-dev (scripts/setup.sh --fuzz).
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]     (default: 60 s each, every target)
# FUZZ_FLAGS adds libFuzzer flags: a long campaign over HDF5's own defects (a hang, a read past
# its buffer; docs/reliability.md) runs with FUZZ_FLAGS="-fork=1 -ignore_crashes=1
# -ignore_timeouts=1", which keeps each finding and goes on. The longest input is left to libFuzzer,
# which sets it from the corpus: one limit for all (200 KB) let a long run's JSON and INI inputs
# grow to a hundred times their seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (scripts/setup.sh --fuzz)" >&2; exit 2; }
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DG2P_FUZZ=ON \
  -DG2P_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz --target fuzz_replay fuzz_readers >/dev/null
((${#targets[@]})) || mapfile -t targets < <(build-fuzz/tests/fuzz/fuzz_replay list)
# Each input is written to a file (HDF5 reads only from files). On ext4, truncating and rewriting a
# file forces its blocks out (auto_da_alloc), so on disk most of a target's time was block I/O:
# in memory (tmpfs) the NPY target ran 3.6x the executions a second (measured side by side).
[ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ] && export TMPDIR=/dev/shm
seeds=$(mktemp -d build-fuzz/seeds.XXXXXX)  # one per run: two runs of other targets may share the build
trap 'rm -rf "$seeds"' EXIT
build-fuzz/tests/fuzz/fuzz_replay seeds "$seeds"
printf '%-12s %12s %8s %8s %9s\n' target executions edges features findings
status=0
for t in "${targets[@]}"; do
  corpus=build-fuzz/corpus/$t findings=build-fuzz/findings/$t
  mkdir -p "$corpus" "$findings"
  dict=tests/fuzz/dictionaries/$t.dict
  log=build-fuzz/fuzz_$t.log
  G2P_FUZZ_TARGET=$t LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp build-fuzz/tests/fuzz/fuzz_readers "$corpus" "$seeds/$t" ${dict:+$( [ -f "$dict" ] && echo "-dict=$dict")} \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
    -artifact_prefix="$findings/" ${FUZZ_FLAGS:-} >"$log" 2>&1 || true
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' ||
    grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#' || echo 0)  # fork mode: its last status line
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  found=$(find "$findings" -type f | wc -l)
  ((found == 0)) || status=1
  printf '%-12s %12s %8s %8s %9s\n' "$t" "$execs" "$cov" "$ft" "$found"
done
exit $status
