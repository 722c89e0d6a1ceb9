#!/usr/bin/env bash
# Effects benchmark by instruction counts (callgrind counts instructions, not seconds, so the
# figures are exact and repeatable on a shared machine). For each variant of the still-water
# tank (750 particles, 100 steps): total instructions, and those of the pair loop alone
# (sph_kernel::forces::Neighbourhood::rates_chunk, inlined into Simulation::pair_loop).
# Usage: studies/effects_callgrind.sh   (needs valgrind)
set -eu
cd "$(dirname "$0")/.."
cargo build --release -p sph-host --example effects >/dev/null 2>&1
bin=target/release/examples/effects
printf '| variant | instructions (whole run) | pair loop | pair loop vs off |\n|---|---|---|---|\n'
base=""
for v in off laminar artificial xsph shepard hydrostatic gravity all; do
  out=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" "$v" >/dev/null 2>&1
  total=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",","",$1); print $1}')
  # The pair loop is inlined into Simulation::pair_loop's closure: sum its lines.
  pair=$(callgrind_annotate "$out" 2>/dev/null | grep 'pair_loop::{{closure}}' | awk '{gsub(",","",$1); s+=$1} END {print s}')
  [ -z "$base" ] && base=$pair
  ratio=$(awk -v a="$pair" -v b="$base" 'BEGIN { printf "%.3f", a / b }')
  printf '| %s | %s | %s | %s |\n' "$v" "$total" "$pair" "$ratio"
  rm -f "$out"
done
