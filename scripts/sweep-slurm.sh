#!/usr/bin/env bash
# One shard of a `trackstation sweep` as a task of a Slurm job array (docs/cli.md):
#   sbatch --array=0-$((N-1)) scripts/sweep-slurm.sh OUT_BASE SWEEP_ARGUMENTS...
# Task K of the N runs `trackstation sweep SWEEP_ARGUMENTS... --shard K/N --out OUT_BASE/shard-K`
# (threads: SLURM_CPUS_PER_TASK when set); then, once every task has finished,
#   trackstation sweep-merge OUT_BASE/shard-* --out OUT_DIR
# SWEEP_ARGUMENTS must be the same for every task and name no --shard, --out or --refine.
# TRACKSTATION: the executable (default: trackstation on the PATH).
#SBATCH --job-name=trackstation-sweep
#SBATCH --output=trackstation-sweep-%A_%a.log
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch --array=0-\$((N-1)) $0 OUT_BASE SWEEP_ARGUMENTS..." >&2
  exit 2
fi
if [[ -z "${SLURM_ARRAY_TASK_ID:-}" || -z "${SLURM_ARRAY_TASK_COUNT:-}" ]]; then
  echo "$0: SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are not set: submit with sbatch --array=0-\$((N-1))" >&2
  exit 2
fi
out_base=$1
shift
threads=()
if [[ -n "${SLURM_CPUS_PER_TASK:-}" ]]; then threads=(--threads "$SLURM_CPUS_PER_TASK"); fi
exec "${TRACKSTATION:-trackstation}" sweep "$@" "${threads[@]}" --quiet \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --out "$out_base/shard-$SLURM_ARRAY_TASK_ID"
