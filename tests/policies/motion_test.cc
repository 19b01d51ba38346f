#include "common/policies/motion.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/core/rng.h"
#include "common/policies/factory.h"

namespace mimic::policies {
namespace {

world::PlayerState Player(Vec2 pos, double body_deg, Vec2 vel = {}) {
  world::PlayerState p;
  p.pos = pos;
  p.body_deg = body_deg;
  p.vel = vel;
  return p;
}

TEST(MotionTest, BallAfterFollowsTheServerStep) {
  const Motion motion{soccer::ServerParams{}};
  Vec2 pos{1.0, -2.0};
  Vec2 vel{2.0, 0.5};
  const Vec2 start = pos;
  const Vec2 start_vel = vel;
  for (int t = 1; t <= 30; ++t) {
    pos += vel;  // move, then decay
    vel *= 0.94;
    const Vec2 predicted = motion.BallAfter(start, start_vel, t);
    EXPECT_NEAR(predicted.x, pos.x, 1e-9) << t;
    EXPECT_NEAR(predicted.y, pos.y, 1e-9) << t;
  }
  const Vec2 rest = motion.BallRest(start, start_vel);
  EXPECT_NEAR(rest.x, 1.0 + 2.0 / 0.06, 1e-9);
}

TEST(MotionTest, DashDistanceFollowsTheServerStep) {
  const Motion motion{soccer::ServerParams{}};
  // From a reported speed of 0.3 along the line, full-power dashes (0.6 per cycle).
  double v = 0.3;
  double x = 0.0;
  for (int n = 1; n <= 20; ++n) {
    v += 0.6;
    x += v;
    v *= 0.4;
    EXPECT_NEAR(motion.DashDistance(0.3, 0.6, n), x, 1e-9) << n;
  }
  // From rest: 0.6, then 0.6 + 0.84 (hand-computed).
  EXPECT_NEAR(motion.DashDistance(0.0, 0.6, 1), 0.6, 1e-12);
  EXPECT_NEAR(motion.DashDistance(0.0, 0.6, 2), 1.44, 1e-12);
}

TEST(MotionTest, InterceptOfAStillBallAhead) {
  const Motion motion{soccer::ServerParams{}};
  // 10 m straight ahead, from rest: n - (2/3)(1 - 0.4^n) >= 10 - 0.7 first holds at n = 10.
  const Interception i = motion.Intercept(Player({0, 0}, 0.0), {10.0, 0.0}, {}, 0.7);
  EXPECT_EQ(i.cycles, 10);
  EXPECT_NEAR(i.point.x, 10.0, 1e-12);
  // Already within the radius.
  EXPECT_EQ(motion.Intercept(Player({0, 0}, 0.0), {0.5, 0.0}, {}, 0.7).cycles, 0);
}

TEST(MotionTest, BallBehindCostsATurn) {
  const Motion motion{soccer::ServerParams{}};
  const world::PlayerState facing = Player({0, 0}, 0.0);
  const world::PlayerState away = Player({0, 0}, 180.0);
  const Motion::Mover f = motion.Prepare(facing);
  const Motion::Mover a = motion.Prepare(away);
  // At rest one turn covers 180 degrees; then the dash runs forward: one cycle lost.
  EXPECT_NEAR(motion.Reach(a, {1.0, 0.0}, 6), motion.DashDistance(0.0, 0.6, 5), 1e-12);
  EXPECT_TRUE(motion.BestMove(a, {1.0, 0.0}, 6).turn_first);
  EXPECT_FALSE(motion.BestMove(f, {1.0, 0.0}, 6).turn_first);
  // For one cycle the back dash (rate 0.7) beats turning, which moves nothing.
  EXPECT_FALSE(motion.BestMove(a, {1.0, 0.0}, 1).turn_first);
  EXPECT_NEAR(motion.Reach(a, {1.0, 0.0}, 1), 0.6 * 0.7, 1e-9);
  EXPECT_EQ(motion.Intercept(away, {10.0, 0.0}, {}, 0.7).cycles, 11);
}

// The skipping in Intercept must keep the earliest cycle: compare with a plain scan.
TEST(MotionTest, InterceptIsTheEarliestReachableCycle) {
  const Motion motion{soccer::ServerParams{}};
  Rng rng(7);
  for (int k = 0; k < 2000; ++k) {
    const world::PlayerState p =
        Player({rng.Uniform(-20, 20), rng.Uniform(-20, 20)}, rng.Uniform(-180, 180),
               Vec2::Polar(rng.Uniform(0, 0.4), rng.Uniform(-kPi, kPi)));
    const Vec2 ball{rng.Uniform(-20, 20), rng.Uniform(-20, 20)};
    const Vec2 vel = Vec2::Polar(rng.Uniform(0, 3.0), rng.Uniform(-kPi, kPi));
    const Motion::Mover m = motion.Prepare(p);
    int expected = -1;
    for (int t = 0; t <= kHorizon && expected < 0; ++t) {
      const Vec2 diff = motion.BallAfter(ball, vel, t) - p.pos;
      const double d = diff.Length();
      if (d <= 1.0 || (t > 0 && motion.Reach(m, diff / d, t) >= d - 1.0)) expected = t;
    }
    EXPECT_EQ(motion.Intercept(p, ball, vel, 1.0).cycles, expected) << k;
  }
}

}  // namespace
}  // namespace mimic::policies

namespace mimic::policies {
namespace {

// Without fullstate the ball can be out of sight: every hand-coded policy then turns to look
// for it (toward its last place when that is off to the side or behind, else round), and plays
// as before while the ball's position is valid.
TEST(MotionTest, PoliciesLookForABallOutOfSight) {
  world::WorldState s;
  s.mode = world::GameMode::kPlayOn;
  s.self.pos = {30.0, 0.0};
  s.self.body_deg = 0.0;
  s.ball.pos = {30.0, 10.0};  // 90 degrees to the right, last seen
  s.ball.pos_valid = s.ball.vel_valid = s.ball.seen_this_cycle = false;
  std::vector<std::unique_ptr<world::Policy>> policies;
  for (const char* name : {"deterministic", "stochastic", "helios"}) {
    auto p = MakeTeacher(name, 3);
    ASSERT_TRUE(p.ok()) << name;
    policies.push_back(std::move(*p));
  }
  policies.push_back(MakeKeeper(3));
  for (auto& p : policies) {
    p->BeginTrial();
    const world::Action a = p->Act(s);
    EXPECT_EQ(a.type, world::ActionType::kTurn);
    EXPECT_NEAR(a.params[world::kTurnDirection], 90.0, 1e-9);
  }
  s.ball.pos = {40.0, 1.0};  // ahead, where the agent looks: not there, so look behind
  EXPECT_NEAR(LookForBall(s)->params[world::kTurnDirection], 180.0, 1e-9);
  s.ball.pos_valid = true;
  EXPECT_FALSE(LookForBall(s).has_value());
  EXPECT_EQ(policies[0]->Act(s).type, world::ActionType::kDash);  // the deterministic teacher's
}

}  // namespace
}  // namespace mimic::policies
