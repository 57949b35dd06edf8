#!/usr/bin/env bash
# Fails when a tracked C++ file differs from .clang-format's style, and when it cannot check: no git, not
# a git checkout, no clang-format, or no file to check. Fix the style with:
#   clang-format -i $(git ls-files '*.cpp' '*.hpp' '*.h')
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
command -v git >/dev/null || { echo "check-format: git not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
command -v clang-format >/dev/null || { echo "check-format: clang-format not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
listing="$(git ls-files '*.cpp' '*.hpp' '*.h')" || { echo "check-format: git ls-files failed in $PWD (not a git checkout?)" >&2; exit 1; }
mapfile -t files <<<"$listing"
if [[ -z "$listing" ]]; then
  echo "check-format: git lists no C++ file in $PWD: nothing was checked" >&2
  exit 1
fi
clang-format --dry-run --Werror "${files[@]}"
echo "check-format: ${#files[@]} files follow .clang-format"
