#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# The merge job of a sharded bake (README "Sharded bakes"), after every array task succeeded
# (submit.sh: --dependency=afterok:<array>): every shard of PB_PLAN in PB_DIR into PB_OUT, plus
# PB_MERGE_ARGS (e.g. --debug-dir, --report).
#SBATCH --job-name=probebake-merge
set -euo pipefail
: "${PB:?probebake binary}" "${PB_PLAN:?plan file}" "${PB_SHARDS:?shard count}" "${PB_DIR:?shard folder}" "${PB_OUT:?probe file}"
shards=()
for ((i = 0; i < PB_SHARDS; ++i)); do shards+=("$PB_DIR/shard.$i.bin"); done
# shellcheck disable=SC2086  # PB_MERGE_ARGS is a list of options
exec "$PB" merge "$PB_PLAN" "${shards[@]}" -o "$PB_OUT" --threads "${SLURM_CPUS_PER_TASK:-0}" \
  ${PB_QUIET:+-q} ${PB_MERGE_ARGS:-}
