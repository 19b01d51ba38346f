#!/usr/bin/env bash
# Usage: tests/sanitize.sh [--tsan-only | --asan-only] [-j N]
#
# The sanitizer run: installs missing Debian packages, then
#   build-tsan/  -DMIMIC_SANITIZE=thread: the suites that start threads (or spawn daemons that
#                do), run under ThreadSanitizer;
#   build-asan/  -DMIMIC_SANITIZE=address,undefined -fno-sanitize-recover=undefined: the suites
#                that parse bytes from outside (rcss codec, record files, dataset log, wire codec,
#                features, the server's datagrams), run under AddressSanitizer (with leak
#                checking) and UndefinedBehaviorSanitizer.
# Every process writes its sanitizer reports to <tree>/sanitizer-logs/, so a report from a daemon
# a test started as a child process (whose stderr the test may discard) is seen too. Exits non-zero
# when a build fails, a test fails or any report was written. docs/TESTING.md says more.
#
#   --tsan-only   only the ThreadSanitizer tree
#   --asan-only   only the AddressSanitizer + UndefinedBehaviorSanitizer tree
#   -j N          parallel build jobs and parallel tests (default: nproc)
# Environment: TSAN_BUILD_DIR (default build-tsan), ASAN_BUILD_DIR (default build-asan).
set -euo pipefail

usage() { echo "usage: tests/sanitize.sh [--tsan-only | --asan-only] [-j N]" >&2; }

jobs="$(nproc)"
run_tsan=1
run_asan=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --tsan-only) run_asan=0 ;;
    --asan-only) run_tsan=0 ;;
    -j | --jobs)
      [[ $# -ge 2 ]] || { echo "tests/sanitize.sh: $1 needs a number" >&2; usage; exit 2; }
      jobs="$2"
      shift ;;
    -j*) jobs="${1#-j}" ;;
    -h | --help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "tests/sanitize.sh: unknown argument '$1'" >&2; usage; exit 2 ;;
  esac
  shift
done
if ! [[ "$jobs" =~ ^[1-9][0-9]*$ ]]; then
  echo "tests/sanitize.sh: -j wants a positive number, not '$jobs'" >&2; usage; exit 2
fi
if [[ $run_tsan -eq 0 && $run_asan -eq 0 ]]; then
  echo "tests/sanitize.sh: --tsan-only and --asan-only exclude each other" >&2; usage; exit 2
fi

source "$(dirname "$0")/../deploy/lib.sh"
cd "$mimic_root"
mimic_install_packages deploy/debian-packages.txt

# The threaded suites: the net trainer and its thread team, the learner (ingest thread, training
# thread; the process test spawns mimic-learner), the zmq and CURVE transport (libzmq's I/O
# threads, the ZAP handler thread), the actor and its fake learner thread (the process tests spawn
# mimic-actor, mimic-replay and mimic-learner), the evaluator daemon (and mimic-evaluator as a
# child), every daemon with CURVE (curve_process_test), the UDP server and the UDP environment (a
# mimic-server thread each). The process tests spawn the binaries of the same tree, so the daemons
# run under ThreadSanitizer too.
tsan_suites=(net_test learner_test learner_process_test transport_test actor_test
             actor_process_test actor_replay_into_learner_test evaluator_test
             evaluator_process_test curve_process_test server_test env_test)
# The parser suites: the rcss codec (with the fuzz corpus and regressions), the message codec
# (proto_test), record files, the dataset log and JSON lines (storage_test), the feature
# extractor, Match and the UDP server that parse players' and trainers' datagrams (protocol_test,
# server_test), the simulator and the game vocabulary they drive, and the fuzzers' corpora and
# regressions (fuzz_replay_test).
asan_suites=(rcss_test proto_test storage_test features_test protocol_test server_test sim_test
             soccer_test fuzz_replay_test)

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

declare -A result
failed=0
tree_env=()  # the sanitizer options (NAME=VALUE) of the tree being run, set before run_tree

# run_tree NAME DIR SANITIZE EXTRA_CXX_FLAGS SUITE... : configure, build, run, check reports.
run_tree() {
  local name="$1" dir="$2" sanitize="$3" cxx_flags="$4"; shift 4
  local start=$SECONDS
  mkdir -p "$dir"
  echo "==== $name: configuring $dir (MIMIC_SANITIZE=$sanitize)"
  if ! cmake -S "$mimic_root" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DMIMIC_BUILD_TESTS=ON -DMIMIC_BUILD_BENCHMARKS=OFF -DMIMIC_SANITIZE="$sanitize" \
      -DCMAKE_CXX_FLAGS="$cxx_flags" "${launcher[@]}" >"$dir/configure.log" 2>&1; then
    tail -n 30 "$dir/configure.log"
    result[$name]="FAILED (configure; $dir/configure.log)"; failed=1; return
  fi
  # Target names, from the Makefile or the Ninja generator.
  cmake --build "$dir" --target help |
    sed -n -e 's/^\.\.\. \([^ ]*\).*/\1/p' -e 's/^\([^ :]*\): phony$/\1/p' >"$dir/targets.txt"
  local suites=() skipped=() s
  for s in "$@"; do
    if grep -qx "$s" "$dir/targets.txt"; then suites+=("$s"); else skipped+=("$s"); fi
  done
  local note=""
  if [[ ${#skipped[@]} -gt 0 ]]; then
    note="; SKIPPED, no such target: ${skipped[*]}"
    echo "==== $name: no target ${skipped[*]} in this tree; skipped"
  fi
  if [[ ${#suites[@]} -eq 0 ]]; then
    result[$name]="FAILED (none of the suites exist)"; failed=1; return
  fi
  echo "==== $name: building ${suites[*]} (-j $jobs; log in $dir/build.log)"
  if ! cmake --build "$dir" --target "${suites[@]}" -j "$jobs" >"$dir/build.log" 2>&1; then
    grep -E -A3 "error|Error" "$dir/build.log" | head -n 60
    result[$name]="FAILED (build; $dir/build.log)"; failed=1; return
  fi
  local logs="$dir/sanitizer-logs"
  rm -rf "$logs"
  mkdir -p "$logs"
  local ctest_args=(-R "^($(IFS='|'; echo "${suites[*]}"))\\." --output-on-failure -j "$jobs"
                    --timeout 1800)
  echo "==== $name: ctest ${ctest_args[*]} (log in $dir/ctest.log)"
  echo "     ${tree_env[*]}"
  local status
  set +e
  (cd "$dir" && env "${tree_env[@]}" ctest "${ctest_args[@]}" 2>&1) | tee "$dir/ctest.log"
  status=${PIPESTATUS[0]}
  set -e
  local reports f printed
  reports=$(find "$logs" -type f | wc -l)
  if [[ $reports -gt 0 ]]; then
    echo "==== $name: $reports process(es) wrote sanitizer reports:"
    for f in "$logs"/*; do echo "---- $f"; cat "$f"; done
  fi
  # UBSan combined with ASan ignores log_path and prints to stderr (the test fails; ctest shows
  # its output): count those too.
  printed=$(grep -cE "runtime error:|ERROR: (Address|Leak)Sanitizer|WARNING: ThreadSanitizer" \
            "$dir/ctest.log" || true)
  reports=$((reports + printed))
  local line
  line=$(grep -E "tests passed" "$dir/ctest.log" | tail -n 1 || true)
  local took=$((SECONDS - start))
  if [[ $status -ne 0 || $reports -gt 0 || -z "$line" ]]; then
    result[$name]="FAILED (${line:-no tests ran}; $reports sanitizer report(s), see above and $logs; ${took} s$note)"
    failed=1
  else
    result[$name]="passed ($line; no sanitizer reports; ${took} s$note)"
  fi
}

start_all=$SECONDS
if [[ $run_tsan -eq 1 ]]; then
  dir="$(realpath -m "${TSAN_BUILD_DIR:-build-tsan}")"
  # halt_on_error: the first report ends the process (exit 66), failing its test. log_path: the
  # reports go to files, one per process, which are checked whatever the exit codes were.
  # tests/tsan.supp says what is suppressed (libzmq and spdlog internals) and why.
  tsan_options="halt_on_error=1 second_deadlock_stack=1"
  tsan_options+=" suppressions=$mimic_root/tests/tsan.supp log_path=$dir/sanitizer-logs/tsan"
  tree_env=("TSAN_OPTIONS=$tsan_options")
  run_tree tsan "$dir" thread "" "${tsan_suites[@]}"
fi
if [[ $run_asan -eq 1 ]]; then
  dir="$(realpath -m "${ASAN_BUILD_DIR:-build-asan}")"
  tree_env=(
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:log_path=$dir/sanitizer-logs/asan"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:log_path=$dir/sanitizer-logs/ubsan")
  run_tree asan "$dir" address,undefined "-fno-sanitize-recover=undefined" "${asan_suites[@]}"
fi

echo
commit="$(git rev-parse --short HEAD 2>/dev/null || echo '?')"
git diff --quiet HEAD 2>/dev/null || commit+=" with uncommitted changes"
echo "==== sanitizer summary (commit $commit, $((SECONDS - start_all)) s, $(date -u '+%Y-%m-%d %H:%M UTC'))"
for name in tsan asan; do
  [[ -n "${result[$name]:-}" ]] && printf '  %-5s %s\n' "$name" "${result[$name]}"
done
if [[ $failed -ne 0 ]]; then
  echo "  => FAILED"
  exit 1
fi
echo "  => passed"
