#!/usr/bin/env bash
# Issue 4's benchmark, in one run: mimic's trainer (mimic-net-bench) beside the PyTorch peer
# (../shared/bench/torch_mimic.py: the same unified network, loss and optimizer), plus the
# separated network, minibatch 256, one thread and the machine's peak GEMM rate (mimic's tiles and
# Eigen, the faster taken) and FMA ceiling. Builds nothing.
#
# Usage: bench/net/compare.sh [BUILD_DIR]        (default: build; the binary must be built)
# Environment: THREADS (ours, default 2), TORCH_STEPS (default 2000 at batch 32, /8 at 256),
# MIMIC_GEMM (avx512 | avx2 | scalar: another GEMM path than the CPU's best, common/net/gemm.h).
#
# The peer gets its best configuration, as its docstring asks: OpenBLAS (pthread) with
# OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE unset for its command alone, 1 and 2 threads, the faster
# quoted.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
bench="$build/bench/net/mimic-net-bench"
peer="$root/../shared/bench/torch_mimic.py"
threads="${THREADS:-2}"
torch_steps="${TORCH_STEPS:-2000}"
[[ -x "$bench" ]] || { echo "compare.sh: $bench not found; build target mimic-net-bench" >&2; exit 1; }
[[ -f "$peer" ]] || { echo "compare.sh: peer $peer not found" >&2; exit 1; }
# Debian's reference BLAS makes PyTorch several times slower: not the peer's best configuration.
blas="$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || true)"
[[ "$blas" == *openblas* ]] || {
  echo "compare.sh: libblas.so.3 is '${blas:-missing}', not OpenBLAS; the peer would not run at its best (apt-get install libopenblas0-pthread)" >&2
  exit 1
}

field() { sed -n "s/.*[ ]$1=\([^ ]*\).*/\1/p" <<<"$2"; }
torch_best() {  # BATCH STEPS -> the faster of 1 and 2 threads, samples/s
  local best=0 line rate t
  for t in 1 2; do
    line=$(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 "$peer" "$t" "$1" "$2")
    echo "  $line" >&2
    rate=$(sed -n 's/.*: \([0-9]*\) samples\/s.*/\1/p' <<<"$line")
    (( rate > best )) && best=$rate
  done
  echo "$best"
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ours (mimic-net-bench):"
uni32=$("$bench" --network unified --batch 32 --threads "$threads" --peak)
echo "  $uni32"
uni256=$("$bench" --network unified --batch 256 --threads "$threads")
echo "  $uni256"
sep32=$("$bench" --network separated --batch 32 --threads "$threads" --seconds 4 --repeats 3)
echo "  $sep32"
# One thread: the per-core figure, which a busy machine disturbs less than the team's.
one32=$("$bench" --network unified --batch 32 --threads 1)
echo "  $one32"
echo "peer (torch_mimic.py, 1 and 2 threads):"
torch32=$(torch_best 32 "$torch_steps")
torch256=$(torch_best 256 $((torch_steps / 8)))
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"

ours32=$(field samples_per_s "$uni32")
ours256=$(field samples_per_s "$uni256")
echo
echo "summary (samples/s; ratio = ours / PyTorch's faster thread count)"
peakline=$(grep peak_gemm <<<"$uni32")
printf '  unified   batch 32 : ours %7s  torch %6s  ratio %5.1fx  share of peak GEMM %s (peak %s GFLOP/s; FMA ceiling %s, share %s)\n' \
  "$ours32" "$torch32" "$(echo "$ours32 / $torch32" | bc -l)" "$(field share_of_peak "$peakline")" \
  "$(field gflops "$peakline")" "$(field fma_ceiling_gflops "$peakline")" \
  "$(field share_of_fma_ceiling "$peakline")"
printf '  unified   batch 256: ours %7s  torch %6s  ratio %5.1fx\n' \
  "$ours256" "$torch256" "$(echo "$ours256 / $torch256" | bc -l)"
printf '  separated batch 32 : ours %7s  (no peer)\n' "$(field samples_per_s "$sep32")"
printf '  unified   batch 32, 1 thread: ours %7s  cpu_share %s (team: %s)\n' \
  "$(field samples_per_s "$one32")" "$(field cpu_share "$one32")" "$(field cpu_share "$uni32")"
