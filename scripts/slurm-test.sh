#!/usr/bin/env bash
# Tests tvsim's cluster campaigns for real: starts a single-node Slurm cluster on this
# machine (Debian's slurm-wlm and munge, no cgroups), submits a campaign as a job array with
# `sbatch --wait`, collects it, and checks that its results table is identical to the same
# campaign run locally. Needs root (it starts munged, slurmctld and slurmd) and a built
# tvsim (TVSIM_BUILD_DIR, default build). Everything it writes is under one temporary
# directory; the daemons it started are stopped on exit.
#
#   TVSIM_BUILD_DIR=build-sweep scripts/slurm-test.sh [SWEEP_FILE]
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
build=${TVSIM_BUILD_DIR:-build}
tvsim=$(realpath "${TVSIM_BINARY:-$build/tvsim}")
sweep=$(realpath "${1:-tests/fixtures/sweeps/gains.xml}")
[ -x "$tvsim" ] || { echo "slurm-test: no tvsim binary at $tvsim (build first)" >&2; exit 2; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  echo "== installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/tvsim-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  local rc=$?
  for f in "$work"/slurmd.pid "$work"/slurmctld.pid "$work"/munged.pid; do
    if [ -s "$f" ]; then kill "$(cat "$f")" 2>/dev/null || true; fi
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  if [ $rc -ne 0 ]; then
    echo "slurm-test: FAILED; logs in $work" >&2
    tail -n 30 "$work"/slurmctld.log "$work"/slurmd.log 2>/dev/null >&2 || true
  else
    rm -rf "$work"
  fi
  exit $rc
}
trap cleanup EXIT

# ---- munge: a private key and socket, so a system munged (if any) is left alone
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$work/munge"
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/munge.seed"
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
munge -n --socket="$socket" | unmunge --socket="$socket" >/dev/null

# ---- slurm.conf for one node, this host, no cgroups
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<EOF
ClusterName=tvsim-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"

echo "== starting slurmctld and slurmd on $host ($cpus cpus)"
slurmctld -i
slurmd
up=0
for _ in $(seq 60); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -n1 || true)
  case "$state" in
    idle*|mix*|alloc*) up=1; break ;;
    down*|drain*) scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
  esac
  sleep 1
done
[ $up = 1 ] || { echo "slurm-test: the node did not come up (state '$state')" >&2; exit 1; }
sinfo

# ---- the campaign through Slurm
out="$work/cluster"
"$tvsim" sweep "$sweep" --out "$out" --emit slurm --chunk 2 --time 00:05:00 --cpus 1 --mem 100M --quiet
echo "== sbatch --wait $out/sweep.sbatch"
t0=$(date +%s.%N)
sbatch --wait "$out/sweep.sbatch"
t1=$(date +%s.%N)
"$tvsim" sweep "$sweep" --out "$out" --collect

# ---- the same campaign locally
local="$work/local"
t2=$(date +%s.%N)
"$tvsim" sweep "$sweep" --out "$local" --jobs "$cpus" --quiet
t3=$(date +%s.%N)

echo "== comparing the tables"
cmp "$out/results.csv" "$local/results.csv"
cmp "$out/results.json" "$local/results.json"
cases=$(($(wc -l <"$local/results.csv") - 1))
awk -v n="$cases" -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" 'BEGIN {
  printf "slurm-test: %d cases, identical tables; Slurm %.1f s, local %.1f s\n", n, b - a, d - c }'
