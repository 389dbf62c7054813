#!/usr/bin/env bash
# Builds CVODE and KINSOL, optimized, from Debian 12's own SUNDIALS source package.
#
# Why: Debian's binary libsundials 6.4.1+dfsg1-3 is compiled without optimization. Its
# debian/rules passes -DCMAKE_C_FLAGS=-fcommon, which replaces the -O2 of
# dpkg-buildflags, so CVODE's vector kernels run at -O0 (N_VLinearSum keeps every
# local on the stack). The same source at -O2 runs the model 1.7x faster at N = 3.
#
# Usage: tools/sundials.sh PREFIX
# Writes PREFIX/{include,lib} and PREFIX/ok. Exits non-zero (having written nothing
# under PREFIX/ok) when the source cannot be fetched or built; the Makefile then links
# Debian's binary libraries instead and says so.
set -euo pipefail

prefix=${1:?usage: tools/sundials.sh PREFIX}
version=6.4.1
# the upstream tarball of Debian's source package sundials 6.4.1+dfsg1-3 (bookworm); its
# checksum is the one in the package's signed .dsc. Debian's patches touch only the
# build of examples, PETSc and multiarch paths, none of the C sources built here.
url=http://deb.debian.org/debian/pool/main/s/sundials/sundials_${version}+dfsg1.orig.tar.xz
sha256=c61157f1d4be06c704bea40cb131eb63ba2dada161989071604d0a0959cdf04a

stamp="$version -O2 from $url"
[ "$(cat "$prefix/ok" 2>/dev/null)" = "$stamp" ] && exit 0
work="$prefix.work"
rm -rf "$work" "$prefix"
mkdir -p "$work"
tarball="$work/sundials.orig.tar.xz"

echo "sundials: fetching Debian's source package ($url)" >&2
if ! curl -fsS --retry 2 -m 300 -o "$tarball" "$url"; then
  echo "sundials: could not fetch the source" >&2
  exit 1
fi
if ! echo "$sha256  $tarball" | sha256sum -c --status; then
  echo "sundials: checksum mismatch for $url" >&2
  exit 1
fi

echo "sundials: building CVODE and KINSOL $version (-O2, static) into $prefix" >&2
tar -xJf "$tarball" -C "$work"
src=$(find "$work" -maxdepth 1 -type d -name "sundials-*" | head -n 1)
log="$work/build.log"
if ! {
  cmake -S "$src" -B "$work/build" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS_RELEASE="-O2 -DNDEBUG" \
    -DCMAKE_INSTALL_PREFIX="$prefix" -DCMAKE_INSTALL_LIBDIR=lib \
    -DBUILD_SHARED_LIBS=OFF -DBUILD_STATIC_LIBS=ON -DCMAKE_POSITION_INDEPENDENT_CODE=ON \
    -DBUILD_CVODE=ON -DBUILD_KINSOL=ON \
    -DBUILD_ARKODE=OFF -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=OFF \
    -DEXAMPLES_ENABLE_C=OFF -DEXAMPLES_ENABLE_CXX=OFF -DEXAMPLES_INSTALL=OFF \
    -DSUNDIALS_INDEX_SIZE=64 &&
  cmake --build "$work/build" -j "$(nproc)" &&
  cmake --install "$work/build"
} >"$log" 2>&1; then
  tail -n 20 "$log" >&2
  echo "sundials: build failed (log: $log)" >&2
  rm -rf "$prefix"
  exit 1
fi
echo "$stamp" >"$prefix/ok"
rm -rf "$work"
