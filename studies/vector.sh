#!/usr/bin/env bash
# The vector pair loop beside an older binary, on one machine in one run: interleaved rounds of
#  - DualSPHysics's dam break (cases/dam_break.toml, dx 0.01, h/dx 1.414, 20,000 particles),
#    300 steps, 1 and 2 threads: OLD, NEW on every vector path this CPU has, NEW in f32;
#  - the paper's largest scene (cases/fault_rupture.toml, 7.5 m tank, dx 0.003, 250,000
#    particles), 300 steps, 2 threads: OLD and NEW.
# Prints each configuration's median particle-steps/s (summary.csv's particle_steps_per_s:
# the time loop only) over ROUNDS rounds, its range, and the ratio of medians to OLD.
#
#   studies/vector.sh OLD_SPH NEW_SPH [ROUNDS]      (default 5 rounds; nothing else running)
set -euo pipefail
cd "$(dirname "$0")/.."
old=$1
new=$2
rounds=${3:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
dam=(run cases/dam_break.toml --dx 0.01 --set h_over_dx=1.414 --set run.max_steps=300
  --set 'run.snapshots=[]' --t-end 10 --quiet --force)
big=(run cases/fault_rupture.toml --dx 0.003 --set tank.length=7.5 --set run.max_steps=300
  --set 'run.snapshots=[]' --quiet --force)
paths=$("$new" run --help | grep -q vector-path && echo "scalar avx2 avx512" || echo "")
configs=()
for t in 1 2; do
  configs+=("dam|$t|old|" "dam|$t|new|auto" "dam|$t|new-f32|auto")
  for p in $paths; do configs+=("dam|$t|new|$p"); done
done
configs+=("big|2|old|" "big|2|new|auto")
rate() { awk -F, '$1 == "particle_steps_per_s" {print $2}' "$1/summary.csv"; }
for r in $(seq "$rounds"); do
  for c in "${configs[@]}"; do
    IFS='|' read -r scene t bin path <<<"$c"
    args=()
    [ "$scene" = dam ] && args=("${dam[@]}") || args=("${big[@]}")
    exe=$new
    [ "$bin" = old ] && exe=$old
    [ "$bin" = new-f32 ] && args+=(--set precision=\"f32\")
    [ -n "$path" ] && [ "$path" != auto ] && args+=(--vector-path "$path")
    if "$exe" "${args[@]}" --threads "$t" --out "$tmp/o" >/dev/null 2>&1 ||
      [ -f "$tmp/o/summary.csv" ]; then
      echo "$c $(rate "$tmp/o") $(awk -F, '$1 == "vector_path" {print $2}' "$tmp/o/summary.csv")" >>"$tmp/rates"
    else
      echo "$c failed" >&2
    fi
    rm -rf "$tmp/o"
  done
done
printf '| scene | threads | binary | path | median particle-steps/s | range | vs OLD (medians) |\n|---|---|---|---|---|---|---|\n'
declare -A base
for c in "${configs[@]}"; do
  vals=$(awk -v c="$c" '$1 == c {print $2}' "$tmp/rates" | sort -g)
  n=$(echo "$vals" | grep -c . || true)
  [ "$n" -eq 0 ] && continue
  med=$(echo "$vals" | awk -v n="$n" 'NR == int((n + 1) / 2) {print}')
  lo=$(echo "$vals" | head -1)
  hi=$(echo "$vals" | tail -1)
  IFS='|' read -r scene t bin path <<<"$c"
  ran=$(awk -v c="$c" '$1 == c {print $3}' "$tmp/rates" | head -1)
  [ "$bin" = old ] && base[$scene$t]=$med
  ratio=$(awk -v a="$med" -v b="${base[$scene$t]:-$med}" 'BEGIN { printf "%.2fx", a / b }')
  printf '| %s | %s | %s | %s | %.2f M | %.2f-%.2f M | %s |\n' "$scene" "$t" "$bin" "${ran:-$path}" \
    "$(awk -v v="$med" 'BEGIN{print v/1e6}')" "$(awk -v v="$lo" 'BEGIN{print v/1e6}')" \
    "$(awk -v v="$hi" 'BEGIN{print v/1e6}')" "$ratio"
done
