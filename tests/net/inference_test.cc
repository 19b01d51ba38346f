// Inference: argmax, clamped powers and wrapped directions, single state against batch, raw outputs
// against the reference.
#include "common/net/inference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/net/bf16_inference.h"
#include "common/net/int8_inference.h"
#include "proto/mimic.pb.h"
#include "tests/net/reference.h"
#include "tests/testing/status.h"

namespace mimic::net {
namespace {

using world::ActionType;

InferenceNet MakeNet(NetworkKind kind, uint64_t seed, int max_batch = 64, int bins = 0,
                     int power_bins = 0) {
  NetworkSpec spec = kind == NetworkKind::kSeparated ? NetworkSpec::Separated(8, {10})
                                                     : NetworkSpec::Unified(8, {24, 12});
  spec.kind = kind;
  spec.kick_direction_bins = bins;
  spec.kick_power_bins = power_bins;
  Result<Network> net = Network::Create(spec);
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(0.7f, rng);
  // Scale the parameter heads' biases into raw units so clamping matters.
  for (const TensorLayout& t : net->layout().tensors()) {
    if (!t.is_bias) continue;
    // With bins, the hidden layers and bin logits keep small biases, so the states, not one bias,
    // choose the bin.
    const bool hidden = net->layout().towers()[t.tower].layers[t.layer].hidden;
    const bool power_head = t.name.ends_with("power_bins.bias");
    const bool bin_head = !power_head && t.name.ends_with("bins.bias");
    for (int r = 0; r < t.rows; ++r) {
      const bool small = power_head ? r < power_bins
                         : bin_head ? r < bins
                                    : hidden && (bins > 0 || power_bins > 0);
      const double spread = small ? 0.1 : 150;
      net->parameters()[net->layout().Offset(t, r, 0)] =
          static_cast<float>(rng.Uniform(-spread, spread));
    }
  }
  proto::WeightSnapshot s;
  WriteSnapshot(*net, SnapshotInfo{4, 1000, 2, 0}, &s);
  Result<InferenceNet> inf = InferenceNet::FromSnapshot(s, 8, max_batch);
  EXPECT_OK(inf);
  return std::move(*inf);
}

TEST(DecideTest, ArgmaxClampsPowersAndWrapsDirections) {
  const float out[10] = {0.1f, 2.0f, -1.0f, 1.9f, 150.0f, -200.0f, 181.0f, -179.0f, -5.0f, NAN};
  const Decision d = InferenceNet::Decide(out, OutputLayout{}, nullptr);
  EXPECT_EQ(d.action, ActionType::kTurn);
  EXPECT_EQ(d.params[world::kDashPower], 100.0f);
  // -200 degrees is the direction 160, 181 is -179: the same angle, not the range's nearest end.
  EXPECT_EQ(d.params[world::kDashDirection], 160.0f);
  EXPECT_EQ(d.params[world::kTurnDirection], -179.0f);
  EXPECT_EQ(d.params[world::kTackleDirection], -179.0f);
  EXPECT_EQ(d.params[world::kKickPower], 0.0f);
  EXPECT_EQ(d.params[world::kKickDirection], 0.0f);  // NaN
}

TEST(DecideTest, NonFiniteAndFarOutputsStayInRange) {
  const float inf = INFINITY;
  const float out[10] = {0, 0, 0, 1, -inf, inf, -inf, 1e30f, inf, 720.0f + 45.0f};
  const Decision d = InferenceNet::Decide(out, OutputLayout{}, nullptr);
  EXPECT_EQ(d.params[world::kDashPower], 0.0f);
  EXPECT_EQ(d.params[world::kDashDirection], 0.0f);
  EXPECT_EQ(d.params[world::kTurnDirection], 0.0f);
  EXPECT_GE(d.params[world::kTackleDirection], -180.0f);
  EXPECT_LE(d.params[world::kTackleDirection], 180.0f);
  EXPECT_EQ(d.params[world::kKickPower], 100.0f);
  EXPECT_EQ(d.params[world::kKickDirection], 45.0f);
}

TEST(InferenceTest, MatchesTheReferenceForwardPass) {
  for (NetworkKind kind :
       {NetworkKind::kUnified, NetworkKind::kSeparated, NetworkKind::kKickTower}) {
    InferenceNet net = MakeNet(kind, 3);
    EXPECT_EQ(net.info().version, 4u);
    EXPECT_EQ(net.info().samples_seen, 1000u);
    const testing::RefBatch b = testing::RandomBatch(8, 20, 5);
    const std::vector<double> p = testing::ParamsOf(net.network());
    std::vector<float> raw(20 * kNumOutputs);
    net.Outputs(b.features.data(), 20, raw.data());
    int clamped = 0;
    for (int j = 0; j < 20; ++j) {
      const std::vector<double> ref = testing::RefOutputs(net.network(), p, b, j);
      for (int k = 0; k < kNumOutputs; ++k) {
        EXPECT_NEAR(raw[j * kNumOutputs + k], ref[k], 1e-4 * (1 + std::fabs(ref[k])));
      }
      const Decision d = net.Act(&b.features[j * 8]);
      int best = 0;
      for (int k = 1; k < 4; ++k) best = ref[k] > ref[best] ? k : best;
      EXPECT_EQ(static_cast<int>(d.action), best);
      for (int s = 0; s < kNumParams; ++s) {
        const double lo = world::kParamRanges[s].lo, hi = world::kParamRanges[s].hi;
        const double want = IsDirectionSlot(s)
                                ? ref[4 + s] - 360.0 * std::floor((ref[4 + s] + 180.0) / 360.0)
                                : std::min(hi, std::max(lo, ref[4 + s]));
        clamped += want != ref[4 + s];
        EXPECT_NEAR(d.params[s], want, 1e-4 * (1 + std::fabs(want)));
      }
    }
    EXPECT_GT(clamped, 0) << "the test should exercise clamping and wrapping";
  }
}

// With bins, the kick direction is the decoded bin, through the snapshot and for every precision;
// the other parameters are as without.
TEST(InferenceTest, BinnedKickDirectionsDecodeTheBins) {
  for (NetworkKind kind :
       {NetworkKind::kUnified, NetworkKind::kSeparated, NetworkKind::kKickTower}) {
    InferenceNet net = MakeNet(kind, 13, 64, /*bins=*/24);
    const OutputLayout layout = net.spec().outputs();
    ASSERT_EQ(layout.size(), 10 + 48);
    Bf16InferenceNet bf16(net.network());
    Int8InferenceNet int8(net.network());
    const testing::RefBatch b = testing::RandomBatch(8, 30, 15);
    const std::vector<double> p = testing::ParamsOf(net.network());
    std::vector<float> raw(30 * layout.size());
    net.Outputs(b.features.data(), 30, raw.data());
    std::vector<int> bins_seen;
    for (int j = 0; j < 30; ++j) {
      const std::vector<double> ref = testing::RefOutputs(net.network(), p, b, j);
      for (int k = 0; k < layout.size(); ++k) {
        EXPECT_NEAR(raw[j * layout.size() + k], ref[k], 1e-4 * (1 + std::fabs(ref[k])));
      }
      const float* o = raw.data() + j * layout.size();
      const Decision d = net.Act(&b.features[j * 8]);
      EXPECT_FLOAT_EQ(d.params[world::kKickDirection],
                      static_cast<float>(DecodeKickDirection(o, layout)));
      EXPECT_NE(d.params[world::kKickDirection],
                InferenceNet::Decide(o, OutputLayout{}, nullptr).params[5]);
      int best = 0;
      for (int k = 1; k < 24; ++k) best = o[10 + k] > o[10 + best] ? k : best;
      bins_seen.push_back(best);
      // bfloat16 and int8 decode their own outputs the same way.
      for (SingleStateNet* fast :
           {static_cast<SingleStateNet*>(&bf16), static_cast<SingleStateNet*>(&int8)}) {
        float fo[kMaxOutputs];
        fast->Outputs(&b.features[j * 8], fo);
        EXPECT_FLOAT_EQ(fast->Act(&b.features[j * 8]).params[world::kKickDirection],
                        static_cast<float>(DecodeKickDirection(fo, layout)));
      }
    }
    std::sort(bins_seen.begin(), bins_seen.end());
    EXPECT_GT(std::unique(bins_seen.begin(), bins_seen.end()) - bins_seen.begin(), 2)
        << "the test should see several bins win";
  }
}

// In the goal frame every precision turns the decoded kick direction back by the goal centre's
// angle (features 13 and 14); the other parameters and the action are the body frame's.
TEST(InferenceTest, TheGoalFrameAddsTheGoalCentresAngle) {
  for (int bins : {0, 24}) {
    NetworkSpec spec = NetworkSpec::Unified(16, {24, 12});
    spec.kind = NetworkKind::kKickTower;
    spec.kick_direction_bins = bins;
    spec.kick_direction_frame = KickDirectionFrame::kGoal;
    Result<Network> built = Network::Create(spec);
    ASSERT_OK(built);
    Rng rng(21);
    built->InitGaussian(0.7f, rng);
    proto::WeightSnapshot s;
    WriteSnapshot(*built, SnapshotInfo{1, 0, 0, 0}, &s);
    Result<InferenceNet> net = InferenceNet::FromSnapshot(s, 16, 64);
    ASSERT_OK(net);
    Bf16InferenceNet bf16(net->network());
    Int8InferenceNet int8(net->network());
    OutputLayout body = spec.outputs();
    body.kick_direction_frame = KickDirectionFrame::kBody;
    const testing::RefBatch b = testing::RandomBatch(16, 30, 23);
    std::vector<Decision> batch(30);
    net->ActBatch(b.features.data(), 30, batch.data());
    for (int j = 0; j < 30; ++j) {
      const float* x = &b.features[j * 16];
      const double goal = std::atan2(double{x[13]}, double{x[14]}) * 180.0 / M_PI;
      float o[kMaxOutputs];
      net->Outputs(x, 1, o);
      const Decision in_body = InferenceNet::Decide(o, body, nullptr);
      const Decision d = net->Act(x);
      EXPECT_NEAR(WrapDegrees(d.params[world::kKickDirection] -
                              (in_body.params[world::kKickDirection] + goal)),
                  0.0, 1e-3);
      EXPECT_EQ(d.action, in_body.action);
      for (int p = 0; p < world::kKickDirection; ++p) EXPECT_EQ(d.params[p], in_body.params[p]);
      EXPECT_EQ(batch[j].params[world::kKickDirection], d.params[world::kKickDirection]);
      for (SingleStateNet* fast :
           {static_cast<SingleStateNet*>(&bf16), static_cast<SingleStateNet*>(&int8)}) {
        float fo[kMaxOutputs];
        fast->Outputs(x, fo);
        const double want = InferenceNet::Decide(fo, body, nullptr).params[world::kKickDirection];
        EXPECT_NEAR(WrapDegrees(fast->Act(x).params[world::kKickDirection] - (want + goal)), 0.0,
                    1e-3);
      }
    }
  }
}

// With power bins (after the direction bins), the kick power is the decoded power bin, in
// [0, 100], for every precision; the direction is still its bins'.
TEST(InferenceTest, BinnedKickPowersDecodeTheBins) {
  for (NetworkKind kind : {NetworkKind::kUnified, NetworkKind::kKickTower}) {
    InferenceNet net = MakeNet(kind, 17, 64, /*bins=*/12, /*power_bins=*/10);
    const OutputLayout layout = net.spec().outputs();
    ASSERT_EQ(layout.size(), 10 + 24 + 20);
    ASSERT_EQ(layout.power_bin_logits(), 34);
    Bf16InferenceNet bf16(net.network());
    Int8InferenceNet int8(net.network());
    const testing::RefBatch b = testing::RandomBatch(8, 30, 19);
    std::vector<float> raw(30 * layout.size());
    net.Outputs(b.features.data(), 30, raw.data());
    std::vector<int> bins_seen;
    for (int j = 0; j < 30; ++j) {
      const float* o = raw.data() + j * layout.size();
      const Decision d = net.Act(&b.features[j * 8]);
      const float power = static_cast<float>(DecodeKickPower(o, layout));
      EXPECT_FLOAT_EQ(d.params[world::kKickPower], power);
      EXPECT_GE(power, 0.0f);
      EXPECT_LE(power, 100.0f);
      EXPECT_FLOAT_EQ(d.params[world::kKickDirection],
                      static_cast<float>(DecodeKickDirection(o, layout)));
      int best = 0;
      for (int k = 1; k < 10; ++k) best = o[34 + k] > o[34 + best] ? k : best;
      bins_seen.push_back(best);
      EXPECT_GE(power, 10.0f * best);
      EXPECT_LE(power, 10.0f * (best + 1));
      for (SingleStateNet* fast :
           {static_cast<SingleStateNet*>(&bf16), static_cast<SingleStateNet*>(&int8)}) {
        float fo[kMaxOutputs];
        fast->Outputs(&b.features[j * 8], fo);
        EXPECT_FLOAT_EQ(fast->Act(&b.features[j * 8]).params[world::kKickPower],
                        static_cast<float>(DecodeKickPower(fo, layout)));
      }
    }
    std::sort(bins_seen.begin(), bins_seen.end());
    EXPECT_GT(std::unique(bins_seen.begin(), bins_seen.end()) - bins_seen.begin(), 2)
        << "the test should see several power bins win";
  }
}

TEST(InferenceTest, BatchEqualsSingleStatesAcrossChunks) {
  InferenceNet net = MakeNet(NetworkKind::kUnified, 7, /*max_batch=*/16);
  const int n = 50;  // 4 chunks of 16
  const testing::RefBatch b = testing::RandomBatch(8, n, 9);
  std::vector<Decision> batch(n);
  net.ActBatch(b.features.data(), n, batch.data());
  for (int j = 0; j < n; ++j) {
    const Decision single = net.Act(&b.features[j * 8]);
    EXPECT_EQ(single.action, batch[j].action) << j;
    for (int s = 0; s < kNumParams; ++s) {
      EXPECT_NEAR(single.params[s], batch[j].params[s], 1e-4 * (1 + std::fabs(single.params[s])));
    }
  }
  net.ActBatch(b.features.data(), 0, batch.data());  // nothing to do, nothing breaks
}

TEST(InferenceTest, CopiesAreIndependent) {
  InferenceNet a = MakeNet(NetworkKind::kSeparated, 11);
  InferenceNet b = a;
  const testing::RefBatch x = testing::RandomBatch(8, 2, 12);
  const Decision da = a.Act(&x.features[0]);
  b.Act(&x.features[8]);
  const Decision again = a.Act(&x.features[0]);
  EXPECT_EQ(da.action, again.action);
  EXPECT_EQ(da.params, again.params);
}

}  // namespace
}  // namespace mimic::net
