#!/usr/bin/env bash
# A sweep spread over shards and merged gives the same results.csv, best.json and heatmap.png bytes
# as the sweep on one machine. MODE: slurm (scripts/sweep-slurm.sh with the job array's variables
# set, no Slurm needed) or parallel (GNU parallel on this machine).
# Usage: sweep_shards_test.sh slurm|parallel TRACKSTATION SOURCE_DIR WORK_DIR [PARALLEL]
set -euo pipefail
mode=$1 exe=$2 src=$3 work=$4 parallel=${5:-parallel}
export QT_QPA_PLATFORM=offscreen
rm -rf "$work"
mkdir -p "$work"
n=3
args=(sweep "$src/resources/trajectories/paper_square.json" --controller kanayama
      --param kx=0.4:1.2:0.4 --param ky=20:40:10 --scenario encoder-noise:std_counts=30)
"$exe" "${args[@]}" --threads 2 --quiet --out "$work/whole"
case "$mode" in
  slurm)
    for ((k = 0; k < n; ++k)); do
      SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=$n SLURM_CPUS_PER_TASK=1 TRACKSTATION=$exe \
        bash "$src/scripts/sweep-slurm.sh" "$work/shards" "${args[@]:1}"
    done
    # Outside a job array the script refuses to run.
    if bash "$src/scripts/sweep-slurm.sh" "$work/shards" "${args[@]:1}" 2>"$work/err"; then
      echo "sweep-slurm.sh ran without SLURM_ARRAY_TASK_ID" >&2
      exit 1
    fi
    grep -q "SLURM_ARRAY_TASK_ID" "$work/err"
    ;;
  parallel)
    "$parallel" -q --will-cite --halt now,fail=1 --jobs 2 \
      "$exe" "${args[@]}" --threads 1 --quiet --shard "{}/$n" --out "$work/shards/shard-{}" \
      ::: $(seq 0 $((n - 1)))
    ;;
  *)
    echo "unknown mode $mode" >&2
    exit 2
    ;;
esac
for ((k = 0; k < n; ++k)); do test -f "$work/shards/shard-$k/manifest.json"; done
"$exe" sweep-merge "$work"/shards/shard-* --out "$work/merged" --quiet
for f in results.csv best.json heatmap.png; do
  cmp "$work/whole/$f" "$work/merged/$f"
done
echo "$mode: $n shards merged, byte-identical to the unsharded sweep"
