#!/usr/bin/env bash
# The layers of model/, lowest first: every call from an object goes to an object of a
# lower layer (what nm lists as undefined there must be defined below), so that the
# calls run one way. A file of its own layer may not call a sibling either.
# Usage: bash tests/layers.sh [BUILD_DIR]
set -u
cd "$(dirname "$0")/.."
build=${1:-build}
layers=(
  "util presets"
  "params linalg numeric"
  "params_io"
  "objects"
  "chain"
  "model"
  "sundials schedule trajectory damping"
  "equilibrium simulate"
  "validate"
  "analysis calibrate"
  "uncertainty control"
  "report"
  "api"
)
declare -A layer_of
for i in "${!layers[@]}"; do
  for f in ${layers[$i]}; do layer_of[$f]=$i; done
done
# the objects of the sources there are (a build tree may hold objects of removed ones)
objects=()
for src in model/*.c model/*.S; do objects+=("$build/model/$(basename "${src%.*}").o"); done
declare -A defined_in
for o in "${objects[@]}"; do
  f=$(basename "$o" .o)
  if [ -z "${layer_of[$f]+x}" ]; then
    echo "layers: model/$f is in no layer: add it to tests/layers.sh and docs/tests.md#layers"
    echo "layers: 0 passed, 1 failed"
    exit 1
  fi
  while read -r sym; do defined_in[$sym]=$f; done < <(nm --defined-only -g "$o" | awk '{print $3}')
done
passed=0
failed=0
for o in "${objects[@]}"; do
  f=$(basename "$o" .o)
  bad=0
  while read -r sym; do
    d=${defined_in[$sym]:-}
    [ -z "$d" ] && continue   # a library's symbol
    if [ "${layer_of[$d]}" -ge "${layer_of[$f]}" ] && [ "$d" != "$f" ]; then
      echo "layers: model/$f.c (layer ${layer_of[$f]}) calls $sym of model/$d.c (layer ${layer_of[$d]})"
      bad=1
    fi
  done < <(nm -u "$o" | awk '{print $2}')
  if [ $bad -eq 0 ]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
done
echo "layers: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
