#!/usr/bin/env bash
# The solitary-wave study (docs/reports/validation.md, "Solitary wave"): cases/solitary.toml, a crest of
# 15 % of the 0.1 m depth started at x0 = 0.6 m in a flat 3.2 m channel, gauges every 2 depths
# from the start to 20 depths on, at 10, 20 and 40 particles per depth, each with a still-water
# control (the same case with initial.wave = "none") whose gauge drift is subtracted; the crest
# height along the channel and the celerity from the crest times against the solitary-wave
# relations (studies/solitary.py). Two runs at a time, one thread each; about 1 min for 10 and
# 20 per depth, 10-15 min for 40.
#
#   studies/solitary.sh [OUT_DIR] [PPD...]     (default out/solitary 10 20 40)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/solitary}
shift || true
ppds=${*:-10 20 40}
cargo build --release -p sph-host >/dev/null
sph=target/release/sph
mkdir -p "$out"
for ppd in $ppds; do
  dx=$(python3 -c "print(0.1 / $ppd)")
  "$sph" run cases/solitary.toml --dx "$dx" --threads 1 --quiet --force \
    --out "$out/wave_$ppd" &
  "$sph" run cases/solitary.toml --dx "$dx" --threads 1 --quiet --force \
    --set initial.wave='"none"' --out "$out/still_$ppd" &
  wait
done
# shellcheck disable=SC2086
python3 studies/solitary.py "$out" $ppds
echo "solitary.csv and solitary_gauges.csv in $out"
