#!/usr/bin/env bash
# make deb: the Debian package of a staged install (make install PREFIX=/usr
# DESTDIR=ROOT): DEBIAN/control with the Depends given (tools/deps.sh --runtime), an
# ldconfig trigger for /usr/lib/libarmsim.so.1, md5sums; built with dpkg-deb
# --root-owner-group, so every file is root's whoever builds it.
# Usage: tools/deb.sh ROOT OUT.deb VERSION ARCH DEPENDS
set -euo pipefail
[ $# -eq 5 ] || { echo "usage: tools/deb.sh ROOT OUT.deb VERSION ARCH DEPENDS" >&2; exit 2; }
root=$1 out=$2 version=$3 arch=$4 depends=$5
[ -x "$root/usr/bin/armsim" ] || { echo "deb: $root/usr/bin/armsim missing: not a staged install with PREFIX=/usr" >&2; exit 1; }
[ -n "$depends" ] || { echo "deb: Depends is empty (tools/deps.sh --runtime printed nothing)" >&2; exit 1; }
# dpkg keeps its own list of the package's files: install's manifest is for make uninstall
rm -f "$root/usr/share/armsim/install-manifest"
mkdir -p "$root/DEBIAN"
size=$(du -sk --exclude=DEBIAN "$root" | cut -f1)
cat >"$root/DEBIAN/control" <<EOF
Package: armsim
Version: $version
Architecture: $arch
Maintainer: ${DEB_MAINTAINER:-armsim maintainers <armsim@localhost>}
Installed-Size: $size
Depends: $depends
Section: science
Priority: optional
Description: pneumatic continuum robot arm: simulator, renderer, server and C library
 armsim simulates the lumped-element model of a pneumatic continuum arm section and of
 Octarm VI (sections in series, McKibben actuators), finds its steady states, inverse
 statics and modes, renders it headlessly (OSMesa) and serves a live web page. The C
 API (libarmsim.so.1, pkg-config armsim) embeds the same model and renderer.
EOF
echo "activate-noawait ldconfig" >"$root/DEBIAN/triggers"
# what a package linking libarmsim.so.MAJOR depends on (dpkg-shlibdeps reads it)
echo "libarmsim ${version%%.*} armsim (>= $version)" >"$root/DEBIAN/shlibs"
(cd "$root" && find . -path ./DEBIAN -prune -o -type f -printf '%P\0' | sort -z | xargs -0 md5sum) >"$root/DEBIAN/md5sums"
chmod 644 "$root/DEBIAN/control" "$root/DEBIAN/triggers" "$root/DEBIAN/shlibs" "$root/DEBIAN/md5sums"
dpkg-deb --root-owner-group -Zxz --build "$root" "$out"
