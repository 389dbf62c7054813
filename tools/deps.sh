#!/usr/bin/env bash
# Installs the Debian packages armsim needs, only those missing.
# This file is the one place the package list lives; the Makefile and .ci/run call it.
set -euo pipefail

# build and libraries
PKGS=(
  build-essential pkg-config
  cmake xz-utils         # tools/sundials.sh: CVODE, KINSOL at -O2 from Debian's source (apt-get source)
  libsundials-dev        # its headers and libraries when that source cannot be fetched
  libcjson-dev           # parameter documents, JSON output
  libgsl-dev             # least squares (calibrate), eigenvalues (modes)
  libopenblas0-serial    # LAPACK for large systems, loaded on first use (model/linalg.h)
  libosmesa6-dev         # headless OpenGL (render/gl_osmesa.c)
  libpng-dev             # PNG frames
  libfreetype-dev fonts-dejavu-core   # text on figures
  libplplot-dev plplot-driver-cairo   # armsim plot
  libmicrohttpd-dev      # armsim serve
  libcurl4-openssl-dev   # the HTTP API tests and the stream benchmark
  chromium               # the page test drives it headless (Playwright)
  clang libclang-rt-14-dev   # make fuzz (libFuzzer)
  valgrind wrk           # make valgrind, make bench
  python3                # make mutate (tools/mutate.py)
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# npm (Playwright, uPlot): the machine's Node.js when it has one, else Debian's
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)

install_npm() {
  # the page's packages, pinned in web/package-lock.json, into web/node_modules
  if [ ! -d web/node_modules/uplot ] || [ ! -d web/node_modules/playwright-core ]; then
    echo "deps: npm ci in web/" >&2
    (cd web && npm ci --no-audit --no-fund --loglevel=error)
  fi
}

if [ ${#missing[@]} -eq 0 ]; then install_npm; exit 0; fi

cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}"
echo "deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -eq 0 ]; then
  sh -c "$cmd"
elif command -v sudo >/dev/null 2>&1; then
  sudo sh -c "$cmd"
else
  echo "deps: missing packages; run as root: $cmd" >&2
  exit 1
fi
install_npm
