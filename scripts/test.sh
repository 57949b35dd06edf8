#!/usr/bin/env bash
# The test command: installs what is missing, builds the normal and the sanitizer (ASan + UBSan)
# configurations, runs every ctest test in both and the fuzzers, and checks that every Debian package the
# builds and tests used is one scripts/install-deps.sh installs. Exit code non-zero on any failure, on a
# build that registers no test, and on a test that skips (a skip hides something missing).
# Every option is set explicitly, so a build tree that scripts/run.sh configured differently runs all its
# tests too.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install-deps.sh
export QT_QPA_PLATFORM=offscreen
export CTEST_OUTPUT_ON_FAILURE=1

# run_ctest DIR [ctest args...]: every test of DIR; fails on none found and on any skipped.
run_ctest() {
  local dir="$1"; shift
  local log="$dir/ctest-output.log"
  local rc=0
  ctest --test-dir "$dir" --parallel 2 --no-tests=error "$@" 2>&1 | tee "$log" || rc=$?
  [[ $rc -eq 0 ]] || return "$rc"
  if grep -Eq '\*\*\*Skipped|Not Run' "$log"; then
    echo "test.sh: tests in $dir were skipped (see above): every test must run here" >&2
    return 1
  fi
}

echo "== formatting (.clang-format) =="
bash scripts/check-format.sh

echo "== normal build (build/) =="
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTS_BUILD_TESTS=ON -DTS_BUILD_BENCHMARKS=ON -DTS_BUILD_FIRMWARE=ON -DTS_SANITIZE=OFF -DTS_WARNINGS_AS_ERRORS=ON
python3 scripts/check-packages.py build
run_ctest build --timeout 600

echo "== sanitizer build (build-asan/, ASan + UBSan) =="
bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=Debug \
  -DTS_BUILD_TESTS=ON -DTS_BUILD_BENCHMARKS=OFF -DTS_BUILD_FIRMWARE=ON -DTS_SANITIZE=ON -DTS_WARNINGS_AS_ERRORS=ON
python3 scripts/check-packages.py build-asan
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  run_ctest build-asan --timeout 900

bash scripts/fuzz.sh
echo "== Debian packages used by every build and test =="
python3 scripts/check-packages.py build build-asan build-fuzz
