#!/usr/bin/env bash
# Scaling and memory table: the dam break (DualSPHysics's geometry, h/dx = 1.414) at
# spacings from 10,000 to 1,000,000 fluid particles, STEPS steps each (snapshots off), on
# THREADS threads. Prints particles, time-stepping throughput (summary.csv's
# particle_steps_per_s: the time loop only), ns per particle-step, peak resident memory
# (/usr/bin/time -f %M) and bytes per particle. The best of REPEAT runs is kept (the machine is
# shared: compare rows of one run, as ratios).
#
#   studies/scaling.sh [THREADS] [STEPS] [REPEAT]      (defaults 1, 40, 2)
set -euo pipefail
cd "$(dirname "$0")/.."
threads=${1:-1}
steps=${2:-40}
repeat=${3:-2}
cargo build --release -p sph-host >/dev/null 2>&1
bin=target/release/sph
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '| dx [m] | particles | particle-steps/s | ns per particle-step | peak RSS [MB] | bytes per particle |\n'
printf '|---|---|---|---|---|---|\n'
for dx in 0.01414 0.01 0.005 0.003162 0.002 0.001414; do
  best=0
  rss=0
  for _ in $(seq "$repeat"); do
    rm -rf "$tmp/out"
    /usr/bin/time -o "$tmp/time" -f '%M' "$bin" run cases/dam_break.toml --dx "$dx" \
      --set h_over_dx=1.414 --set "run.max_steps=$steps" --set 'run.snapshots=[]' \
      --t-end 10 --threads "$threads" --quiet --out "$tmp/out" >/dev/null 2>&1
    r=$(awk -F, '$1 == "particle_steps_per_s" {print $2}' "$tmp/out/summary.csv")
    n=$(awk -F, '$1 == "particles" {print $2}' "$tmp/out/summary.csv")
    m=$(tail -n 1 "$tmp/time")
    best=$(awk -v a="$best" -v b="$r" 'BEGIN {print (b > a) ? b : a}')
    rss=$m
  done
  awk -v dx="$dx" -v n="$n" -v r="$best" -v m="$rss" 'BEGIN {
    printf "| %s | %d | %.2f M | %.0f | %.0f | %.0f |\n", dx, n, r / 1e6, 1e9 / r, m / 1024, m * 1024 / n }'
done
