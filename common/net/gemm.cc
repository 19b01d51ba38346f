#include "common/net/gemm.h"

#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdlib>

#include "common/core/cpu.h"
#include "common/core/logging.h"
#include "common/net/gemm_kernels.h"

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

namespace {

using TileFn = void (*)(const Operands&, int, int, int, int, float*, ptrdiff_t);

TileFn FnOf(Path path) {
  switch (path) {
#if defined(MIMIC_GEMM_X86)
    case Path::kAvx512:
      return &internal::ComputeTileAvx512;
    case Path::kAvx2:
      return &internal::ComputeTileAvx2;
#endif
    default:
      return &ComputeTileScalar;
  }
}

// What MIMIC_GEMM asked for, when it was not followed.
std::string& EnvNote() {
  static std::string note;
  return note;
}

Path ChooseAtStart() {
  const Path best = BestPath();
  const char* env = std::getenv("MIMIC_GEMM");
  if (env == nullptr || *env == '\0') return best;
  const std::optional<Path> asked = ParsePath(env);
  if (!asked) {
    EnvNote() = "MIMIC_GEMM=" + std::string(env) + " is not avx512, avx2 or scalar";
    return best;
  }
  if (!PathSupported(*asked)) {
    EnvNote() = "MIMIC_GEMM=" + std::string(env) + " is not supported by this CPU or build";
    return best;
  }
  return *asked;
}

void Resolve(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd);

// Starts as Resolve, which chooses on the first call (constant-initialised: no order-of-
// initialisation question), then the chosen kernel.
std::atomic<TileFn> g_tile{&Resolve};
std::atomic<int> g_path{-1};

void Install(Path path) {
  g_path.store(static_cast<int>(path), std::memory_order_relaxed);
  g_tile.store(FnOf(path), std::memory_order_release);
}

void Resolve(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd) {
  ActivePath();
  g_tile.load(std::memory_order_acquire)(ops, i0, mi, j0, nj, dst, ldd);
}

}  // namespace

std::string_view PathName(Path path) {
  switch (path) {
    case Path::kAvx512:
      return "avx512";
    case Path::kAvx2:
      return "avx2";
    case Path::kScalar:
      break;
  }
  return "scalar";
}

std::optional<Path> ParsePath(std::string_view name) {
  for (Path p : kPaths) {
    if (name == PathName(p)) return p;
  }
  return std::nullopt;
}

bool PathSupported(Path path) {
  switch (path) {
    case Path::kScalar:
      return true;
#if defined(MIMIC_GEMM_X86)
    case Path::kAvx2:
      return ThisCpu().has_avx2_fma();
    case Path::kAvx512:
      return ThisCpu().has_avx512();
#endif
    default:
      return false;
  }
}

Path BestPath() {
  if (PathSupported(Path::kAvx512)) return Path::kAvx512;
  if (PathSupported(Path::kAvx2)) return Path::kAvx2;
  return Path::kScalar;
}

Path ActivePath() {
  // Two threads may both choose on their first call; they choose the same.
  int p = g_path.load(std::memory_order_acquire);
  if (p < 0) {
    static const Path chosen = ChooseAtStart();
    Install(chosen);
    p = static_cast<int>(chosen);
  }
  return static_cast<Path>(p);
}

void SetPath(Path path) {
  assert(PathSupported(path));
  ActivePath();  // the environment's note is made once, whatever is set later
  Install(PathSupported(path) ? path : BestPath());
}

std::string DescribePath() {
  const Path active = ActivePath();
  std::string s = "gemm=" + std::string(PathName(active));
  // The note quotes the environment's value, so it goes through LogValue.
  if (!EnvNote().empty()) s += " gemm_note=" + LogValue(EnvNote() + ", using the best");
  return s;
}

void ComputeTile(const Operands& ops, int i0, int mi, int j0, int nj, float* dst, ptrdiff_t ldd) {
  assert(mi >= 1 && mi <= kMaxTileRows && nj >= 1 && nj <= kMaxTileCols / ((mi + 15) / 16));
  g_tile.load(std::memory_order_relaxed)(ops, i0, mi, j0, nj, dst, ldd);
}

void ComputeTileOn(Path path, const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                   ptrdiff_t ldd) {
  assert(PathSupported(path));
  FnOf(PathSupported(path) ? path : Path::kScalar)(ops, i0, mi, j0, nj, dst, ldd);
}

}  // namespace mimic::net::gemm
