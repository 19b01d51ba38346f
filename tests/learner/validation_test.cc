// CheckHello / CheckBatch: one test per kind of Hello the learner refuses and of tuple the trainer
// cannot learn from.
#include "learner/validation.h"

#include <gtest/gtest.h>

#include <limits>

#include "tests/learner/learner_test_util.h"

namespace mimic::learner {
namespace {

using testing::MakeBatch;

const Expectations kExpect{58, proto::FEATURE_PROFILE_PAPER, proto::TASK_EMPTY_GOAL, 1024};

std::string ReasonOf(const proto::TransitionBatch& b) {
  auto r = CheckBatch(b, kExpect);
  return r ? r->reason : "accepted";
}

TEST(CheckBatch, AcceptsAValidBatch) { EXPECT_EQ(ReasonOf(MakeBatch(1, 1, 100)), "accepted"); }

TEST(CheckBatch, AcceptsFeaturesAndParamsExactlyAtTheirBounds) {
  auto b = MakeBatch(1, 1, 2);
  b.mutable_transitions(0)->set_features(3, 1.0f);
  b.mutable_transitions(0)->set_features(4, -1.0f);
  b.mutable_transitions(1)->set_params(1, 180.0f);
  b.mutable_transitions(1)->set_params(0, 0.0f);
  EXPECT_EQ(ReasonOf(b), "accepted");
}

TEST(CheckBatch, RefusesSequenceZero) { EXPECT_EQ(ReasonOf(MakeBatch(1, 0, 3)), "sequence"); }

TEST(CheckBatch, RefusesAWrongFeatureCount) {
  EXPECT_EQ(ReasonOf(MakeBatch(1, 1, 3, 0, 66)), "feature_count");
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(2)->mutable_features()->RemoveLast();
  EXPECT_EQ(ReasonOf(b), "feature_count");
}

TEST(CheckBatch, RefusesNaNAndInfiniteFeatures) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(1)->set_features(7, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(ReasonOf(b), "non_finite_feature");
  auto c = MakeBatch(1, 1, 3);
  c.mutable_transitions(0)->set_features(0, std::numeric_limits<float>::infinity());
  EXPECT_EQ(ReasonOf(c), "non_finite_feature");
}

TEST(CheckBatch, RefusesFeaturesOutsideMinusOneOne) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(2)->set_features(57, 1.01f);
  EXPECT_EQ(ReasonOf(b), "feature_range");
  auto r = CheckBatch(b, kExpect);
  EXPECT_NE(r->detail.find("transitions[2].features[57]"), std::string::npos) << r->detail;
}

TEST(CheckBatch, RefusesActionsOutsideTheLearnedFour) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(0)->set_action(static_cast<proto::ActionType>(4));  // catch
  EXPECT_EQ(ReasonOf(b), "action_range");
  b.mutable_transitions(0)->set_action(static_cast<proto::ActionType>(-1));
  EXPECT_EQ(ReasonOf(b), "action_range");
}

TEST(CheckBatch, RefusesAnUnknownExecutorAndAMimicStepWithoutItsSnapshot) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(1)->set_executor(proto::EXECUTOR_MIMIC);
  b.mutable_transitions(1)->set_acting_version(4);
  b.mutable_transitions(1)->set_dagger_round(2);
  EXPECT_EQ(ReasonOf(b), "accepted");
  b.mutable_transitions(1)->set_acting_version(0);
  EXPECT_EQ(ReasonOf(b), "acting_version");
  b.mutable_transitions(1)->set_acting_version(4);
  b.mutable_transitions(2)->set_executor(static_cast<proto::Executor>(7));
  EXPECT_EQ(ReasonOf(b), "executor");
  EXPECT_NE(CheckBatch(b, kExpect)->detail.find("transitions[2].executor is 7"), std::string::npos);
}

TEST(CheckBatch, RefusesMissingOrExtraParams) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(0)->add_params(0);
  EXPECT_EQ(ReasonOf(b), "param_count");
}

TEST(CheckBatch, RefusesNonFiniteParams) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(1)->set_params(5, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(ReasonOf(b), "non_finite_param");
}

TEST(CheckBatch, RefusesParamsOutsideTheirRanges) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(1)->set_params(0, 101.0f);  // dash power above 100
  EXPECT_EQ(ReasonOf(b), "param_range");
  auto c = MakeBatch(1, 1, 3);
  c.mutable_transitions(1)->set_params(3, -181.0f);  // tackle direction below -180
  EXPECT_EQ(ReasonOf(c), "param_range");
}

TEST(CheckBatch, RefusesATransitionOfAnotherActor) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(2)->set_actor_id(2);
  EXPECT_EQ(ReasonOf(b), "actor_mismatch");
}

TEST(CheckBatch, RefusesAnotherProfile) {
  auto b = MakeBatch(1, 1, 3);
  b.mutable_transitions(0)->set_profile(proto::FEATURE_PROFILE_CURRENT);
  EXPECT_EQ(ReasonOf(b), "profile");
}

TEST(CheckHello, ChecksFeatureSizeProfileAndTaskWhereSet) {
  auto hello = testing::HelloMessage(1).hello();
  EXPECT_FALSE(CheckHello(hello, kExpect).has_value());
  hello.set_feature_size(66);
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "feature_size");
  hello.set_feature_size(0);  // not said: not checked
  EXPECT_FALSE(CheckHello(hello, kExpect).has_value());
  hello.set_task(proto::TASK_KEEPER);
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "task");
  // A keeper actor also sends 66 features: the refusal names the task, what its operator must
  // change, not the size.
  hello.set_feature_size(66);
  const auto both = CheckHello(hello, kExpect);
  ASSERT_TRUE(both.has_value());
  EXPECT_EQ(both->reason, "task");
  EXPECT_NE(both->detail.find("hello.task is TASK_KEEPER; this learner learns TASK_EMPTY_GOAL"),
            std::string::npos)
      << both->detail;
  hello.set_feature_size(0);
  hello.set_task(proto::TASK_EMPTY_GOAL);
  hello.set_profile(proto::FEATURE_PROFILE_CURRENT);
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "profile");
}

TEST(CheckHello, BoundsWhatASessionKeepsAndRefusesTheEvaluationsStream) {
  auto hello = testing::HelloMessage(1).hello();
  hello.set_host(std::string(kMaxHelloHostBytes, 'h'));
  hello.set_role(std::string(kMaxHelloRoleBytes, 'r'));
  EXPECT_FALSE(CheckHello(hello, kExpect).has_value());
  hello.set_host(std::string(kMaxHelloHostBytes + 1, 'h'));
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "hello_field");
  hello.set_host("h");
  hello.set_role(std::string(1 << 20, 'r'));
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "hello_field");
  hello.set_role("actor");
  hello.set_actor_id(std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "actor_id");
  hello.set_actor_id(0);  // asks for one: fine
  EXPECT_FALSE(CheckHello(hello, kExpect).has_value());
  hello.set_max_queue(1025);
  EXPECT_EQ(CheckHello(hello, kExpect)->reason, "sequence_window");
  hello.set_max_queue(1024);
  EXPECT_FALSE(CheckHello(hello, kExpect).has_value());
}

// Improvement mode: a batch whose transitions carry a PlayedStep (proto/mimic.proto).
proto::TransitionBatch PlayedBatch() {
  auto b = MakeBatch(1, 1, 3);
  for (proto::Transition& t : *b.mutable_transitions()) {
    proto::PlayedStep& p = *t.mutable_played();
    p.set_action(proto::ACTION_KICK);
    for (float v : {50.0f, -10.0f, 170.0f, 0.0f, 100.0f, -180.0f}) p.add_params(v);
    for (float w : {0.1f, 0.2f, 0.05f, 0.65f}) p.add_weights(w);
    p.set_reward(0.25f);
  }
  b.mutable_transitions(2)->mutable_played()->set_terminal(true);
  return b;
}

TEST(CheckPlayed, AcceptsPlayedStepsAndTransitionsWithout) {
  EXPECT_EQ(ReasonOf(PlayedBatch()), "accepted");
  auto b = PlayedBatch();
  b.mutable_transitions(1)->clear_played();  // a teacher-only tuple beside them: as before
  EXPECT_EQ(ReasonOf(b), "accepted");
  auto one_hot = PlayedBatch();
  proto::PlayedStep& p = *one_hot.mutable_transitions(0)->mutable_played();
  p.set_action(proto::ACTION_DASH);
  for (int k = 0; k < 4; ++k) p.set_weights(k, k == 0 ? 1.0f : 0.0f);
  p.set_reward(-kMaxAbsReward);
  EXPECT_EQ(ReasonOf(one_hot), "accepted");
}

TEST(CheckPlayed, RefusesANonFiniteOrUnboundedReward) {
  for (float r : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                  -std::numeric_limits<float>::infinity(), kMaxAbsReward * 1.01f}) {
    auto b = PlayedBatch();
    b.mutable_transitions(1)->mutable_played()->set_reward(r);
    auto refusal = CheckBatch(b, kExpect);
    ASSERT_TRUE(refusal.has_value()) << r;
    EXPECT_EQ(refusal->reason, "reward");
    EXPECT_NE(refusal->detail.find("transitions[1].played.reward"), std::string::npos)
        << refusal->detail;
  }
}

TEST(CheckPlayed, RefusesWeightsThatAreNotADistributionOrDisagreeWithTheAction) {
  auto sum = PlayedBatch();
  sum.mutable_transitions(0)->mutable_played()->set_weights(0, 0.3f);  // sums to 1.2
  EXPECT_EQ(ReasonOf(sum), "played_weights");
  auto negative = PlayedBatch();
  negative.mutable_transitions(0)->mutable_played()->set_weights(0, -0.1f);
  negative.mutable_transitions(0)->mutable_played()->set_weights(3, 0.85f);
  EXPECT_EQ(ReasonOf(negative), "played_weights");
  auto nan = PlayedBatch();
  nan.mutable_transitions(0)->mutable_played()->set_weights(
      2, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(ReasonOf(nan), "played_weights");
  auto three = PlayedBatch();
  three.mutable_transitions(0)->mutable_played()->mutable_weights()->RemoveLast();
  EXPECT_EQ(ReasonOf(three), "played_weights");
  auto five = PlayedBatch();
  five.mutable_transitions(0)->mutable_played()->add_weights(0.0f);
  EXPECT_EQ(ReasonOf(five), "played_weights");
  auto argmax = PlayedBatch();  // the kick was played, but the dash holds the largest weight
  argmax.mutable_transitions(0)->mutable_played()->set_action(proto::ACTION_TURN);
  EXPECT_EQ(ReasonOf(argmax), "played_weights");
}

TEST(CheckPlayed, RefusesAPlayedActionOutOfTheEnumAndWrongParams) {
  auto action = PlayedBatch();
  action.mutable_transitions(2)->mutable_played()->set_action(static_cast<proto::ActionType>(4));
  EXPECT_EQ(ReasonOf(action), "played_action");
  auto negative = PlayedBatch();
  negative.mutable_transitions(2)->mutable_played()->set_action(static_cast<proto::ActionType>(-1));
  EXPECT_EQ(ReasonOf(negative), "played_action");
  auto count = PlayedBatch();
  count.mutable_transitions(0)->mutable_played()->mutable_params()->RemoveLast();
  EXPECT_EQ(ReasonOf(count), "played_param");
  auto none = PlayedBatch();
  none.mutable_transitions(0)->mutable_played()->clear_params();
  EXPECT_EQ(ReasonOf(none), "played_param");
  auto range = PlayedBatch();
  range.mutable_transitions(0)->mutable_played()->set_params(4, 100.5f);  // kick power
  EXPECT_EQ(ReasonOf(range), "played_param");
  auto nan = PlayedBatch();
  nan.mutable_transitions(0)->mutable_played()->set_params(1,
                                                           std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(ReasonOf(nan), "played_param");
}

}  // namespace
}  // namespace mimic::learner
