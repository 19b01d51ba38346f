#!/usr/bin/env bash
# The test command: installs missing Debian packages, builds Release with tests, runs every test,
# then builds the network library and its tests portably (tests/portable/check.sh) beside it.
# Usage: tests/run.sh [ctest args...]      (environment: BUILD_DIR, default build/;
#                                           PORTABLE_CHECK=0 skips the portable build)
set -euo pipefail
source "$(dirname "$0")/../deploy/lib.sh"
cd "$mimic_root"

mimic_install_packages deploy/debian-packages.txt
build_dir="${BUILD_DIR:-build}"
mimic_build "$build_dir" -DMIMIC_BUILD_TESTS=ON -DMIMIC_BUILD_BENCHMARKS=ON
cd "$build_dir"
set +e
ctest --output-on-failure -j "$(nproc)" --timeout 600 "$@" 2>&1 | tee ctest.log
status=${PIPESTATUS[0]}
set -e
echo "---- ctest summary ----"
grep -E "tests passed|tests failed|Total Test time" ctest.log || true
if [[ "${PORTABLE_CHECK:-1}" != 0 ]]; then
  echo "---- portable build ----"
  cd "$mimic_root"
  tests/portable/check.sh "$build_dir-portable" || status=1
fi
exit "$status"
