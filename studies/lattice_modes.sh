#!/usr/bin/env bash
# Lattice modes of a still tank: which h/dx let rows or columns slide against each other, and
# how fast, measured beside the linear analysis of the square lattice (sph_host::analysis::lattice).
# Reproduces the table of docs/reports/validation.md, "Why some h/dx grow a lattice mode"
# (recorded 2026-12-17).
#
# A 0.5 m tank, 0.2 m deep, the shipped cases' settings (Shepard every 10 steps, XSPH 0.5,
# laminar viscosity, Verlet, ghost walls, C = 0.2) but for h/dx and XSPH as each row says.
# `sph-host/examples/lattice_mode.rs` makes each row.
#
# Usage: studies/lattice_modes.sh [OUT_DIR]   (default target/studies/lattice_modes; about
# 15 min on one core). Each variant's series is OUT_DIR/<name>.txt; the table goes to stdout
# and OUT_DIR/table.md. With REUSE=1, a finished variant is not run again.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/studies/lattice_modes}
mkdir -p "$out"
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} nice -n 19 cargo build --release -q -p sph-host \
    --example lattice_mode
bin=target/release/examples/lattice_mode

# name | arguments
variants=(
    "h13_20|ppd=20 h_over_dx=1.3 t_end=2"
    "h14_40|ppd=40 h_over_dx=1.4 t_end=4"
    "h1414_40|ppd=40 h_over_dx=1.414 t_end=4"
    "h15_20|ppd=20 h_over_dx=1.5 t_end=5"
    "h15_40|ppd=40 h_over_dx=1.5 t_end=3"
    "h15_40_noxsph|ppd=40 h_over_dx=1.5 t_end=2 xsph=off"
    "h20_40|ppd=40 h_over_dx=2 t_end=3"
)

for v in "${variants[@]}"; do
    IFS='|' read -r name args <<<"$v"
    if [ "${REUSE:-0}" = 1 ] && grep -q growth_cols "$out/$name.txt" 2>/dev/null; then
        continue
    fi
    # shellcheck disable=SC2086
    nice -n 19 "$bin" $args >"$out/$name.txt" 2>&1 || true
done

# A row per variant: the analysis's least stable mode (wavenumber over pi/dx, stiffness) and
# e-folding rate at the bed's pressure with XSPH's share; the measured rates of the rows' and
# columns' amplitudes, the wavenumber of the rows' mode while it grows (at 1e-3 mm/s) and the
# first time the rows' amplitude passes 1 mm/s.
{
    echo "| h/dx | ppd | XSPH | least stable mode, k dx/pi | stiffness | predicted at the bed [1/s] | measured, rows [1/s] | columns [1/s] | rows' k dx/pi while growing | rows pass 1 mm/s at [s] |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for v in "${variants[@]}"; do
        IFS='|' read -r name args <<<"$v"
        awk -v args="$args" '
            /^# ppd/ { ppd = $3 }
            /^# least_stable/ { k = $4 " " $5; stiff = $NF }
            /^# predicted_per_s/ { bed = $4 }
            /^# growth_rows/ { rows = $NF }
            /^# growth_cols/ { cols = $NF }
            /^ *[0-9]/ {
                if (!krow && $2 > 1e-3) krow = $3
                if (!t1 && $2 > 1) t1 = $1
            }
            END {
                h = args; sub(/.*h_over_dx=/, "", h); sub(/ .*/, "", h)
                x = (args ~ /xsph=off/) ? "off" : "0.5"
                gsub(/[\[\],]/, "", k)
                printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", h, ppd, x, k, stiff, bed, rows, cols, krow ? krow : "-", t1 ? t1 : "-"
            }' "$out/$name.txt"
    done
} | tee "$out/table.md"
