#!/usr/bin/env bash
# make test-alone: every C test in a process of its own, so that none depends on another
# having run first (the server tests start their server on first use).
# Usage: bash tests/alone.sh [BUILD_DIR]
set -u
export ARMSIM_CACHE=off # the dampers' default searched, not read from disk (damping.h)
cd "$(dirname "$0")/.."
build=${1:-build}
passed=0
failed=0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
names=$("$build/test_armsim" --list) || exit 1
while IFS= read -r t; do
  if "$build/test_armsim" --armsim "$build/armsim" "$t" > "$log" 2>&1; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL alone: $t"
    tail -5 "$log"
  fi
done <<< "$names"
echo "alone: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
