#!/usr/bin/env bash
# The layering of docs/architecture.md, checked on the sources' #include lines: no directory includes
# a layer above it, and core, link/protocol, link/station/core and firmware/ include no Qt.
# Usage: check_layers.sh SOURCE_ROOT. Prints every offending line; fails if there is one.
set -euo pipefail
root="$1"
status=0
# check DIR REGEX WHY: no #include in DIR's C++ files matches REGEX.
check() {
  local dir="$1" regex="$2" why="$3" hits
  hits="$(grep -rnE --include='*.cpp' --include='*.hpp' --include='*.h' "^[[:space:]]*#[[:space:]]*include[[:space:]]*[<\"]($regex)" \
    "$root/$dir" || true)"
  if [[ -n "$hits" ]]; then
    echo "$dir: $why:"
    echo "$hits"
    status=1
  fi
}
qt='Q[A-Za-z]+|Qt[A-Za-z]+/'
check core "$qt|trackstation/(link|formats|logs|station|ui|firmware)/" "core includes Qt or a layer above it"
check link/protocol "$qt|trackstation/(core|formats|logs|station|ui|firmware|link/station)/" \
  "the protocol includes Qt or a layer above it"
check link/station/core "$qt|trackstation/(core|formats|logs|station|ui|firmware)/|trackstation/link/station/[a-z_]+\.hpp" \
  "the station core includes Qt, the Qt edge or a layer above it"
check link/station/src "trackstation/(formats|logs|station|ui|firmware)/" "link/station includes a layer above it"
check link/station/include "trackstation/(formats|logs|station|ui|firmware)/" "link/station includes a layer above it"
check firmware "$qt|trackstation/(formats|logs|station|ui|link/station)/" "the firmware includes Qt or the station"
check formats "trackstation/(link/station|logs|station|ui|firmware)/" "formats includes a layer above it"
check logs "trackstation/(station|ui|firmware)/" "logs includes a layer above it"
check station "trackstation/ui/" "the composition root includes the ui"
[[ $status -eq 0 ]] && echo "check_layers: every #include goes down the layers"
exit $status
