// Bf16InferenceNet: bfloat16 rounding, the vector kernel against the scalar one bit for bit, the
// outputs against a double-precision forward pass over the rounded weights, and the decision
// against the exact network's.
#include "common/net/bf16_inference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "common/core/rng.h"
#include "tests/net/fast_inference_testing.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

using test_nets::Binned;
using test_nets::KickTower;
using test_nets::MakeNetwork;
using test_nets::PowerBinned;
using test_nets::RandomState;

// The forward pass in double over the bfloat16-rounded weights (float biases).
std::vector<double> Reference(const Network& net, const std::vector<float>& x) {
  std::vector<double> out(static_cast<size_t>(net.spec().outputs().size()), 0.0);
  const float* params = net.parameters();
  for (const TowerLayout& t : net.layout().towers()) {
    std::vector<double> a(x.begin(), x.end());
    for (const LayerLayout& l : t.layers) {
      std::vector<double> z(static_cast<size_t>(l.out));
      for (int u = 0; u < l.out; ++u) {
        double s = 0;
        for (int p = 0; p < l.in; ++p) {
          const float w = params[l.weight_offset + static_cast<size_t>(p) * l.out + u];
          s += static_cast<double>(FromBf16(ToBf16(w))) * a[static_cast<size_t>(p)];
        }
        s += params[l.bias_offset + u];
        z[static_cast<size_t>(u)] = l.hidden && s < 0 ? s * t.spec.leaky_slope : s;
      }
      if (!l.hidden) {
        for (int u = 0; u < l.out; ++u) out[t.spec.output_offset + u] = z[static_cast<size_t>(u)];
      }
      a = std::move(z);
    }
  }
  return out;
}

TEST(Bf16Test, RoundsToNearestEven) {
  EXPECT_EQ(ToBf16(1.0f), 0x3F80);
  EXPECT_EQ(FromBf16(ToBf16(1.0f)), 1.0f);
  EXPECT_EQ(FromBf16(ToBf16(-2.5f)), -2.5f);
  // 1 + 2^-8 is halfway between 1 and 1 + 2^-7: ties go to the even (1.0).
  EXPECT_EQ(FromBf16(ToBf16(1.0f + 1.0f / 256)), 1.0f);
  // Just above halfway rounds up.
  EXPECT_EQ(FromBf16(ToBf16(1.0f + 1.0f / 256 + 1.0f / 4096)), 1.0f + 1.0f / 128);
  EXPECT_TRUE(std::isnan(FromBf16(ToBf16(std::numeric_limits<float>::quiet_NaN()))));
  EXPECT_TRUE(std::isinf(FromBf16(ToBf16(std::numeric_limits<float>::infinity()))));
  // bfloat16 keeps 8 significant bits: rounding moves a value by at most 2^-8 of itself.
  Rng rng(5);
  for (int i = 0; i < 10000; ++i) {
    const float v = static_cast<float>(rng.Uniform(-3, 3));
    EXPECT_LE(std::fabs(FromBf16(ToBf16(v)) - v), std::fabs(v) / 256) << v;
  }
}

// Sizes that leave partial blocks of 32 units, whole blocks, one block and fewer than 16 units,
// an input wider than every layer (66 features, the keeper task's), for all three kinds, with and
// without kick-direction (and kick-power) bins.
std::vector<NetworkSpec> Specs() {
  return {NetworkSpec::Unified(58, {1000, 512, 200, 64}),
          NetworkSpec::Unified(7, {33, 5}),
          NetworkSpec::Unified(66, {128, 96, 32}),
          NetworkSpec::Unified(66, {64, 32}),
          NetworkSpec::Separated(12, {40, 17}),
          Binned(NetworkSpec::Unified(66, {64, 32}), 72),
          KickTower(Binned(NetworkSpec::Unified(20, {48, 16}), 36)),
          KickTower(PowerBinned(Binned(NetworkSpec::Unified(20, {48, 16}), 36), 20)),
          PowerBinned(NetworkSpec::Unified(66, {64, 32}), 10),
          Binned(NetworkSpec::Separated(12, {40, 17}), 6)};
}

TEST(Bf16InferenceTest, VectorKernelGivesTheScalarKernelsBits) {
  for (const NetworkSpec& spec : Specs()) {
    const Network net = MakeNetwork(spec, 11, 0.1f);
    Bf16InferenceNet fast(net);
    Rng rng(2);
    for (int i = 0; i < 20; ++i) {
      const std::vector<float> x = RandomState(spec.input_size, rng);
      float a[kMaxOutputs] = {}, b[kMaxOutputs] = {};
      fast.Outputs(x.data(), a);
      fast.OutputsScalar(x.data(), b);
      EXPECT_EQ(std::memcmp(a, b, sizeof a), 0)
          << "kernel " << Bf16InferenceNet::Kernel() << " input " << spec.input_size;
    }
  }
}

TEST(Bf16InferenceTest, OutputsAreTheRoundedWeightsForwardPass) {
  for (const NetworkSpec& spec : Specs()) {
    const Network net = MakeNetwork(spec, 4, 0.1f);
    Bf16InferenceNet fast(net);
    EXPECT_EQ(fast.input_size(), spec.input_size);
    Rng rng(9);
    for (int i = 0; i < 10; ++i) {
      const std::vector<float> x = RandomState(spec.input_size, rng);
      float out[kMaxOutputs];
      fast.Outputs(x.data(), out);
      const std::vector<double> ref = Reference(net, x);
      for (int j = 0; j < spec.outputs().size(); ++j) {
        EXPECT_NEAR(out[j], ref[static_cast<size_t>(j)], 1e-4 * (1 + std::fabs(ref[j])))
            << "output " << j << " input " << spec.input_size;
      }
    }
  }
}

TEST(Bf16InferenceTest, DecidesAsTheExactNetworkAlmostAlways) {
  const Network net = MakeNetwork(NetworkSpec::Unified(58, {1000, 512, 200, 64}), 7, 0.04f);
  Bf16InferenceNet fast(net);
  InferenceNet exact = InferenceNet::FromNetwork(net, {}, 1);
  Rng rng(1);
  int differ = 0;
  double worst = 0;
  constexpr int kStates = 500;
  for (int i = 0; i < kStates; ++i) {
    const std::vector<float> x = RandomState(58, rng);
    const Decision a = exact.Act(x.data()), b = fast.Act(x.data());
    differ += a.action != b.action;
    for (int j = 0; j < kNumParams; ++j) {
      worst = std::max(worst, static_cast<double>(std::fabs(a.params[j] - b.params[j])));
    }
  }
  // Rounding moves each weight by at most 2^-8 of itself: an action flips only at a near tie.
  EXPECT_LE(differ, kStates / 50);
  EXPECT_LT(worst, 0.5);  // raw units (degrees, power)
  EXPECT_GT(worst, 0.0);  // it is not the exact network
}

}  // namespace
}  // namespace mimic::net
