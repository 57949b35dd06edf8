#!/usr/bin/env bash
# The test command: installs what is missing, builds the normal and the sanitizer (ASan + UBSan)
# configurations, and runs every ctest test in both. Exit code non-zero on any failure.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
export QT_QPA_PLATFORM=offscreen
export CTEST_OUTPUT_ON_FAILURE=1

echo "== formatting (.clang-format) =="
bash scripts/check-format.sh

echo "== normal build (build/) =="
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTS_WARNINGS_AS_ERRORS=ON
ctest --test-dir build --parallel 2 --timeout 600

echo "== sanitizer build (build-asan/, ASan + UBSan) =="
bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=Debug -DTS_SANITIZE=ON -DTS_BUILD_BENCHMARKS=OFF -DTS_WARNINGS_AS_ERRORS=ON
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --parallel 2 --timeout 900
bash scripts/fuzz.sh
