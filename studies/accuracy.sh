#!/usr/bin/env bash
# The default accuracy-versus-time study (docs/reports/performance.md, "Accuracy against cost"), in one
# command:
# the three sweeps (still water, fault rupture, dam break; one file per scene because a sweep
# has one base case) and the Pareto picture. About 20 minutes on 2 cores.
#
#   studies/accuracy.sh [OUT_DIR]      (default out/accuracy; the picture is OUT_DIR/accuracy.svg)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/accuracy}
cargo build --release -p sph-host >/dev/null
sph=target/release/sph
for scene in still_water fault_rupture dam_break; do
  # --keep-going: a few points fail numerically (Euler in the fault-rupture sweep, one dam-break
  # point); their rows say so, and the study goes on.
  "$sph" sweep "cases/sweeps/accuracy_$scene.toml" --out "$out/$scene" --jobs 2 --keep-going
done
"$sph" pareto "$out/accuracy.svg" \
  --sweep "$out/still_water/sweep.csv:pressure_rms_error_rel:still water" \
  --sweep "$out/fault_rupture/sweep.csv:wave_speed_error_rel:fault rupture" \
  --sweep "$out/dam_break/sweep.csv:front_rms_error:dam break"
echo "accuracy.csv and accuracy.svg in $out"
