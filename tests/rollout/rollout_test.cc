// Policy improvement by rollouts (improve/rollout.h): perturbations stay legal and touch only
// the action's own parameters; identical candidates score identically (common random numbers),
// so the base action wins ties; a candidate that wastes steps loses to the base; shots and the
// other actions are what they say; the same seed gives the same choices.
#include "common/rollout/rollout.h"

#include <gtest/gtest.h>

#include "common/policies/factory.h"
#include "tests/testing/status.h"

namespace mimic::rollout {
namespace {

TEST(Rollout, PerturbMovesOnlyTheActionsOwnParametersWithinTheirRanges) {
  Rng rng(3);
  const world::Action dash = world::Action::Dash(98.0, 170.0);
  bool moved_power = false, wrapped = false;
  for (int k = 0; k < 200; ++k) {
    const world::Action p = Perturb(dash, 10.0, 30.0, &rng);
    EXPECT_EQ(p.type, world::ActionType::kDash);
    EXPECT_GE(p.params[world::kDashPower], 0.0);
    EXPECT_LE(p.params[world::kDashPower], 100.0);
    EXPECT_GT(p.params[world::kDashDirection], -180.0);
    EXPECT_LE(p.params[world::kDashDirection], 180.0);
    for (int s : {world::kTurnDirection, world::kTackleDirection, world::kKickPower,
                  world::kKickDirection}) {
      EXPECT_EQ(p.params[s], 0.0);
    }
    moved_power |= p.params[world::kDashPower] != 98.0;
    wrapped |= p.params[world::kDashDirection] < 0.0;  // 170 + more than 10 wraps to negative
  }
  EXPECT_TRUE(moved_power);
  EXPECT_TRUE(wrapped);
  const world::Action kick = world::Action::Kick(50.0, -20.0);
  EXPECT_EQ(Perturb(kick, 0.0, 0.0, &rng).params, kick.params);
}

struct Trial {
  std::unique_ptr<env::TaskEnvironment> env;
  std::unique_ptr<world::Policy> base;
};

// An empty-goal trial `steps` steps in, played by the deterministic teacher (the base).
Trial TrialAt(int steps) {
  env::TaskOptions o;
  o.seed = 8;
  auto env = env::TaskEnvironment::Create(o);
  EXPECT_OK(env);
  auto base = policies::MakeTeacher("deterministic", 0);
  EXPECT_OK(base);
  EXPECT_OK((*env)->Reset());
  for (int k = 0; k < steps; ++k) {
    (*env)->Act((*base)->Act((*env)->State()));
    EXPECT_EQ((*env)->Step(), world::TrialStatus::kInGame);
  }
  return {std::move(*env), std::move(*base)};
}

TEST(Rollout, IdenticalCandidatesScoreAlikeSoTheBaseActionWinsTies) {
  Trial t = TrialAt(5);
  Options o;
  o.samples = 3;
  Improver improver(o, t.base.get());
  const world::Action base = t.base->Act(t.env->State());
  const world::Action chosen = improver.Improve(*t.env, base, {base, base});
  EXPECT_EQ(chosen.type, base.type);
  EXPECT_EQ(chosen.params, base.params);
  EXPECT_EQ(improver.stats().changed, 0);
  EXPECT_EQ(improver.stats().decisions, 1);
  EXPECT_EQ(improver.stats().compared, 1);
  EXPECT_GT(improver.stats().base_value_sum, 0.0);  // the teacher scores from here
  EXPECT_EQ(improver.stats().base_value_sum, improver.stats().best_value_sum);
  // The rollouts left the trial where it was.
  EXPECT_EQ(t.env->trial_steps(), 5);
  // With nothing but the base action nothing is rolled out.
  const int64_t steps = improver.stats().rollout_steps;
  EXPECT_EQ(improver.Improve(*t.env, base).params, base.params);
  EXPECT_EQ(improver.stats().rollout_steps, steps);
  EXPECT_EQ(improver.stats().compared, 1);
}

TEST(Rollout, ShotsAimAtTheGoalLineInTheBodyFrameOnlyWhenTheBallIsKickable) {
  world::WorldState s;
  s.self.pos = {40.0, 3.0};
  s.self.body_deg = 90.0;
  s.ball.pos = {40.5, 3.0};
  const std::vector<world::Action> shots = ShotsAtTheGoal(s, {3.0, 15.0}, 80.0);
  ASSERT_EQ(shots.size(), 2u);
  EXPECT_EQ(shots[0].type, world::ActionType::kKick);
  EXPECT_EQ(shots[0].params[world::kKickPower], 80.0);
  EXPECT_NEAR(shots[0].params[world::kKickDirection], -90.0, 1e-9);        // straight ahead in x
  EXPECT_NEAR(shots[1].params[world::kKickDirection], 45.0 - 90.0, 1e-9);  // 12 up, 12 on
  s.ball.pos = {41.5, 3.0};
  EXPECT_TRUE(ShotsAtTheGoal(s, {0.0}).empty());
}

TEST(Rollout, OtherActionsCarryTheDecisionsParametersForEach) {
  const std::array<float, world::kNumParams> p = {90.0f, 10.0f, -30.0f, 5.0f, 40.0f, 120.0f};
  const std::vector<world::Action> others = OtherActions(world::ActionType::kKick, p);
  ASSERT_EQ(others.size(), 2u);
  EXPECT_EQ(others[0].type, world::ActionType::kDash);
  EXPECT_EQ(others[0].params[world::kDashPower], 90.0);
  EXPECT_EQ(others[0].params[world::kDashDirection], 10.0);
  EXPECT_EQ(others[0].params[world::kKickPower], 0.0);
  EXPECT_EQ(others[1].type, world::ActionType::kTurn);
  EXPECT_EQ(others[1].params[world::kTurnDirection], -30.0);
}

TEST(Rollout, AScoreIsTheDiscountedGoalAndWastedStepsLoseToTheBase) {
  Trial t = TrialAt(5);
  Options o;
  o.samples = 8;
  Improver improver(o, t.base.get());
  const world::Action base = t.base->Act(t.env->State());
  const double v = improver.Value(*t.env, base, 4, 77);
  // The teacher scores every one of these: each rollout is gamma^T for a goal T steps on.
  EXPECT_GT(v, std::pow(0.99, 200));
  EXPECT_LT(v, 0.99);
  // Standing still for a step first: no better, in expectation about one factor gamma worse.
  const double still = improver.Value(*t.env, world::Action::Dash(0.0, 0.0), 4, 77);
  EXPECT_LT(still, v);
  // Kicking at nothing is a wasted step too; turning the back to the goal costs more.
  const world::Action turn_away = world::Action::Turn(180.0);
  EXPECT_LT(improver.Value(*t.env, turn_away, 4, 77), v);
  const world::Action chosen =
      improver.Improve(*t.env, base, {world::Action::Dash(0.0, 0.0), turn_away});
  EXPECT_EQ(improver.stats().alternative, 0);
  EXPECT_NE(chosen.type, world::ActionType::kTurn);
}

TEST(Rollout, TheSameSeedMakesTheSameChoices) {
  auto choices = [](uint64_t seed) {
    Trial t = TrialAt(3);
    Options o;
    o.perturbations = 3;
    o.seed = seed;
    Improver improver(o, t.base.get());
    std::vector<double> out;
    for (int k = 0; k < 6; ++k) {
      const world::Action a = improver.Improve(*t.env, t.base->Act(t.env->State()));
      out.push_back(static_cast<double>(a.type));
      out.insert(out.end(), a.params.begin(), a.params.end());
      t.env->Act(a);
      if (t.env->Step() != world::TrialStatus::kInGame) break;
    }
    out.push_back(static_cast<double>(improver.stats().rollout_steps));
    return out;
  };
  const std::vector<double> a = choices(5);
  EXPECT_EQ(choices(5), a);
  EXPECT_NE(choices(6), a);
}

}  // namespace
}  // namespace mimic::rollout
