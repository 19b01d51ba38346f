// Int8InferenceNet: the quantized weights, the VNNI kernel against the portable one bit for bit,
// the outputs against a double-precision pass that quantizes as documented, and the decision
// against the exact network's.
#include "common/net/int8_inference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "common/core/rng.h"
#include "common/net/bf16_inference.h"
#include "tests/net/fast_inference_testing.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

using test_nets::Binned;
using test_nets::KickTower;
using test_nets::MakeNetwork;
using test_nets::PowerBinned;
using test_nets::RandomState;

float Weight(const Network& net, const LayerLayout& l, int u, int p) {
  return net.parameters()[l.weight_offset + static_cast<size_t>(p) * l.out + u];
}

// The forward pass as the header documents it, in double where it is not integer: bfloat16
// layers over the rounded weights, int8 layers over the net's codes and scales, with the inputs'
// codes computed by the documented formula.
std::vector<double> Reference(const Network& net, const Int8InferenceNet& fast,
                              const std::vector<float>& x) {
  std::vector<double> out(static_cast<size_t>(net.spec().outputs().size()), 0.0);
  const auto& towers = net.layout().towers();
  for (size_t ti = 0; ti < towers.size(); ++ti) {
    const TowerLayout& t = towers[ti];
    std::vector<double> a(x.begin(), x.end());
    for (size_t li = 0; li < t.layers.size(); ++li) {
      const LayerLayout& l = t.layers[li];
      const int tower = static_cast<int>(ti), layer = static_cast<int>(li);
      std::vector<double> z(static_cast<size_t>(l.out));
      if (fast.IsInt8(tower, layer)) {
        // The kernel sees float activations; quantize those exactly as documented.
        float lo = static_cast<float>(a[0]), hi = lo;
        for (double v : a) {
          lo = std::min(lo, static_cast<float>(v));
          hi = std::max(hi, static_cast<float>(v));
        }
        const double step = hi > lo ? (hi - lo) / 65535.0f : 0.0f;
        const float inverse = hi > lo ? 65535.0f / (hi - lo) : 0.0f;
        std::vector<int> codes;
        for (double v : a) {
          const float code = std::nearbyint((static_cast<float>(v) - lo) * inverse);
          codes.push_back(static_cast<int>(std::clamp(code, 0.0f, 65535.0f)));
        }
        for (int u = 0; u < l.out; ++u) {
          long sum = 0, row = 0;
          for (int p = 0; p < l.in; ++p) {
            sum += codes[p] * fast.QuantizedWeight(tower, layer, u, p);
            row += fast.QuantizedWeight(tower, layer, u, p);
          }
          const double s =
              (sum * step + row * static_cast<double>(lo)) * fast.UnitScale(tower, layer, u) +
              net.parameters()[l.bias_offset + u];
          z[static_cast<size_t>(u)] = s < 0 ? s * t.spec.leaky_slope : s;
        }
      } else {
        for (int u = 0; u < l.out; ++u) {
          double s = 0;
          for (int p = 0; p < l.in; ++p) {
            s += static_cast<double>(FromBf16(ToBf16(Weight(net, l, u, p)))) * a[p];
          }
          s += net.parameters()[l.bias_offset + u];
          z[static_cast<size_t>(u)] = l.hidden && s < 0 ? s * t.spec.leaky_slope : s;
        }
      }
      if (!l.hidden) {
        for (int u = 0; u < l.out; ++u) out[t.spec.output_offset + u] = z[static_cast<size_t>(u)];
      }
      // The kernels carry float activations between layers.
      for (double& v : z) v = static_cast<float>(v);
      a = std::move(z);
    }
  }
  return out;
}

// Partial runs of 8 blocks and partial blocks of 16 units, inputs not a multiple of 4, a layer of
// fewer than 16 units, one hidden layer, all three kinds, with and without kick-direction (and
// kick-power) bins.
std::vector<NetworkSpec> Specs() {
  return {NetworkSpec::Unified(58, {1000, 512, 200, 64}),
          NetworkSpec::Unified(7, {33, 5}),
          NetworkSpec::Unified(66, {130, 97, 31}),
          NetworkSpec::Unified(66, {64}),
          NetworkSpec::Separated(12, {40, 17, 9}),
          Binned(NetworkSpec::Unified(66, {64}), 72),
          KickTower(Binned(NetworkSpec::Unified(20, {48, 16}), 36)),
          KickTower(PowerBinned(Binned(NetworkSpec::Unified(20, {48, 16}), 36), 20)),
          PowerBinned(NetworkSpec::Unified(66, {64}), 10),
          Binned(NetworkSpec::Separated(12, {40, 17, 9}), 6)};
}

TEST(Int8InferenceTest, HiddenLayersAreInt8AndTheOutputLayerBf16) {
  const Network net = MakeNetwork(NetworkSpec::Unified(58, {1000, 512, 200, 64}), 1, 0.05f);
  Int8InferenceNet fast(net);
  for (int li = 0; li < 4; ++li) EXPECT_TRUE(fast.IsInt8(0, li)) << li;
  EXPECT_FALSE(fast.IsInt8(0, 4));  // gives the outputs
  // About a byte a weight (0.69 M weights, padded), a quarter of float32's 2.7 MB.
  EXPECT_LT(fast.weight_bytes(), 740'000u);
  EXPECT_GT(fast.weight_bytes(), 690'000u);
}

TEST(Int8InferenceTest, WeightsAreRoundedToTheirUnitsScale) {
  const Network net = MakeNetwork(NetworkSpec::Unified(66, {130, 97, 31}), 3, 0.2f);
  Int8InferenceNet fast(net);
  const TowerLayout& t = net.layout().towers()[0];
  for (int li = 0; li <= 2; ++li) {
    const LayerLayout& l = t.layers[static_cast<size_t>(li)];
    for (int u = 0; u < l.out; ++u) {
      const float scale = fast.UnitScale(0, li, u);
      float largest = 0;
      int widest_code = 0;
      for (int p = 0; p < l.in; ++p) largest = std::max(largest, std::fabs(Weight(net, l, u, p)));
      EXPECT_FLOAT_EQ(scale, largest / 127);
      for (int p = 0; p < l.in; ++p) {
        const int code = fast.QuantizedWeight(0, li, u, p);
        widest_code = std::max(widest_code, std::abs(code));
        EXPECT_LE(std::fabs(code * scale - Weight(net, l, u, p)), scale * 0.5001f)
            << "layer " << li << " unit " << u << " input " << p;
      }
      EXPECT_EQ(widest_code, 127) << "the largest weight takes the whole range";
    }
  }
}

TEST(Int8InferenceTest, VectorKernelGivesThePortableKernelsBits) {
  for (const NetworkSpec& spec : Specs()) {
    const Network net = MakeNetwork(spec, 11, 0.1f);
    Int8InferenceNet fast(net);
    Rng rng(2);
    for (int i = 0; i < 20; ++i) {
      const std::vector<float> x = RandomState(spec.input_size, rng);
      float a[kMaxOutputs] = {}, b[kMaxOutputs] = {};
      fast.Outputs(x.data(), a);
      fast.OutputsScalar(x.data(), b);
      EXPECT_EQ(std::memcmp(a, b, sizeof a), 0)
          << "kernel " << Int8InferenceNet::Kernel() << " input " << spec.input_size;
    }
  }
}

TEST(Int8InferenceTest, OutputsAreTheDocumentedArithmetic) {
  for (const NetworkSpec& spec : Specs()) {
    const Network net = MakeNetwork(spec, 4, 0.1f);
    Int8InferenceNet fast(net);
    EXPECT_EQ(fast.input_size(), spec.input_size);
    Rng rng(9);
    for (int i = 0; i < 10; ++i) {
      const std::vector<float> x = RandomState(spec.input_size, rng);
      float out[kMaxOutputs];
      fast.Outputs(x.data(), out);
      const std::vector<double> ref = Reference(net, fast, x);
      for (int j = 0; j < spec.outputs().size(); ++j) {
        EXPECT_NEAR(out[j], ref[static_cast<size_t>(j)], 1e-4 * (1 + std::fabs(ref[j])))
            << "output " << j << " input " << spec.input_size;
      }
    }
  }
}

TEST(Int8InferenceTest, ActivationsOfZeroGiveTheBiases) {
  // A first layer with zero weights and biases leaves the second a zero input: its scale is 0 and
  // every unit is its bias (no division by zero, no NaN).
  Network net = MakeNetwork(NetworkSpec::Unified(8, {32, 16}), 5, 0.1f);
  const LayerLayout& first = net.layout().towers()[0].layers[0];
  for (int u = 0; u < first.out; ++u) {
    net.parameters()[first.bias_offset + u] = 0;
    for (int p = 0; p < first.in; ++p) {
      net.parameters()[first.weight_offset + static_cast<size_t>(p) * first.out + u] = 0;
    }
  }
  Int8InferenceNet fast(net);
  Rng rng(6);
  const std::vector<float> x = RandomState(8, rng);
  float out[kNumOutputs];
  fast.Outputs(x.data(), out);
  const std::vector<double> ref = Reference(net, fast, x);
  for (int j = 0; j < kNumOutputs; ++j) {
    EXPECT_TRUE(std::isfinite(out[j]));
    EXPECT_NEAR(out[j], ref[static_cast<size_t>(j)], 1e-5 * (1 + std::fabs(ref[j])));
  }
}

TEST(Int8InferenceTest, SmallInputsBesideALargeOneStillCount) {
  // One feature at 50 and the rest about 0.01: with 8-bit input codes (256 steps over the range)
  // the small ones would all round to the same code and drop out; 16-bit codes keep them.
  const Network net = MakeNetwork(NetworkSpec::Unified(16, {64, 32}), 8, 0.3f);
  Int8InferenceNet fast(net);
  InferenceNet exact = InferenceNet::FromNetwork(net, {}, 1);
  Rng rng(4);
  std::vector<float> x(16), bare(16, 0.0f);
  for (float& v : x) v = static_cast<float>(rng.Uniform(-0.01, 0.01));
  x[0] = bare[0] = 50.0f;
  float e[kNumOutputs], e0[kNumOutputs], f[kNumOutputs], f0[kNumOutputs];
  exact.Outputs(x.data(), 1, e);
  exact.Outputs(bare.data(), 1, e0);
  fast.Outputs(x.data(), f);
  fast.Outputs(bare.data(), f0);
  int widest = 0;
  for (int j = 0; j < kNumOutputs; ++j) {
    if (std::fabs(e[j] - e0[j]) > std::fabs(e[widest] - e0[widest])) widest = j;
  }
  const float want = e[widest] - e0[widest], got = f[widest] - f0[widest];
  ASSERT_GT(std::fabs(want), 1e-3f) << "the small inputs should move an output";
  EXPECT_NEAR(got, want, 0.1f * std::fabs(want)) << "output " << widest;
}

TEST(Int8InferenceTest, DecidesAsTheExactNetworkAlmostAlways) {
  const Network net = MakeNetwork(NetworkSpec::Unified(58, {1000, 512, 200, 64}), 7, 0.04f);
  Int8InferenceNet fast(net);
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
  std::printf("int8: %d of %d actions differ, worst parameter difference %.3f\n", differ, kStates,
              worst);
  EXPECT_LE(differ, kStates / 20);
  EXPECT_LT(worst, 5.0);  // raw units (degrees, power)
  EXPECT_GT(worst, 0.0);  // it is not the exact network
}

}  // namespace
}  // namespace mimic::net
