#!/usr/bin/env bash
# make install / make uninstall (make deb stages an install): armsim's files under
# DESTDIR + PREFIX. install writes a manifest (PREFIX/share/armsim/install-manifest) of
# every file it put there and every directory it had to make, so that uninstall removes
# exactly those (the directories once empty), nothing else, even from a source tree
# that has changed since. DESTDIR itself is never removed.
#
# Usage: tools/install.sh ACTION BUILD PREFIX DESTDIR VERSION, ACTION one of
#   install, uninstall
#   files        what install would put there, one a line, relative to PREFIX
#   dirs-before  before another part's install (python/python.mk's python-install):
#                the directories under DESTDIR+PREFIX now
#   adopt-dirs   after it: those it made are noted in the manifest, so that uninstall
#                removes them once that part's uninstall has emptied them
set -euo pipefail
cd "$(dirname "$0")/.."

usage="usage: tools/install.sh install|uninstall|files|dirs-before|adopt-dirs BUILD PREFIX DESTDIR VERSION"
[ $# -eq 5 ] || { echo "$usage" >&2; exit 2; }
action=$1 build=$2 prefix=$3 destdir=$4 version=$5
case $action in install | uninstall | files | dirs-before | adopt-dirs) ;; *) echo "$usage" >&2; exit 2 ;; esac
# PREFIX is written into armsim.pc and found again by the binary: absolute, one word
case $prefix in
  "") echo "install: PREFIX is empty; give an absolute path, e.g. PREFIX=/usr/local" >&2; exit 2 ;;
  /*) ;;
  *) echo "install: PREFIX '$prefix' is relative; give an absolute path, e.g. PREFIX=/usr/local" >&2; exit 2 ;;
esac
if [[ $prefix =~ [[:space:]] || $destdir =~ [[:space:]] ]]; then
  echo "install: PREFIX and DESTDIR may not hold spaces ('$prefix', '$destdir')" >&2
  exit 2
fi
while [ "${prefix%/}" != "$prefix" ]; do prefix=${prefix%/}; done   # "/usr/" -> "/usr", "/" -> ""
major=${version%%.*}
manifest_rel=share/armsim/install-manifest

# what install puts where: MODE SOURCE DEST (DEST relative to PREFIX); MODE "link"
# makes DEST a symbolic link to SOURCE, "pc" writes armsim.pc from its template
files() {
  echo "755 $build/armsim bin/armsim"
  echo "644 $build/armsim-render.so lib/armsim/armsim-render.so"
  echo "644 $build/armsim-serve.so lib/armsim/armsim-serve.so"
  echo "644 $build/libarmsim.so.$version lib/libarmsim.so.$version"
  echo "link libarmsim.so.$version lib/libarmsim.so.$major"
  echo "link libarmsim.so.$major lib/libarmsim.so"
  for f in include/armsim/*.h; do echo "644 $f $f"; done
  echo "pc tools/armsim.pc.in lib/pkgconfig/armsim.pc"
  # what the presets, worlds and the validation's tables are made of, example batch jobs, and the page
  for d in params worlds schedules jobs; do
    for f in data/$d/*; do echo "644 $f share/armsim/$d/${f##*/}"; done
  done
  echo "644 data/paper_tables.csv share/armsim/paper_tables.csv"
  for f in index.html app.js view3d.js style.css; do echo "644 web/$f share/armsim/web/$f"; done
  # what server/api.c serves from web/node_modules, and the licences that go with them
  for f in three/build/three.module.min.js three/LICENSE uplot/dist/uPlot.iife.min.js \
    uplot/dist/uPlot.min.css uplot/LICENSE; do
    echo "644 web/node_modules/$f share/armsim/web/node_modules/$f"
  done
  echo "644 $build/armsim.1 share/man/man1/armsim.1"
}

root="$destdir$prefix"
manifest="$root/$manifest_rel"
before="$build/install-dirs.before"

# mkdir -p that notes in $made each directory it makes (parents first), below DESTDIR
made=()
make_dir() {
  local d=$1 up=()
  while [ ! -d "$destdir$d" ] && [ -n "$d" ] && [ "$d" != / ]; do
    up=("$d" "${up[@]+"${up[@]}"}")
    d=${d%/*}
  done
  for d in "${up[@]+"${up[@]}"}"; do
    mkdir "$destdir$d"
    made+=("$d")
  done
}

case $action in
files)
  files | awk '{print $3}'
  echo "$manifest_rel"
  ;;

install)
  # everything there first: a missing part stops the install before it starts
  while read -r mode src dest; do
    case $mode in link) continue ;; esac
    [ -e "$src" ] || { echo "install: $src is missing (make builds it; make deps fetches web/node_modules)" >&2; exit 1; }
    [ -e "$destdir$prefix/$dest" ] && [ -d "$destdir$prefix/$dest" ] &&
      { echo "install: $destdir$prefix/$dest is a directory" >&2; exit 1; }
  done < <(files)
  # an earlier install's manifest is kept: its directories are still install's, and so
  # are its files still there (one this tree no longer installs is uninstalled too)
  old=() old_files=()
  if [ -f "$manifest" ]; then
    mapfile -t old < <(grep '^d ' "$manifest" | cut -c3-)
    mapfile -t old_files < <(grep '^f ' "$manifest" | cut -c3-)
  fi
  [ -z "$destdir" ] || mkdir -p "$destdir"   # the staging root itself: the caller's
  installed=()
  while read -r mode src dest; do
    make_dir "$prefix/${dest%/*}"
    out="$destdir$prefix/$dest"
    case $mode in
      link) ln -sfn "$src" "$out" ;;
      pc) sed -e "s|@PREFIX@|${prefix:-/}|g" -e "s|@VERSION@|$version|g" "$src" >"$out.tmp" &&
            chmod 644 "$out.tmp" && mv "$out.tmp" "$out" ;;
      *) install -m "$mode" "$src" "$out" ;;
    esac
    installed+=("$prefix/$dest")
  done < <(files)
  make_dir "$prefix/${manifest_rel%/*}"
  {
    echo "# armsim $version: what \`make install\` put here (f: a file, d: a directory it made); \`make uninstall\` reads it"
    for d in "${old[@]+"${old[@]}"}" "${made[@]+"${made[@]}"}"; do echo "d $d"; done
    for f in "${old_files[@]+"${old_files[@]}"}"; do
      if [ -e "$destdir$f" ] || [ -L "$destdir$f" ]; then echo "f $f"; fi
    done
    for f in "${installed[@]}" "$prefix/$manifest_rel"; do echo "f $f"; done
  } | awk '!seen[$0]++' >"$manifest.tmp"
  mv "$manifest.tmp" "$manifest"
  echo "install: armsim $version in $destdir${prefix:-/} (${#installed[@]} files)"
  ;;

dirs-before)
  find "$root" -type d | sort >"$before"
  ;;

adopt-dirs)
  [ -f "$before" ] && [ -f "$manifest" ] || { echo "install: adopt-dirs without dirs-before and an install" >&2; exit 1; }
  comm -13 "$before" <(find "$root" -type d | sort) | while read -r d; do echo "d ${d#"$destdir"}"; done >>"$manifest"
  rm -f "$before"
  ;;

uninstall)
  if [ ! -f "$manifest" ]; then
    echo "uninstall: no $manifest: armsim is not installed in $destdir${prefix:-/}"
    exit 0
  fi
  mapfile -t rm_files < <(grep '^f ' "$manifest" | cut -c3-)
  # the directories install made, deepest first
  mapfile -t rm_dirs < <(grep '^d ' "$manifest" | cut -c3- | awk '{print length($0) " " $0}' | sort -rn | cut -d' ' -f2-)
  n=0
  for f in "${rm_files[@]+"${rm_files[@]}"}"; do
    if [ -L "$destdir$f" ] || [ -f "$destdir$f" ]; then rm -f "$destdir$f"; n=$((n + 1)); fi
  done
  # each only once empty: what others put there stays, and so do they
  for d in "${rm_dirs[@]+"${rm_dirs[@]}"}"; do rmdir "$destdir$d" 2>/dev/null || true; done
  echo "uninstall: armsim removed from $destdir${prefix:-/} ($n files)"
  ;;
esac
