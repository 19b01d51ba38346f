#!/usr/bin/env bash
# The portable build (-DMIMIC_PORTABLE=ON: -march=x86-64-v3, AVX2 + FMA) of the network library
# and its tests, beside the native one: the tests pass, the GEMM picks the running CPU's best path
# at run time, and no AVX-512 instruction appears outside the AVX-512 tile kernels
# (common/net/gemm_avx512.cc) and the AVX-512 clones of target_clones functions (AdaDelta's
# update: the loader picks a clone for the CPU), so the binary also runs on a CPU without AVX-512.
# Usage: tests/portable/check.sh BUILD_DIR   (configured and built here; x86-64 only)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
dir="${1:?usage: tests/portable/check.sh BUILD_DIR}"
[[ "$(uname -m)" == x86_64 ]] || { echo "portable: not x86-64, nothing to check"; exit 0; }
cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DMIMIC_PORTABLE=ON \
  -DMIMIC_BUILD_TESTS=ON -DMIMIC_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$dir" -j "$(nproc)" --target net_test >/dev/null
bin="$dir/tests/net/net_test"
"$bin" --gtest_brief=1
# Functions with an AVX-512 instruction: zmm or mask registers, the upper 16 xmm/ymm registers,
# embedded broadcasts, or EVEX-only mnemonics (kmov as a whole word: vmaskmovpd is AVX).
evex='zmm|%k[0-7]|[xy]mm(1[6-9]|2[0-9]|3[01])|\{1to[0-9]+\}|vpternlog|vperm[it]2|[[:space:]]kmov[bwdq]'
# One disassembly: the demangled names of the functions holding such an instruction.
with_avx512=$(objdump -d --no-show-raw-insn "$bin" |
  awk -v re="$evex" '/^[0-9a-f]+ <.*>:$/ { fn = $2 } $0 ~ re { print fn }' | sort -u | c++filt)
leaks=$(grep -v -e 'mimic::net::gemm::internal::(anonymous namespace)::Kernel<' \
  -e '\[clone \.avx512f\]>:$' <<<"$with_avx512" || true)
kernels=$(grep -c . <<<"$with_avx512" || true)
if [[ -n "$leaks" ]]; then
  echo "portable: AVX-512 instructions outside the AVX-512 GEMM kernels and clones:" >&2
  echo "$leaks" >&2
  exit 1
fi
# The check would pass vacuously if the AVX-512 kernels were not in the binary at all.
(( kernels >= 80 )) || { echo "portable: only $kernels functions with AVX-512 found, expected 89" >&2; exit 1; }
echo "portable: net_test passed; $kernels functions with AVX-512 (GEMM kernels and clones), none elsewhere"
