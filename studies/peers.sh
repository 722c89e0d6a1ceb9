#!/usr/bin/env bash
# This solver and PySPH on the 2D dam break, in one run on one machine.
#
#   studies/peers.sh PYSPH_VENV [WORK_DIR]
#
# PYSPH_VENV: a venv with pysph==1.0b2:
#   python3 -m venv peers-venv && . peers-venv/bin/activate
#   pip install -U pip setuptools wheel
#   pip install cython numpy mako cyarray compyle beaker pytools
#   pip install --no-build-isolation pysph==1.0b2      # builds its Cython extensions: ~4 min
# Runs:
#  1. `sph` on cases/dam_break.toml at DualSPHysics's resolution and smoothing length
#     (dx = 0.01, h/dx = 1.414), 1 and 2 threads, best of REPEAT runs of STEPS steps;
#  2. `sph` at PySPH's settings (dx = 0.0075, h/dx = 1.3, artificial viscosity 0.1, XSPH 0.5),
#     the same way;
#  3. studies/pysph_bench.sh at dx = 0.015 and 0.0075, 1 and 2 threads.
# Throughput is fluid particle-steps per second of the time loop (sph's summary.csv; PySPH's
# fluid_ps_per_s column). The machine must be otherwise idle (pysph_bench.sh waits for it).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${1:?usage: studies/peers.sh PYSPH_VENV [WORK_DIR]}
work=${2:-$(mktemp -d)}
steps=${STEPS:-400}
repeat=${REPEAT:-3}
cargo build --release -p sph-host >/dev/null 2>&1
bin=target/release/sph
best() { # threads args...
  local t=$1 b=0 r; shift
  for _ in $(seq "$repeat"); do
    rm -rf "$work/sph"
    "$bin" run cases/dam_break.toml --set "run.max_steps=$steps" --set 'run.snapshots=[]' \
      --t-end 10 --threads "$t" --quiet --out "$work/sph" "$@" >/dev/null 2>&1
    r=$(awk -F, '$1 == "particle_steps_per_s" {print $2}' "$work/sph/summary.csv")
    b=$(awk -v a="$b" -v c="$r" 'BEGIN {print (c > a) ? c : a}')
  done
  n=$(awk -F, '$1 == "particles" {print $2}' "$work/sph/summary.csv")
  printf '%s\t%s\t%s\t%.2f M\n' "$*" "$n" "$t" "$(awk -v b="$b" 'BEGIN {print b / 1e6}')"
}
printf 'sph settings\tfluid particles\tthreads\tparticle-steps/s\n'
for t in 1 2; do best "$t" --dx 0.01 --set h_over_dx=1.414; done
for t in 1 2; do
  best "$t" --dx 0.0075 --set h_over_dx=1.3 --set viscosity.alpha=0.1 --set xsph.eps=0.5
done
DXS="0.015 0.0075" REPS=1 EXTRA_KERNELS="" bash studies/pysph_bench.sh "$venv" "$work/pysph"
