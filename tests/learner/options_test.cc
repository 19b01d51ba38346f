// The learner's loss flags: --param-loss-weights, --directions and --kick-direction-bins parse or
// say what is wrong.
#include "learner/options.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mimic::learner
