#include "common/net/gemm.h"

#include <array>
#include <cassert>
#include <cmath>
#include <utility>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace mimic::net::gemm {

void ComputeTileScalar(const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                       ptrdiff_t ldd) {
  // p outside i, so the compiler can vectorise the chains along i where the target has FMA.
  for (int j = 0; j < nj; ++j) {
    float acc[kMaxTileRows] = {};
    const float* b = ops.b + static_cast<ptrdiff_t>(j0 + j) * ops.b_j;
    for (int p = 0; p < ops.k; ++p) {
      const float* a = ops.a + i0 + p * ops.lda;
      const float bp = b[p * ops.b_p];
      for (int i = 0; i < mi; ++i) acc[i] = std::fma(a[i], bp, acc[i]);
    }
    for (int i = 0; i < mi; ++i) dst[j * ldd + i] = acc[i];
  }
}

#if defined(__AVX512F__)
namespace {

// RV vectors of A x NR broadcast columns of B, all 24 (or fewer) accumulators in registers. kCols:
// B's columns are contiguous (one pointer per column, advancing by one float); otherwise its rows
// are (one pointer, constant offsets within the row).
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
  // kCols: one pointer per column, indexed by p; otherwise one pointer to row p.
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

template <int RV, bool kCols, size_t... J>
constexpr std::array<KernelFn, sizeof...(J)> Row(std::index_sequence<J...>) {
  return {&Kernel<RV, static_cast<int>(J) + 1, kCols>...};
}

// kTable[cols][rv - 1][nj - 1], nj <= 24 / rv.
template <bool kCols>
struct Table {
  static constexpr auto r1 = Row<1, kCols>(std::make_index_sequence<24>());
  static constexpr auto r2 = Row<2, kCols>(std::make_index_sequence<12>());
  static constexpr auto r3 = Row<3, kCols>(std::make_index_sequence<8>());
  static KernelFn Get(int rv, int nj) {
    return rv == 1 ? r1[nj - 1] : rv == 2 ? r2[nj - 1] : r3[nj - 1];
  }
};

}  // namespace

void ComputeTile(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd) {
  const int rv = (mi + 15) / 16;
  assert(rv >= 1 && rv <= 3 && nj >= 1 && nj <= 24 / rv);
  if (ops.b_p == 1) {
    Table<true>::Get(rv, nj)(ops, i0, mi, j0, dst, ldd);
  } else {
    assert(ops.b_j == 1);
    Table<false>::Get(rv, nj)(ops, i0, mi, j0, dst, ldd);
  }
}

#else  // no AVX-512: the scalar kernel (same bits, slower)

void ComputeTile(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd) {
  ComputeTileScalar(ops, i0, mi, j0, nj, dst, ldd);
}

#endif

}  // namespace mimic::net::gemm
