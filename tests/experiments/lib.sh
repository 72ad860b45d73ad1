# Shared by the command-line tests: a temporary directory and pass/fail/skip tallies.
# A test script ends with `finish`: it prints "N passed, N failed, N skipped" (counted, never
# written by hand) and exits 1 if anything failed, 77 if something was skipped (ctest reports the
# test as skipped: SKIP_RETURN_CODE 77), 0 otherwise.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0
fail=0
skipped=0
ok() { echo "ok   $1"; passed=$((passed + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }
skip() { echo "SKIP $1"; skipped=$((skipped + 1)); }
finish() {
  echo "$passed passed, $fail failed, $skipped skipped"
  ((fail == 0)) || exit 1
  ((skipped == 0)) || exit 77
  exit 0
}
