// TrialPairer: a trial's stored steps become replay transitions with next states from the next
// step, its terminal flag and Monte Carlo returns; gaps, imitation tuples, duplicates and
// unfinished trials as learner/trial_pairer.h says.
#include "learner/trial_pairer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/core/rng.h"
#include "common/improve/action_codec.h"
#include "tests/learner/learner_test_util.h"

namespace mimic::learner {
namespace {

// Step `step` of (actor 1, trial), features all step / 100, reward step + 1.
proto::Transition Step(uint64_t trial, uint32_t step, bool terminal, uint64_t version = 3) {
  proto::Transition t = testing::MakeTransition(1, trial, step, 58);
  for (int f = 0; f < t.features_size(); ++f) t.set_features(f, static_cast<float>(step) / 100);
  t.set_acting_version(version);
  proto::PlayedStep& p = *t.mutable_played();
  p.set_action(proto::ACTION_DASH);
  for (float v : {50.0f, 0.0f, 0.0f, 0.0f, 0.0f, 90.0f}) p.add_params(v);
  for (float w : {1.0f, 0.0f, 0.0f, 0.0f}) p.add_weights(w);
  p.set_reward(static_cast<float>(step + 1));
  p.set_terminal(terminal);
  return t;
}

net::OutputLayout Layout() {
  return net::NetworkSpec::Unified(58, {}).outputs();
}

TEST(TrialPairer, PairsConsecutiveStepsWithReturnsAtTheTerminalStep) {
  TrialPairer pairer(0.5f, Layout());
  improve::Replay replay(58, 100);
  EXPECT_EQ(pairer.Add(Step(0, 0, false), &replay), 0u);
  EXPECT_EQ(pairer.Add(Step(0, 1, false), &replay), 0u);
  EXPECT_EQ(replay.size(), 0u) << "held until the trial ends";
  EXPECT_EQ(pairer.Add(Step(0, 2, true, 4), &replay), 3u);
  EXPECT_EQ(pairer.counters().trials, 1u);
  EXPECT_EQ(pairer.max_acting_version(), 4u);
  // Rewards 1, 2, 3 and gamma 0.5: returns 1 + 0.5 (2 + 0.5 x 3) = 2.75, 3.5, 3.
  Rng rng(1);
  improve::ReplayBatch b;
  std::map<float, int> seen;
  for (int k = 0; k < 200; ++k) {
    replay.Sample(1, rng, &b);
    const float step = b.rewards[0] - 1;
    seen[step]++;
    EXPECT_FLOAT_EQ(b.states[0], step / 100);
    if (step < 2) {
      EXPECT_EQ(b.terminals[0], 0);
      EXPECT_FLOAT_EQ(b.next_states[0], (step + 1) / 100) << "the next step's features";
    } else {
      EXPECT_EQ(b.terminals[0], 1);
    }
    const float want = step == 0 ? 2.75f : step == 1 ? 3.5f : 3.0f;
    EXPECT_FLOAT_EQ(b.mc_returns[0], want);
    EXPECT_FLOAT_EQ(b.actions[0], 1.0f);
    EXPECT_FLOAT_EQ(b.actions[improve::kActionWeights], improve::NormalizeParam(0, 50.0));
    EXPECT_EQ(b.teacher_actions[0], Step(0, 0, false).action())
        << "the label, not the played action";
  }
  EXPECT_EQ(seen.size(), 3u);
}

TEST(TrialPairer, LeavesOutAStepWithoutSuccessorAndIgnoresImitationTuples) {
  TrialPairer pairer(0.9f, Layout());
  improve::Replay replay(58, 100);
  pairer.Add(testing::MakeTransition(1, 5, 0, 58), &replay);  // no PlayedStep
  pairer.Add(Step(0, 0, false), &replay);
  pairer.Add(Step(0, 2, false), &replay);  // step 1 was not recorded
  pairer.Add(Step(0, 2, false), &replay);  // twice
  pairer.Add(Step(0, 3, true), &replay);
  EXPECT_EQ(replay.size(), 2u) << "steps 2 and 3";
  EXPECT_EQ(pairer.counters().unpaired, 1u);
  EXPECT_EQ(pairer.counters().unplayed, 1u);
  EXPECT_EQ(pairer.counters().duplicates, 1u);
}

TEST(TrialPairer, InterleavedTrialsAndABoundOnUnfinishedOnes) {
  TrialPairer pairer(0.9f, Layout(), /*max_pending_trials=*/2);
  improve::Replay replay(58, 100);
  pairer.Add(Step(0, 0, false), &replay);
  pairer.Add(Step(1, 0, false), &replay);
  pairer.Add(Step(1, 1, true), &replay);
  EXPECT_EQ(replay.size(), 2u);
  EXPECT_EQ(pairer.counters().pending_trials, 1u);
  pairer.Add(Step(2, 0, false), &replay);
  pairer.Add(Step(3, 0, false), &replay);  // a third unfinished trial: trial 0 goes
  EXPECT_EQ(pairer.counters().evicted_trials, 1u);
  EXPECT_EQ(pairer.counters().pending_trials, 2u);
  pairer.Add(Step(0, 1, true), &replay);  // its end alone: a one-step trial
  EXPECT_EQ(replay.size(), 3u);
}

}  // namespace
}  // namespace mimic::learner
