#!/usr/bin/env bash
# valgrind memcheck over the CLI commands that do the work: any memory error or leak
# (beyond tests/valgrind.supp) fails. Usage: tests/valgrind.sh [build/armsim]
set -uo pipefail
export ARMSIM_CACHE=off # the dampers' default searched, not read from disk (damping.h)
armsim=${1:-build/armsim}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0
run() {
  if valgrind -q --error-exitcode=9 --leak-check=full --show-leak-kinds=definite,indirect \
       --errors-for-leak-kinds=definite,indirect --suppressions=tests/valgrind.supp \
       "$armsim" "$@" > "$out/stdout" 2> "$out/stderr"; then
    echo "PASS valgrind: armsim $*"
  else
    echo "FAIL valgrind: armsim $*"
    tail -30 "$out/stderr"
    fail=1
  fi
}
run simulate --p1 206.841 --p2 103.421 --t-end 2 --dt 0.1
run equilibrium --p1 344.735 --p2 137.894
run validate --format json
run render --p1 300 --p2 120 --width 160 --height 120 --out "$out/frame.png"
run render --p1 300 --p2 120 --t 0.5 --width 320 --height 240 --no-aa --out "$out/frame2.png"
# the spatial arms: dynamics, steady state, the inverse and a frame
run simulate --arm octarm --modules 2 --pressures 300,101.325,101.325,101.325,250,101.325,101.325,101.325,200 --t-end 0.5 --dt 0.1
run inverse --arm octarm --modules 2 --tip 0.02,0.01,1.33
run render --arm section --pressures 300,101.325,101.325 --width 160 --height 120 --out "$out/frame3.png"
exit $fail
