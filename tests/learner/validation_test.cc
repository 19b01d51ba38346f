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

}  // namespace
}  // namespace mimic::learner
