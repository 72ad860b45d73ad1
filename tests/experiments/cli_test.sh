#!/usr/bin/env bash
# The g2p program's contract with a user: help, version, and exit code 2 with a message that
# names the mistake and lists what exists. Usage: cli_test.sh PATH/TO/g2p
set -u
g2p=$1
fail=0
check() {  # check NAME WANT_RC NEEDLE -- ARGS...
  local name=$1 want=$2 needle=$3
  shift 4
  local out rc
  out=$("$g2p" "$@" 2>&1)
  rc=$?
  if [[ $rc -ne $want || "$out" != *"$needle"* ]]; then
    echo "FAIL $name: rc=$rc (want $want), output lacks '$needle':"
    echo "$out" | head -5
    fail=$((fail + 1))
  else
    echo "ok   $name"
  fi
}
check help 0 "commands:" -- --help
check help_lists_bench 0 "bench" -- --help
check version 0 "(git " -- --version
check no_command 2 "usage:" --
check unknown_command 2 "unknown command 'bnch'. Did you mean 'bench'? Available: bench" -- bnch
check unknown_global_option 2 "unknown option '--thread'" -- --thread 2 bench core
check command_help 0 "--json" -- bench --help
check unknown_option 2 "unknown option '--jsn'. Did you mean '--json'?" -- bench core --jsn
check unknown_suite 2 "unknown bench suite 'cor'. Did you mean 'core'? Available: core, kitchen, render, sim." -- bench cor
check missing_suite 2 "suite" -- bench
check bad_threads 2 "--threads" -- bench core --threads -1
total=11
echo "$((total - fail)) passed, $fail failed"
[[ $fail -eq 0 ]]
