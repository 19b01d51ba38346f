// The learner's loss flags: --param-loss-weights and --directions parse or say what is wrong.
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

}  // namespace
}  // namespace mimic::learner
