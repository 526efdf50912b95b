#!/usr/bin/env bash
# A real Slurm cycle for `drtk sweep`: a one-node cluster on localhost (munge, slurmctld,
# slurmd from the distribution's packages, installed if missing), its state, logs and munge key
# under a temporary directory; submits the job array that `drtk sweep slurm` writes for a small
# spec, waits for the array and its dependent merge, and compares the merged CSV byte for byte
# with an uninterrupted single-process run. Stops the daemons it started by their process ids.
#
#   scripts/slurm-test.sh            (as root, or with sudo for the packages; builds drtk in
#                                     release mode if needed)
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
drtk="${CARGO_TARGET_DIR:-$repo/target}/release/drtk"
[ -x "$drtk" ] || cargo build --release --manifest-path "$repo/Cargo.toml"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
   ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm-test: installing munge and Slurm from the distribution's packages"
  export DEBIAN_FRONTEND=noninteractive
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo -E"
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends munge slurmctld slurmd slurm-client >/dev/null
fi

tmp=$(mktemp -d /tmp/drtk-slurm.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "slurm-test: FAILED: $*" >&2
  for f in "$tmp"/log/* "$tmp"/out/slurm/*.log; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; } >&2
  done
  exit 1
}

mkdir -p "$tmp"/{munge,state,spool,log,run}
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
munged -F --force --key-file="$tmp/munge/munge.key" --socket="$socket" \
  --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/log/munged.log" \
  --seed-file="$tmp/munge/munged.seed" >"$tmp/log/munged.out" 2>&1 &
pids+=($!)

host=$(hostname -s)
export SLURM_CONF="$tmp/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=drtk-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=drtk Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not start"
slurmctld -D -i >"$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D >"$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 0.1
done
sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' || fail "the node did not come up"

# the spec: an admissible map of the paper's plant, 3 x 2 x 100 points in 15 chunks
cat > "$tmp/spec.toml" <<SPEC
analysis = "admissible"
[fixed]
m = 1.861
c = 2.495
k = 355.6
[[axis]]
name = "h"
values = "0.006:0.012:3"
[[axis]]
name = "zeta_bar"
values = [0.3, 0.5]
[[axis]]
name = "wd"
values = "1:60:100"
[output]
dir = "$tmp/out"
chunk_size = 40
SPEC

start=$(date +%s.%N)
(cd "$tmp" && "$drtk" sweep slurm spec.toml --tasks 3 --cpus-per-task 1 --time 00:05:00 --submit)
for _ in $(seq 600); do
  [ -z "$(squeue -h 2>/dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h)" ] || fail "jobs still queued after 120 s"
end=$(date +%s.%N)
[ -f "$tmp/out/results.csv" ] || fail "the merge job wrote no results.csv"
shards=$(ls "$tmp/out/shards" | wc -l)
[ "$shards" = 3 ] || fail "expected 3 shard files, found $shards"

"$drtk" sweep run "$tmp/spec.toml" --out "$tmp/local" --quiet >/dev/null
"$drtk" sweep merge "$tmp/local" >/dev/null
cmp "$tmp/out/results.csv" "$tmp/local/results.csv" || fail "cluster and local results differ"
rows=$(($(wc -l < "$tmp/out/results.csv") - 1))
printf 'slurm-test: ok: 3 array tasks and the merge job on a one-node cluster, %d rows identical to a single-process run (%.1f s from submission)\n' \
  "$rows" "$(echo "$end - $start" | bc -l)"
