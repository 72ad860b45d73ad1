#!/usr/bin/env bash
# Builds game2policy with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/
# (RelWithDebInfo) and runs the whole test suite there: every unit test, the campaigns and the
# reference checks. A report of either sanitizer fails the test it occurs in.
# Usage: scripts/test_sanitized.sh [CTEST_ARGS...]   (e.g. -R Gemm to run a subset)
set -euo pipefail
cd "$(dirname "$0")/.."
export G2P_BUILD_DIR=${G2P_BUILD_DIR:-build-asan} G2P_BUILD_TYPE=RelWithDebInfo
scripts/build.sh --reference -DG2P_SANITIZE=ON
# Leaks are reported too; a failed check prints its stack and exits non-zero at once.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Every test but the Slurm backend's: it tests a single-node cluster's scheduling (requeues,
# dependencies, time-limit warnings) through the same stage code the registry's tests sanitize,
# and under the sanitizers' slowdown its waits on Slurm time out (measured: 742 s, a requeued
# training not resumed in time). The plain suite runs it.
ctest --test-dir "$G2P_BUILD_DIR" --output-on-failure -j2 -E '^registry\.slurm_backend$' "$@"
