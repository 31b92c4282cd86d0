#!/usr/bin/env bash
# Runs every test/rostest/*.test with rostest (each starts its own master on a free port) and
# prints one closing line "N passed, N failed". Expects the workspace environment (make test).
# Not --text: with it rostest exits 0 even when its test fails (measured: a test that raised
# gave exit status 0 with --text, 2 without), and every failure would count as passed.
cd "$(dirname "$0")"
passed=0; failed=0; failures=""
for t in *.test; do
  echo "=== rostest $t"
  if rostest autocharge "$t"; then passed=$((passed + 1)); else failed=$((failed + 1)); failures="$failures $t"; fi
done
[ -n "$failures" ] && echo "failed:$failures"
echo "rostest: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
