#!/usr/bin/env bash
# The import graph of sph-host's top-level modules (sph-host/src/<module>/ or <module>.rs):
# lists every edge `module -> module` that a `crate::<module>` path in code makes (comments,
# including doc links, are not imports), and fails when an edge goes sideways or upwards
# against the layer order below, or when the edges make a circle (tsort). ARCHITECTURE.md
# explains the layers. Then the same graph of sph-kernel's modules (a folder counts as one
# module), which has no layers written down but may have no circle either.
# Usage: studies/imports.sh (from anywhere in the repository).
set -euo pipefail
cd "$(dirname "$0")/../sph-host/src"

# Lowest first; modules on one line form one layer (they may not import each other).
layers=(
  "error series"
  "output"
  "case"
  "instruments analysis"
  "run"
  "sweep"
  "cli"
)
declare -A level
for i in "${!layers[@]}"; do
  for m in ${layers[$i]}; do level[$m]=$i; done
done

# Every edge `from to` of the crate in the current folder: a file's top-level module (its
# folder, or the file) names `crate::to` in code. Comments (// to the end of the line) are
# dropped; lib.rs and main.rs are left out.
crate_edges() {
  for f in $(find . -name '*.rs' | sort); do
    f=${f#./}
    case $f in
      lib.rs | main.rs) continue ;;
    esac
    from=${f%%/*}
    from=${from%.rs}
    sed -e 's#//.*##' "$f" | grep -oE '\bcrate::[a-z_]+' | sed 's/crate:://' | sort -u |
      while read -r to; do
        [ "$to" != "$from" ] && echo "$from $to"
      done
  done | sort -u
}

edges=$(crate_edges)

status=0
for m in $(find . -mindepth 1 -maxdepth 1 \( -type d -o -name '*.rs' \) | sed 's#^\./##; s#\.rs$##' | sort); do
  case $m in lib | main) continue ;; esac
  if [ -z "${level[$m]+set}" ]; then
    echo "FAILED: module $m is in no layer of studies/imports.sh" >&2
    status=1
  fi
done
while read -r from to; do
  [ -z "$from" ] && continue
  if [ -z "${level[$to]+set}" ] || [ -z "${level[$from]+set}" ]; then
    echo "$from -> $to   unknown module" >&2
    status=1
  elif [ "${level[$to]}" -lt "${level[$from]}" ]; then
    echo "$from -> $to"
  else
    echo "$from -> $to   FAILED: not downwards (layer ${level[$from]} to ${level[$to]})" >&2
    status=1
  fi
done <<<"$edges"
if ! echo "$edges" | tsort >/dev/null 2>/tmp/imports.$$; then
  echo "FAILED: the imports make a circle:" >&2
  cat /tmp/imports.$$ >&2
  status=1
fi
rm -f /tmp/imports.$$
[ $status = 0 ] && echo "ok: $(echo "$edges" | grep -c .) edges, all downwards, no circle"

# The kernel: every edge, and no circle.
cd ../../sph-kernel/src
kedges=$(crate_edges)
if ! echo "$kedges" | tsort >/dev/null 2>/tmp/imports.$$; then
  echo "FAILED: the kernel's imports make a circle:" >&2
  cat /tmp/imports.$$ >&2
  status=1
else
  echo "ok: the kernel's $(echo "$kedges" | grep -c .) edges make no circle; lowest first:" \
    "$(echo "$kedges" | tsort | tac | tr '\n' ' ')"
fi
rm -f /tmp/imports.$$
exit $status
