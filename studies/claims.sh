#!/usr/bin/env bash
# Regenerates the figures the README quotes that a change of the solver makes stale, instead of
# typing them: the coarse default run's particles, steps and wall reflections (`sph run` with no
# case), and the list of golden files with the test that checks each.
#
# The README's picture, docs/figures/gauges_stacked_coarse_default.svg, is the run's own
# gauges_stacked.svg: with --check the script fails when the committed picture is not the file
# the run writes today (.ci/run does this), with --write it copies the new picture over it.
#
# Usage: studies/claims.sh [--check|--write] [OUT_DIR]   (default target/claims; about 170 s
# of CPU on 2026-12-17). Prints Markdown-ready lines on stdout; the run's files stay in OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=
case ${1:-} in --check|--write) mode=$1; shift ;; esac
out=${1:-target/claims}
cargo build --release -q -p sph-host
mkdir -p "$out"
target/release/sph run --quiet --force --out "$out/coarse_default" >"$out/coarse_default.log"
summary="$out/coarse_default/summary.csv"
get() {
  local v
  v=$(awk -F, -v k="$1" '$1 == k { print $2 }' "$summary")
  [ -n "$v" ] || { echo "$summary has no $1" >&2; exit 1; }
  echo "$v"
}
echo "## Coarse default: sph run (no case), commit $(git rev-parse --short HEAD), $(date -u +%F)"
echo "- particles: $(get particles)"
echo "- steps: $(get steps)"
echo "- t_end reached: $(get t_end) s"
echo "- wall_reflections: $(get wall_reflections)"
echo "- state_hash: $(get state_hash)"
echo "- wave_speed_peaks: $(get wave_speed_peaks) m/s"
echo
echo "## Golden files (tests/golden/) and the test that checks each"
for f in tests/golden/*; do
  name=$(basename "$f")
  stem=${name%.*}
  # The test file that names the golden file (by its stem: golden.rs builds "{name}.golden").
  by=$(grep -rl --include=*.rs -e "\"$stem\"" -e "$name" tests/tests sph-kernel/tests 2>/dev/null |
    sort | tr '\n' ' ')
  [ -n "$by" ] || { echo "no test checks $f" >&2; exit 1; }
  what=$(grep -m1 '^scene ' "$f" | sed 's/^scene //' || true)
  case $name in
    *.golden) what="$what, $(grep -m1 '^precision ' "$f" | sed 's/^precision //'): state hash, every field, gauges" ;;
    *.fnv) what="FNV-1a state hash (also checked under Miri on four targets by .ci/run)" ;;
  esac
  echo "- \`$f\`: $what (checked by ${by% })"
done

picture=docs/figures/gauges_stacked_coarse_default.svg
case $mode in
  --check)
    if ! cmp -s "$out/coarse_default/gauges_stacked.svg" "$picture"; then
      echo "$picture is not the picture sph run writes today: run studies/claims.sh --write" >&2
      exit 1
    fi ;;
  --write) cp "$out/coarse_default/gauges_stacked.svg" "$picture" ;;
esac
