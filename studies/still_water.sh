#!/usr/bin/env bash
# Still water: does the free surface stay where it is? Reproduces the tables of
# docs/reports/validation.md, "A free surface at rest" (recorded 2026-12-17).
#
# A 0.5 m tank, 0.2 m deep, three gauges (x = 0.125, 0.25, 0.375 m), 3 s, with each suspect of
# a drifting level switched on and off (`sph-host/examples/still_drift.rs` prints the rows; its
# defaults are the shipped cases' settings: Shepard every 10 steps, XSPH 0.5, laminar
# viscosity, Verlet with an Euler step every 40, ghost walls, h/dx = 1.5, C = 0.2).
#
# Usage: studies/still_water.sh [OUT_DIR]   (default target/studies/still_water; about 50 min
# on one core). Each variant's full record is OUT_DIR/<name>.txt; the table goes to stdout and
# OUT_DIR/table.md. With REUSE=1, a variant whose record is complete is not run again.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/studies/still_water}
mkdir -p "$out"
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} nice -n 19 cargo build --release -q -p sph-host \
    --example still_drift
bin=target/release/examples/still_drift

# name | what is switched | arguments
variants=(
    "base20|as shipped (Shepard every 10 steps)|ppd=20"
    "xsph_off20|XSPH off|ppd=20 xsph=off"
    "visc_none20|no viscosity|ppd=20 visc=none"
    "no_euler20|no Verlet Euler steps but the filtered ones|ppd=20 euler_every=1000000"
    "symplectic20|symplectic integrator|ppd=20 integ=symplectic"
    "euler20|explicit Euler, C = 0.1 (twice the steps)|ppd=20 integ=euler cfl=0.1"
    "dummy20|dummy walls|ppd=20 walls=dummy"
    "shep5_20|Shepard every 5 steps|ppd=20 shepard=5"
    "shep30_20|Shepard every 30 steps|ppd=20 shepard=30"
    "shep0_20|no filter|ppd=20 shepard=0"
    "mls20|MLS filter every 10 steps|ppd=20 filter=mls"
    "base10|as shipped|ppd=10"
    "mls10|MLS filter|ppd=10 filter=mls"
    "base40|as shipped|ppd=40"
    "shep0_40|no filter|ppd=40 shepard=0"
    "mls40|MLS filter|ppd=40 filter=mls"
    "molteni20|no filter, Molteni diffusion (delta 0.1)|ppd=20 shepard=0 diffusion=molteni"
    "fourtakas20|no filter, Fourtakas diffusion (delta 0.1)|ppd=20 shepard=0 diffusion=fourtakas"
    "molteni40|no filter, Molteni diffusion|ppd=40 shepard=0 diffusion=molteni"
    "fourtakas40|no filter, Fourtakas diffusion|ppd=40 shepard=0 diffusion=fourtakas"
    "mls_fourtakas40|MLS filter and Fourtakas diffusion|ppd=40 filter=mls diffusion=fourtakas"
    "mls_art40|MLS filter, artificial viscosity alpha = 0.01|ppd=40 filter=mls visc=artificial alpha=0.01"
    "shep_h2_40|as shipped, h/dx = 2|ppd=40 h_over_dx=2"
    "mls_h2_20|MLS filter, h/dx = 2|ppd=20 filter=mls h_over_dx=2"
    "mls_h2_40|MLS filter, h/dx = 2|ppd=40 filter=mls h_over_dx=2"
)

for v in "${variants[@]}"; do
    IFS='|' read -r name _ args <<<"$v"
    if [ "${REUSE:-0}" = 1 ] && grep -q drift_rate "$out/$name.txt" 2>/dev/null; then
        continue
    fi
    # shellcheck disable=SC2086
    nice -n 19 "$bin" $args t_end=3 every=0.25 >"$out/$name.txt" 2>&1 || true
done

# A row per variant: the mean level change from t = 0 over the three gauges at 1, 2 and 3 s
# (and the range over the gauges at 3 s), the largest change at any gauge and sample, the top
# row's gap to the second at 3 s, the fastest
# particle at 3 s, and the drift rate (least squares over 0-3 s).
{
    echo "| variant | ppd | level at 1 s [mm] | at 2 s | at 3 s (gauge range) | largest at any gauge, 0-3 s | top-row gap at 3 s [dx] | fastest at 3 s [mm/s] | drift rate [mm/s] |"
    echo "|---|---|---|---|---|---|---|---|---|"
    for v in "${variants[@]}"; do
        IFS='|' read -r name what args <<<"$v"
        f="$out/$name.txt"
        ppd=$(sed -n 's/.*ppd=\([0-9]*\).*/\1/p' <<<"$args")
        if grep -q '^# failed' "$f"; then
            echo "| $what | $ppd | $(grep '^# failed' "$f" | sed 's/^# //') ||||||"
            continue
        fi
        awk -v what="$what" -v ppd="$ppd" '
            /^ / { t = $1 + 0
                   a = ($6 < 0 ? -$6 : $6); b = ($7 < 0 ? -$7 : $7)
                   if (a > m) m = a
                   if (b > m) m = b
                   if (t > 0.99 && t < 1.01) l1 = $5
                   if (t > 1.99 && t < 2.01) l2 = $5
                   if (t > 2.99 && t < 3.01) { l3 = $5; lo = $6; hi = $7; gap = $10; u = $12 } }
            /drift_rate/ { r = $3 }
            END { printf "| %s | %s | %+.3f | %+.3f | %+.3f (%+.3f .. %+.3f) | %.3f | %.3f | %.1f | %+.4f |\n",
                         what, ppd, l1, l2, l3, lo, hi, m, gap, u, r }' "$f"
    done
} | tee "$out/table.md"
