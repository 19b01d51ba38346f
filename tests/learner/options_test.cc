// The learner's loss flags: --param-loss-weights, --directions and --kick-direction-bins parse or
// say what is wrong; the stop conditions turn into the options that carry them out.
#include "learner/options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

TEST(LossFlagsTest, SixWeightsParse) {
  auto w = ParseParamLossWeights("1,1,1,1,10,2.5");
  ASSERT_OK(w);
  EXPECT_EQ((*w)[0], 1.0f);
  EXPECT_EQ((*w)[4], 10.0f);
  EXPECT_EQ((*w)[5], 2.5f);
  auto zeros = ParseParamLossWeights("0,0,0,0,0,0");
  ASSERT_OK(zeros);
  EXPECT_EQ((*zeros)[3], 0.0f);
}

TEST(LossFlagsTest, BadWeightsAreRefusedByName) {
  for (const char* bad :
       {"", "1,1,1,1,1", "1,1,1,1,1,1,1", "1,1,1,1,1,", ",1,1,1,1,1", "1,1,1,-1,1,1",
        "1,1,1,nan,1,1", "1,1,1,inf,1,1", "1,1,1,1e7,1,1", "1,1,1,x,1,1", "1 ,1,1,1,1,1"}) {
    auto w = ParseParamLossWeights(bad);
    ASSERT_FALSE(w.ok()) << bad;
    EXPECT_EQ(w.status().code(), Status::Code::kInvalidArgument) << bad;
    EXPECT_NE(w.status().message().find("--param-loss-weights"), std::string::npos) << bad;
  }
}

TEST(LossFlagsTest, DirectionsAreCircularOrRaw) {
  auto circular = ParseDirections("circular");
  ASSERT_OK(circular);
  EXPECT_TRUE(*circular);
  auto raw = ParseDirections("raw");
  ASSERT_OK(raw);
  EXPECT_FALSE(*raw);
  auto bad = ParseDirections("wrapped");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("'wrapped'"), std::string::npos);
  // The learner's default is circular; the paper's protocol asks for raw.
  EXPECT_TRUE(LearnerOptions{}.circular_directions);
}

TEST(LossFlagsTest, KickDirectionBinsReachTheNetworkOrAreRefusedByName) {
  LearnerOptions o;
  o.dir = "/tmp/unused";
  EXPECT_EQ(o.Network().kick_direction_bins, 0);  // the paper's regression by default
  o.kick_direction_bins = 72;
  ASSERT_OK(o.Validate());
  EXPECT_EQ(o.Network().kick_direction_bins, 72);
  EXPECT_EQ(o.Network().outputs().size(), 10 + 144);
  for (int bad : {-3, 1, 361, 100000}) {
    o.kick_direction_bins = bad;
    const Status st = o.Validate();
    ASSERT_FALSE(st.ok()) << bad;
    EXPECT_NE(st.message().find("--kick-direction-bins"), std::string::npos) << st.message();
  }
}

TEST(LossFlagsTest, KickPowerBinsReachTheNetworkOrAreRefusedByName) {
  LearnerOptions o;
  o.dir = "/tmp/unused";
  EXPECT_EQ(o.Network().kick_power_bins, 0);
  o.network = net::NetworkKind::kKickTower;
  o.kick_direction_bins = 72;
  o.kick_power_bins = 20;
  ASSERT_OK(o.Validate());
  EXPECT_EQ(o.Network().kick_power_bins, 20);
  EXPECT_EQ(o.Network().outputs().size(), 10 + 144 + 40);
  for (int bad : {-1, 1, 101}) {
    o.kick_power_bins = bad;
    const Status st = o.Validate();
    ASSERT_FALSE(st.ok()) << bad;
    EXPECT_NE(st.message().find("--kick-power-bins"), std::string::npos) << st.message();
  }
  o.kick_power_bins = 20;
  o.network = net::NetworkKind::kSeparated;
  const Status sep = o.Validate();
  ASSERT_FALSE(sep.ok());
  EXPECT_NE(sep.message().find("--kick-power-bins needs --network unified or kick-tower"),
            std::string::npos)
      << sep.message();
}

TEST(LossFlagsTest, TheKickDirectionFrameReachesTheNetwork) {
  LearnerOptions o;
  o.dir = "/tmp/unused";
  EXPECT_EQ(o.Network().kick_direction_frame, net::KickDirectionFrame::kBody);
  o.network = net::NetworkKind::kKickTower;
  o.kick_direction_frame = net::KickDirectionFrame::kGoal;
  ASSERT_OK(o.Validate());
  EXPECT_EQ(o.Network().kick_direction_frame, net::KickDirectionFrame::kGoal);
  EXPECT_EQ(o.Network().outputs().kick_direction_frame, net::KickDirectionFrame::kGoal);
}

TEST(StopConditionsTest, StopAfterEpochsTrainsThatManyAndExits) {
  LearnerOptions o;
  ASSERT_OK(o.ApplyStopConditions(/*epochs_given=*/false, /*min_samples_given=*/false));
  EXPECT_FALSE(o.exit_when_done);  // none: serve until signalled
  o.stop_after_epochs = 4;
  ASSERT_OK(o.ApplyStopConditions(false, false));
  EXPECT_EQ(o.epochs, 4);
  EXPECT_TRUE(o.exit_when_done);
  EXPECT_EQ(o.min_samples, LearnerOptions().min_samples);
}

TEST(StopConditionsTest, StopAfterEpochsAndADifferentEpochsAreRefused) {
  LearnerOptions o;
  o.stop_after_epochs = 4;
  o.epochs = 7;
  const Status st = o.ApplyStopConditions(/*epochs_given=*/true, false);
  EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(st.message().find("--stop-after-epochs 4 and --epochs 7"), std::string::npos)
      << st.ToString();
  o.epochs = 4;
  EXPECT_OK(o.ApplyStopConditions(true, false));  // the same number is fine
}

TEST(StopConditionsTest, StopAfterTuplesStartsTrainingThereUnlessToldOtherwise) {
  LearnerOptions o;
  o.stop_after_tuples = 50000;
  o.epochs = 3;
  ASSERT_OK(o.ApplyStopConditions(false, /*min_samples_given=*/false));
  EXPECT_EQ(o.min_samples, 50000u);
  EXPECT_TRUE(o.exit_when_done);

  LearnerOptions early;
  early.stop_after_tuples = 50000;
  early.min_samples = 1000;
  ASSERT_OK(early.ApplyStopConditions(false, /*min_samples_given=*/true));
  EXPECT_EQ(early.min_samples, 1000u);

  LearnerOptions never;
  never.stop_after_tuples = 50000;
  never.min_samples = 60000;
  const Status st = never.ApplyStopConditions(false, true);
  EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(st.message().find("training would never start"), std::string::npos) << st.ToString();

  LearnerOptions forever;  // epochs 0 trains on: nothing to exit after
  forever.stop_after_tuples = 100;
  forever.epochs = 0;
  ASSERT_OK(forever.ApplyStopConditions(false, false));
  EXPECT_FALSE(forever.exit_when_done);
}

TEST(StopConditionsTest, StopConditionsDoNotCombineWithDagger) {
  for (int which = 0; which < 2; ++which) {
    LearnerOptions o;
    o.dagger_rounds = 2;
    if (which == 0) o.stop_after_epochs = 3;
    if (which == 1) o.stop_after_tuples = 3000;
    const Status st = o.ApplyStopConditions(false, false);
    EXPECT_EQ(st.code(), Status::Code::kInvalidArgument) << which;
    EXPECT_NE(st.message().find("--dagger-rounds"), std::string::npos) << st.ToString();
  }
}

// `valid` passes Validate; each of `breaks` applied to it alone is refused with a message that
// names `flag`.
void ExpectEachRefusedByName(const LearnerOptions& valid,
                             const std::vector<void (*)(ImproveOptions&)>& breaks,
                             const std::string& flag) {
  ASSERT_TRUE(valid.Validate().ok()) << valid.Validate().ToString();
  for (auto b : breaks) {
    LearnerOptions bad = valid;
    b(bad.improve);
    const Status st = bad.Validate();
    EXPECT_EQ(st.code(), Status::Code::kInvalidArgument);
    EXPECT_NE(st.message().find(flag), std::string::npos) << st.message();
  }
}

// Valid options of the improvement mode, for the tests below to vary.
LearnerOptions Improving() {
  LearnerOptions o;
  o.dir = "/tmp/unused";
  o.improve.on = true;
  o.improve.from = "/tmp/unused/mimic.pb";
  return o;
}

TEST(ImproveOptionsTest, StabilityOptionsOutOfRangeAreRefusedByName) {
  LearnerOptions o = Improving();
  o.improve.beta1 = 0.95f;
  o.improve.clip_norm = 10.0f;
  o.improve.twin_critics = true;
  o.improve.target_noise = 0.1f;
  o.improve.actor_every = 2;
  o.improve.actor_start = 1000;
  ExpectEachRefusedByName(
      o,
      {[](ImproveOptions& b) { b.beta1 = 1.0f; }, [](ImproveOptions& b) { b.beta1 = -0.1f; },
       [](ImproveOptions& b) { b.clip_norm = -1.0f; },
       [](ImproveOptions& b) { b.target_noise = -0.1f; },
       [](ImproveOptions& b) { b.target_noise_clip = std::nanf(""); },
       [](ImproveOptions& b) { b.actor_every = 0; }},
      "--beta1");
}

TEST(ImproveOptionsTest, NegativeBinQWeightOrMarginIsRefusedByName) {
  LearnerOptions o = Improving();
  o.improve.bin_q_weight = 0.5f;
  o.improve.bin_q_margin = 0.01f;
  ExpectEachRefusedByName(o,
                          {[](ImproveOptions& b) { b.bin_q_weight = -0.1f; },
                           [](ImproveOptions& b) { b.bin_q_margin = -1.0f; },
                           [](ImproveOptions& b) { b.bin_q_weight = std::nanf(""); },
                           [](ImproveOptions& b) { b.bin_q_top_k = -1; }},
                          "--bin-q-weight");
}

TEST(ImproveOptionsTest, QParamsAreSlotNamesOrAll) {
  auto all = ParseQParams("all");
  ASSERT_OK(all);
  EXPECT_EQ(QParamsName(*all), "all");
  auto kick = ParseQParams("kick_direction,kick_power");
  ASSERT_OK(kick);
  EXPECT_TRUE((*kick)[world::kKickPower] && (*kick)[world::kKickDirection]);
  EXPECT_FALSE((*kick)[world::kDashPower] || (*kick)[world::kDashDirection]);
  EXPECT_EQ(QParamsName(*kick), "kick_power,kick_direction");
  for (const char* bad :
       {"", "feet", "kick_power,", ",kick_power", "Kick_Power", "all,kick_power"}) {
    auto r = ParseQParams(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("--q-params"), std::string::npos) << r.status().message();
  }
}

TEST(ImproveOptionsTest, BadSelfImitationWeightOrClipIsRefusedByName) {
  LearnerOptions o = Improving();
  o.improve.sil_weight = 1.0f;
  ExpectEachRefusedByName(o,
                          {[](ImproveOptions& b) { b.sil_weight = -0.5f; },
                           [](ImproveOptions& b) { b.sil_weight = std::nanf(""); },
                           [](ImproveOptions& b) { b.sil_clip = 0.0f; },
                           [](ImproveOptions& b) { b.sil_clip = std::nanf(""); }},
                          "--sil-weight");
}
}  // namespace
}  // namespace mimic::learner
