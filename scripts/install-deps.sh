#!/usr/bin/env bash
# Installs the Debian 12 packages TrackStation needs, only those that are missing.
# Runs apt-get as root, or through sudo when not root. Installs use --no-install-recommends, so every
# package a script, build or test uses is named here or pulled in through Depends/Pre-Depends of one
# that is; scripts/check-packages.py (run by scripts/test.sh) checks that against what the builds and
# tests actually used.
#   bash scripts/install-deps.sh          install what is missing
#   bash scripts/install-deps.sh --list   print the package names, one a line (installs nothing)
set -euo pipefail

# npm: Debian's package, unless an npm came with the installed nodejs (NodeSource's nodejs bundles it and
# conflicts with Debian's npm). The same answer before and after the install, so --list is stable.
npm_package() {
  if dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed"; then
    echo npm
  elif ! command -v npm >/dev/null 2>&1; then
    echo npm
  fi
}

PACKAGES=(
  # the host build
  cmake ninja-build g++ ccache pkg-config git
  qt6-base-dev qt6-serialport-dev qt6-svg-dev libqcustomplot-dev
  libeigen3-dev libmuparser-dev zlib1g-dev
  googletest libgtest-dev libbenchmark-dev
  fonts-dejavu-core
  # formatting check and the sanitizer/fuzzer build (clang's libFuzzer and its runtime)
  clang-format clang libclang-rt-14-dev
  # the Cortex-M4 firmware cross build (firmware/cross), with its C++ standard library
  gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi libstdc++-arm-none-eabi-newlib
  # the emulated board (tests/firmware_emulated, scripts/cycle-budget.sh): QEMU's mps2-an386
  qemu-system-arm
  # the scripts in scripts/ (cycle budget, driver path pricing, the package check)
  python3
  # sweeps spread over machines: GNU parallel (tests/app, docs/cli.md)
  parallel
  # installing like a desktop application (packaging/): AppStream check, man pages, the .deb (CPack's DEB
  # generator runs dpkg-shlibdeps and file)
  appstream help2man dpkg-dev file
  # the external MCAP check (tests/logs): node + npm; the npm package unless node bundles npm (NodeSource's does)
  nodejs $(npm_package)
)

if [[ "${1:-}" == "--list" ]]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
