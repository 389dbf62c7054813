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
package=sundials
debian_version=6.4.1+dfsg1-3   # bookworm's
# the upstream tarball's checksum, as the package's signed .dsc gives it. Debian's
# patches touch only the build of examples, PETSc and multiarch paths, none of the C
# sources built here.
sha256=c61157f1d4be06c704bea40cb131eb63ba2dada161989071604d0a0959cdf04a

stamp="$version -O2 from apt-get source $package=$debian_version"
[ "$(cat "$prefix/ok" 2>/dev/null)" = "$stamp" ] && exit 0
mkdir -p "$(dirname "$prefix")"
work="$(cd "$(dirname "$prefix")" && pwd)/$(basename "$prefix").work"  # apt wants absolute paths
rm -rf "$work" "$prefix"
mkdir -p "$work/apt/sources.list.d" "$work/apt/lists/partial" "$work/apt/cache/archives/partial" "$work/src"
: >"$work/apt/sources.list"

# deb-src entries made from this machine's own sources (deb822 files and the classic
# list), in an apt configuration of our own: the system's is left as it is, and the
# repository names no archive
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  sed -e 's/^Types:.*/Types: deb-src/' "$f" >"$work/apt/sources.list.d/$(basename "$f")"
done
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] || continue
  sed -n -e 's/^deb \(.*\)/deb-src \1/p' "$f" >"$work/apt/sources.list.d/$(basename "$f").list"
done
apt_opts=(-o "Dir::Etc::SourceList=$work/apt/sources.list" -o "Dir::Etc::SourceParts=$work/apt/sources.list.d"
          -o "Dir::State::Lists=$work/apt/lists" -o "Dir::Cache=$work/apt/cache"
          -o "Debug::NoLocking=1" -o "APT::Sandbox::User=root")
echo "sundials: fetching Debian's source package $package=$debian_version (apt-get source)" >&2
if ! apt-get "${apt_opts[@]}" -qq update >"$work/apt.log" 2>&1 ||
   ! (cd "$work/src" && apt-get "${apt_opts[@]}" -qq source --download-only \
        "$package=$debian_version") >>"$work/apt.log" 2>&1; then
  tail -n 5 "$work/apt.log" >&2
  echo "sundials: could not fetch the source" >&2
  exit 1
fi
tarball=$(find "$work/src" -maxdepth 1 -name "${package}_${version}*.orig.tar.*" | head -n 1)
dsc=$(find "$work/src" -maxdepth 1 -name "${package}_*.dsc" | head -n 1)
# apt checked the files against the signed index; check the tarball against the .dsc
# and against the checksum pinned above, so that another upload cannot slip in
if [ -z "$tarball" ] || [ -z "$dsc" ] ||
   ! grep -q " $sha256 [0-9]* $(basename "$tarball")\$" "$dsc" ||
   ! echo "$sha256  $tarball" | sha256sum -c --status; then
  echo "sundials: the source's checksum is not the pinned one ($sha256)" >&2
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
