// The register-blocked float GEMM behind every pass of the network (private to common/net and its
// tests):
//
//   C(i, j) = sum_{p < k} A(i, p) B(p, j),   A(i, p) = a[i + p lda],   B(p, j) = b[p b_p + j b_j]
//
// A is read as 16-float vectors down its columns (i is the vectorised dimension), B one element at
// a time, broadcast. One of B's strides must be 1: either B's columns are contiguous (b_p == 1: a
// weight column, a feature-major activation row) or its rows are (b_j == 1: a weight column read
// as a row of W^T, a packed panel). The caller picks which matrix plays A so that no pass needs a
// transposed copy of the weights.
//
// The tile kernel is chosen when the process first multiplies, for the CPU it runs on: AVX-512
// where the CPU has it, else AVX2 with FMA, else scalar std::fma; MIMIC_GEMM=avx512|avx2|scalar in
// the environment picks another that the CPU supports. So a binary built for a generic x86-64
// baseline (-DMIMIC_PORTABLE=ON) still multiplies with AVX-512 where it finds it.
//
// Determinism: every C(i, j) is one fused multiply-add chain over p = 0, 1, ..., k-1 starting from
// +0, whatever the blocking, the tile it falls in, the thread that computes it or the kernel; every
// path gives the same bits (std::fma is exact).
//
// Results arrive tile by tile: epi(i0, mi, j0, nj, tile, ld) receives C(i0 + i, j0 + j) at
// tile[j * ld + i] for i < mi, j < nj, so the caller adds bias or activation while the tile is in
// cache; or straight into a column-major matrix (MultiplyInto). Nothing allocates.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace mimic::net::gemm {

// The tile kernels, by instruction set.
enum class Path { kScalar, kAvx2, kAvx512 };
inline constexpr Path kPaths[] = {Path::kScalar, Path::kAvx2, Path::kAvx512};
std::string_view PathName(Path path);  // "scalar", "avx2", "avx512"
std::optional<Path> ParsePath(std::string_view name);
// Compiled into this binary and usable on the running CPU.
bool PathSupported(Path path);
// The best supported path (what runs unless MIMIC_GEMM or SetPath says otherwise).
Path BestPath();
// The path ComputeTile uses now (chosen at the first call if nothing chose it before).
Path ActivePath();
// For tests and benchmarks. REQUIRES: PathSupported(path); no multiplication running meanwhile.
void SetPath(Path path);
// For logs: gemm=avx512, and why MIMIC_GEMM was not followed if it was set and not followed.
std::string DescribePath();

struct Operands {
  int m = 0;  // rows of C (vectorised)
  int n = 0;  // columns of C
  int k = 0;  // the reduction
  const float* a = nullptr;
  ptrdiff_t lda = 0;
  const float* b = nullptr;
  ptrdiff_t b_p = 1;  // b_p == 1 or b_j == 1
  ptrdiff_t b_j = 1;
};

// Largest tile: 3 vectors (48 rows) x 8 columns, 2 x 12 or 1 x 24 (24 accumulators each).
inline constexpr int kMaxTileRows = 48;
inline constexpr int kMaxTileCols = 24;

// The tile kernel: C(i0 + i, j0 + j) of `ops` to dst[j * ldd + i] for i < mi, j < nj (nothing
// else written), on the active path. REQUIRES: 1 <= mi <= 48, 1 <= nj <= 24 / ceil(mi / 16).
void ComputeTile(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd);
// The same on a given path. REQUIRES: PathSupported(path).
void ComputeTileOn(Path path, const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                   ptrdiff_t ldd);
// The same with scalar std::fma: the path of CPUs without AVX2, and the tests' reference.
void ComputeTileScalar(const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                       ptrdiff_t ldd);

// Rows per tile for m rows: 16, 32 or 48; and the columns that go with them.
inline int TileRows(int m) {
  return m <= 16 ? 16 : m <= 32 ? 32 : 48;
}
// One pointer per B column when B's columns are contiguous: at most 12 of them, so they stay in
// registers.
inline int TileCols(int tile_rows, const Operands& ops) {
  const int cols = tile_rows == 16 ? 24 : tile_rows == 32 ? 12 : 8;
  return ops.b_p == 1 && cols > 12 ? 12 : cols;
}

// Every tile of C, columns outer (a tile's B columns stay in L1 while A streams past; for a weight
// gradient the optimizer then walks down whole columns of W): fn(i0, mi, j0, nj).
template <typename Fn>
void ForEachTile(const Operands& ops, Fn&& fn) {
  if (ops.m <= 0 || ops.n <= 0) return;
  const int rows = TileRows(ops.m);
  const int cols = TileCols(rows, ops);
  for (int j0 = 0; j0 < ops.n; j0 += cols) {
    const int nj = ops.n - j0 < cols ? ops.n - j0 : cols;
    for (int i0 = 0; i0 < ops.m; i0 += rows) fn(i0, ops.m - i0 < rows ? ops.m - i0 : rows, j0, nj);
  }
}

template <typename Epi>
void Multiply(const Operands& ops, Epi&& epi) {
  alignas(64) float tile[kMaxTileRows * kMaxTileCols];
  ForEachTile(ops, [&](int i0, int mi, int j0, int nj) {
    const int ld = (mi + 15) / 16 * 16;
    ComputeTile(ops, i0, mi, j0, nj, tile, ld);
    epi(i0, mi, j0, nj, static_cast<const float*>(tile), ld);
  });
}

// All of C, column-major, to c[i + j * ldc] (ldc >= m), straight from the registers.
inline void MultiplyInto(const Operands& ops, float* c, ptrdiff_t ldc) {
  ForEachTile(ops, [&](int i0, int mi, int j0, int nj) {
    ComputeTile(ops, i0, mi, j0, nj, c + i0 + j0 * ldc, ldc);
  });
}

}  // namespace mimic::net::gemm
