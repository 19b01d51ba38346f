#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "common/core/rng.h"
#include "common/features/feature_index.h"
#include "common/improve/action_codec.h"
#include "common/net/inference.h"
#include "common/net/loss.h"

namespace mimic::improve {
namespace {

TEST(Codec, NormalizesParametersOntoTheUnitInterval) {
  EXPECT_FLOAT_EQ(NormalizeParam(world::kDashPower, 0.0), -1.0f);
  EXPECT_FLOAT_EQ(NormalizeParam(world::kDashPower, 100.0), 1.0f);
  EXPECT_FLOAT_EQ(NormalizeParam(world::kKickPower, 75.0), 0.5f);
  EXPECT_FLOAT_EQ(NormalizeParam(world::kTurnDirection, -90.0), -0.5f);
  EXPECT_NEAR(DenormalizeParam(world::kKickDirection, NormalizeParam(world::kKickDirection, 33.0)),
              33.0, 1e-4);
  EXPECT_EQ(HalfRange(world::kKickPower), 50.0);
  EXPECT_EQ(HalfRange(world::kDashDirection), 180.0);
}

TEST(Codec, InvertingGradientsByHand) {
  // Hausknecht & Stone 2016, 4.3.3, on a power in [0, 100]; d is dLoss/dp (negative: increase p).
  EXPECT_FLOAT_EQ(InvertGradient(-2.0f, 25.0f, 0.0f, 100.0f), -2.0f * 0.75f);
  EXPECT_FLOAT_EQ(InvertGradient(2.0f, 25.0f, 0.0f, 100.0f), 2.0f * 0.25f);
  // At a bound the push further out vanishes; past it, it turns round.
  EXPECT_FLOAT_EQ(InvertGradient(-1.0f, 100.0f, 0.0f, 100.0f), 0.0f);
  EXPECT_FLOAT_EQ(InvertGradient(-1.0f, 110.0f, 0.0f, 100.0f), 0.1f);
  EXPECT_FLOAT_EQ(InvertGradient(1.0f, -20.0f, 0.0f, 100.0f), -0.2f);
  // Inward it is never reversed.
  EXPECT_FLOAT_EQ(InvertGradient(1.0f, 110.0f, 0.0f, 100.0f), 1.1f);
  EXPECT_EQ(InvertGradient(0.0f, 50.0f, 0.0f, 100.0f), 0.0f);
}

// A linear "critic" on the action input, Q = c . a, so dQ/da = c.
double LinearQ(const float* outputs, const net::OutputLayout& layout, const CodecOptions& codec,
               const std::vector<float>& c) {
  float a[kCriticActionSize];
  EncodeOutputs(outputs, layout, nullptr, codec, a);
  double q = 0.0;
  for (int i = 0; i < kCriticActionSize; ++i) q += double{c[i]} * a[i];
  return q;
}

std::vector<float> Coefficients(uint64_t seed) {
  Rng rng(seed);
  std::vector<float> c(kCriticActionSize);
  for (float& v : c) v = static_cast<float>(rng.Uniform(-1.0, 1.0));
  return c;
}

TEST(Codec, OutputGradientMatchesFiniteDifferencesUnified) {
  const net::OutputLayout layout;  // the paper's 10 outputs
  std::vector<float> o = {0.3f, -0.2f, 0.1f, 0.6f, 40.0f, 30.0f, -50.0f, 120.0f, 70.0f, -15.0f};
  const std::vector<float> c = Coefficients(1);
  for (float temperature : {1.0f, 2.5f}) {
    CodecOptions codec;
    codec.invert_gradients = false;
    codec.temperature = temperature;
    std::vector<float> d(layout.size());
    OutputGradient(o.data(), layout, c.data(), codec, d.data());
    for (int i = 0; i < layout.size(); ++i) {
      const double h = i < kActionWeights ? 1e-2 : 0.5;
      std::vector<float> up = o, down = o;
      up[i] += static_cast<float>(h);
      down[i] -= static_cast<float>(h);
      const double numeric =
          (LinearQ(up.data(), layout, codec, c) - LinearQ(down.data(), layout, codec, c)) / (2 * h);
      EXPECT_NEAR(d[i], numeric, 1e-4 + 1e-2 * std::fabs(numeric)) << "output " << i;
    }
  }
}

TEST(Codec, InvertingGradientsApplyToTheRawParameters) {
  const net::OutputLayout layout;
  std::vector<float> o = {0.0f, 0.0f, 0.0f, 0.0f, 40.0f, 30.0f, -50.0f, 120.0f, 70.0f, -15.0f};
  const std::vector<float> c = Coefficients(2);
  CodecOptions plain;
  plain.invert_gradients = false;
  CodecOptions inverted;
  std::vector<float> p(layout.size()), inv(layout.size());
  OutputGradient(o.data(), layout, c.data(), plain, p.data());
  OutputGradient(o.data(), layout, c.data(), inverted, inv.data());
  for (int a = 0; a < kActionWeights; ++a) EXPECT_EQ(inv[a], p[a]);
  for (int s = 0; s < net::kNumParams; ++s) {
    const float lo = static_cast<float>(world::kParamRanges[s].lo);
    const float hi = static_cast<float>(world::kParamRanges[s].hi);
    EXPECT_FLOAT_EQ(inv[kActionWeights + s],
                    InvertGradient(p[kActionWeights + s], o[kActionWeights + s], lo, hi));
    EXPECT_FLOAT_EQ(p[kActionWeights + s],
                    static_cast<float>(c[kActionWeights + s] / HalfRange(s)));
  }
}

TEST(Codec, BinnedKickGoesToTheChosenBinsResidual) {
  net::OutputLayout layout;
  layout.kick_direction_bins = 4;  // 90 degrees a bin
  layout.kick_power_bins = 2;      // 50 a bin
  std::vector<float> o(layout.size(), 0.0f);
  o[layout.bin_logits() + 2] = 3.0f;  // bin 2: [0, 90)
  o[layout.bin_residuals() + 2] = 0.1f;
  o[layout.power_bin_logits() + 1] = 1.0f;  // bin 1: [50, 100]
  o[layout.power_bin_residuals() + 1] = -0.2f;
  const std::vector<float> c = Coefficients(3);
  CodecOptions codec;
  codec.invert_gradients = false;
  std::vector<float> d(layout.size());
  OutputGradient(o.data(), layout, c.data(), codec, d.data());
  // direction = -180 + (2 + 0.5 + r) 90 = 54 at r = 0.1: 90 degrees per unit of residual.
  const int dir = layout.bin_residuals() + 2;
  const int pow = layout.power_bin_residuals() + 1;
  EXPECT_FLOAT_EQ(d[dir],
                  static_cast<float>(c[kActionWeights + world::kKickDirection] / 180.0 * 90.0));
  EXPECT_FLOAT_EQ(d[pow], static_cast<float>(c[kActionWeights + world::kKickPower] / 50.0 * 50.0));
  for (int i = 0; i < layout.size(); ++i) {
    if (i < kActionWeights + world::kKickPower || i == dir || i == pow) continue;
    EXPECT_EQ(d[i], 0.0f) << "output " << i;  // 8, 9, the bins' logits, other residuals
  }
  // And by finite differences on the residuals.
  for (int i : {dir, pow}) {
    std::vector<float> up = o, down = o;
    up[i] += 0.01f;
    down[i] -= 0.01f;
    const double numeric =
        (LinearQ(up.data(), layout, codec, c) - LinearQ(down.data(), layout, codec, c)) / 0.02;
    EXPECT_NEAR(d[i], numeric, 1e-3 + 1e-2 * std::fabs(numeric));
  }
  // Inverted on the residual's own bounds, [-0.5, 0.5].
  CodecOptions inverted;
  std::vector<float> di(layout.size());
  OutputGradient(o.data(), layout, c.data(), inverted, di.data());
  EXPECT_FLOAT_EQ(di[dir], InvertGradient(d[dir], 0.1f, -0.5f, 0.5f));
  EXPECT_FLOAT_EQ(di[pow], InvertGradient(d[pow], -0.2f, -0.5f, 0.5f));
}

TEST(Codec, EncodesWhatTheMimicPlays) {
  const net::OutputLayout layout;
  std::vector<float> o = {0.3f, -0.2f, 0.1f, 2.0f, 140.0f, 190.0f, -50.0f, 120.0f, 70.0f, -15.0f};
  float a[kCriticActionSize];
  EncodeOutputs(o.data(), layout, nullptr, CodecOptions{}, a);
  const net::Decision d = net::InferenceNet::Decide(o.data(), layout, nullptr);
  double sum = 0.0;
  for (int i = 0; i < kActionWeights; ++i) sum += a[i];
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_GT(a[3], a[0]);
  EXPECT_FLOAT_EQ(a[kActionWeights + world::kDashPower], 1.0f);  // clamped to 100
  EXPECT_FLOAT_EQ(a[kActionWeights + world::kDashDirection], static_cast<float>(-170.0 / 180.0));
  for (int s = 0; s < net::kNumParams; ++s) {
    EXPECT_FLOAT_EQ(a[kActionWeights + s], NormalizeParam(s, d.params[s]));
  }
}

TEST(Codec, ForcedBinsDecodeTheirOwnResidualInTheGoalFrame) {
  // 8 direction bins (45 degrees) in the goal frame, 5 power bins (20 each).
  net::OutputLayout layout;
  layout.kick_direction_bins = 8;
  layout.kick_power_bins = 5;
  layout.kick_direction_frame = net::KickDirectionFrame::kGoal;
  Rng rng(7);
  std::vector<float> o(layout.size());
  for (float& v : o) v = static_cast<float>(rng.Uniform(-0.8, 0.8));  // residuals past +-0.5 too
  o[world::kKickPower + net::kNumActions] = 70.0f;
  std::vector<float> features(20, 0.0f);
  const double goal = 30.0;  // the goal centre 30 degrees from the body's heading
  features[features::kGoalCenterSin] = static_cast<float>(std::sin(goal * std::numbers::pi / 180));
  features[features::kGoalCenterCos] = static_cast<float>(std::cos(goal * std::numbers::pi / 180));
  const CodecOptions codec;
  std::vector<float> scratch(layout.size());
  float own[kCriticActionSize], forced[kCriticActionSize];
  EncodeOutputs(o.data(), layout, features.data(), codec, own);
  // -1, -1: the network's own choice, to the bit.
  EncodeOutputsWithBins(o.data(), layout, features.data(), codec, -1, -1, scratch.data(), forced);
  for (int i = 0; i < kCriticActionSize; ++i) EXPECT_EQ(forced[i], own[i]) << i;
  const int own_power = net::ChosenBin(o.data() + layout.power_bin_logits(), 5);
  for (int b = 0; b < 8; ++b) {
    EncodeOutputsWithBins(o.data(), layout, features.data(), codec, b, -1, scratch.data(), forced);
    const double r = std::clamp(double{o[layout.bin_residuals() + b]}, -0.5, 0.5);
    const double body = net::WrapDegrees(-180.0 + (b + 0.5 + r) * 45.0 + goal);
    EXPECT_NEAR(forced[kActionWeights + world::kKickDirection], body / 180.0, 1e-5) << b;
    for (int i = 0; i < kCriticActionSize; ++i) {
      if (i != kActionWeights + world::kKickDirection)
        EXPECT_EQ(forced[i], own[i]) << b << " " << i;
    }
  }
  for (int b = 0; b < 5; ++b) {
    EncodeOutputsWithBins(o.data(), layout, features.data(), codec, -1, b, scratch.data(), forced);
    const double r = std::clamp(double{o[layout.power_bin_residuals() + b]}, -0.5, 0.5);
    EXPECT_NEAR(forced[kActionWeights + world::kKickPower], ((b + 0.5 + r) * 20.0 - 50.0) / 50.0,
                1e-5)
        << b;
    for (int i = 0; i < kCriticActionSize; ++i) {
      if (i != kActionWeights + world::kKickPower) EXPECT_EQ(forced[i], own[i]) << b << " " << i;
    }
  }
  // Forcing the network's own power bin changes nothing.
  EncodeOutputsWithBins(o.data(), layout, features.data(), codec, -1, own_power, scratch.data(),
                        forced);
  for (int i = 0; i < kCriticActionSize; ++i) EXPECT_EQ(forced[i], own[i]) << i;
}

}  // namespace
}  // namespace mimic::improve
