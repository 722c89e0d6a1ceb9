#!/usr/bin/env bash
# The propagation study (docs/reports/validation.md, "Propagation"): cases/propagation.toml, a small
# uplift (linear crest 4 % of the 0.1 m depth) in a 2.5 m tank with gauges 1 to 15 depths beyond
# the plate's edge, at 10, 20 and 40 particles per depth, each with a still-water control (the
# same case with the plate off) whose gauge drift is subtracted; the crest, the RMS of the series
# and the half-height arrival against linear theory (docs/refdata/uplift/propagation_linear.csv).
# Two runs at a time, one thread each; about 1.5 min for 10 and 20 per depth, 20 min for 40.
#
#   studies/propagation.sh [OUT_DIR] [PPD...]     (default out/propagation 10 20 40; 80 takes
#                                                  about eight times as long as 40)
#
# SETS="KEY=VALUE ..." adds --set overrides to every run, wave and control, e.g.
# SETS="shepard.method=mls h_over_dx=2.0" (docs/reports/validation.md, "Propagation").
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/propagation}
shift || true
ppds=${*:-10 20 40}
cargo build --release -p sph-host >/dev/null
sph=target/release/sph
mkdir -p "$out"
sets=()
for kv in ${SETS:-}; do sets+=(--set "$kv"); done
for ppd in $ppds; do
  dx=$(python3 -c "print(0.1 / $ppd)")
  "$sph" run cases/propagation.toml --dx "$dx" --threads 1 --quiet --force \
    "${sets[@]}" --out "$out/wave_$ppd" &
  "$sph" run cases/propagation.toml --dx "$dx" --threads 1 --quiet --force \
    "${sets[@]}" --set plate.enabled=false --out "$out/still_$ppd" &
  wait
done
# shellcheck disable=SC2086
python3 studies/propagation.py "$out" $ppds > "$out/propagation.csv"
echo "propagation.csv in $out"
