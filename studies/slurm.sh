#!/usr/bin/env bash
# A sweep under a real Slurm on one machine (docs/reference/sweeps.md, "Slurm"): installs Debian's Slurm
# and MUNGE when missing, starts a one-node cluster (munged, slurmctld and slurmd on localhost),
# submits the sweep as a job array (sbatch --array=1-TASKS, one shard a task, `--shard slurm`),
# merges in a job that depends on the array, then runs the same sweep in one process and checks
# that the two tables are equal apart from the timing columns. Stops the daemons it started at
# the end (KEEP_SLURM=1 leaves them running).
#
#   studies/slurm.sh [SWEEP.toml] [TASKS] [OUT_DIR]
#       default: cases/sweeps/accuracy_dam_break.toml (32 points), 4 tasks, out/slurm
#
# Needs: Debian (apt-get), root (it installs packages and starts daemons), and the Rust
# toolchain of rust-toolchain.toml to build `sph`. Exit status 0 when the tables agree.
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-cases/sweeps/accuracy_dam_break.toml}
tasks=${2:-4}
out=$(realpath -m "${3:-out/slurm}")
start=$(date +%s)
say() { echo "[$(( $(date +%s) - start )) s] $*"; }

if [ "$(id -u)" != 0 ]; then
  echo "studies/slurm.sh: run as root (it installs Slurm and starts its daemons)" >&2
  exit 2
fi
for c in slurmctld slurmd sbatch munged; do
  if ! command -v "$c" >/dev/null; then
    say "installing slurmctld, slurmd, slurm-client and munge (apt-get)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurmctld slurmd slurm-client munge >/dev/null
    break
  fi
done

say "building sph"
cargo build --release -p sph-host >/dev/null
sph=$(realpath target/release/sph)
sweep=$(realpath "$sweep")

# --- a one-node cluster on localhost ---------------------------------------------------------
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
if [ ! -s /etc/munge/munge.key ]; then
  mungekey --create --keyfile=/etc/munge/munge.key
  chown munge:munge /etc/munge/munge.key
  chmod 400 /etc/munge/munge.key
fi
mkdir -p /run/munge /var/log/munge /var/lib/munge /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
chown munge:munge /run/munge /var/log/munge /var/lib/munge
cat > /etc/slurm/slurm.conf <<EOF
# Written by studies/slurm.sh: one node, this machine, on localhost.
ClusterName=sph
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

started=()
stop() {
  if [ "${KEEP_SLURM:-0}" = 1 ]; then
    say "leaving ${started[*]:-nothing} running (KEEP_SLURM=1)"
    return
  fi
  for p in "${started[@]}"; do
    local pidfile=/run/$p.pid
    [ "$p" = munged ] && pidfile=/run/munge/munged.pid
    if [ -s "$pidfile" ]; then kill "$(cat "$pidfile")" 2>/dev/null || true; fi
  done
  say "stopped ${started[*]:-nothing}"
}
trap stop EXIT
if ! munge -n </dev/null >/dev/null 2>&1; then
  say "starting munged"
  runuser -u munge -- /usr/sbin/munged
  started+=(munged)
fi
munge -n | unmunge >/dev/null
if ! scontrol ping 2>/dev/null | grep -q UP; then
  say "starting slurmctld"
  slurmctld -c -i
  started+=(slurmctld)
fi
if ! pgrep -x slurmd >/dev/null; then
  say "starting slurmd"
  slurmd
  started+=(slurmd)
fi
for _ in $(seq 60); do
  if sinfo -h -o %T 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; then break; fi
  sleep 1
done
sinfo
sinfo -h -o %T | grep -Eq '^(idle|mixed|allocated)' || { echo "the node did not come up" >&2; exit 1; }

# --- the sweep as a job array, then the merge as a job that waits for it ---------------------
rm -rf "$out"
mkdir -p "$out/logs"
say "sweep $(basename "$sweep"): sbatch --array=1-$tasks into $out/shards"
array=$(sbatch --parsable --array="1-$tasks" --cpus-per-task=1 --job-name=sweep \
  --output="$out/logs/%A_%a.out" --chdir="$PWD" \
  --wrap="'$sph' sweep '$sweep' --out '$out/shards' --jobs 1 --shard slurm --keep-going")
say "array job $array submitted; the merge waits for it (--dependency=afterany)"
sbatch --parsable --wait --dependency="afterany:$array" --job-name=merge \
  --output="$out/logs/merge.out" --chdir="$PWD" \
  --wrap="'$sph' sweep merge '$out/shards' --keep-going" >/dev/null
say "array and merge done"
for f in "$out"/logs/*.out; do
  echo "--- $(basename "$f")"
  cat "$f"
done

# --- the same sweep in one process -------------------------------------------------------------
say "the same sweep in one process (--jobs $cpus) into $out/single"
"$sph" sweep "$sweep" --out "$out/single" --jobs "$cpus" --keep-going

untimed() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i != "wall_s" && $i != "particle_steps_per_s") keep[++n] = i }
           { s = ""; for (j = 1; j <= n; j++) s = s (j > 1 ? "," : "") $keep[j]; print s }' "$1"
}
rows=$(( $(wc -l < "$out/single/sweep.csv") - 1 ))
if diff <(untimed "$out/shards/sweep.csv") <(untimed "$out/single/sweep.csv") >"$out/diff.txt"; then
  say "EQUAL: the merged table of $tasks Slurm array tasks equals the single-process table ($rows points; every column but wall_s and particle_steps_per_s)"
else
  say "DIFFERENT: see $out/diff.txt"
  head -20 "$out/diff.txt"
  exit 1
fi
