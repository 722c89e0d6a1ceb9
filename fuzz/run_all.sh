#!/usr/bin/env bash
# Runs every fuzz target for SECONDS_PER_TARGET seconds, one after the other, then prints a table
# of executions and coverage (cov:/ft: of libFuzzer's last status line) per target.
#
#   fuzz/run_all.sh SECONDS_PER_TARGET [TARGET...]
#
# New inputs go to fuzz/work/corpus/<target> (not committed); the committed seeds in
# fuzz/corpus/<target> are read, never written. Crashes land in fuzz/artifacts/<target>/.
# Logs: fuzz/work/logs/<target>.log. Needs nightly and cargo-fuzz (`cargo install cargo-fuzz`).
# Extra libFuzzer flags can be given in FUZZ_FLAGS (e.g. FUZZ_FLAGS="-jobs=2 -workers=2").
set -uo pipefail

secs=${1:?usage: fuzz/run_all.sh SECONDS_PER_TARGET [TARGET...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
cd "$here"
if [ $# -gt 0 ]; then
    targets=("$@")
else
    targets=(ghosts grid step checkpoint case_parser)
fi
mkdir -p work/logs
cargo +nightly fuzz build || exit 1

declare -A result
for t in "${targets[@]}"; do
    mkdir -p "work/corpus/$t" "corpus/$t"
    log="work/logs/$t.log"
    echo "== $t: ${secs}s (log $log)"
    # shellcheck disable=SC2086
    cargo +nightly fuzz run "$t" "work/corpus/$t" "corpus/$t" -- \
        -max_total_time="$secs" -timeout=30 -print_final_stats=1 ${FUZZ_FLAGS:-} >"$log" 2>&1
    rc=$?
    # Last status line: "#1234  REDUCE cov: 567 ft: 890 corp: ..." (or "DONE").
    last=$(grep -E '^#[0-9]+' "$log" | tail -n 1)
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    [ -n "$execs" ] || execs=$(printf '%s' "$last" | sed -E 's/^#([0-9]+).*/\1/')
    cov=$(printf '%s' "$last" | sed -nE 's/.*cov: ([0-9]+).*/\1/p')
    ft=$(printf '%s' "$last" | sed -nE 's/.*ft: ([0-9]+).*/\1/p')
    corp=$(printf '%s' "$last" | sed -nE 's/.*corp: ([0-9]+).*/\1/p')
    if [ "$rc" -eq 0 ]; then
        status=ok
    elif grep -q 'ERROR: libFuzzer: timeout' "$log"; then
        status="TIMEOUT (see $log)"
    else
        status="CRASH rc=$rc (see $log, fuzz/artifacts/$t/)"
    fi
    result[$t]="${execs:-?}|${cov:-?}|${ft:-?}|${corp:-?}|$status"
done

echo
printf '%-12s %12s %8s %8s %8s  %s\n' target execs cov ft corpus status
for t in "${targets[@]}"; do
    IFS='|' read -r e c f p s <<<"${result[$t]}"
    printf '%-12s %12s %8s %8s %8s  %s\n' "$t" "$e" "$c" "$f" "$p" "$s"
done
