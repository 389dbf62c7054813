#!/usr/bin/env bash
# Installs the Debian packages a goal needs, only those missing, and for the goals that
# serve or test the page, its npm packages. This file is the one place the package list
# lives: the Makefile, .ci/run and `make deb` (its Depends) read it.
#
# Usage: tools/deps.sh [GOAL]   GOAL (default build), each adding to the one before
#                                (mpi adds to build alone; test and ci include it):
#          build   what `make` needs: compiler, SUNDIALS' build, the -dev libraries,
#                  fonts, Python's headers and NumPy (make python), help2man
#          run     + the page's npm packages (make run: three.js and uPlot are served)
#          mpi     build + Open MPI (make mpi: build/armsim-mpi, mpicc, mpirun)
#          test    + what the tests need: libcurl, Chromium, pytest, Playwright, and
#                  mpi's Open MPI (make test, test-alone, bench, load)
#          ci      + clang's libFuzzer, valgrind, wrk (make ci, .ci/run)
#        tools/deps.sh --list GOAL        the Debian packages GOAL needs, one a line
#        tools/deps.sh --runtime [PKG...] the .deb's Depends: the run-time packages the
#                                         build packages bring, less those of each PKG
#        tools/deps.sh --web [DIR]        refresh DIR/node_modules (default web) alone
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

# goal  package              what it brings at run time (the .deb's Depends; - none)
#                                                  what for
table() {
  cat <<'EOF'
build build-essential        libc6                 the compiler; the C library every binary runs on
build pkg-config             -                     the libraries' flags
build cmake                  -                     tools/sundials.sh: CVODE, KINSOL at -O2 from Debian's source
build xz-utils               -                     (apt-get source's tarballs)
build libsundials-dev        libsundials-cvode6,libsundials-kinsol6,libsundials-nvecserial6,libsundials-sunmatrix4,libsundials-sunlinsol3   when that source cannot be fetched (else linked in)
build libcjson-dev           libcjson1             parameter documents, JSON output
build libgsl-dev             libgsl27              least squares (calibrate), eigenvalues (modes)
build libopenblas0-serial    libopenblas0-serial   LAPACK for large systems, loaded on first use (model/linalg.h)
build libosmesa6-dev         libosmesa6            headless OpenGL (render/gl_osmesa.c)
build libpng-dev             libpng16-16           PNG frames
build libfreetype-dev        libfreetype6          text on figures
build fonts-dejavu-core      fonts-dejavu-core     (its font)
build libplplot-dev          libplplot17           armsim plot
build plplot-driver-cairo    plplot-driver-cairo   (PLplot's output)
build libmicrohttpd-dev      libmicrohttpd12       armsim serve
build python3-dev            python3               make python: the C extension (python/)
build python3-numpy          python3-numpy         (its arrays)
build help2man               -                     the man page (make install)
mpi   libopenmpi-dev         -                     make mpi: build/armsim-mpi (mpi/farm_mpi.c), mpicc's flags
mpi   openmpi-bin            -                     (mpirun: tests/mpi.sh, make bench)
test  libcurl4-openssl-dev   -                     the HTTP API tests, the stream benchmark, the load test
test  chromium               -                     the page test drives it headless (Playwright)
test  python3-pytest         -                     the Python package's tests
test  python3                -                     tests/reference.py, make mutate
ci    clang                  -                     make fuzz (libFuzzer)
ci    libclang-rt-14-dev     -                     (its runtime)
ci    valgrind               -                     make valgrind
ci    wrk                    -                     make bench's HTTP rows
EOF
}

goal_rank() {
  case $1 in
    build) echo 0 ;; run) echo 1 ;; test) echo 2 ;; ci) echo 3 ;;
    mpi) echo 0 ;; # build's, and Open MPI; test and ci include it
    *) echo "deps: GOAL: '$1' is not build, run, mpi, test or ci" >&2; return 1 ;;
  esac
}

# the Debian packages of goal $1 and those below it
packages_of() {
  local want have goal pkg _
  want=$(goal_rank "$1")
  while read -r goal pkg _; do
    if [ "$goal" = mpi ]; then
      if [ "$1" = mpi ] || [ "$want" -ge 2 ]; then echo "$pkg"; fi
      continue
    fi
    have=$(goal_rank "$goal")
    [ "$have" -le "$want" ] && echo "$pkg"
  done < <(table)
  return 0
}

# the run-time packages of the build packages, in the table's order, once each, less
# those of the packages named (libsundials-dev when SUNDIALS is linked in, Python's
# when there is no python/)
runtime() {
  local goal pkg rt _ skip out=() seen=" "
  while read -r goal pkg rt _; do
    [ "$goal" = build ] && [ "$rt" != - ] || continue
    for skip in "$@"; do [ "$skip" = "$pkg" ] && continue 2; done
    for r in ${rt//,/ }; do
      case $seen in *" $r "*) ;; *) out+=("$r"); seen+="$r " ;; esac
    done
  done < <(table)
  local IFS=,
  echo "${out[*]}" | sed 's/,/, /g'
}

# DIR/node_modules as DIR/package-lock.json pins it: `npm ci` again whenever the
# lockfile's sha256 differs from the one written after the last `npm ci` (or none was),
# so that a tree from an older lockfile is refreshed, not kept because it exists
web_packages() {
  local dir=${1:-$root/web} lock nm want
  lock="$dir/package-lock.json"
  nm="$dir/node_modules"
  [ -f "$lock" ] || { echo "deps: no $lock" >&2; return 1; }
  want=$(sha256sum "$lock" | cut -d' ' -f1)
  if [ -L "$nm" ]; then
    # a link to another checkout's tree: never rewritten from here; only checked
    if locked_versions_held "$dir"; then return 0; fi
    echo "deps: $nm links to $(readlink -f "$nm"), which does not hold $lock's packages:" \
      "refresh that tree (tools/deps.sh --web $(dirname "$(readlink -f "$nm")")) or remove the link" >&2
    return 1
  fi
  [ "$(cat "$nm/.armsim-lock" 2>/dev/null)" = "$want" ] && return 0
  command -v npm >/dev/null 2>&1 || { echo "deps: npm is not installed (tools/deps.sh run installs it)" >&2; return 1; }
  echo "deps: npm ci in $dir ($lock is not the one $nm was installed from)" >&2
  rm -f "$nm/.armsim-lock"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  echo "$want" >"$nm/.armsim-lock"
}

# every package DIR/package-lock.json pins is in DIR/node_modules at its version; else
# the differences on stderr
locked_versions_held() {
  node -e '
    const fs = require("fs"), path = require("path"), dir = process.argv[1];
    const lock = JSON.parse(fs.readFileSync(path.join(dir, "package-lock.json"), "utf8"));
    const bad = [];
    for (const [k, v] of Object.entries(lock.packages || {})) {
      if (!k.startsWith("node_modules/")) continue;
      let have = "missing";
      try { have = JSON.parse(fs.readFileSync(path.join(dir, k, "package.json"), "utf8")).version; } catch (e) {}
      if (have !== v.version) bad.push(`${k.slice(13)} ${have} (locked ${v.version})`);
    }
    if (bad.length) { console.error("deps: " + bad.join(", ")); process.exit(1); }' "$1"
}

case ${1:-build} in
  --list) packages_of "${2:?usage: tools/deps.sh --list GOAL}"; exit 0 ;;
  --runtime) shift; runtime "$@"; exit 0 ;;
  --web) web_packages "${2:-$root/web}"; exit 0 ;;
  -*) echo "deps: unknown option '$1' (usage: tools/deps.sh [build|run|mpi|test|ci], --list GOAL, --runtime, --web)" >&2; exit 2 ;;
esac
goal=${1:-build}
rank=$(goal_rank "$goal") || exit 2

missing=()
while read -r p; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    case " ${missing[*]-} " in *" $p "*) ;; *) missing+=("$p") ;; esac
  fi
done < <(packages_of "$goal")
# npm (Playwright, uPlot, three.js): the machine's Node.js when it has one, else Debian's
if [ "$rank" -ge 1 ] && ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if [ ${#missing[@]} -gt 0 ]; then
  cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}"
  echo "deps: installing ${missing[*]} ($goal)" >&2
  if [ "$(id -u)" -eq 0 ]; then
    sh -c "$cmd"
  elif command -v sudo >/dev/null 2>&1; then
    sudo sh -c "$cmd"
  else
    echo "deps: missing packages; run as root: $cmd" >&2
    exit 1
  fi
fi
if [ "$rank" -ge 1 ]; then web_packages "$root/web"; fi
