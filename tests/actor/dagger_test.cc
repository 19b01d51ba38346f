// DAgger in the collector: beta 1 plays the behaviour-cloning stream, beta 0 executes only the
// mimic while the labels stay the teacher's, per-trial draws, the snapshot's version and round
// on every tuple, and the same seed and snapshot giving the same stream twice.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "actor/batcher.h"
#include "actor/collector.h"
#include "common/features/feature_index.h"
#include "common/net/network.h"
#include "common/net/snapshot.h"
#include "common/policies/mimic_policy.h"
#include "tests/actor/always_turn.h"
#include "tests/testing/status.h"

namespace mimic::actor {
namespace {

// A mimic that always turns by +40 degrees, whatever the state: linear heads, zero weights.
proto::WeightSnapshot AlwaysTurnSnapshot(uint64_t version, uint32_t round) {
  proto::WeightSnapshot s;
  net::WriteSnapshot(AlwaysTurnNetwork(40.0f), net::SnapshotInfo{version, 1000, 1, 0}, &s);
  s.set_dagger_round(round);
  return s;
}

MimicMix Mix(double beta, bool per_trial = false, uint64_t version = 7, uint32_t round = 2) {
  auto policy = policies::MakeMimicPolicy(AlwaysTurnSnapshot(version, round),
                                          policies::MimicPrecision::kBf16);
  EXPECT_OK(policy);
  MimicMix m;
  m.policy = std::move(*policy);
  m.version = version;
  m.round = round;
  m.beta = beta;
  m.per_trial = per_trial;
  return m;
}

struct Played {
  proto::TransitionBatch batch;
  CollectorCounters counters;
};

// Trials 0..n-1 of actor 3, seed 11, empty goal, stochastic teacher, with `mix` (if any).
Played Play(int n, std::optional<MimicMix> mix) {
  CollectorOptions o;
  o.seed = 11;
  o.actor_id = 3;
  auto c = Collector::Create(o, 0);
  EXPECT_OK(c);
  if (mix) (*c)->SetMimic(std::move(*mix));
  Batcher batcher(o.actor_id, 1 << 30, 1);
  while ((*c)->counters().trials < static_cast<uint64_t>(n)) EXPECT_OK((*c)->Step(batcher));
  return {batcher.Take(), (*c)->counters()};
}

// The tuple without its DAgger fields.
std::string Core(proto::Transition t) {
  t.clear_acting_version();
  t.clear_executor();
  t.clear_dagger_round();
  return t.SerializeAsString();
}

TEST(Dagger, BetaOnePlaysTheBehaviourCloningStreamBitForBit) {
  const Played bc = Play(4, std::nullopt);
  const Played one = Play(4, Mix(1.0));
  ASSERT_EQ(bc.batch.transitions_size(), one.batch.transitions_size());
  ASSERT_GT(bc.batch.transitions_size(), 100);
  for (int i = 0; i < bc.batch.transitions_size(); ++i) {
    const proto::Transition& t = one.batch.transitions(i);
    EXPECT_EQ(t.executor(), proto::EXECUTOR_TEACHER);
    EXPECT_EQ(Core(t), bc.batch.transitions(i).SerializeAsString()) << "tuple " << i;
  }
  EXPECT_EQ(bc.batch.SerializeAsString().size() > 0, true);
  ASSERT_EQ(bc.batch.trial_ends_size(), one.batch.trial_ends_size());
  for (int i = 0; i < bc.batch.trial_ends_size(); ++i) {
    EXPECT_EQ(bc.batch.trial_ends(i).SerializeAsString(),
              one.batch.trial_ends(i).SerializeAsString());
  }
  EXPECT_EQ(one.counters.mimic_steps, 0u);
  // Without a mimic the DAgger fields are absent: the stream is today's, byte for byte.
  for (const proto::Transition& t : bc.batch.transitions()) {
    EXPECT_EQ(t.acting_version(), 0u);
    EXPECT_EQ(t.dagger_round(), 0u);
  }
}

TEST(Dagger, BetaZeroExecutesOnlyTheMimicAndLabelsWithTheTeacher) {
  const Played zero = Play(2, Mix(0.0));
  ASSERT_GT(zero.batch.transitions_size(), 0);
  EXPECT_EQ(zero.counters.mimic_steps, zero.counters.cycles);
  std::set<int> labels;
  for (const proto::Transition& t : zero.batch.transitions()) {
    EXPECT_EQ(t.executor(), proto::EXECUTOR_MIMIC);
    EXPECT_EQ(t.acting_version(), 7u);
    EXPECT_EQ(t.dagger_round(), 2u);
    labels.insert(t.action());
  }
  // The mimic only turns; the labels are the teacher's, who dashes to the ball it sees.
  EXPECT_TRUE(labels.count(proto::ACTION_DASH)) << "the labels are not the teacher's";
  // Turning on the spot, the agent never moves: its position features stay put within a trial.
  const auto& first = zero.batch.transitions(0);
  const auto& later = zero.batch.transitions(20);
  ASSERT_EQ(first.trial_id(), later.trial_id());
  EXPECT_EQ(first.features(features::kGoalCenterProximity),
            later.features(features::kGoalCenterProximity));
  // Every trial of a mimic that never kicks runs out of time.
  for (const proto::TrialEnd& e : zero.batch.trial_ends()) {
    EXPECT_EQ(e.status(), proto::TRIAL_OUT_OF_TIME);
  }
}

TEST(Dagger, BetaMixesPerStepOrPerTrialFromSeededDraws) {
  const Played half = Play(6, Mix(0.5));
  const double share =
      static_cast<double>(half.counters.mimic_steps) / static_cast<double>(half.counters.cycles);
  EXPECT_GT(share, 0.35);
  EXPECT_LT(share, 0.65);
  // The same seed and snapshot: the same stream, bit for bit.
  EXPECT_EQ(Play(6, Mix(0.5)).batch.SerializeAsString(), half.batch.SerializeAsString());
  // Per trial: one executor for the whole trial.
  const Played trials = Play(12, Mix(0.5, /*per_trial=*/true));
  std::map<uint64_t, std::set<int>> executors;
  for (const proto::Transition& t : trials.batch.transitions()) {
    executors[t.trial_id()].insert(t.executor());
  }
  int mimic_trials = 0;
  for (const auto& [trial, e] : executors) {
    EXPECT_EQ(e.size(), 1u) << "trial " << trial;
    mimic_trials += e.count(proto::EXECUTOR_MIMIC) ? 1 : 0;
  }
  EXPECT_GT(mimic_trials, 0);
  EXPECT_LT(mimic_trials, static_cast<int>(executors.size()));
}

TEST(Dagger, ANewMimicTakesOverAtTheNextTrial) {
  CollectorOptions o;
  o.seed = 11;
  o.actor_id = 3;
  auto c = Collector::Create(o, 0);
  ASSERT_OK(c);
  Batcher batcher(o.actor_id, 1 << 30, 1);
  for (int i = 0; i < 5; ++i) ASSERT_OK((*c)->Step(batcher));
  ASSERT_TRUE((*c)->in_trial());
  (*c)->SetMimic(Mix(0.0, false, 9, 3));
  while ((*c)->counters().trials < 2) ASSERT_OK((*c)->Step(batcher));
  const proto::TransitionBatch b = batcher.Take();
  for (const proto::Transition& t : b.transitions()) {
    if (t.trial_id() == 0) {
      EXPECT_EQ(t.acting_version(), 0u);  // the trial that was running stays the teacher's
    } else {
      EXPECT_EQ(t.acting_version(), 9u);
      EXPECT_EQ(t.dagger_round(), 3u);
      EXPECT_EQ(t.executor(), proto::EXECUTOR_MIMIC);
    }
  }
}

}  // namespace
}  // namespace mimic::actor
