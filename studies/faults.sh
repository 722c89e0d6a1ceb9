#!/usr/bin/env bash
# Fault injection (docs/reports/reliability.md): `kill -9` at random moments, and SIGINT, SIGTERM and
# SIGHUP part way, of `sph run` on the still-water tank (dx = 0.01 m to 0.4 s, checkpoints every
# 25 steps, three snapshots, one thread), and two runs started into one folder. Prints a table:
# trials tried, held, failed.
#
# A kill -9 trial holds when every file the killed run left under its final name is complete
# (each snapshot byte-identical to the uninterrupted run's; summary.csv, if any, says ok) and
# the next run in the folder (a resume from checkpoint.bin when there is one, else a fresh
# start) ends with the uninterrupted run's state hash, its snapshots identical too, and no
# temporary file left. A signal trial holds when the run exits 128 + the signal with
# summary.csv saying `status,interrupted` and a checkpoint whose resume gives the uninterrupted
# hash (or, signalled too late, simply finished with that hash). A two-run trial holds when
# the second run is refused (exit 2) and the first ends with the uninterrupted hash.
#
#
# Then the groups of the folder's lifecycle, the limits and sweeps, EACH trials each (the
# limits once each): a reused folder (a run with other settings and snapshots is refused with
# exit 2, the earlier files intact; with --force none of them is left); a forgotten --resume
# (SIGTERM part way; the same command without --resume is refused with exit 2, the checkpoint
# unchanged, and the resume gives the uninterrupted hash); the memory limits (`ulimit -v`,
# `ulimit -d` against a case needing more: exit 2, no folder) and --threads 100000 (exit 2
# within 10 s, no folder); nohup (SIGHUP to a run started under nohup: exit 0, the
# uninterrupted hash); sweep signals (a two-point sweep signalled part way exits 128 + the
# signal with a partial table; its rerun exits 0 and the long point has the uninterrupted
# hash); sweep locks (a second sweep into a running sweep's folder is refused with exit 2).
#
#   studies/faults.sh [KILLS] [SIGNALS_EACH] [PAIRS] [SEED] [EACH]   (defaults 30, 3, 3, 1, 3)
set -euo pipefail
cd "$(dirname "$0")/.."
kills=${1:-30}
each=${2:-3}
pairs=${3:-3}
RANDOM=${4:-1}
each_new=${5:-3}
cargo build --release -p sph-host >/dev/null 2>&1
bin=$PWD/target/release/sph
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(run cases/still_water.toml --set dx=0.01 --t-end 0.4 --threads 1 --quiet
  --set 'run.snapshots=[0.1, 0.2, 0.3]')
hash_of() { sed -n 's/^state-hash: //p' "$1"; }

"$bin" "${args[@]}" --out "$tmp/ref" >"$tmp/ref.out"
ref=$(hash_of "$tmp/ref.out")

# Every snapshot in $1 is the reference's, byte for byte.
snapshots_match() {
  local f
  for f in "$1"/snapshot_t*.csv "$1"/snapshot_t*.vtk; do
    [ -e "$f" ] || continue
    cmp -s "$f" "$tmp/ref/$(basename "$f")" || { echo "  $f differs" >&2; return 1; }
  done
}
no_temporaries() { ! compgen -G "$1/*.sph-tmp" >/dev/null; }

k_held=0 k_failed=0 k_resumed=0
for i in $(seq "$kills"); do
  d=$tmp/k$i
  "$bin" "${args[@]}" --checkpoint-every 25 --out "$d" >/dev/null 2>&1 &
  pid=$!
  # 0 to 4 s (the run takes about 4 s alone on a core).
  sleep "$((RANDOM % 4)).$(printf %03d $((RANDOM % 1000)))"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  ok=1
  snapshots_match "$d" || ok=0
  if [ -e "$d/summary.csv" ] && ! grep -qx 'status,ok' "$d/summary.csv"; then ok=0; fi
  if [ -e "$d/checkpoint.bin" ]; then
    k_resumed=$((k_resumed + 1))
    "$bin" "${args[@]}" --out "$d" --resume "$d/checkpoint.bin" >"$d.out" 2>"$d.err" || ok=0
  else
    "$bin" "${args[@]}" --out "$d" >"$d.out" 2>"$d.err" || ok=0
  fi
  [ "$(hash_of "$d.out")" = "$ref" ] || ok=0
  snapshots_match "$d" || ok=0
  no_temporaries "$d" || ok=0
  if [ "$ok" = 1 ]; then
    k_held=$((k_held + 1))
  else
    k_failed=$((k_failed + 1))
    echo "  kill trial $i failed" >&2
  fi
done

declare -A s_held s_failed
for sig in INT TERM HUP; do
  s_held[$sig]=0 s_failed[$sig]=0
  case $sig in INT) code=130 ;; TERM) code=143 ;; HUP) code=129 ;; esac
  for i in $(seq "$each"); do
    d=$tmp/s$sig$i
    "$bin" "${args[@]}" --out "$d" >"$d.run" 2>"$d.err" &
    pid=$!
    sleep "0.$((200 + RANDOM % 800))"  # 0.2 to 1 s
    kill -"$sig" "$pid" 2>/dev/null || true
    rc=0
    wait "$pid" || rc=$?
    ok=1
    if [ "$rc" = "$code" ]; then
      grep -qx 'status,interrupted' "$d/summary.csv" || ok=0
      grep -q '^resume with: ' "$d.err" || ok=0
      "$bin" "${args[@]}" --out "$d" --resume "$d/checkpoint.bin" >"$d.out" 2>&1 || ok=0
      [ "$(hash_of "$d.out")" = "$ref" ] || ok=0
    elif [ "$rc" = 0 ]; then
      [ "$(hash_of "$d.run")" = "$ref" ] || ok=0
    else
      ok=0
    fi
    snapshots_match "$d" || ok=0
    no_temporaries "$d" || ok=0
    if [ "$ok" = 1 ]; then
      s_held[$sig]=$((s_held[$sig] + 1))
    else
      s_failed[$sig]=$((s_failed[$sig] + 1))
      echo "  SIG$sig trial $i failed (exit $rc)" >&2
    fi
  done
done

p_held=0 p_failed=0
for i in $(seq "$pairs"); do
  d=$tmp/p$i
  "$bin" "${args[@]}" --out "$d" >"$d.a" 2>&1 &
  pid=$!
  while [ ! -e "$d/run.csv" ]; do sleep 0.01; done
  rc=0
  "$bin" run cases/still_water.toml --set dx=0.02 --t-end 0.05 --quiet --out "$d" \
    >/dev/null 2>&1 || rc=$?
  wait "$pid" || true
  if [ "$rc" = 2 ] && [ "$(hash_of "$d.a")" = "$ref" ]; then
    p_held=$((p_held + 1))
  else
    p_failed=$((p_failed + 1))
  fi
done

# The groups of the folder's lifecycle, the limits and sweeps.
declare -A g_tried g_held
groups=(reused forgotten memory threads nohup sweep_signal sweep_lock)
for g in "${groups[@]}"; do g_tried[$g]=0 g_held[$g]=0; done
tally() { g_tried[$1]=$((g_tried[$1] + 1)); [ "$2" = 1 ] && g_held[$1]=$((g_held[$1] + 1)); true; }
short=(run cases/still_water.toml --threads 1 --quiet)

for i in $(seq "$each_new"); do
  d=$tmp/r$i
  ok=1
  "$bin" "${short[@]}" --set dx=0.02 --t-end 0.3 --set 'run.snapshots=[0.1, 0.2, 0.3]' \
    --out "$d" >/dev/null 2>&1 || ok=0
  rc=0
  "$bin" "${short[@]}" --set dx=0.03 --t-end 0.15 --set 'run.snapshots=[0.1]' --out "$d" \
    >/dev/null 2>"$d.err" || rc=$?
  { [ "$rc" = 2 ] && grep -q snapshot_t0.200 "$d.err" && [ -e "$d/snapshot_t0.300.csv" ]; } || ok=0
  "$bin" "${short[@]}" --set dx=0.03 --t-end 0.15 --set 'run.snapshots=[0.1]' --out "$d" \
    --force >/dev/null 2>&1 || ok=0
  ! compgen -G "$d/snapshot_t0.[23]*" >/dev/null || ok=0
  tally reused $ok
done

for i in $(seq "$each_new"); do
  d=$tmp/f$i
  "$bin" "${args[@]}" --out "$d" >/dev/null 2>&1 &
  pid=$!
  sleep "0.$((300 + RANDOM % 600))"
  kill -TERM "$pid" 2>/dev/null || true
  rc=0
  wait "$pid" || rc=$?
  ok=1
  if [ "$rc" = 143 ]; then
    cp "$d/checkpoint.bin" "$d.ck"
    rc=0
    "$bin" "${args[@]}" --out "$d" >/dev/null 2>"$d.err" || rc=$?
    { [ "$rc" = 2 ] && grep -q 'resume with: ' "$d.err" && cmp -s "$d/checkpoint.bin" "$d.ck"; } || ok=0
    "$bin" "${args[@]}" --out "$d" --resume "$d/checkpoint.bin" >"$d.out" 2>&1 || ok=0
    [ "$(hash_of "$d.out")" = "$ref" ] || ok=0
  else
    ok=0
  fi
  tally forgotten $ok
done

for lim in "-v 300000" "-d 300000"; do
  d=$tmp/m${lim:1:1}
  rc=0
  (ulimit $lim && exec "$bin" run cases/still_water.toml --dx 3e-4 --t-end 0.0001 --threads 1 \
    --quiet --out "$d") >/dev/null 2>&1 || rc=$?
  ok=0
  [ "$rc" = 2 ] && [ ! -e "$d" ] && ok=1
  tally memory $ok
done
d=$tmp/t
rc=0
start=$SECONDS
"$bin" "${short[@]}" --threads 100000 --out "$d" >/dev/null 2>&1 || rc=$?
ok=0
[ "$rc" = 2 ] && [ ! -e "$d" ] && [ $((SECONDS - start)) -lt 10 ] && ok=1
tally threads $ok

for i in $(seq "$each_new"); do
  d=$tmp/n$i
  nohup "$bin" "${args[@]}" --out "$d" >"$d.out" 2>/dev/null &
  pid=$!
  sleep "0.$((300 + RANDOM % 600))"
  kill -HUP "$pid" 2>/dev/null || true
  rc=0
  wait "$pid" || rc=$?
  ok=0
  [ "$rc" = 0 ] && [ "$(hash_of "$d.out")" = "$ref" ] && ok=1
  tally nohup $ok
done

cat >"$tmp/sweep.toml" <<EOF
base = "$PWD/cases/still_water.toml"
set = ["run.t_end=0.4"]
[grid]
dx = [0.01, 0.03]
EOF
# Not SIGINT: a background job of a non-interactive shell starts with SIGINT ignored, and
# sph leaves a signal ignored at its start alone.
sigs=(TERM HUP)
for i in $(seq "$each_new"); do
  d=$tmp/w$i
  sig=${sigs[$(((i - 1) % 2))]}
  case $sig in INT) code=130 ;; TERM) code=143 ;; HUP) code=129 ;; esac
  "$bin" sweep "$tmp/sweep.toml" --jobs 1 --out "$d" >/dev/null 2>"$d.err" &
  pid=$!
  while [ ! -e "$d/points/0000/run.csv" ]; do sleep 0.01; done
  rc=0
  "$bin" sweep "$tmp/sweep.toml" --jobs 1 --out "$d" >/dev/null 2>&1 || rc=$?
  ok=0
  [ "$rc" = 2 ] && ok=1
  tally sweep_lock $ok
  sleep "0.$((300 + RANDOM % 600))"
  kill -"$sig" "$pid" 2>/dev/null || true
  rc=0
  wait "$pid" || rc=$?
  ok=1
  { [ "$rc" = "$code" ] && grep -q partial "$d.err" && grep -q interrupted "$d/sweep.csv"; } || ok=0
  "$bin" sweep "$tmp/sweep.toml" --jobs 1 --out "$d" >/dev/null 2>&1 || ok=0
  grep -qx "state_hash,$ref" "$d/points/0000/summary.csv" || ok=0
  tally sweep_signal $ok
done

printf '| trial | tried | held | failed |\n|---|---|---|---|\n'
printf '| kill -9 at a random moment (%d of them resumed from a checkpoint) | %d | %d | %d |\n' \
  "$k_resumed" "$kills" "$k_held" "$k_failed"
for sig in INT TERM HUP; do
  printf '| SIG%s part way, then resume | %d | %d | %d |\n' \
    "$sig" "$each" "${s_held[$sig]}" "${s_failed[$sig]}"
done
printf '| a second run into a running folder | %d | %d | %d |\n' "$pairs" "$p_held" "$p_failed"
declare -A label=(
  [reused]="a reused folder: refused with other outputs, cleared with --force"
  [forgotten]="a forgotten --resume after SIGTERM: refused, checkpoint kept, then resumed"
  [memory]="ulimit -v, ulimit -d below the case's buffers: refused before the run"
  [threads]="--threads 100000: refused before anything is written"
  [nohup]="SIGHUP to a run under nohup: ignored, the run finishes"
  [sweep_signal]="SIGTERM or SIGHUP to a sweep, then its rerun"
  [sweep_lock]="a second sweep into a running sweep's folder"
)
for g in "${groups[@]}"; do
  printf '| %s | %d | %d | %d |\n' "${label[$g]}" "${g_tried[$g]}" "${g_held[$g]}" \
    "$((g_tried[$g] - g_held[$g]))"
done
