#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs TrackStation.
#   - With a display (DISPLAY or WAYLAND_DISPLAY set): opens the ground-station window on the
#     simulated robot with resources/trajectories/paper_square.json loaded, ready to press Start
#     (docs/gui.md). Extra arguments go to `trackstation gui`.
#   - With no display: the headless paper reproduction (Figs. 6-14); its pictures and numbers go to
#     out/paper/ (or the directory given as the first argument), and it says where they went.
# build/ gets the same compile options as scripts/test.sh's normal build (so the two share every object),
# without the tests and benchmarks; every option is set explicitly.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTS_BUILD_TESTS=OFF -DTS_BUILD_BENCHMARKS=OFF -DTS_BUILD_FIRMWARE=ON -DTS_SANITIZE=OFF -DTS_WARNINGS_AS_ERRORS=ON
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]] && build/app/trackstation help gui >/dev/null 2>&1; then
  exec build/app/trackstation gui --simulated --trajectory resources/trajectories/paper_square.json "$@"
fi
exec bash scripts/reproduce-paper.sh "${1:-$root/out/paper}"
