#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs TrackStation.
# With no GUI (this release) or no display, it runs the headless paper reproduction and
# says where its pictures went.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTS_BUILD_TESTS=OFF -DTS_BUILD_BENCHMARKS=OFF
exec bash scripts/reproduce-paper.sh "${1:-$root/out/paper}"
