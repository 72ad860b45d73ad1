#!/usr/bin/env bash
# Sorts a fuzz campaign's findings by where they stop: replays each input kept in
# build-fuzz/findings/TARGET/ (scripts/fuzz.sh) under the same sanitizers and prints, per place, how
# many findings stop there and one example. The place is the first stack frame past the sanitizers'
# runtime, libc, the C++ library and allocation: a function of g2p's, or a library
# (libhdf5_serial.so, …) when its frames have no symbols. A finding that no longer reproduces
# (fixed since, or a timeout that depends on load) is counted as such.
# Usage: scripts/fuzz_triage.sh TARGET [SECONDS_PER_INPUT]
set -uo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: scripts/fuzz_triage.sh TARGET [SECONDS_PER_INPUT]}
seconds=${2:-5}
dir=build-fuzz/findings/$target
[ -d "$dir" ] || { echo "fuzz_triage: $dir: no findings of target '$target'" >&2; exit 2; }
export TMPDIR=${TMPDIR:-/dev/shm} G2P_FUZZ_TARGET=$target LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp
runtime=' in main |__libc_start|asan_|__asan|__sanitizer|__interceptor|interceptor_|__ubsan|compiler-rt|libFuzzer|fuzzer::|LLVMFuzzer|libc\.so|libstdc\+\+|libgcc|malloc|calloc|realloc|operator new|strdup|memcpy|memmove|memset|__libc'
for f in "$dir"/*; do
  out=$(timeout $((seconds * 4)) build-fuzz/tests/fuzz/fuzz_readers -timeout="$seconds" -rss_limit_mb=2048 "$f" 2>&1)
  frame=$(grep -E '^    #[0-9]+ ' <<<"$out" | grep -vE "$runtime" | head -1)
  if [ -z "$frame" ]; then
    where="(does not reproduce)"
  elif [[ $frame =~ \ in\ ([A-Za-z_][A-Za-z0-9_:~]*) ]]; then
    where=${BASH_REMATCH[1]}
  elif [[ $frame =~ \(([^ +]+) ]]; then
    where=$(basename "${BASH_REMATCH[1]}")
  else
    where="(unreadable stack)"
  fi
  printf '%s\t%s\n' "$where" "$(basename "$f")"
done | sort | awk -F'\t' '{n[$1]++; if (!($1 in ex)) ex[$1] = $2} END {for (w in n) printf "%5d  %-40s e.g. %s\n", n[w], w, ex[w]}' | sort -rn
