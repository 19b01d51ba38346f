// Labels improved by rollouts (collector.h RolloutLabelOptions), in improvement mode and in
// DAgger: at kickable states a full-power shot replaces the teacher's label when the mimic's
// rollouts score it better; the labels are the teacher's elsewhere and without the option; the
// same seed plays the same stream; options that do not fit are refused by name.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "actor/batcher.h"
#include "actor/collector.h"
#include "common/net/network.h"
#include "common/net/snapshot.h"
#include "common/policies/mimic_policy.h"
#include "tests/actor/always_turn.h"
#include "tests/testing/status.h"

namespace mimic::actor {
namespace {

// An acting network that always turns: its rollouts never reach the ball again, so only a shot
// that rolls into the goal by itself scores in them.
ActingNet AlwaysTurn() {
  return {std::make_shared<net::InferenceNet>(
              net::InferenceNet::FromNetwork(AlwaysTurnNetwork(0.0f), {3, 0, 0, 0}, 1)),
          3};
}

CollectorOptions Improving(std::vector<double> shot_y) {
  CollectorOptions o;
  o.seed = 5;
  o.actor_id = 2;
  o.improve.on = true;
  o.improve.teacher_trials = 1000;  // the teacher plays (and reaches the ball); the net rolls out
  o.rollout.shot_y = std::move(shot_y);
  o.rollout.samples = 2;
  return o;
}

struct Played {
  proto::TransitionBatch batch;
  CollectorCounters counters;
};

Played Play(const CollectorOptions& o, int trials) {
  auto c = Collector::Create(o, 0);
  EXPECT_OK(c);
  (*c)->SetActing(AlwaysTurn());
  Batcher batcher(o.actor_id, 1 << 30, 1);
  while ((*c)->counters().trials < static_cast<uint64_t>(trials)) EXPECT_OK((*c)->Step(batcher));
  return {batcher.Take(), (*c)->counters()};
}

TEST(RolloutLabels, AShotThatScoresByItselfReplacesTheTeachersLabel) {
  const Played teacher = Play(Improving({}), 4);
  const Played improved = Play(Improving({-4.0, 0.0, 4.0}), 4);
  EXPECT_EQ(teacher.counters.rollout_labels, 0u);
  ASSERT_GT(improved.counters.rollout_labels, 0u);
  // Each replaced label is one of the shots: a full-power kick.
  int shots = 0;
  for (const proto::Transition& t : improved.batch.transitions()) {
    if (t.action() == proto::ACTION_KICK && t.params(world::kKickPower) == 100.0f) ++shots;
  }
  EXPECT_GE(shots, static_cast<int>(improved.counters.rollout_labels));
  // The played shots end the trials sooner than the teacher's dribbles.
  EXPECT_LT(improved.counters.transitions, teacher.counters.transitions);
  // The same seed, the same stream.
  const Played again = Play(Improving({-4.0, 0.0, 4.0}), 4);
  EXPECT_EQ(again.batch.SerializeAsString(), improved.batch.SerializeAsString());
}

// DAgger with beta 1 (the teacher executes; the always-turning mimic plays the rollouts).
Played PlayDagger(std::vector<double> shot_y, int trials) {
  CollectorOptions o;
  o.seed = 5;
  o.actor_id = 2;
  o.rollout.shot_y = std::move(shot_y);
  o.rollout.samples = 2;
  auto c = Collector::Create(o, 0);
  EXPECT_OK(c);
  proto::WeightSnapshot snapshot;
  net::WriteSnapshot(AlwaysTurnNetwork(0.0f), net::SnapshotInfo{4, 1000, 1, 0}, &snapshot);
  auto policy = policies::MakeMimicPolicy(snapshot);
  EXPECT_OK(policy);
  MimicMix mix;
  mix.policy = std::move(*policy);
  mix.version = 4;
  mix.beta = 1.0;
  (*c)->SetMimic(std::move(mix));
  Batcher batcher(o.actor_id, 1 << 30, 1);
  while ((*c)->counters().trials < static_cast<uint64_t>(trials)) EXPECT_OK((*c)->Step(batcher));
  return {batcher.Take(), (*c)->counters()};
}

TEST(RolloutLabels, DaggerLabelsAreImprovedByTheRoundsMimicsRollouts) {
  const Played teacher = PlayDagger({}, 4);
  const Played improved = PlayDagger({-4.0, 0.0, 4.0}, 4);
  EXPECT_EQ(teacher.counters.rollout_labels, 0u);
  ASSERT_GT(improved.counters.rollout_labels, 0u);
  EXPECT_LT(improved.counters.transitions, teacher.counters.transitions);  // beta 1 plays them
  EXPECT_EQ(PlayDagger({-4.0, 0.0, 4.0}, 4).batch.SerializeAsString(),
            improved.batch.SerializeAsString());
}

TEST(RolloutLabels, OptionsThatDoNotFitAreRefusedByName) {
  CollectorOptions server = Improving({0.0});
  server.improve.on = false;
  server.server = "127.0.0.1:6000";
  EXPECT_NE(CheckOptions(server).message().find("cannot be forked"), std::string::npos);
  CollectorOptions no_samples = Improving({0.0});
  no_samples.rollout.samples = 0;
  EXPECT_NE(CheckOptions(no_samples).message().find("--rollout-samples"), std::string::npos);
  CollectorOptions off_goal = Improving({40.0});
  EXPECT_NE(CheckOptions(off_goal).message().find("off the goal line"), std::string::npos);
  EXPECT_OK(CheckOptions(Improving({-5.0, 5.0})));
}

}  // namespace
}  // namespace mimic::actor
