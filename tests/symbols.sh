#!/usr/bin/env bash
# libarmsim.so exports exactly the C API: the functions include/armsim/*.h declare
# (every armsim_NAME( outside comments) against what `nm -D --defined-only` lists, both
# ways; what differs is printed. armsim.h includes every header, and the library's
# soname is libarmsim.so.MAJOR of the headers' version.
# Usage: bash tests/symbols.sh [BUILD_DIR]   (default build)
set -u
cd "$(dirname "$0")/.." || exit 2
build=${1:-build}
lib="$build/libarmsim.so"
passed=0
failed=0
pass() { echo "PASS symbols: $1"; passed=$((passed + 1)); }
fail() { echo "FAIL symbols: $1"; failed=$((failed + 1)); }
finish() { echo "symbols: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit; }

if [ ! -e "$lib" ]; then
  fail "no $lib (make lib builds it)"
  finish
fi

# the headers' functions: comments dropped by the preprocessor (-fpreprocessed keeps
# the macros unexpanded, so only what is written is read), then each armsim_NAME
# followed by "(" (a type such as armsim_error never is)
declared=$(for h in include/armsim/*.h; do cc -fpreprocessed -dD -E -P -x c "$h" 2>/dev/null; done |
  grep -oE '\barmsim_[A-Za-z0-9_]+[[:space:]]*\(' | sed 's/[[:space:]]*($//' | sort -u)
# every symbol the library defines in its dynamic table (functions, data), less the
# version node; "name@@ARMSIM_1" as nm prints it is the name
exported=$(nm -D --defined-only "$lib" | awk '$2 != "A" { sub(/@.*/, "", $3); print $3 }' | sort -u)

if [ "$(echo "$declared" | grep -c .)" -ge 10 ]; then
  pass "the headers declare $(echo "$declared" | grep -c .) functions"
else
  fail "the headers declare only $(echo "$declared" | grep -c .) functions: the parse is wrong"
fi

missing=$(comm -23 <(echo "$declared") <(echo "$exported") | grep . || true)
extra=$(comm -13 <(echo "$declared") <(echo "$exported") | grep . || true)
if [ -z "$missing" ]; then
  pass "every declared function is exported"
else
  fail "declared in include/armsim/ but not exported by $lib ($(echo "$missing" | grep -c .)):"
  echo "$missing" | sed 's/^/    /'
fi
if [ -z "$extra" ]; then
  pass "nothing else is exported"
else
  fail "exported by $lib but declared in no header ($(echo "$extra" | grep -c .)):"
  echo "$extra" | sed 's/^/    /'
fi

# a function declared is one defined: exported as a function, not data
data=$(nm -D --defined-only "$lib" | awk '$2 !~ /^[TtWiA]$/ { sub(/@.*/, "", $3); print $3 }' | grep . || true)
if [ -z "$data" ]; then pass "every export is code"; else fail "exported as data: $data"; fi

# armsim.h is the one include: it includes every header
notincluded=()
for h in include/armsim/*.h; do
  n=${h##*/}
  [ "$n" = armsim.h ] && continue
  grep -q "^#include \"$n\"" include/armsim/armsim.h || notincluded+=("$n")
done
if [ ${#notincluded[@]} -eq 0 ]; then pass "armsim.h includes every header"
else fail "armsim.h does not include ${notincluded[*]}"; fi

# the soname is libarmsim.so.MAJOR, and the links lead to the versioned file
version=$(sed -n 's/^#define ARMSIM_VERSION_STRING "\(.*\)"/\1/p' include/armsim/common.h)
soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
if [ "$soname" = "libarmsim.so.${version%%.*}" ] && [ "$(readlink -f "$lib")" = "$(readlink -f "$build/libarmsim.so.$version")" ] &&
  [ "$(readlink "$build/$soname")" = "libarmsim.so.$version" ]; then
  pass "soname $soname, $lib -> $soname -> libarmsim.so.$version"
else
  fail "soname '$soname', links $(readlink "$lib") $(readlink "$build/$soname" 2>/dev/null); wanted libarmsim.so.${version%%.*} -> libarmsim.so.$version"
fi
finish
