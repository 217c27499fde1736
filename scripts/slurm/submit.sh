#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# A sharded bake on Slurm (docs/scale.md "Sharded bakes"): the plan here, then a job array of N
# shards and a merge job that starts when every shard succeeded.
#   scripts/slurm/submit.sh SCENE -o probes.bin --shards N [--dir DIR] [--wait]
#                           [--sbatch "ARGS"] [--merge-args "ARGS"] [-- BAKE OPTIONS]
# DIR (default probes.bin.shards) must be on a file system every node sees. Prints the array's
# and the merge's job ids; --wait returns when the merge ends, with its exit status.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
PB=${PROBEBAKE:-$(command -v probebake || true)}
scene="" out="" shards="" dir="" wait=0 sbatch_args="" merge_args=""
while [ $# -gt 0 ]; do
  case $1 in
    -o) out=$2; shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --dir) dir=$2; shift 2 ;;
    --wait) wait=1; shift ;;
    --sbatch) sbatch_args=$2; shift 2 ;;
    --merge-args) merge_args=$2; shift 2 ;;
    --) shift; break ;;
    -*) echo "submit.sh: unknown option $1" >&2; exit 64 ;;
    *) scene=$1; shift ;;
  esac
done
[ -n "$scene" ] && [ -n "$out" ] && [ -n "$shards" ] || { sed -n '3,9p' "$0" >&2; exit 64; }
[ -x "$PB" ] || { echo "submit.sh: no probebake binary (set PROBEBAKE)" >&2; exit 64; }
command -v sbatch >/dev/null || { echo "submit.sh: sbatch not found: is Slurm installed here?" >&2; exit 69; }
PB=$(realpath "$PB")
out=$(realpath -m "$out")
dir=$(realpath -m "${dir:-$out.shards}")
mkdir -p "$dir"
plan="$dir/plan.pbp"
"$PB" plan "$scene" -o "$plan" -q "$@"
export PB PB_PLAN="$plan" PB_SHARDS="$shards" PB_DIR="$dir" PB_OUT="$out" PB_MERGE_ARGS="$merge_args" PB_QUIET=1
# shellcheck disable=SC2086  # sbatch_args is a list of options
array=$(sbatch --parsable --array="0-$((shards - 1))" --output="$dir/shard.%a.log" \
  $sbatch_args "$here/bake_shard.sbatch")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$dir/merge.log" $sbatch_args "$here/merge.sbatch")
merge=${merge%%;*}
echo "array $array merge $merge"
[ $wait -eq 1 ] || exit 0
# --wait: poll the merge job (sbatch --wait polls with a back-off of up to half a minute).
while :; do
  state=$(scontrol show job "$merge" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  case $state in
    COMPLETED) exit 0 ;;
    PENDING | RUNNING | CONFIGURING | COMPLETING | "") sleep 0.5 ;;
    *) echo "submit.sh: the merge job $merge ended $state (array $array): see $dir/*.log" >&2; exit 1 ;;
  esac
done
