#include "common/policies/helios_teacher.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

#include "common/policies/factory.h"
#include "common/policies/keeper.h"
#include "common/soccer/physics.h"
#include "tests/policies/trials.h"

namespace mimic::policies {
namespace {

using testing::Play;
using world::ActionType;

bool SameAction(const world::Action& a, const world::Action& b) {
  return a.type == b.type &&
         std::memcmp(a.params.data(), b.params.data(), sizeof(double) * a.params.size()) == 0;
}

std::array<int, 6> CountTypes(const std::vector<testing::Step>& steps) {
  std::array<int, 6> n{};
  for (const auto& step : steps) ++n[static_cast<size_t>(step.action.type)];
  return n;
}

// The plan it keeps across cycles comes from its own seeded generator: same seed, same trials.
TEST(HeliosTeacherTest, SameSeedSameTrajectoryBitForBit) {
  for (const env::Task task : {env::Task::kEmptyGoal, env::Task::kKeeper}) {
    Keeper keeper_a(11), keeper_b(11);
    HeliosTeacher a(5), b(5);
    const auto run_a = Play(task, 3, a, &keeper_a, 5, true);
    const auto run_b = Play(task, 3, b, &keeper_b, 5, true);
    ASSERT_EQ(run_a.steps.size(), run_b.steps.size());
    ASSERT_GT(run_a.steps.size(), 200u);
    for (size_t i = 0; i < run_a.steps.size(); ++i) {
      ASSERT_TRUE(SameAction(run_a.steps[i].action, run_b.steps[i].action)) << "step " << i;
      ASSERT_EQ(
          std::memcmp(&run_a.steps[i].state.self.pos, &run_b.steps[i].state.self.pos, sizeof(Vec2)),
          0)
          << "step " << i;
    }
  }
}

TEST(HeliosTeacherTest, OtherSeedsPlayOtherTrials) {
  HeliosTeacher a(5), b(6);
  const auto run_a = Play(env::Task::kEmptyGoal, 3, a, nullptr, 3, true);
  const auto run_b = Play(env::Task::kEmptyGoal, 3, b, nullptr, 3, true);
  size_t same = 0;
  const size_t n = std::min(run_a.steps.size(), run_b.steps.size());
  for (size_t i = 0; i < n; ++i) same += SameAction(run_a.steps[i].action, run_b.steps[i].action);
  EXPECT_LT(same, n / 2);
}

TEST(HeliosTeacherTest, IsSelectableByName) {
  auto teacher = MakeTeacher("helios", 1);
  ASSERT_TRUE(teacher.ok());
  EXPECT_EQ((*teacher)->name(), "helios");
  EXPECT_TRUE(MakePolicy("helios", 1).ok());
}

// Like agent2d's go-to-point: far off the target it turns, and it dashes straight ahead (never
// sideways) when it does dash toward a target in front.
TEST(HeliosTeacherTest, TurnsWhenFarOffAndDashesStraight) {
  HeliosTeacher teacher(1);
  const world::Action turn = teacher.Act(testing::PlayOnState({0, 0}, 0.0, {0.0, 10.0}));
  ASSERT_EQ(turn.type, ActionType::kTurn);
  EXPECT_NEAR(turn.params[world::kTurnDirection], 90.0, 2.0);
  const world::Action dash = teacher.Act(testing::PlayOnState({0, 0}, 0.0, {10.0, 1.0}));
  ASSERT_EQ(dash.type, ActionType::kDash);
  EXPECT_EQ(dash.params[world::kDashDirection], 0.0);
  EXPECT_GE(dash.params[world::kDashPower], 97.0);
}

// A running player turns less than asked (inertia); the teacher asks for more, as agent2d does.
TEST(HeliosTeacherTest, TurnsCompensateInertia) {
  HeliosTeacher teacher(1);
  world::WorldState s = testing::PlayOnState({0, 0}, 0.0, {0.0, 10.0});
  s.self.vel = {0.4, 0.0};
  const world::Action turn = teacher.Act(s);
  ASSERT_EQ(turn.type, ActionType::kTurn);
  EXPECT_GT(turn.params[world::kTurnDirection], 150.0);
}

// Close to an empty goal with the ball slow and badly placed, the shot is a multi-kick: the
// first kick does not send the ball to the goal at once but keeps it near the player, and the
// plan's next kick (same target) is faster than one kick could have made it.
TEST(HeliosTeacherTest, ShootsWithMoreThanOneKickWhenOneIsNotEnough) {
  HeliosTeacher teacher(3);
  teacher.BeginTrial();
  // Facing the goal with the ball behind it on the side: one kick from there reaches about
  // 1.8 m/cycle (kick effectiveness 0.68), a kick from in front of the body 2.6.
  world::WorldState s = testing::PlayOnState({40.0, 0.0}, 0.0, {39.6, 0.7});
  s.cycle = 100;
  const world::Action first = teacher.Act(s);
  ASSERT_EQ(first.type, ActionType::kKick);
  const soccer::ServerParams p;
  const Vec2 accel = soccer::KickAcceleration(p, s.self.pos, Deg2Rad(s.self.body_deg), s.ball.pos,
                                              first.params[world::kKickPower],
                                              first.params[world::kKickDirection]);
  const Vec2 ball_next = s.ball.pos + accel;
  EXPECT_LT(ball_next.DistanceTo(s.self.pos), 1.0) << "the first kick keeps the ball kickable";
  world::WorldState next = s;
  next.cycle = 101;
  next.ball.pos = ball_next;
  next.ball.vel = accel * p.ball_decay;
  const world::Action second = teacher.Act(next);
  ASSERT_EQ(second.type, ActionType::kKick);
  const Vec2 v2 =
      next.ball.vel + soccer::KickAcceleration(p, next.self.pos, Deg2Rad(next.self.body_deg),
                                               next.ball.pos, second.params[world::kKickPower],
                                               second.params[world::kKickDirection]);
  EXPECT_GT(v2.Length(), 2.3) << "faster than one kick could have made it";
  EXPECT_GT(v2.x, 0.9 * v2.Length()) << "toward the goal";
}

// Whole trials: the action mix that makes it Helios-like (far more turns than the stochastic
// teacher's 3%, kicks for dribbling and shooting, no tackles), every parameter legal, and it
// scores on the empty goal and often, but not always, against the keeper.
TEST(HeliosTeacherTest, PlaysLikeHeliosOverWholeTrials) {
  HeliosTeacher teacher(21);
  const auto empty = Play(env::Task::kEmptyGoal, 21, teacher, nullptr, 200, true);
  EXPECT_GE(empty.goals, 180) << "of " << empty.trials;
  Keeper keeper(22);
  const auto vs_keeper = Play(env::Task::kKeeper, 22, teacher, &keeper, 200, true);
  EXPECT_GE(vs_keeper.goals, 100) << "of " << vs_keeper.trials;
  EXPECT_LE(vs_keeper.goals, 180) << "of " << vs_keeper.trials;
  for (const auto* run : {&empty, &vs_keeper}) {
    const std::array<int, 6> n = CountTypes(run->steps);
    const double total = static_cast<double>(run->steps.size());
    EXPECT_GT(n[static_cast<size_t>(ActionType::kTurn)] / total, 0.08);
    EXPECT_GT(n[static_cast<size_t>(ActionType::kKick)] / total, 0.05);
    EXPECT_GT(n[static_cast<size_t>(ActionType::kDash)] / total, 0.5);
    EXPECT_EQ(n[static_cast<size_t>(ActionType::kTackle)] +
                  n[static_cast<size_t>(ActionType::kNoop)] +
                  n[static_cast<size_t>(ActionType::kCatch)],
              0);
    for (const auto& step : run->steps) {
      for (size_t slot = 0; slot < world::kNumParams; ++slot) {
        ASSERT_GE(step.action.params[slot], world::kParamRanges[slot].lo) << "slot " << slot;
        ASSERT_LE(step.action.params[slot], world::kParamRanges[slot].hi) << "slot " << slot;
      }
    }
  }
  // Turning with the ball (kickable) happens: it turns before dribbling off, and while holding.
  int kickable_turns = 0;
  for (const auto& step : vs_keeper.steps) {
    kickable_turns += step.action.type == ActionType::kTurn &&
                      step.state.ball.pos.DistanceTo(step.state.self.pos) <= 1.03;
  }
  EXPECT_GT(kickable_turns, 20);
}

}  // namespace
}  // namespace mimic::policies
