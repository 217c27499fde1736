#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# One task of a sharded bake's job array (README "Sharded bakes"): shard SLURM_ARRAY_TASK_ID of
# PB_SHARDS of the plan PB_PLAN, written to PB_DIR/shard.<id>.bin. submit.sh sets the variables;
# to re-run one failed shard alone:
#   sbatch --array=2 --export=ALL,PB=...,PB_PLAN=...,PB_SHARDS=4,PB_DIR=... bake_shard.sbatch
#SBATCH --job-name=probebake-shard
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${PB:?probebake binary}" "${PB_PLAN:?plan file}" "${PB_SHARDS:?shard count}" "${PB_DIR:?shard folder}"
i=${SLURM_ARRAY_TASK_ID:?run as a job array task}
exec "$PB" bake-shard "$PB_PLAN" --shard "$i/$PB_SHARDS" -o "$PB_DIR/shard.$i.bin" \
  --threads "${SLURM_CPUS_PER_TASK:-0}" ${PB_QUIET:+-q}
