#!/usr/bin/env bash
# make test: the C suite, the layering checks, today's outputs held (reference), the
# documentation's examples, the fuzz replays, the library's exports (symbols), make
# install / uninstall / deb and the C example against the install (install), armsim-mpi
# under mpirun (mpi) and the page test, each to its end even when one fails, then one closing line summing them all:
# "N passed, N failed".
# Usage: bash tests/run.sh [BUILD_DIR]   (default build)
set -u
export ARMSIM_CACHE=off # the dampers' default searched, not read from disk (damping.h)
cd "$(dirname "$0")/.."
build=${1:-build}
targets=(params_json set schedule measurements pressures http)
passed=0
failed=0
log=$(mktemp)
trap 'rm -f "$log"' EXIT

# suite NAME COMMAND...: run it, add its "...: N passed, N failed" line to the totals; a
# suite that exits non-zero without counting a failure (a crash) counts as one failed
suite() {
  local name=$1
  shift
  "$@" 2>&1 | tee "$log"
  local rc=${PIPESTATUS[0]}
  local line p=0 f=0
  line=$(grep -E ': [0-9]+ passed, [0-9]+ failed$' "$log" | tail -1)
  if [[ $line =~ ([0-9]+)\ passed,\ ([0-9]+)\ failed$ ]]; then
    p=${BASH_REMATCH[1]}
    f=${BASH_REMATCH[2]}
  fi
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
    echo "$name: exited $rc without a failed test counted: counted as one failed"
    f=1
  fi
  passed=$((passed + p))
  failed=$((failed + f))
}

suite c "$build/test_armsim" --armsim "$build/armsim"
suite layering "$build/test_layering"
suite layers bash tests/layers.sh "$build"
suite reference python3 tests/reference.py "$build/armsim"
suite examples bash tests/examples.sh "$build"
suite python /usr/bin/python3 tests/python/run.py "$build"
for t in "${targets[@]}"; do
  suite "fuzz $t" "$build/fuzz_replay_$t" "tests/fuzz/$t" - "build/fuzz/corpus/$t"
done
suite symbols bash tests/symbols.sh "$build"
suite install bash tests/install.sh "$build"
suite mpi bash tests/mpi.sh "$build"
suite page node tests/page.test.mjs "$build/armsim"
suite page-token node tests/page.test.mjs "$build/armsim" --exposed

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
