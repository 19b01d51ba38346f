// The AVX2 + FMA tile kernel, for x86-64 CPUs without AVX-512 (and for portable builds). A tile
// from gemm.h's blocking (up to 48 rows x 24 columns) is walked in blocks of 2 vectors of 8 rows x
// 6 columns: 12 of the 16 ymm registers accumulate, 2 hold A, 1 the broadcast. Each C(i, j) is the
// same single FMA chain as on every other path, so the bits match. Compiled with -mavx2 -mfma;
// called only where the running CPU has them (gemm.cc).
#include <immintrin.h>

#include "common/net/gemm_kernels.h"

namespace mimic::net::gemm::internal {
namespace {

constexpr int kBlockRows = 16;
constexpr int kBlockCols = 6;

inline __m256i LaneMask(int lanes) {
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(lanes), iota);
}

// RV vectors (8 rows each) of A x NR columns of B; rows i0 .. i0 + mi of this block.
template <int RV, int NR, bool kCols>
void Kernel(const Operands& ops, int i0, int mi, int j0, float* dst, ptrdiff_t ldd) {
  __m256 acc[RV][NR];
#pragma GCC unroll 12
  for (int v = 0; v < RV; ++v) {
#pragma GCC unroll 12
    for (int j = 0; j < NR; ++j) acc[v][j] = _mm256_setzero_ps();
  }
  __m256i mask[RV];
#pragma GCC unroll 2
  for (int v = 0; v < RV; ++v) mask[v] = LaneMask(mi - 8 * v);
  const float* a = ops.a + i0;
  const ptrdiff_t lda = ops.lda;
  const int k = ops.k;
  const float* bcol[kCols ? NR : 1];
  if constexpr (kCols) {
#pragma GCC unroll 12
    for (int j = 0; j < NR; ++j) bcol[j] = ops.b + static_cast<ptrdiff_t>(j0 + j) * ops.b_j;
  }
  const float* brow = ops.b + j0;
  const ptrdiff_t b_p = ops.b_p;
  for (int p = 0; p < k; ++p) {
    __m256 av[RV];
#pragma GCC unroll 2
    for (int v = 0; v < RV; ++v) av[v] = _mm256_maskload_ps(a + 8 * v, mask[v]);
#pragma GCC unroll 12
    for (int j = 0; j < NR; ++j) {
      const __m256 bb = _mm256_broadcast_ss(kCols ? bcol[j] + p : brow + j);
#pragma GCC unroll 2
      for (int v = 0; v < RV; ++v) acc[v][j] = _mm256_fmadd_ps(av[v], bb, acc[v][j]);
    }
    a += lda;
    if constexpr (!kCols) brow += b_p;
  }
#pragma GCC unroll 12
  for (int j = 0; j < NR; ++j) {
#pragma GCC unroll 2
    for (int v = 0; v < RV; ++v) _mm256_maskstore_ps(dst + j * ldd + 8 * v, mask[v], acc[v][j]);
  }
}

using KernelFn = void (*)(const Operands&, int, int, int, float*, ptrdiff_t);

template <int RV, bool kCols, int... J>
struct Row {
  static constexpr KernelFn fns[sizeof...(J)] = {&Kernel<RV, J + 1, kCols>...};
};

template <bool kCols, int RV, int... J>
constexpr const KernelFn* MakeRow(std::integer_sequence<int, J...>) {
  return Row<RV, kCols, J...>::fns;
}

// [rv - 1][nr - 1], plain arrays (no template from a shared header is instantiated here).
template <bool kCols>
KernelFn Get(int rv, int nr) {
  static constexpr const KernelFn* rows[2] = {
      MakeRow<kCols, 1>(std::make_integer_sequence<int, kBlockCols>()),
      MakeRow<kCols, 2>(std::make_integer_sequence<int, kBlockCols>())};
  return rows[rv - 1][nr - 1];
}

template <bool kCols>
void Blocks(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd) {
  for (int jb = 0; jb < nj; jb += kBlockCols) {
    const int nr = nj - jb < kBlockCols ? nj - jb : kBlockCols;
    for (int ib = 0; ib < mi; ib += kBlockRows) {
      const int rows = mi - ib < kBlockRows ? mi - ib : kBlockRows;
      Get<kCols>((rows + 7) / 8, nr)(ops, i0 + ib, rows, j0 + jb, dst + jb * ldd + ib, ldd);
    }
  }
}

}  // namespace

void ComputeTileAvx2(const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                     ptrdiff_t ldd) {
  if (ops.b_p == 1) {
    Blocks<true>(ops, i0, mi, j0, nj, dst, ldd);
  } else {
    Blocks<false>(ops, i0, mi, j0, nj, dst, ldd);
  }
}

}  // namespace mimic::net::gemm::internal
