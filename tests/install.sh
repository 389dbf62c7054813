#!/usr/bin/env bash
# make install, make uninstall and make deb, checked against what they put there:
# - a bad PREFIX (relative, empty) is refused in one line naming it, nothing written;
# - an install into a scratch DESTDIR holds the expected files, no more, no fewer (the
#   list made here from the tree: the headers, data/, the files server/api.c serves, the
#   Python package's own install when python/python.mk is there);
# - the installed binary, run from DESTDIR, prints build/armsim's equilibrium, finds its
#   plugins in PREFIX/lib/armsim (render's PNG is build/armsim's) and serves the page and
#   the worlds from PREFIX/share/armsim; pkg-config finds the library; Debian's python3
#   imports the Python package from there, on the installed library;
# - examples/step_response.c, built with `pkg-config --cflags --libs armsim` against
#   that install, prints the tip `armsim simulate --schedule` prints at the same times;
# - make uninstall leaves DESTDIR as it was before (a file and an empty directory that
#   were there survive), and a second one changes nothing;
# - make deb: Depends as tools/deps.sh gives them, naming a package for every library
#   the binaries need; unpacked (dpkg-deb -x), its --version and equilibria are
#   build/armsim's, byte for byte.
# Usage: bash tests/install.sh [BUILD_DIR]   (default build)
set -u
export ARMSIM_CACHE=off LC_ALL=C
unset ARMSIM_PLUGIN_DIR
cd "$(dirname "$0")/.." || exit 2
build=${1:-build}
armsim="$build/armsim"
version=$(sed -n 's/^#define ARMSIM_VERSION_STRING "\(.*\)"/\1/p' include/armsim/common.h)
major=${version%%.*}
scratch=$(mktemp -d)
server_pid=
trap '[ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null; rm -rf "$scratch"' EXIT
passed=0
failed=0
pass() { echo "PASS install: $1"; passed=$((passed + 1)); }
fail() { echo "FAIL install: $1"; failed=$((failed + 1)); }
check() { local what=$1; shift; if "$@"; then pass "$what"; else fail "$what"; fi; }
finish() { echo "install: $passed passed, $failed failed"; [ "$failed" -eq 0 ]; exit; }
# a make of this tree; under `make test` the jobserver of the make above is not ours
submake() { MAKEFLAGS=$(printf '%s' "${MAKEFLAGS-}" | sed -E 's/--jobserver-(auth|fds)=[^ ]*//g') \
  make --no-print-directory BUILD="$build" "$@"; }
# both lists sorted; what one has and the other lacks, printed
same_list() {
  local what=$1 want=$2 have=$3 missing extra
  missing=$(comm -23 "$want" "$have")
  extra=$(comm -13 "$want" "$have")
  if [ -z "$missing$extra" ]; then pass "$what ($(wc -l <"$want") entries)"; return; fi
  fail "$what"
  [ -z "$missing" ] || { echo "  missing:"; echo "$missing" | sed 's/^/    /'; }
  [ -z "$extra" ] || { echo "  not expected:"; echo "$extra" | sed 's/^/    /'; }
}

if [ ! -x "$armsim" ]; then fail "no $armsim (make builds it)"; finish; fi
# a sanitizer's build (make asan): what loads its library must load the sanitizer first
san_flags=()
# shellcheck disable=SC2054
if nm "$armsim" 2>/dev/null | grep -q '__asan_init'; then san_flags=(-fsanitize=address,undefined); fi
python_loaded=0
submake -n python-install >/dev/null 2>&1 && python_loaded=1

# --- a bad PREFIX -----------------------------------------------------------
for bad in relative/usr ""; do
  submake install PREFIX="$bad" DESTDIR="$scratch/bad" >/dev/null 2>"$scratch/err"
  rc=$?
  if [ $rc -ne 0 ] && [ "$(grep -c . "$scratch/err")" -eq 1 ] && grep -q "PREFIX" "$scratch/err" &&
    [ ! -e "$scratch/bad" ]; then
    pass "PREFIX='$bad' refused in one line naming it, nothing written"
  else
    fail "PREFIX='$bad': exit $rc, wanted an error naming PREFIX in one line and no $scratch/bad:"
    sed 's/^/    /' "$scratch/err"
  fi
done

# --- what an install holds --------------------------------------------------
# expected_files PREFIX: every file and link an install puts under PREFIX, relative to
# DESTDIR, from the tree itself
expected_files() {
  local p=$1 f
  {
    echo "$p/bin/armsim"
    echo "$p/lib/armsim/armsim-render.so"
    echo "$p/lib/armsim/armsim-serve.so"
    echo "$p/lib/libarmsim.so.$version"
    echo "$p/lib/libarmsim.so.$major"
    echo "$p/lib/libarmsim.so"
    echo "$p/lib/pkgconfig/armsim.pc"
    for f in include/armsim/*.h; do echo "$p/$f"; done
    for f in data/params/* data/worlds/* data/schedules/* data/jobs/* data/paper_tables.csv; do
      echo "$p/share/armsim/${f#data/}"
    done
    # what the server serves from its web directory (server/api.c's table), and the
    # vendored packages' licences
    sed -n '/^static ArmStaticFile files\[\] = {/,/^};/p' server/api.c |
      sed -n 's/^ *{"[^"]*", "\([^"]*\)".*/\1/p' | sort -u | sed "s|^|$p/share/armsim/web/|"
    echo "$p/share/armsim/web/node_modules/three/LICENSE"
    echo "$p/share/armsim/web/node_modules/uplot/LICENSE"
    echo "$p/share/man/man1/armsim.1"
  } | sort -u
}
# the files and links under a tree, relative to it
tree_files() { (cd "$1" && find . \( -type f -o -type l \) -printf '/%P\n' | sort); }
# the whole tree (directories too), to compare before and after
tree_all() { (cd "$1" && find . -mindepth 1 -printf '/%P %y\n' | sort); }

prefix=/usr/local
dest="$scratch/dest"
# DESTDIR as someone else left it: a file in bin/, an empty man1/ (it must stay)
mkdir -p "$dest$prefix/bin" "$dest$prefix/share/man/man1"
echo "not armsim's" >"$dest$prefix/bin/someone-elses"
tree_all "$dest" >"$scratch/before"

expected_files "$prefix" >"$scratch/want"
echo "$prefix/share/armsim/install-manifest" >>"$scratch/want"
if [ $python_loaded -eq 1 ]; then
  # the Python package's part is what its own install puts there
  if submake python-install PREFIX="$prefix" DESTDIR="$scratch/py" >"$scratch/py.log" 2>&1; then
    tree_files "$scratch/py" >>"$scratch/want"
  else
    fail "make python-install PREFIX=$prefix DESTDIR=...: failed"
    sed 's/^/    /' "$scratch/py.log" | tail -20
  fi
fi
echo "$prefix/bin/someone-elses" >>"$scratch/want"
sort -u -o "$scratch/want" "$scratch/want"

if submake install PREFIX="$prefix" DESTDIR="$dest" >"$scratch/install.log" 2>&1; then
  pass "make install PREFIX=$prefix DESTDIR=(scratch)"
else
  fail "make install PREFIX=$prefix DESTDIR=(scratch): failed"
  sed 's/^/    /' "$scratch/install.log" | tail -20
fi
tree_files "$dest" >"$scratch/have"
same_list "the installed files are the expected ones, both ways" "$scratch/want" "$scratch/have"

root="$dest$prefix"
links() {
  [ "$(readlink "$root/lib/libarmsim.so")" = "libarmsim.so.$major" ] &&
    [ "$(readlink "$root/lib/libarmsim.so.$major")" = "libarmsim.so.$version" ]
}
check "lib/libarmsim.so -> libarmsim.so.$major -> libarmsim.so.$version" links
modes() { [ -x "$root/bin/armsim" ] && [ -z "$(find "$root" -perm -o+w ! -type l)" ]; }
check "bin/armsim is executable, nothing is written by all" modes
for f in include/armsim/*.h data/worlds/*.json web/index.html; do
  case $f in
    include/*) to=$f ;; data/*) to=share/armsim/${f#data/} ;; web/*) to=share/armsim/$f ;;
  esac
  cmp -s "$f" "$root/$to" || fail "$to is not $f"
done
pass "the headers, worlds and page are the tree's"

# the version: --version's first line, and pkg-config's
first=$("$root/bin/armsim" --version | head -n 1)
check "the installed armsim --version says 'armsim $version' first" test "$first" = "armsim $version"
check "--version of the installed binary (its plugins' libraries too) is build/armsim's" \
  test "$("$root/bin/armsim" --version)" = "$("$armsim" --version)"
# only the install's .pc: none of the system's (armsim.pc requires no other)
pc() { PKG_CONFIG_PATH="$root/lib/pkgconfig" PKG_CONFIG_LIBDIR='' pkg-config "$@" 2>&1; }
check "pkg-config --modversion armsim is $version" test "$(pc --modversion armsim)" = "$version"
check "armsim.pc names PREFIX: -I$prefix/include, -L$prefix/lib -larmsim" \
  test "$(pc --cflags --libs armsim | tr -s ' ' | sed 's/ $//')" = "-I$prefix/include -L$prefix/lib -larmsim"
check "pkg-config --define-prefix finds the DESTDIR copy" \
  test "$(pc --define-prefix --cflags --libs armsim | tr -s ' ' | sed 's/ $//')" = "-I$root/include -L$root/lib -larmsim"
man_page() {
  local man="$root/share/man/man1/armsim.1"
  grep -q "^\.TH ARMSIM \"1\" .*\"armsim $version\"" "$man" &&
    [ "$(grep -c '^\.SS "armsim ' "$man")" -eq "$("$armsim" --help | awk '/^commands:/ { c = 1; next } c && /^$/ { c = 0 } c && /^  [a-z]+ / { n++ } END { print n }')" ]
}
check "the man page is armsim(1), version $version, a section for each command" man_page

# --- the installed binary, run from DESTDIR ---------------------------------
eq='equilibrium --p1 250 --p2 150 --format json'
# shellcheck disable=SC2086
check "the installed armsim's $eq is build/armsim's" \
  test "$("$root/bin/armsim" $eq 2>&1)" = "$("$armsim" $eq 2>&1)"
render='render --p1 250 --p2 150 --width 96 --height 64'
# shellcheck disable=SC2086
if "$root/bin/armsim" $render --out "$scratch/installed.png" 2>"$scratch/err" &&
  "$armsim" $render --out "$scratch/build.png" && cmp -s "$scratch/installed.png" "$scratch/build.png"; then
  pass "render from PREFIX/lib/armsim's plugin: the PNG is build/armsim's"
else
  fail "render from the install: $(cat "$scratch/err")"
fi
# and it is that directory it loads them from: without it, a line naming it
mv "$root/lib/armsim" "$root/lib/armsim.away"
# shellcheck disable=SC2086
"$root/bin/armsim" $render --out "$scratch/never.png" 2>"$scratch/err"
rc=$?
mv "$root/lib/armsim.away" "$root/lib/armsim"
if [ $rc -eq 2 ] && [ "$(grep -c . "$scratch/err")" -eq 1 ] && [ ! -e "$scratch/never.png" ] &&
  grep -qF "$root/lib/armsim" "$scratch/err"; then
  pass "without PREFIX/lib/armsim, render exits 2 naming it in one line"
else
  fail "without PREFIX/lib/armsim, render: exit $rc, wanted 2 and one line naming $root/lib/armsim: $(cat "$scratch/err")"
fi

# serve: the page and the worlds from PREFIX/share/armsim, from another directory
(cd "$scratch" && exec "$root/bin/armsim" serve --port 0 --no-token >"$scratch/serve.out" 2>"$scratch/serve.err") &
server_pid=$!
url=
for _ in $(seq 100); do
  url=$(sed -n 's/^listening on \(http:[^ ]*\)$/\1/p' "$scratch/serve.out")
  [ -n "$url" ] && break
  kill -0 "$server_pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$url" ]; then
  fail "the installed armsim serve did not start: $(cat "$scratch/serve.err")"
else
  ok=1
  while read -r path file; do
    curl -sf -o "$scratch/got" "$url${path#/}" && cmp -s "$scratch/got" "$root/share/armsim/web/$file" ||
      { fail "serve: GET $path is not share/armsim/web/$file"; ok=0; }
  done < <(sed -n '/^static ArmStaticFile files\[\] = {/,/^};/p' server/api.c |
    sed -n 's/^ *{"\([^"]*\)", "\([^"]*\)".*/\1 \2/p')
  [ $ok -eq 1 ] && pass "serve: the page and its vendored packages from share/armsim/web"
  worlds=$(curl -sf "${url}api/worlds" | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["worlds"]))' 2>/dev/null)
  check "serve: GET /api/worlds lists share/armsim/worlds' $(ls data/worlds/*.json | wc -l) worlds" \
    test "${worlds:-0}" -eq "$(ls data/worlds/*.json | wc -l)"
  check "serve: no file missing at start" test -z "$(grep -i missing "$scratch/serve.err")"
fi
[ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
server_pid=

# the Python package, when there is one: Debian's python3 imports it from the install,
# and it runs on the installed library
if [ $python_loaded -eq 1 ] && [ ${#san_flags[@]} -gt 0 ]; then
  pass "python3 imports armsim from the install: skipped (a sanitizer's build, which python3 cannot load)"
elif [ $python_loaded -eq 1 ]; then
  init=$(grep '/armsim/__init__\.py$' "$scratch/want" | head -n 1)
  site=$dest${init%/armsim/__init__.py}
  maps=$(cd "$scratch" && PYTHONPATH="$site" /usr/bin/python3 -c \
    'import armsim, sys; print(armsim.__file__); sys.stdout.write(open("/proc/self/maps").read())' 2>&1)
  if [ -n "$init" ] && grep -qF "$dest$init" <<<"$maps" && grep -qF "$root/lib/libarmsim.so.$version" <<<"$maps"; then
    pass "python3 imports armsim from the install, on the installed libarmsim.so.$major"
  else
    fail "python3 with PYTHONPATH=${site:-?}: armsim not imported from the install, or not on its library:"
    grep -E 'armsim|Error' <<<"$maps" | head -5 | sed 's/^/    /'
  fi
fi

# --- examples/step_response.c against the install ---------------------------
# shellcheck disable=SC2046
if ! cc -std=c11 -Wall -Wextra -Werror "${san_flags[@]+"${san_flags[@]}"}" -o "$scratch/step_response" \
  examples/step_response.c $(pc --define-prefix --cflags --libs armsim) 2>"$scratch/err"; then
  fail "examples/step_response.c does not build against the install (pkg-config --cflags --libs armsim):"
  sed 's/^/    /' "$scratch/err" | head -20
elif ! LD_LIBRARY_PATH="$root/lib" "$scratch/step_response" >"$scratch/example.csv" 2>"$scratch/err"; then
  fail "examples/step_response failed: $(cat "$scratch/err")"
else
  check "the example runs on the installed libarmsim.so.$major" \
    test -n "$(LD_LIBRARY_PATH="$root/lib" ldd "$scratch/step_response" | grep -F "$root/lib/libarmsim.so.$major")"
  # the same steps as a schedule: 250/150 kPa from rest, 150/250 at 1 s
  printf 't,p1,p2\n0,250,150\n1,150,250\n' >"$scratch/steps.csv"
  "$armsim" simulate --schedule "$scratch/steps.csv" --t-end 2 --dt 0.1 >"$scratch/cli.csv"
  # the CLI's tip columns (by name) at the example's digits
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print "t,tip_x,tip_z"; next }
           { printf "%.1f,%.6f,%.6f\n", $c["t"], $c["tip_x"], $c["tip_z"] }' "$scratch/cli.csv" >"$scratch/cli_tip.csv"
  if [ "$(wc -l <"$scratch/example.csv")" -eq 22 ] && cmp -s "$scratch/example.csv" "$scratch/cli_tip.csv"; then
    pass "examples/step_response prints armsim simulate --schedule's tip, 21 times to 1 um"
  else
    fail "examples/step_response's tip is not armsim simulate's (example | CLI):"
    paste -d'|' "$scratch/example.csv" "$scratch/cli_tip.csv" | sed 's/^/    /' | head -25
  fi
fi

# --- uninstall ----------------------------------------------------------------
if submake uninstall PREFIX="$prefix" DESTDIR="$dest" >"$scratch/uninstall.log" 2>&1; then
  pass "make uninstall PREFIX=$prefix DESTDIR=(scratch)"
else
  fail "make uninstall: failed"
  sed 's/^/    /' "$scratch/uninstall.log" | tail -20
fi
tree_all "$dest" >"$scratch/after"
same_list "after uninstall DESTDIR is as it was (someone else's file and empty man1/ kept)" \
  "$scratch/before" "$scratch/after"
submake uninstall PREFIX="$prefix" DESTDIR="$dest" >/dev/null 2>&1
rc=$?
tree_all "$dest" >"$scratch/again"
if [ $rc -eq 0 ] && cmp -s "$scratch/before" "$scratch/again"; then
  pass "a second uninstall exits 0 and changes nothing"
else
  fail "a second uninstall: exit $rc, or DESTDIR changed"
fi

# --- the Debian package -------------------------------------------------------
arch=$(dpkg --print-architecture)
deb="$build/armsim_${version}_$arch.deb"
rm -f "$deb"
if submake deb >"$scratch/deb.log" 2>&1 && [ -f "$deb" ]; then
  pass "make deb: $deb"
else
  fail "make deb: no $deb"
  sed 's/^/    /' "$scratch/deb.log" | tail -20
  finish
fi
field() { dpkg-deb -f "$deb" "$1"; }
check "Package armsim, Version $version, Architecture $arch" \
  test "$(field Package) $(field Version) $(field Architecture)" = "armsim $version $arch"
# Depends: tools/deps.sh's run-time packages, less SUNDIALS' when it is linked in and
# Python's without python/
skip=()
grep -q 'ARM_SUNDIALS_OPTIMIZED=1' "$build/config.mk" && skip+=(libsundials-dev)
[ $python_loaded -eq 1 ] || skip+=(python3-dev python3-numpy)
depends=$(field Depends)
runtime=$(bash tools/deps.sh --runtime "${skip[@]+"${skip[@]}"}")
if [ -n "$depends" ] && [ "$depends" = "$runtime" ]; then
  pass "Depends is tools/deps.sh --runtime's: $depends"
else
  fail "Depends is '$depends', tools/deps.sh --runtime ${skip[*]+(less ${skip[*]}) }says '$runtime'"
fi
check "dpkg-deb -I shows the Depends" grep -qF " Depends: $depends" <(dpkg-deb -I "$deb")
IFS=', ' read -r -a deps <<<"$depends"
unknown=()
for p in "${deps[@]}"; do apt-cache show "$p" >/dev/null 2>&1 || unknown+=("$p"); done
check "every package Depends names is one Debian knows${unknown[*]+: not ${unknown[*]}}" test ${#unknown[@]} -eq 0

unpacked="$scratch/deb"
dpkg-deb -x "$deb" "$unpacked"
# the package holds an install with PREFIX=/usr (its manifest aside: dpkg keeps its own)
expected_files /usr >"$scratch/deb_want"
[ $python_loaded -eq 1 ] && { submake python-install PREFIX=/usr DESTDIR="$scratch/pyusr" >/dev/null 2>&1; tree_files "$scratch/pyusr" >>"$scratch/deb_want"; }
sort -u -o "$scratch/deb_want" "$scratch/deb_want"
tree_files "$unpacked" >"$scratch/deb_have"
same_list "the package's files are an install with PREFIX=/usr" "$scratch/deb_want" "$scratch/deb_have"
check "every file in the package is root's" test -z "$(dpkg-deb -c "$deb" | awk '$2 != "root/root"')"

# every library a binary in the package needs (its NEEDED entries, as dpkg-shlibdeps
# reads them) comes from a package Depends names, or from the package itself; a
# sanitizer's build needs its runtime, which no package of ours would
needs=()
sanitized=0
while read -r elf; do
  declare -A where=()
  while read -r lib arrow path _; do
    [ "$arrow" = "=>" ] && where[$lib]=$path
  done < <(LD_LIBRARY_PATH="$unpacked/usr/lib" ldd "$elf" 2>/dev/null)
  for lib in $(readelf -d "$elf" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    case $lib in libasan* | libubsan* | liblsan* | libtsan*) sanitized=1; continue ;; esac
    path=${where[$lib]:-not-found}
    case $path in "$unpacked"/*) continue ;; esac
    owner=""
    for q in "$path" "$(readlink -f "$path")" "$(readlink -f "$path" | sed 's|^/usr/lib/|/lib/|')"; do
      owner=$(dpkg -S "$q" 2>/dev/null | head -n 1 | cut -d: -f1) && [ -n "$owner" ] && break
    done
    needs+=("$lib:${owner:-nobody}")
  done
  unset where
done < <(find "$unpacked" -type f \( -name '*.so*' -o -path '*/bin/*' \) -exec sh -c 'head -c 4 "$1" | grep -q ELF' _ {} \; -print)
notdep=()
for n in $(printf '%s\n' "${needs[@]+"${needs[@]}"}" | sort -u); do
  case " ${deps[*]} " in *" ${n#*:} "*) ;; *) notdep+=("$n") ;; esac
done
if [ $sanitized -eq 1 ]; then
  pass "Depends against the libraries the binaries need: skipped (a sanitizer's build)"
else
  if [ ${#notdep[@]} -eq 0 ] && [ ${#needs[@]} -gt 0 ]; then
    pass "Depends names the package of every library the binaries need ($(printf '%s\n' "${needs[@]}" | sort -u | wc -l) libraries)"
  else
    fail "Depends lacks the package of a library the binaries need (library:package): ${notdep[*]-none found}"
  fi
fi
# and what is loaded by path: serial OpenBLAS (the configuration's), the font
blas=$(sed -n "s/.*ARM_OPENBLAS_SERIAL='\"\(.*\)\"'.*/\1/p" "$build/config.mk")
font=$(sed -n 's/^#define ARM_FONT_DEFAULT "\(.*\)"/\1/p' render/text.h)
for f in $blas $font; do
  owner=$(dpkg -S "$f" 2>/dev/null | head -n 1 | cut -d: -f1)
  case " ${deps[*]} " in *" $owner "*) pass "Depends has $owner, which holds $f" ;;
    *) fail "Depends lacks ${owner:-the package} holding $f, loaded at run time" ;; esac
done

# the unpacked tree's armsim is build/armsim, byte for byte in what it prints
bin="$unpacked/usr/bin/armsim"
for args in "--version" "equilibrium --p1 250 --p2 150 --format json" \
  "equilibrium --arm octarm --pressures 300,101.325,101.325,101.325,250,101.325,101.325,101.325,200 --format json"; do
  # shellcheck disable=SC2086
  if "$bin" $args >"$scratch/deb.out" 2>&1 && "$armsim" $args >"$scratch/build.out" 2>&1 &&
    cmp -s "$scratch/deb.out" "$scratch/build.out"; then
    pass "the unpacked package's armsim $args is build/armsim's"
  else
    fail "the unpacked package's armsim $args differs from build/armsim's:"
    diff "$scratch/build.out" "$scratch/deb.out" | head -10 | sed 's/^/    /'
  fi
done
finish
