#!/usr/bin/env bash
# Fuzzing as a benchmark, not a CI step: builds the libFuzzer targets with clang
# (-fsanitize=fuzzer,address,undefined) in their own build folder, runs each for a fixed number of
# executions from a copy of its seed corpus (one process each), and prints per target the
# executions, libFuzzer's coverage (cov: edges, ft: features), crashes, and wall and CPU time.
#
#   bench/fuzz/run.sh [TARGET...]        (default: rcss envelope match storage)
#
# Targets: rcss (tests/rcss/fuzz: the s-expression parser and every player / trainer / server
# message decoder), envelope (tests/fuzz: proto codec DecodeInto of every learner message),
# match (tests/fuzz: a mimic-server session, which decodes and executes player and trainer
# commands), storage (tests/fuzz: record files and the dataset log read and recovered). rcss and
# match get the protocol's words as a dictionary (bench/fuzz/rcss.dict).
#
# Environment: BUILD (default build-fuzz), OUT (default /tmp/mimic-fuzz: corpora grown by the run,
# logs, crash artifacts), JOBS (build parallelism, default 1), and the executions per target
# RCSS_RUNS, ENVELOPE_RUNS (default 10000000), MATCH_RUNS (default 1000000), STORAGE_RUNS
# (default 2000000). A crash stops its target; its input is OUT/TARGET/crash-*, and belongs in
# tests/rcss/fuzz/regressions/ or tests/fuzz/regressions/TARGET/, which the normal suites replay.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${BUILD:-$root/build-fuzz}"
out="${OUT:-/tmp/mimic-fuzz}"
jobs="${JOBS:-1}"
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(rcss envelope match storage)

declare -A runs=([rcss]="${RCSS_RUNS:-10000000}" [envelope]="${ENVELOPE_RUNS:-10000000}"
                 [match]="${MATCH_RUNS:-1000000}" [storage]="${STORAGE_RUNS:-2000000}")
declare -A binary=([rcss]=tests/rcss/fuzz/rcss_fuzz [envelope]=tests/fuzz/envelope_fuzz
                   [match]=tests/fuzz/match_fuzz [storage]=tests/fuzz/storage_fuzz)
declare -A seeds=([rcss]=tests/rcss/fuzz/corpus [envelope]=tests/fuzz/corpus/envelope
                  [match]=tests/fuzz/corpus/match [storage]=tests/fuzz/corpus/storage)
declare -A regressions=([rcss]=tests/rcss/fuzz/regressions [envelope]=tests/fuzz/regressions/envelope
                        [match]=tests/fuzz/regressions/match [storage]=tests/fuzz/regressions/storage)
declare -A dict=([rcss]=bench/fuzz/rcss.dict [match]=bench/fuzz/rcss.dict)
for t in "${targets[@]}"; do
  [[ -n "${binary[$t]:-}" ]] || { echo "unknown target $t (rcss envelope match storage)" >&2; exit 2; }
done

command -v clang++ >/dev/null || { echo "bench/fuzz/run.sh needs clang (apt-get install clang)" >&2; exit 2; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DMIMIC_BUILD_FUZZERS=ON -DMIMIC_BUILD_BENCHMARKS=OFF -DMIMIC_NATIVE=OFF "${launcher[@]}" >/dev/null
build_targets=(fuzz_seeds)
for t in "${targets[@]}"; do build_targets+=("$(basename "${binary[$t]}")"); done
cmake --build "$build" -j"$jobs" --target "${build_targets[@]}" >/dev/null

# The binary seeds again from fuzz_seeds, so they follow the current formats.
rm -rf "$out/fresh-seeds"
"$build/tests/fuzz/fuzz_seeds" "$out/fresh-seeds" >/dev/null

echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')  commit: $(git -C "$root" rev-parse --short HEAD)"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//') x $(nproc)" \
     " load: $(cut -d' ' -f1-3 /proc/loadavg)  $(clang++ --version | head -1)"
printf '%-9s %12s %8s %8s %8s %8s %9s %9s %s\n' target executions cov ft corpus crashes wall_s cpu_s exec/s
for t in "${targets[@]}"; do
  dir="$out/$t"
  rm -rf "$dir"
  mkdir -p "$dir/corpus"
  cp "$root/${seeds[$t]}"/* "$dir/corpus/"
  [[ -d "$out/fresh-seeds/$t" ]] && cp "$out/fresh-seeds/$t"/* "$dir/corpus/"
  inputs=("$dir/corpus")
  [[ -d "$root/${regressions[$t]}" ]] && inputs+=("$root/${regressions[$t]}")
  options=(-runs="${runs[$t]}" -timeout=10 -print_final_stats=1 -artifact_prefix="$dir/")
  [[ -n "${dict[$t]:-}" ]] && options+=(-dict="$root/${dict[$t]}")
  status=0
  /usr/bin/time -f '%e %U %S' -o "$dir/time" \
    "$build/${binary[$t]}" "${options[@]}" "${inputs[@]}" >"$dir/log" 2>&1 || status=$?
  read -r wall user sys < <(tail -1 "$dir/time")  # after "Command exited with ..." on a crash
  last="$(grep -E '^#[0-9]+' "$dir/log" | grep 'cov:' | tail -1)"
  executions="$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)"
  cov="$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")"
  ft="$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")"
  corpus="$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$last")"
  crashes="$(find "$dir" -maxdepth 1 -name 'crash-*' -o -maxdepth 1 -name 'timeout-*' \
               -o -maxdepth 1 -name 'oom-*' -o -maxdepth 1 -name 'leak-*' | wc -l)"
  cpu="$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.1f", u + s }')"
  rate="$(awk -v n="${executions:-0}" -v w="$wall" 'BEGIN { printf "%.0f", (w > 0 ? n / w : 0) }')"
  printf '%-9s %12s %8s %8s %8s %8s %9s %9s %s\n' "$t" "${executions:-?}" "${cov:-?}" "${ft:-?}" \
    "${corpus:-?}" "$crashes" "$wall" "$cpu" "$rate"
  if [[ $status -ne 0 || $crashes -ne 0 ]]; then
    echo "  $t: exit $status, see $dir/log and $dir/crash-*" >&2
  fi
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
