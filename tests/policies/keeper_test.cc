#include "common/policies/keeper.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/env/command_layer.h"
#include "common/env/observe.h"
#include "common/policies/deterministic_teacher.h"
#include "common/policies/stochastic_teacher.h"
#include "common/soccer/physics.h"
#include "sim/world.h"
#include "tests/policies/trials.h"

namespace mimic::policies {
namespace {

using world::ActionType;

Keeper::Options Exact() {
  Keeper::Options o;
  o.guard_line_jitter = 0.0;
  o.aim_behind_jitter = 0.0;
  return o;
}

// A keeper-frame state: the keeper at `self` facing `body_deg`, the ball at `ball`.
world::WorldState State(Vec2 self, double body_deg, Vec2 ball, Vec2 ball_vel = {},
                        int64_t cycle = 100) {
  world::WorldState s;
  s.cycle = cycle;
  s.mode = world::GameMode::kPlayOn;
  s.self.side = soccer::Side::kRight;
  s.self.goalie = true;
  s.self.pos = self;
  s.self.body_deg = body_deg;
  s.ball.pos = ball;
  s.ball.vel = ball_vel;
  return s;
}

TEST(KeeperTest, GuardPointIsOnTheLineFromTheBallToBehindTheGoal) {
  Keeper keeper(1, Exact());
  keeper.BeginTrial();
  // Hand-computed: y = ball.y * (-49.8 + 59.5) / (ball.x + 59.5).
  const Vec2 a = keeper.GuardPoint({-30.0, 10.0});
  EXPECT_NEAR(a.x, -49.8, 1e-12);
  EXPECT_NEAR(a.y, 10.0 * 9.7 / 29.5, 1e-9);  // 3.2881
  const Vec2 b = keeper.GuardPoint({-20.0, -4.0});
  EXPECT_NEAR(b.y, -4.0 * 9.7 / 39.5, 1e-9);  // -0.9823
  EXPECT_NEAR(keeper.GuardPoint({0.0, 0.0}).y, 0.0, 1e-12);
  // Clamped to G - 0.5 = 6.51.
  EXPECT_NEAR(keeper.GuardPoint({-40.0, -20.0}).y, -6.51, 1e-9);
}

// The keeper in the simulator (global frame: it defends x = +52.5), an attacker standing on a
// still ball; the keeper plays its own actions through the command layer.
Vec2 KeeperSettlesAt(Vec2 ball_global, uint64_t seed) {
  soccer::ServerParams params;
  params.coach = true;  // referees off, as for HFO over a trainer
  sim::World world(params, seed);
  const sim::PlayerId attacker = *world.AddPlayer(soccer::Side::kLeft, false);
  const sim::PlayerId goalie = *world.AddPlayer(soccer::Side::kRight, true);
  world.ChangePlayMode(soccer::PlayMode::kPlayOn);
  world.PlacePlayer(goalie, {52.5, 0.0});
  world.PlacePlayer(attacker, ball_global - Vec2{0.7, 0.0});
  world.PlaceBall(ball_global);
  Keeper keeper(seed, Exact());
  keeper.BeginTrial();
  world::WorldState view;
  for (int t = 0; t < 60; ++t) {
    env::ObserveWorld(world, goalie, env::ObservationPrecision::kExact, &view);
    const env::ServerCommand c = env::ToServerCommand(keeper.Act(view), view, params);
    if (c.kind == env::ServerCommand::Kind::kDash) world.Dash(goalie, c.power, c.direction);
    if (c.kind == env::ServerCommand::Kind::kTurn) world.Turn(goalie, c.direction);
    world.Step();
    EXPECT_GT(world.ball().pos.DistanceTo(world.player(goalie).pos), 1.085) << "touched the ball";
  }
  return -world.player(goalie).pos;  // back to the keeper's frame
}

TEST(KeeperTest, PositionsBetweenBallAndGoalCentre) {
  Keeper guard(1, Exact());
  guard.BeginTrial();
  for (const Vec2 ball : {Vec2{-40.0, 5.0}, Vec2{-38.0, -2.0}, Vec2{-35.0, 12.0}}) {
    const Vec2 target = guard.GuardPoint(ball);
    for (uint64_t seed : {1u, 2u, 3u}) {
      const Vec2 at = KeeperSettlesAt(-ball, seed);
      // It stops within max(0.5, 0.1 x ball distance) of the target (SPEC.md 13.1).
      const double tolerance = std::max(0.5, 0.1 * ball.DistanceTo(target)) + 0.25;
      EXPECT_LE(at.DistanceTo(target), tolerance)
          << "ball (" << ball.x << ", " << ball.y << ") keeper (" << at.x << ", " << at.y << ")";
      EXPECT_LT(at.x, ball.x);
    }
  }
}

TEST(KeeperTest, CatchesOnlyWhenAllowed) {
  const soccer::ServerParams params;
  Keeper keeper(1, Exact());
  keeper.BeginTrial();
  // Ball 1.1 m straight ahead of a keeper facing +y, in the penalty area.
  const world::WorldState ahead = State({-50.0, 0.0}, 90.0, {-50.0, 1.1});
  const world::Action a = keeper.Act(ahead);
  ASSERT_EQ(a.type, ActionType::kCatch);
  EXPECT_NEAR(a.catch_direction, 0.0, 1e-9);
  // Within the catch ban (5 cycles) no second catch; after it, again.
  world::WorldState later = ahead;
  later.cycle = 105;
  EXPECT_NE(keeper.Act(later).type, ActionType::kCatch);
  later.cycle = 106;
  EXPECT_EQ(keeper.Act(later).type, ActionType::kCatch);

  // 1.25 m away, 30 degrees off the body: the catch is turned so the ball lies in the
  // rectangle's corner.
  keeper.BeginTrial();
  const Vec2 rel = Vec2::Polar(1.25, Deg2Rad(90.0 + 30.0));
  const world::WorldState off = State({-50.0, 0.0}, 90.0, Vec2{-50.0, 0.0} + rel);
  const world::Action b = keeper.Act(off);
  ASSERT_EQ(b.type, ActionType::kCatch);
  const Vec2 in_catch_frame = rel.Rotated(-Deg2Rad(90.0 + b.catch_direction));
  EXPECT_GT(soccer::CatchProbability(params, in_catch_frame), 0.0);

  // Not allowed: ball behind the body, outside the penalty area shrunk by 1 m, too far, or
  // not in play_on.
  keeper.BeginTrial();
  EXPECT_NE(keeper.Act(State({-50.0, 0.0}, 90.0, {-50.0, -1.1})).type, ActionType::kCatch);
  EXPECT_NE(keeper.Act(State({-36.5, 0.0}, 90.0, {-36.5, 1.1})).type, ActionType::kCatch);
  EXPECT_NE(keeper.Act(State({-50.0, 0.0}, 90.0, {-50.0, 1.35})).type, ActionType::kCatch);
  world::WorldState stopped = ahead;
  stopped.mode = world::GameMode::kOther;
  EXPECT_NE(keeper.Act(stopped).type, ActionType::kCatch);
}

TEST(KeeperTest, TacklesOnlyWhenLikelyToSucceed) {
  Keeper keeper(1, Exact());
  keeper.BeginTrial();
  // Outside the penalty area (no catch), a fast ball 1.4 m ahead crossing the keeper's path:
  // success 1 - (1.4 / 2)^6 = 0.88 >= 0.8, and it cannot be reached next cycle.
  const world::WorldState fast = State({-30.0, 0.0}, 0.0, {-28.6, 0.0}, {0.0, 2.5});
  const world::Action a = keeper.Act(fast);
  ASSERT_EQ(a.type, ActionType::kTackle);
  // Straight ahead, away from the goal, is the strongest clearance.
  EXPECT_NEAR(a.params[world::kTackleDirection], 0.0, 1e-9);
  // 1.8 m ahead: success 0.47. Behind the body: no backward tackles.
  EXPECT_NE(keeper.Act(State({-30.0, 0.0}, 0.0, {-28.2, 0.0}, {0.0, 2.5})).type,
            ActionType::kTackle);
  EXPECT_NE(keeper.Act(State({-30.0, 0.0}, 180.0, {-28.6, 0.0}, {0.0, 2.5})).type,
            ActionType::kTackle);
  // Locked after a tackle: nothing.
  world::WorldState frozen = fast;
  frozen.tackle_expires = 5;
  EXPECT_EQ(keeper.Act(frozen).type, ActionType::kNoop);
}

TEST(KeeperTest, StopsMostShotsOfTheDeterministicTeacher) {
  Keeper keeper(31);
  DeterministicTeacher teacher;
  const auto run = testing::Play(env::Task::kKeeper, 31, teacher, &keeper, 200);
  EXPECT_LE(run.goals, 20) << "of " << run.trials;  // paper: 3.5%
  EXPECT_GE(run.captured, 160);
}

TEST(KeeperTest, LetsTheStochasticTeacherScoreOften) {
  Keeper keeper(32);
  StochasticTeacher teacher(32);
  const auto run = testing::Play(env::Task::kKeeper, 32, teacher, &keeper, 200);
  EXPECT_GE(run.goals, 110) << "of " << run.trials;  // paper: 71.5%
  EXPECT_LE(run.goals, 175);
}

}  // namespace
}  // namespace mimic::policies
