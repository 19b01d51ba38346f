#!/usr/bin/env bash
# Issue 12's benchmark, in one run: single-state inference of the paper's networks, exact
# (InferenceNet), with bfloat16 weights (Bf16InferenceNet) and with int8 hidden layers
# (Int8InferenceNet), beside PyTorch's (inference_peer.py,
# one thread); then what an acting actor gets: embedded steps/s with the mimic policy of each
# precision (mimic-env-bench). Builds nothing.
#
# Usage: bench/net/inference.sh [BUILD_DIR]        (default: build; the benchmarks must be built)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
net_bench="$build/bench/net/mimic-net-bench"
env_bench="$build/bench/env/mimic-env-bench"
for b in "$net_bench" "$env_bench"; do
  [[ -x "$b" ]] || { echo "inference.sh: $b not found; build the benchmarks" >&2; exit 1; }
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1 /proc/loadavg)"
for network in unified separated; do
  "$net_bench" --network "$network" --inference --seconds 0.3 --repeats 1 | grep '^inference'
done
blas="$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 2>/dev/null || true)"
if ! /usr/bin/python3 -c "import torch" 2>/dev/null; then
  echo "peer: python3-torch is not installed (apt-get install python3-torch libopenblas0-pthread)"
elif [[ "$blas" != *openblas* ]]; then
  # Debian's reference BLAS makes PyTorch several times slower: not the peer's best.
  echo "peer: skipped: libblas.so.3 is '${blas:-missing}', not OpenBLAS (apt-get install libopenblas0-pthread)"
else
  /usr/bin/python3 "$root/bench/net/inference_peer.py" 2
fi
"$env_bench" --cases mimic,mimic-bf16,mimic-int8,mimic-keeper,mimic-bf16-keeper,mimic-int8-keeper \
  --seconds 2 --repeats 3
