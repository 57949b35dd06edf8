#!/usr/bin/env bash
# ctest logs_mcap_validity: logs written by `trackstation simulate --log` and `run --simulated --log`
# are checked by a reader that is not ours, @mcap/core from the npm registry (validate_mcap.mjs).
# @mcap/core is installed once into WORK_DIR/node. Exit 77 (ctest: skipped) only when npm cannot
# reach the registry.
#
#   mcap_validate.sh TRACKSTATION_EXE RESOURCES_DIR WORK_DIR
set -euo pipefail
exe="$1"
resources="$2"
work="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
node_dir="$work/node"
mkdir -p "$node_dir"

if [ ! -f "$node_dir/node_modules/@mcap/core/package.json" ]; then
  # A package.json of its own, so npm installs here and not into a parent project.
  [ -f "$node_dir/package.json" ] || echo '{ "name": "ts-mcap-validate", "private": true }' >"$node_dir/package.json"
  if ! (cd "$node_dir" && npm install --no-audit --no-fund --loglevel=error @mcap/core@2 >npm.log 2>&1); then
    if grep -qiE "ENOTFOUND|EAI_AGAIN|ECONNREFUSED|ECONNRESET|ETIMEDOUT|ENETUNREACH|network" "$node_dir/npm.log"; then
      echo "SKIPPED: npm install @mcap/core failed for lack of network:"
      tail -n 5 "$node_dir/npm.log"
      exit 77
    fi
    echo "npm install @mcap/core failed:"
    cat "$node_dir/npm.log"
    exit 1
  fi
fi

rm -f "$work/simulate.mcap" "$work/run.mcap"
"$exe" simulate "$resources/trajectories/paper_square.json" --plant robot --log "$work/simulate.mcap" --quiet
node "$here/validate_mcap.mjs" "$node_dir" "$work/simulate.mcap" \
  /trackstation/header=1 /trackstation/telemetry=801 /trackstation/events=2


"$exe" run --simulated --trajectory "$resources/trajectories/paper_square.json" --log "$work/run.mcap" --quiet
node "$here/validate_mcap.mjs" "$node_dir" "$work/run.mcap" \
  /trackstation/header=1 /trackstation/telemetry'>='790 /trackstation/link/raw'>='1000 \
  /trackstation/events'>='4 /trackstation/link/stats'>='1
