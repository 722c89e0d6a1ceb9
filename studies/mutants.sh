#!/usr/bin/env bash
# Mutation testing of the kernel's physics modules with cargo-mutants: each mutant (one operator
# or return value changed in one function) is built and the kernel's own tests are run against
# it; a mutant that no test fails on is "missed". The golden-file test (tests/tiny_scene.rs) and
# the doc tests are left out, so that a caught mutant is caught by a test that checks physics or
# geometry, not by a pinned hash. Results per module and the survivors: docs/reports/testing.md.
#
# Usage: studies/mutants.sh [MODULE...]   (default: terms eos wendland boundary motion)
# ITERATE=1 re-tests only the mutants a previous run in the same folder did not catch.
# Output: target/mutants/MODULE/mutants.out/{caught,missed,timeout,unviable}.txt and one
# summary line per module on stdout. CPU-hungry: one job, debug builds; about 10-20 s a mutant
# on one free core (terms 113, eos 58, wendland 89, boundary 262, motion 37 mutants on
# 2026-12-17). Needs cargo-mutants (`cargo install cargo-mutants --locked`).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo-mutants >/dev/null; then
  echo "cargo-mutants is not installed: cargo install cargo-mutants --locked" >&2
  exit 2
fi
modules=("$@")
[ ${#modules[@]} -gt 0 ] || modules=(terms eos wendland boundary motion)
tests=(--lib)
for t in sph-kernel/tests/*.rs; do
  name=$(basename "$t" .rs)
  [ "$name" = tiny_scene ] && continue # the golden hash
  tests+=("--test=$name")
done
for m in "${modules[@]}"; do
  src="sph-kernel/src/$m.rs"
  [ -f "$src" ] || { echo "no module $src" >&2; exit 2; }
  out="target/mutants/$m"
  mkdir -p "$out"
  args=()
  for t in "${tests[@]}"; do args+=("--cargo-test-arg=$t"); done
  # Exit status 2 (missed) and 3 (timeouts) are results, not failures of the script.
  rc=0
  cargo mutants --file "$src" --test-package sph-kernel -j 1 --timeout 60 --build-timeout 600 \
    --no-shuffle --output "$out" ${ITERATE:+--iterate} "${args[@]}" >"$out/log.txt" 2>&1 || rc=$?
  case $rc in
    0 | 2 | 3) ;;
    *) echo "cargo mutants failed on $src (exit $rc): see $out/log.txt" >&2; exit "$rc" ;;
  esac
  d="$out/mutants.out"
  n() { if [ -f "$d/$1.txt" ]; then grep -c . "$d/$1.txt" || true; else echo 0; fi; }
  caught=$(n caught) missed=$(n missed) timeout=$(n timeout) unviable=$(n unviable)
  if [ -f "$d/previously_caught.txt" ]; then
    # An ITERATE run: previously_caught.txt lists the earlier run's caught and unviable ones.
    prev_unviable=0
    [ -f "$out/mutants.out.old/unviable.txt" ] && prev_unviable=$(grep -c . "$out/mutants.out.old/unviable.txt" || true)
    caught=$((caught + $(grep -c . "$d/previously_caught.txt" || true) - prev_unviable))
    unviable=$((unviable + prev_unviable))
  fi
  viable=$((caught + missed + timeout))
  share=$(awk -v c=$((caught + timeout)) -v v=$viable 'BEGIN { printf "%.1f", v ? 100 * c / v : 0 }')
  echo "$m: caught $caught, timeout $timeout, missed $missed, unviable $unviable: caught share $share % of $viable viable"
done
