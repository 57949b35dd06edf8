#!/usr/bin/env bash
# Headless reproduction of the paper's results (Sections V and VI):
#   Figs. 6-8   paper square, ideal plant (Eq. 6), Table 1 gains          -> square-ideal-fixed/
#   Figs. 9-11  paper square on the wheel-level robot plant                -> square-robot-fixed/
#   Figs. 12-14 the arc path of Section VI on the robot plant              -> arcs-robot-fixed/
# plus every other combination of path x plant x gain mode (fixed Table 1 gains, scheduled Eqs. 21-22).
# Usage: scripts/reproduce-paper.sh [OUT_DIR]   (default out/paper). Needs a built build/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/paper}"
exe="${TRACKSTATION:-$root/build/app/trackstation}"
export QT_QPA_PLATFORM="${QT_QPA_PLATFORM:-offscreen}"
mkdir -p "$out"
summary="$out/summary.txt"
: > "$summary"
for path in square arcs; do
  for plant in ideal robot; do
    for mode in fixed scheduled; do
      case "$mode" in
        fixed) gains="fixed:0.8,3.0,0.8" ;;
        scheduled) gains="scheduled:0.2,30" ;;
      esac
      dir="$out/$path-$plant-$mode"
      mkdir -p "$dir"
      {
        echo "== $path, $plant plant, $mode gains =="
        "$exe" simulate "$root/resources/trajectories/paper_$path.json" --plant "$plant" --gains "$gains" \
          --seed 1 --csv "$dir/run.csv" --metrics "$dir/metrics.json" --plots "$dir"
        echo
      } | tee -a "$summary"
    done
  done
done
echo "Paper reproduction written to $out (plots: $out/*/xy.png, velocities.png, errors.png; numbers: $out/summary.txt)"
