#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# A real single-node Slurm (Debian's slurm-wlm and munge; munged, slurmctld and slurmd on
# localhost, private sockets, ports and state in a scratch folder): scripts/slurm/submit.sh
# bakes the bundled Cornell box as a 4-shard job array and a merge job that depends on it, and
# the result must be the one-machine bake's bytes; then one shard is re-run alone through the
# array script and merged again. Installs the packages when they are missing and it may (root,
# apt); skips (77), naming the reason, only where Slurm cannot be installed or started.
# Usage: slurm_test.sh path/to/probebake path/to/source
. "$(dirname "$0")/lib.sh" "$@"
skip() { echo "SKIP: $*"; exit 77; }

need=()
for c in munged slurmctld slurmd sbatch; do command -v $c >/dev/null || need+=("$c"); done
if [ ${#need[@]} -gt 0 ]; then
  [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null || skip "Slurm is not installed (${need[*]}) and this user cannot install it"
  echo "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  { apt-get install -y -qq --no-install-recommends slurm-wlm munge >"$T/apt.log" 2>&1 ||
    { apt-get update -qq >/dev/null 2>&1 &&
      apt-get install -y -qq --no-install-recommends slurm-wlm munge >"$T/apt.log" 2>&1; }; } ||
    skip "apt-get could not install slurm-wlm and munge: $(tail -n 1 "$T/apt.log")"
fi
[ "$(id -u)" -eq 0 ] || skip "slurmd must run as root to start jobs as their user"

S=$T/slurm
mkdir -p "$S/state" "$S/spool"
host=$(hostname -s)
port=$((17000 + ($$ % 1000) * 2))
dd if=/dev/urandom of="$S/munge.key" bs=1024 count=1 status=none && chmod 600 "$S/munge.key"
# The daemons of this test only: the processes whose command line names its folder.
stop() {
  pkill -TERM -f -- "$S/" 2>/dev/null
  for _ in $(seq 50); do pgrep -f -- "$S/" >/dev/null || break; sleep 0.1; done
  pkill -KILL -f -- "$S/" 2>/dev/null
  rm -rf "$T"
}
trap stop EXIT
munged -f --socket="$S/munge.sock" --key-file="$S/munge.key" --log-file="$S/munged.log" \
  --pid-file="$S/munged.pid" --seed-file="$S/munged.seed" || skip "munged would not start: $(tail -n 1 "$S/munged.log")"
mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024))
cat >"$S/slurm.conf" <<EOF
ClusterName=probebake-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$S/munge.sock
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/slurmctld.log
SlurmdLogFile=$S/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=2048
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=probebake Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$S/slurm.conf
slurmctld -f "$SLURM_CONF" || skip "slurmctld would not start: $(tail -n 2 "$S/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" || skip "slurmd would not start: $(tail -n 2 "$S/slurmd.log" 2>/dev/null)"
for _ in $(seq 60); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 0.5
done
sinfo -h -o %t 2>/dev/null | grep -q idle ||
  skip "the node never came up idle: $(tail -n 2 "$S/slurmd.log" "$S/slurmctld.log" 2>/dev/null | tr '\n' ' ')"

scene=$SRC/scenes/cornell_box.gltf
start=$(date +%s.%N)
"$PB" -q "$scene" -o "$T/one.bin" || fail "one-machine bake"
one=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
start=$(date +%s.%N)
PROBEBAKE=$PB bash "$SRC/scripts/slurm/submit.sh" "$scene" -o "$T/slurm.bin" --shards 4 --wait \
  --dir "$T/shards" || fail "the Slurm bake: $(cat "$T"/shards/*.log 2>/dev/null | tail -n 3)"
sharded=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
cmp -s "$T/one.bin" "$T/slurm.bin" || fail "the 4-shard Slurm bake differs from the one-machine bake"
printf "one machine %.1f s; 4-shard Slurm array + merge %.1f s (submit to merged file)\n" "$one" "$sharded"

# One shard lost and re-run alone through the array script, then merged again.
rm -f "$T/shards/shard.2.bin" "$T/slurm.bin"
export PB PB_PLAN=$T/shards/plan.pbp PB_SHARDS=4 PB_DIR=$T/shards PB_OUT=$T/slurm.bin PB_QUIET=1
job=$(sbatch --parsable --array=2 --output="$T/shards/rerun.log" "$SRC/scripts/slurm/bake_shard.sbatch")
for _ in $(seq 240); do
  state=$(scontrol show job "${job%%;*}" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1)
  [ "$state" = COMPLETED ] && break
  case $state in FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;; esac
  sleep 0.5
done
[ "$state" = COMPLETED ] || fail "the re-run shard ended ${state:-unknown}: $(cat "$T/shards/rerun.log")"
"$PB" merge -q "$PB_PLAN" "$T"/shards/shard.{0,1,2,3}.bin -o "$T/slurm.bin" || fail "merge after the re-run"
cmp -s "$T/one.bin" "$T/slurm.bin" || fail "the merge after re-running shard 2 differs"
finish slurm_test
