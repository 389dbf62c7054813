#!/usr/bin/env bash
# The documentation's examples run: every line that starts with `build/armsim ` inside a
# ```sh block of README.md and docs/*.md is run, in the document's order, in a scratch
# directory of its own per document (build/ holding links to the binary and its
# plugins, a copy of data/ and of the schedules in tests/reference/), so that an example
# that writes files writes them there, never into the checkout. Each must exit 0, or N
# when its line says `# exits N`. `serve` is no runnable example (it does not return):
# show it in a ```text block. A line ending in a backslash continues on the next.
# Usage: bash tests/examples.sh [BUILD_DIR]   (default build)
set -u
cd "$(dirname "$0")/.."
root=$(pwd)
build=${1:-build}
case $build in /*) ;; *) build="$root/$build" ;; esac
limit=${EXAMPLES_TIMEOUT:-120}   # s per example: a hung one fails instead of stalling the suite
passed=0
failed=0
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# a scratch directory with what the examples need
make_scratch() {
  local dir=$1
  mkdir -p "$dir/build" "$dir/tests/reference"
  for f in armsim armsim-render.so armsim-serve.so; do
    [ -e "$build/$f" ] && ln -s "$build/$f" "$dir/build/$f"
  done
  cp -R data "$dir/data"
  cp tests/reference/*.csv "$dir/tests/reference/"
}

# the example lines of one Markdown file, one a line (continuations joined)
examples_of() {
  awk '
    /^```/ {
      if (!inblock) { inblock = 1; sh = ($0 ~ /^```sh[ \t]*$/) } else { inblock = 0; sh = 0 }
      next
    }
    inblock && sh {
      line = $0
      if (cont != "") { sub(/^[ \t]+/, "", line); line = cont line }
      if (line ~ /\\$/) { sub(/[ \t]*\\$/, " ", line); cont = line; next }
      cont = ""
      if (line ~ /^build\/armsim /) print line
    }' "$1"
}

docs=(README.md)
for f in docs/*.md; do [ -e "$f" ] && docs+=("$f"); done
n=0
for doc in "${docs[@]}"; do
  n=$((n + 1))
  dir="$scratch/$n"
  make_scratch "$dir"
  while IFS= read -r line; do
    want=0
    if [[ $line =~ \#[[:space:]]*exits[[:space:]]+([0-9]+)[[:space:]]*$ ]]; then want=${BASH_REMATCH[1]}; fi
    if [[ $line =~ ^build/armsim[[:space:]]+serve([[:space:]]|$) ]]; then
      echo "FAIL examples: $line (exit -, wanted $want): serve does not return: show it in a text block ($doc)"
      failed=$((failed + 1))
      continue
    fi
    (cd "$dir" && timeout "$limit" bash -o pipefail -c "$line" </dev/null >"$scratch/out" 2>"$scratch/err")
    rc=$?
    if [ "$rc" -eq "$want" ]; then
      echo "PASS examples: $line"
      passed=$((passed + 1))
    else
      first=$(head -n 1 "$scratch/err")
      [ "$rc" -eq 124 ] && first="timed out after $limit s"
      echo "FAIL examples: $line (exit $rc, wanted $want): ${first:-(no stderr)}"
      failed=$((failed + 1))
    fi
  done < <(examples_of "$doc")
done
echo "examples: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
