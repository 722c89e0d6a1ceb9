#!/usr/bin/env bash
# The paper's studies (Wana et al. 2019, Figs 5-8), each one run of `sph`:
#   tank length 3.0 / 5.5 / 7.5 m at dx = 0.006 (Figs 5-6),
#   plate displacement 0.03 / 0.06 / 0.09 m in the 3 m tank (Fig. 8),
#   resolution 0.006 against 0.003 at WG1 (Fig. 7; the 0.003 run is
#   separate: see docs/reports/validation.md).
# Usage: studies/paper_studies.sh [SPH_BINARY] [OUT_DIR] [THREADS]
set -euo pipefail
cd "$(dirname "$0")/.."
sph=${1:-target/release/sph}
out=${2:-out/studies}
threads=${3:-2}
mkdir -p "$out"
run() {
  local name=$1; shift
  if [ -f "$out/$name/summary.csv" ] && grep -q '^status,ok' "$out/$name/summary.csv"; then
    echo "skip $name (done)"; return
  fi
  echo "== $name: $*"
  /usr/bin/time -v "$sph" run cases/fault_rupture.toml --threads "$threads" --out "$out/$name" --force "$@" \
    > "$out/$name.log" 2>&1 || echo "$name failed (see $out/$name.log)"
}
run tank3.0_dx0.006 --set tank.length=3.0
run tank5.5_dx0.006 --set tank.length=5.5
run tank7.5_dx0.006 --set tank.length=7.5
run rise0.03_tank3.0 --set tank.length=3.0 --set plate.motion=plate_displacement_rise0.03.csv
run rise0.09_tank3.0 --set tank.length=3.0 --set plate.motion=plate_displacement_rise0.09.csv
echo done
