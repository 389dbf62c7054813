#!/usr/bin/env bash
# Installs the Debian packages armsim needs, only those missing.
# This file is the one place the package list lives; the Makefile and .ci/run call it.
set -euo pipefail

# build and libraries
PKGS=(
  build-essential pkg-config
  libsundials-dev        # CVODE (integration), KINSOL (steady state)
  libcjson-dev           # parameter documents, JSON output
  libgsl-dev             # dense factorizations, least squares (calibrate), eigenvalues (modes)
  libopenblas-dev        # the BLAS under GSL
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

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
