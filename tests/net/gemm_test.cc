// The GEMM tile kernels against a plain triple loop (bit for bit: both are one fused multiply-add
// chain per element) and against double precision, on random shapes with odd sizes and both
// B layouts; and the passes built on them: the same bits on 1, 2 and 3 threads, the fused training
// step equal to its parts, the small-batch inference path equal to Forward.
#include "common/net/gemm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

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

TEST(GemmTest, MatchesAPlainLoopBitForBitOnOddShapes) {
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
            ASSERT_EQ(std::memcmp(&into[static_cast<size_t>(j) * ldc], &c[static_cast<size_t>(j) * m],
                                  m * sizeof(float)),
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
}

TEST(GemmTest, ScalarKernelGivesTheSameBits) {
  uint64_t seed = 100;
  for (int m : {1, 16, 20, 40, 48}) {
    for (int nj : {1, 5, 8}) {
      for (bool cols : {true, false}) {
        const Problem p = MakeProblem(m, nj, 37, cols, seed++);
        alignas(64) float fast[gemm::kMaxTileRows * gemm::kMaxTileCols];
        alignas(64) float slow[gemm::kMaxTileRows * gemm::kMaxTileCols];
        const int ld = m + 1;
        gemm::ComputeTile(p.ops, 0, m, 0, nj, fast, ld);
        gemm::ComputeTileScalar(p.ops, 0, m, 0, nj, slow, ld);
        for (int j = 0; j < nj; ++j) {
          EXPECT_EQ(std::memcmp(fast + j * ld, slow + j * ld, m * sizeof(float)), 0);
        }
      }
    }
  }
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
