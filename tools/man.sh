#!/usr/bin/env bash
# The man page armsim.1, made by Debian's help2man from `armsim --help`, with each
# command's --help (its own options, then the model options once) in sections of their
# own, so that `man armsim` says what `armsim COMMAND --help` says. The version is
# --version's first line; the libraries on the lines after it vary by machine and stay
# out of the page. Its date is the last commit's (SOURCE_DATE_EPOCH), not today's.
# Usage: tools/man.sh ARMSIM OUT
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: tools/man.sh ARMSIM OUT" >&2; exit 2; }
armsim=$1 out=$2
command -v help2man >/dev/null 2>&1 || { echo "man: help2man is not installed (make deps-build)" >&2; exit 1; }
version=$("$armsim" --version | head -n 1)
case $version in
  "armsim "[0-9]*) ;;
  *) echo "man: $armsim --version's first line is '$version', not 'armsim VERSION'" >&2; exit 1 ;;
esac
inc=$(mktemp)
trap 'rm -f "$inc" "$out.tmp"' EXIT

# text as roff shows it verbatim: backslashes escaped, no line read as a request, the
# options' hyphens as minus signs (so that they can be searched and copied)
roff() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/" -e 's/-/\\-/g'; }

commands=$("$armsim" --help | awk '/^commands:/ { c = 1; next } c && /^$/ { c = 0 } c && /^  [a-z]+ / { print $1 }')
[ -n "$commands" ] || { echo "man: no commands in $armsim --help" >&2; exit 1; }
{
  echo "[COMMANDS]"
  for cmd in $commands; do
    echo ".SS \"armsim $cmd\""
    echo ".nf"
    "$armsim" "$cmd" --help | sed '/^model options:/,$d' | roff
    echo ".fi"
  done
  echo "[MODEL OPTIONS]"
  echo "Every command takes these."
  echo ".nf"
  "$armsim" params --help | sed -n '/^model options:/,$p' | sed 1d | roff
  echo ".fi"
  cat <<'EOF'
[ENVIRONMENT]
.TP
.B ARMSIM_PLUGIN_DIR
Where the renderer and the server (armsim\-render.so, armsim\-serve.so) are loaded
from; else beside the binary, else PREFIX/lib/armsim.
.TP
.B ARMSIM_CACHE
The directory of the bending dampers' cached defaults ("off": none); else
$XDG_CACHE_HOME/armsim, else ~/.cache/armsim.
.TP
.B ARMSIM_TOKEN
The token
.B serve
asks of clients, when
.B \-\-token
is not given.
[FILES]
.TP
.I PREFIX/share/armsim/worlds/
The shipped worlds (\fB\-\-world\fR), which \fBserve\fR lists.
.TP
.I PREFIX/share/armsim/params/
The presets' parameter documents (built into the binary; a copy to start from).
.TP
.I PREFIX/share/armsim/web/
The page \fBserve\fR serves.
.TP
.I PREFIX/lib/libarmsim.so.1, PREFIX/include/armsim/armsim.h
The C API: \fBpkg\-config \-\-cflags \-\-libs armsim\fR.
EOF
} >"$inc"

SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-$(git log -1 --format=%ct 2>/dev/null || date +%s)} \
  help2man --no-info --section=1 --version-string="${version#armsim }" \
  --name="simulate, render and serve a pneumatic continuum robot arm" \
  --include="$inc" --output="$out.tmp" "$armsim"
mv "$out.tmp" "$out"
