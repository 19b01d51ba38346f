// The GEMM tile kernels against a plain triple loop (bit for bit: both are one fused multiply-add
// chain per element) and against double precision, on random shapes with odd sizes and both
// B layouts, on every kernel path the running CPU supports; how the path is chosen; and the passes
// built on them: the same bits on 1, 2 and 3 threads and on every path, the fused training step
// equal to its parts, the small-batch inference path equal to Forward.
#include "common/net/gemm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "common/core/cpu.h"
#include "common/core/rng.h"
#include "common/net/adadelta.h"
#include "common/net/loss.h"
#include "common/net/network.h"
#include "common/net/team.h"
#include "tests/net/reference.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

struct Problem {
  int m, n, k;
  bool cols;  // B's columns contiguous (b_p == 1), else its rows (b_j == 1)
  std::vector<float> a, b;
  gemm::Operands ops;
};

Problem MakeProblem(int m, int n, int k, bool cols, uint64_t seed) {
  Rng rng(seed);
  Problem p{m, n, k, cols, {}, {}, {}};
  const int lda = m + 3;  // padding between columns, never read
  p.a.resize(static_cast<size_t>(lda) * k);
  for (float& v : p.a) v = static_cast<float>(rng.Uniform(-1, 1));
  const int ldb = (cols ? k : n) + 5;
  p.b.resize(static_cast<size_t>(ldb) * (cols ? n : k));
  for (float& v : p.b) v = static_cast<float>(rng.Uniform(-1, 1));
  p.ops.m = m;
  p.ops.n = n;
  p.ops.k = k;
  p.ops.a = p.a.data();
  p.ops.lda = lda;
  p.ops.b = p.b.data();
  p.ops.b_p = cols ? 1 : ldb;
  p.ops.b_j = cols ? ldb : 1;
  return p;
}

float A(const Problem& p, int i, int q) { return p.a[i + q * p.ops.lda]; }
float B(const Problem& p, int q, int j) { return p.b[q * p.ops.b_p + j * p.ops.b_j]; }

// Runs body once on every path this CPU supports (and says which it cannot test), then restores the
// path that was active.
template <typename Body>
void OnEveryPath(Body&& body) {
  const gemm::Path was = gemm::ActivePath();
  for (gemm::Path path : gemm::kPaths) {
    if (!gemm::PathSupported(path)) {
      std::cout << "[ NOTE     ] gemm path " << gemm::PathName(path)
                << " is not supported here: not tested\n";
      continue;
    }
    gemm::SetPath(path);
    ASSERT_EQ(gemm::ActivePath(), path);
    SCOPED_TRACE("gemm path " + std::string(gemm::PathName(path)));
    body(path);
  }
  gemm::SetPath(was);
}

TEST(GemmTest, MatchesAPlainLoopBitForBitOnOddShapes) {
  OnEveryPath([](gemm::Path) {
    uint64_t seed = 1;
    int checked = 0;
    for (int m : {1, 5, 16, 17, 31, 32, 33, 47, 48, 49, 100, 130}) {
      for (int n : {1, 3, 8, 9, 12, 13, 24, 25, 50}) {
        for (int k : {1, 7, 32, 61}) {
          for (bool cols : {true, false}) {
            const Problem p = MakeProblem(m, n, k, cols, seed++);
            std::vector<float> c(static_cast<size_t>(m) * n, NAN);
            std::vector<int> seen(static_cast<size_t>(m) * n, 0);
            gemm::Multiply(p.ops, [&](int i0, int mi, int j0, int nj, const float* tile, int ld) {
              ASSERT_GE(ld, mi);
              for (int j = 0; j < nj; ++j) {
                for (int i = 0; i < mi; ++i) {
                  c[(i0 + i) + static_cast<size_t>(j0 + j) * m] = tile[j * ld + i];
                  ++seen[(i0 + i) + static_cast<size_t>(j0 + j) * m];
                }
              }
            });
            // Straight into a matrix with padding rows, which stay untouched.
            const int ldc = m + 2;
            std::vector<float> into(static_cast<size_t>(ldc) * n, -7.0f);
            gemm::MultiplyInto(p.ops, into.data(), ldc);
            for (int j = 0; j < n; ++j) {
              ASSERT_EQ(std::memcmp(&into[static_cast<size_t>(j) * ldc],
                                    &c[static_cast<size_t>(j) * m], m * sizeof(float)),
                        0);
              ASSERT_EQ(into[static_cast<size_t>(j) * ldc + m], -7.0f);
              ASSERT_EQ(into[static_cast<size_t>(j) * ldc + m + 1], -7.0f);
            }
            for (int j = 0; j < n; ++j) {
              for (int i = 0; i < m; ++i) {
                float ref = 0.0f;
                double exact = 0.0;
                for (int q = 0; q < k; ++q) {
                  ref = std::fma(A(p, i, q), B(p, q, j), ref);
                  exact += double{A(p, i, q)} * double{B(p, q, j)};
                }
                const size_t at = i + static_cast<size_t>(j) * m;
                ASSERT_EQ(seen[at], 1) << m << "x" << n << "x" << k;
                ASSERT_EQ(std::memcmp(&c[at], &ref, sizeof(float)), 0)
                    << m << "x" << n << "x" << k << " cols " << cols << " at " << i << "," << j;
                ASSERT_NEAR(c[at], exact, 1e-5 * k);
              }
            }
            ++checked;
          }
        }
      }
    }
    EXPECT_EQ(checked, 12 * 9 * 4 * 2);
  });
}

// Every tile shape the blocking can ask for (1-48 rows, up to 24 / ceil(rows / 16) columns), both
// B layouts, on every supported path against the scalar kernel; nothing outside the tile written.
TEST(GemmTest, EveryPathGivesTheScalarKernelsBitsOnEveryTileShape) {
  int paths = 0;
  for (gemm::Path path : gemm::kPaths) {
    if (!gemm::PathSupported(path)) continue;
    ++paths;
    uint64_t seed = 100;
    for (int m = 1; m <= gemm::kMaxTileRows; ++m) {
      for (int nj = 1; nj <= gemm::kMaxTileCols / ((m + 15) / 16); ++nj) {
        for (bool cols : {true, false}) {
          const int k = 1 + static_cast<int>(seed % 41);
          const Problem p = MakeProblem(m + 3, nj + 2, k, cols, seed++);
          alignas(64) float fast[(gemm::kMaxTileRows + 1) * gemm::kMaxTileCols];
          alignas(64) float slow[(gemm::kMaxTileRows + 1) * gemm::kMaxTileCols];
          std::fill(std::begin(fast), std::end(fast), -3.0f);
          const int ld = m + 1;
          // An offset tile (i0 = 2, j0 = 1), so the kernels' pointer arithmetic is checked too.
          gemm::ComputeTileOn(path, p.ops, 2, m, 1, nj, fast, ld);
          gemm::ComputeTileScalar(p.ops, 2, m, 1, nj, slow, ld);
          for (int j = 0; j < nj; ++j) {
            ASSERT_EQ(std::memcmp(fast + j * ld, slow + j * ld, m * sizeof(float)), 0)
                << gemm::PathName(path) << " " << m << "x" << nj << " k " << k << " cols " << cols;
            ASSERT_EQ(fast[j * ld + m], -3.0f) << "wrote past the tile's rows";
          }
          ASSERT_EQ(fast[nj * ld], -3.0f) << "wrote past the tile's columns";
        }
      }
    }
  }
  EXPECT_GE(paths, 1);
}

TEST(GemmTest, PathsByNameAndTheBestIsActiveByDefault) {
  for (gemm::Path path : gemm::kPaths) EXPECT_EQ(gemm::ParsePath(gemm::PathName(path)), path);
  EXPECT_FALSE(gemm::ParsePath("avx9").has_value());
  EXPECT_FALSE(gemm::ParsePath("").has_value());
  EXPECT_TRUE(gemm::PathSupported(gemm::Path::kScalar));
  EXPECT_TRUE(gemm::PathSupported(gemm::BestPath()));
#if defined(__x86_64__)
  // On x86-64 the AVX2 and AVX-512 kernels are always compiled in: the CPU alone decides.
  EXPECT_EQ(gemm::PathSupported(gemm::Path::kAvx512), ThisCpu().has_avx512());
  EXPECT_EQ(gemm::PathSupported(gemm::Path::kAvx2), ThisCpu().has_avx2_fma());
#endif
  if (std::getenv("MIMIC_GEMM") == nullptr) {
    EXPECT_EQ(gemm::ActivePath(), gemm::BestPath());
    EXPECT_EQ(gemm::DescribePath(), "gemm=" + std::string(gemm::PathName(gemm::BestPath())));
  }
}

// MIMIC_GEMM is read at the first multiplication of a process: a fresh process (the death test's
// re-executed child) with MIMIC_GEMM=scalar multiplies on the scalar path; an unknown or
// unsupported name keeps the best and says why in DescribePath.
TEST(GemmDeathTest, TheEnvironmentChoosesThePathAtTheFirstMultiplication) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  auto first_path_with = [](const char* value) {
    setenv("MIMIC_GEMM", value, 1);
    const Problem p = MakeProblem(5, 3, 4, true, 1);
    std::vector<float> c(15);
    gemm::MultiplyInto(p.ops, c.data(), 5);
    std::cerr << gemm::DescribePath() << "\n";
    std::exit(static_cast<int>(gemm::ActivePath()));
  };
  EXPECT_EXIT(first_path_with("scalar"), ::testing::ExitedWithCode(0), "gemm=scalar");
  EXPECT_EXIT(first_path_with("avx9"),
              ::testing::ExitedWithCode(static_cast<int>(gemm::BestPath())),
              "MIMIC_GEMM=avx9 is not avx512, avx2 or scalar");
  if (!gemm::PathSupported(gemm::Path::kAvx512)) {
    EXPECT_EXIT(first_path_with("avx512"),
                ::testing::ExitedWithCode(static_cast<int>(gemm::BestPath())),
                "not supported by this CPU");
  }
  unsetenv("MIMIC_GEMM");
}

Network RandomNetwork(NetworkKind kind, std::vector<int> hidden, uint64_t seed) {
  NetworkSpec spec = kind == NetworkKind::kUnified ? NetworkSpec::Unified(7, std::move(hidden))
                                                   : NetworkSpec::Separated(7, std::move(hidden));
  spec.leaky_slope = 0.1f;
  Result<Network> net = Network::Create(spec);
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(0.4f, rng);
  return std::move(*net);
}

std::vector<float> Params(const Network& net) {
  return std::vector<float>(net.parameters(), net.parameters() + net.layout().total_floats());
}

// TrainStep on `threads` threads, `steps` times, on one batch of n samples.
struct StepResult {
  std::vector<float> params, outputs, msd;
};
StepResult RunTrainSteps(const Network& start, int n, int threads, bool fused) {
  Network net = start;
  const testing::RefBatch b = testing::RandomBatch(7, n, 77, 20.0);
  AdaDelta opt(net.layout(), AdaDeltaOptions{});
  Workspace ws(net, n + 3);
  Team team(threads);
  StepResult r;
  for (int step = 0; step < 3; ++step) {
    std::copy(b.features.begin(), b.features.end(), ws.input());
    auto run = [&](int member) {
      const Worker w{&team, member, threads};
      if (fused) {
        TrainStep(net, ws, n, b.actions.data(), b.params.data(), LossOptions{}, opt, w);
      } else {
        Forward(net, ws, n, w);
        if (member == 0) {
          DualLoss(ws.outputs(), OutputLayout{}, b.actions.data(), b.params.data(), n,
                   LossOptions{}, ws.d_outputs(), nullptr);
        }
        w.Sync();
        BackwardAndUpdate(net, ws, n, opt, w);
      }
    };
    team.Run(run);
    opt.FinishStep();
  }
  r.params = Params(net);
  r.outputs.assign(ws.outputs(), ws.outputs() + n * kNumOutputs);
  r.msd.assign(opt.mean_square_delta(), opt.mean_square_delta() + net.layout().total_floats());
  return r;
}

TEST(PassesTest, TrainStepEqualsItsPartsOnAnyThreadCount) {
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kSeparated}) {
    const Network start = RandomNetwork(
        kind, kind == NetworkKind::kUnified ? std::vector<int>{61, 50, 17} : std::vector<int>{33, 9},
        5);
    for (int n : {1, 15, 17, 33, 50}) {
      const StepResult ref = RunTrainSteps(start, n, 1, false);
      // 3 and 4: members sharing a half split its samples.
      for (int threads : {1, 2, 3, 4}) {
        for (bool fused : {false, true}) {
          const StepResult got = RunTrainSteps(start, n, threads, fused);
          EXPECT_TRUE(got.params == ref.params && got.msd == ref.msd && got.outputs == ref.outputs)
              << "n " << n << " threads " << threads << " fused " << fused;
        }
      }
    }
  }
}

// Training on every kernel path gives the scalar path's bits, on two threads.
TEST(PassesTest, TrainStepGivesTheSameBitsOnEveryPath) {
  const Network start = RandomNetwork(NetworkKind::kUnified, {61, 50, 17}, 6);
  const gemm::Path was = gemm::ActivePath();
  gemm::SetPath(gemm::Path::kScalar);
  const StepResult ref = RunTrainSteps(start, 33, 2, true);
  gemm::SetPath(was);
  OnEveryPath([&](gemm::Path) {
    const StepResult got = RunTrainSteps(start, 33, 2, true);
    EXPECT_TRUE(got.params == ref.params && got.msd == ref.msd && got.outputs == ref.outputs);
  });
}

TEST(PassesTest, ForwardMatchesTheReferenceAndSmallBatchPathGivesTheSameBits) {
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kSeparated}) {
    const Network net = RandomNetwork(kind, {70, 20}, 9);
    for (int n : {1, 2, 7, 15, 16, 19}) {
      const testing::RefBatch b = testing::RandomBatch(7, n, 3);
      Workspace ws(net, 40), small(net, n);
      std::copy(b.features.begin(), b.features.end(), ws.input());
      std::copy(b.features.begin(), b.features.end(), small.input());
      Forward(net, ws, n, Worker{});
      ForwardOutputs(net, small, n);
      EXPECT_EQ(std::memcmp(ws.outputs(), small.outputs(), n * kNumOutputs * sizeof(float)), 0)
          << "n " << n;
      const std::vector<double> p = testing::ParamsOf(net);
      for (int j = 0; j < n; ++j) {
        const std::vector<double> want = testing::RefOutputs(net, p, b, j);
        for (int o = 0; o < kNumOutputs; ++o) {
          EXPECT_NEAR(ws.outputs()[j * kNumOutputs + o], want[o], 1e-4) << j << " " << o;
        }
      }
    }
  }
}

}  // namespace
}  // namespace mimic::net
