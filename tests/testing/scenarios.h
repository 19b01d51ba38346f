// Shared scenes for the simulator's tests and benchmarks (in the spirit of Box2D's shared/
// folder): the same scene, built one way, wherever it is used. Header-only, so the benchmarks
// (built without the test libraries) use it too.
#pragma once

#include <cmath>

#include "common/core/geometry.h"
#include "common/soccer/field.h"
#include "sim/world.h"

namespace mimic::test {

// One striker (left, unum 1) and a goalie (right, unum 1) in play_on near the right goal: the
// striker at (30, 5) facing +x, the goalie on its line at (50, 0) facing the striker, the ball
// at rest at `ball`. The tests and benchmarks drive the goalie themselves.
struct StrikerVsGoalie {
  StrikerVsGoalie(const sim::ServerParams& params, uint64_t seed, Vec2 ball_at)
      : world(params, seed), ball(ball_at) {
    striker = *world.AddPlayer(soccer::Side::kLeft, false);
    goalie = *world.AddPlayer(soccer::Side::kRight, true);
    world.ChangePlayMode(soccer::PlayMode::kPlayOn);
    Reset();
  }

  // The players back on their spots, the ball at rest at `ball`, and play on.
  void Reset() {
    world.MovePlayer(soccer::Side::kLeft, 1, {30, 5}, 0.0, Vec2{});
    world.MovePlayer(soccer::Side::kRight, 1, {50, 0}, 180.0, Vec2{});
    world.MoveBall(ball, {});
    if (world.play_mode() != soccer::PlayMode::kPlayOn) {
      world.ChangePlayMode(soccer::PlayMode::kPlayOn);
    }
  }

  // The striker's command of this cycle: a kick at the goal centre with kick_power when the ball
  // is kickable, else a turn to the ball when it is more than 10 degrees off, else a full dash.
  void StrikerActs(double kick_power) {
    const sim::Player& s = world.player(striker);
    const Vec2 to_ball = world.ball().pos - s.pos;
    const double rel = Rad2Deg(NormalizeRad(to_ball.Angle() - s.body_committed));
    if (world.BallKickable(striker)) {
      const Vec2 to_goal = Vec2(soccer::kPitchHalfLength, 0) - s.pos;
      world.Kick(striker, kick_power, Rad2Deg(NormalizeRad(to_goal.Angle() - s.body_committed)));
    } else if (std::fabs(rel) > 10) {
      world.Turn(striker, rel);
    } else {
      world.Dash(striker, 100, 0);
    }
  }

  // The angle (degrees, relative to the goalie's body) from the goalie to the ball.
  double GoalieToBall() const {
    const sim::Player& g = world.player(goalie);
    return Rad2Deg(NormalizeRad((world.ball().pos - g.pos).Angle() - g.body_committed));
  }

  sim::World world;
  Vec2 ball;
  sim::PlayerId striker = -1;
  sim::PlayerId goalie = -1;
};

}  // namespace mimic::test
