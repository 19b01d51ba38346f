// The AVX-512 tile kernel: up to 3 vectors of 16 rows x 8 columns, 2 x 12 or 1 x 24 (24 of the
// 32 zmm registers as accumulators). Compiled with -mavx512f/bw/vl/dq whatever the build's -march;
// called only where the running CPU has them (gemm.cc).
#include <immintrin.h>

#include "common/net/gemm_kernels.h"

namespace mimic::net::gemm::internal {
namespace {

// RV vectors of A x NR broadcast columns of B, all accumulators in registers. kCols: B's columns
// are contiguous (one pointer per column, advancing by one float); otherwise its rows are (one
// pointer, constant offsets within the row).
template <int RV, int NR, bool kCols>
void Kernel(const Operands& ops, int i0, int mi, int j0, float* dst, ptrdiff_t ldd) {
  __m512 acc[RV][NR];
#pragma GCC unroll 32
  for (int v = 0; v < RV; ++v) {
#pragma GCC unroll 32
    for (int j = 0; j < NR; ++j) acc[v][j] = _mm512_setzero_ps();
  }
  __mmask16 mask[RV];
#pragma GCC unroll 4
  for (int v = 0; v < RV; ++v) {
    const int lanes = mi - 16 * v;
    mask[v] = lanes >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << lanes) - 1u);
  }
  const float* a = ops.a + i0;
  const ptrdiff_t lda = ops.lda;
  const int k = ops.k;
  const float* bcol[kCols ? NR : 1];
  if constexpr (kCols) {
#pragma GCC unroll 32
    for (int j = 0; j < NR; ++j) bcol[j] = ops.b + static_cast<ptrdiff_t>(j0 + j) * ops.b_j;
  }
  const float* brow = ops.b + j0;
  const ptrdiff_t b_p = ops.b_p;
  for (int p = 0; p < k; ++p) {
    __m512 av[RV];
#pragma GCC unroll 4
    for (int v = 0; v < RV; ++v) av[v] = _mm512_maskz_loadu_ps(mask[v], a + 16 * v);
#pragma GCC unroll 32
    for (int j = 0; j < NR; ++j) {
      const __m512 bb = _mm512_set1_ps(kCols ? bcol[j][p] : brow[j]);
#pragma GCC unroll 4
      for (int v = 0; v < RV; ++v) acc[v][j] = _mm512_fmadd_ps(av[v], bb, acc[v][j]);
    }
    a += lda;
    if constexpr (!kCols) brow += b_p;
  }
#pragma GCC unroll 32
  for (int j = 0; j < NR; ++j) {
#pragma GCC unroll 4
    for (int v = 0; v < RV; ++v) _mm512_mask_storeu_ps(dst + j * ldd + 16 * v, mask[v], acc[v][j]);
  }
}

using KernelFn = void (*)(const Operands&, int, int, int, float*, ptrdiff_t);

// Plain arrays, not std::array: no template from a shared header is instantiated here.
template <int RV, bool kCols, int... J>
struct Row {
  static constexpr KernelFn fns[sizeof...(J)] = {&Kernel<RV, J + 1, kCols>...};
};

template <bool kCols, int RV, int... J>
constexpr const KernelFn* MakeRow(std::integer_sequence<int, J...>) {
  return Row<RV, kCols, J...>::fns;
}

// [rv - 1][nj - 1], nj <= 24 / rv.
template <bool kCols>
KernelFn Get(int rv, int nj) {
  static constexpr const KernelFn* rows[3] = {
      MakeRow<kCols, 1>(std::make_integer_sequence<int, 24>()),
      MakeRow<kCols, 2>(std::make_integer_sequence<int, 12>()),
      MakeRow<kCols, 3>(std::make_integer_sequence<int, 8>())};
  return rows[rv - 1][nj - 1];
}

}  // namespace

void ComputeTileAvx512(const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                       ptrdiff_t ldd) {
  const int rv = (mi + 15) / 16;
  if (ops.b_p == 1) {
    Get<true>(rv, nj)(ops, i0, mi, j0, dst, ldd);
  } else {
    Get<false>(rv, nj)(ops, i0, mi, j0, dst, ldd);
  }
}

}  // namespace mimic::net::gemm::internal
