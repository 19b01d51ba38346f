#include "common/policies/stochastic_teacher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/env/command_layer.h"
#include "common/policies/keeper.h"
#include "common/soccer/physics.h"
#include "tests/policies/trials.h"

namespace mimic::policies {
namespace {

using testing::Play;
using world::ActionType;

world::WorldState State(Vec2 self, double body_deg, Vec2 ball, Vec2 ball_vel = {}) {
  return testing::PlayOnState(self, body_deg, ball, ball_vel);
}

bool SameAction(const world::Action& a, const world::Action& b) {
  return a.type == b.type &&
         std::memcmp(a.params.data(), b.params.data(), sizeof(double) * a.params.size()) == 0;
}

// The ball velocity a kick action gives, without noise.
Vec2 BallVelocityAfter(const world::WorldState& s, const world::Action& kick) {
  const soccer::ServerParams p;
  return s.ball.vel + soccer::KickAcceleration(p, s.self.pos, Deg2Rad(s.self.body_deg), s.ball.pos,
                                               kick.params[world::kKickPower],
                                               kick.params[world::kKickDirection]);
}

TEST(StochasticTeacherTest, SameSeedSameActionsBitForBit) {
  for (const env::Task task : {env::Task::kEmptyGoal, env::Task::kKeeper}) {
    Keeper keeper_a(11), keeper_b(11);
    StochasticTeacher a(5), b(5);
    const auto run_a = Play(task, 3, a, &keeper_a, 3, true);
    const auto run_b = Play(task, 3, b, &keeper_b, 3, true);
    ASSERT_EQ(run_a.steps.size(), run_b.steps.size());
    ASSERT_GT(run_a.steps.size(), 100u);
    for (size_t i = 0; i < run_a.steps.size(); ++i) {
      ASSERT_TRUE(SameAction(run_a.steps[i].action, run_b.steps[i].action)) << "step " << i;
    }
  }
}

TEST(StochasticTeacherTest, OtherSeedsActOtherwiseOnTheSameStates) {
  StochasticTeacher a(5);
  const auto run = Play(env::Task::kEmptyGoal, 3, a, nullptr, 2, true);
  StochasticTeacher other(6);
  int different = 0;
  for (const auto& step : run.steps) different += !SameAction(other.Act(step.state), step.action);
  // Full dashes, turns and kicks all carry noise.
  EXPECT_GT(different, static_cast<int>(run.steps.size()) / 2);
}

TEST(StochasticTeacherTest, KicksOnlyWhenKickableAndUsesOnlyThePaperActions) {
  const soccer::ServerParams params;
  for (const env::Task task : {env::Task::kEmptyGoal, env::Task::kKeeper}) {
    Keeper keeper(2);
    StochasticTeacher teacher(9);
    const auto run = Play(task, 4, teacher, &keeper, 40, true);
    int kicks = 0;
    for (const auto& step : run.steps) {
      const ActionType type = step.action.type;
      ASSERT_TRUE(type == ActionType::kDash || type == ActionType::kTurn ||
                  type == ActionType::kKick);
      if (type != ActionType::kKick) continue;
      ++kicks;
      EXPECT_TRUE(env::AgentKickable(step.state, params));
      EXPECT_GE(step.action.params[world::kKickPower], 0.0);
      EXPECT_LE(step.action.params[world::kKickPower], 100.0);
    }
    EXPECT_GT(kicks, 40);
  }
}

TEST(StochasticTeacherTest, ShootsIntoTheMouthCloseToAnEmptyGoal) {
  StochasticTeacher teacher(1);
  // 12 m out, ball 0.6 m ahead: a full-speed kick inside the posts (minus the margin).
  const world::WorldState s = State({40.0, 3.0}, 0.0, {40.6, 3.0});
  for (int k = 0; k < 50; ++k) {
    const world::Action a = teacher.Act(s);
    ASSERT_EQ(a.type, ActionType::kKick);
    const Vec2 v = BallVelocityAfter(s, a);
    const double y_at_goal = s.ball.pos.y + v.y * (52.5 - s.ball.pos.x) / v.x;
    EXPECT_LE(std::fabs(y_at_goal), 7.01 - 1.0 + 1e-9);
    EXPECT_GT(v.Length(), 2.0);
  }
}

TEST(StochasticTeacherTest, DribblesTowardTheGoalFarFromIt) {
  StochasticTeacher teacher(1);
  // 40 m out, facing the goal, ball 0.6 m ahead: a short kick toward the goal.
  const world::WorldState s = State({12.0, 0.0}, 0.0, {12.6, 0.0});
  for (int k = 0; k < 50; ++k) {
    const world::Action a = teacher.Act(s);
    ASSERT_EQ(a.type, ActionType::kKick);
    EXPECT_LT(a.params[world::kKickPower], 70.0);
    const Vec2 v = BallVelocityAfter(s, a);
    EXPECT_GE(v.Length(), 0.9 - 1e-9);
    EXPECT_LE(v.Length(), 1.3 + 1e-9);
    EXPECT_LE(std::fabs(Rad2Deg(v.Angle())), 6.0 + 1e-9);
  }
}

TEST(StochasticTeacherTest, RunsAtTheBallAndTurnsWhenItIsFarOff) {
  StochasticTeacher teacher(1);
  const world::Action run = teacher.Act(State({0, 0}, 0.0, {10.0, 2.0}));
  ASSERT_EQ(run.type, ActionType::kDash);
  EXPECT_NEAR(run.params[world::kDashDirection], Rad2Deg(std::atan2(2.0, 10.0)), 1e-9);
  EXPECT_GE(run.params[world::kDashPower], 92.0);
  const world::Action turn = teacher.Act(State({0, 0}, 0.0, {-10.0, 2.0}));
  ASSERT_EQ(turn.type, ActionType::kTurn);
  EXPECT_NEAR(std::fabs(turn.params[world::kTurnDirection]), 168.7, 3.0 + 0.1);
}

TEST(StochasticTeacherTest, ScoresOnTheEmptyGoal) {
  StochasticTeacher teacher(21);
  const auto run = Play(env::Task::kEmptyGoal, 21, teacher, nullptr, 200);
  EXPECT_GE(run.goals, 180) << "of " << run.trials;
}

}  // namespace
}  // namespace mimic::policies

namespace mimic::policies {
namespace {

// The learner refuses a tuple whose parameters leave their legal ranges. A ball right behind the
// player asks for a turn of about 180 degrees, which the turn jitter once carried past 180.
TEST(StochasticTeacherTest, TurnsNear180StayInTheLegalRange) {
  StochasticTeacher teacher(5);
  int turns = 0;
  for (int i = 0; i < 400; ++i) {
    const double side = (i % 2 == 0) ? 0.01 : -0.01;
    const world::Action a = teacher.Act(State({10, 0}, 0.0, {-10, side}));
    if (a.type != ActionType::kTurn) continue;
    ++turns;
    ASSERT_GE(a.params[world::kTurnDirection], world::kParamRanges[world::kTurnDirection].lo);
    ASSERT_LE(a.params[world::kTurnDirection], world::kParamRanges[world::kTurnDirection].hi);
  }
  EXPECT_GT(turns, 300);
}

// Whole trials on both tasks: every parameter of every action inside its range.
TEST(StochasticTeacherTest, EveryActionStaysInItsLegalRanges) {
  for (const env::Task task : {env::Task::kEmptyGoal, env::Task::kKeeper}) {
    StochasticTeacher teacher(5);
    Keeper keeper(6);
    const auto counts = testing::Play(task, 3, teacher, &keeper, 150, /*record=*/true);
    ASSERT_GT(counts.steps.size(), 5000u);
    for (const auto& step : counts.steps) {
      for (size_t slot = 0; slot < world::kNumParams; ++slot) {
        ASSERT_GE(step.action.params[slot], world::kParamRanges[slot].lo) << "slot " << slot;
        ASSERT_LE(step.action.params[slot], world::kParamRanges[slot].hi) << "slot " << slot;
      }
    }
  }
}

}  // namespace
}  // namespace mimic::policies
