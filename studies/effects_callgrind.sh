#!/usr/bin/env bash
# Effects benchmark. Instruction counts (callgrind counts instructions, not seconds, so the
# figures are exact and repeatable on a shared machine) for each variant of the still-water
# tank (750 particles, 100 steps): total instructions, and the inclusive count of the pair loop
# (Simulation::pair_loop: the generic loop with the variant's terms). The `baseline` row is
# the hand-written loop (continuity and pressure, no generic terms; examples/effects.rs
# baseline_rates, one neighbour at a time in the kernel's order of sums) run over the
# neighbourhood of each of the `off` run's 100 steps, compared with the generic `off` loop run
# on the same neighbourhoods in the same process (generic_off_rates). Valgrind runs no AVX-512:
# the counts are of the AVX2 path where the CPU has it (SPH's widest path under valgrind). Then wall times from one `effects time` run (every variant
# interleaved, medians over ROUNDS rounds): the whole run and one pair loop, as ratios to `off`.
# Usage: studies/effects_callgrind.sh [ROUNDS]   (needs valgrind; ROUNDS default 31)
set -eu
cd "$(dirname "$0")/.."
rounds=${1:-31}
cargo build --release -p sph-host --example effects >/dev/null 2>&1
bin=target/release/examples/effects
times=$(mktemp)
"$bin" time "$rounds" >"$times"
incl() { callgrind_annotate --inclusive=yes "$1" 2>/dev/null | grep -F "$2 [" | head -1 | awk '{gsub(",","",$1); print $1}'; }
printf '| variant | instructions (whole run) | pair loop | pair loop vs off | wall time, whole run vs off | wall time, pair loop vs off |\n|---|---|---|---|---|---|\n'
base=""
for v in off baseline laminar artificial xsph shepard hydrostatic gravity all; do
  out=$(mktemp)
  run=$v
  valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" "$run" >/dev/null 2>&1
  total=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
  case $v in
    baseline) pair=$(incl "$out" "effects::baseline_rates"); ref=$(incl "$out" "effects::generic_off_rates"); total="(off + checks)" ;;
    *) pair=$(incl "$out" "Simulation<R>::pair_loop"); ref=$base ;;
  esac
  [ -z "$base" ] && base=$pair && ref=$pair
  ratio=$(awk -v a="$pair" -v b="$ref" 'BEGIN { printf "%.4f", a / b }')
  [ "$v" = baseline ] && ratio="$ratio (vs generic off, same neighbourhoods: $ref)"
  wt=$(awk -F'|' -v v=" $v " '$2 == v { gsub(/ /, "", $4); gsub(/ /, "", $6); print $4 "|" $6 }' "$times")
  printf '| %s | %s | %s | %s | %s | %s |\n' "$v" "$total" "$pair" "$ratio" "${wt%%|*}" "${wt##*|}"
  rm -f "$out"
done
echo
cat "$times"
rm -f "$times"
