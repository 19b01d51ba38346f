// Look-ahead for the hand-coded policies: where an untouched ball will be, how far a player can
// get in n cycles, and the earliest cycle it can reach a moving ball. The closed forms follow the
// server's step (SPEC.md sections 4 and 5): an object moves by its velocity, then the velocity
// decays; a dash adds its acceleration before the move. Decay powers are tabulated once, so each
// query is a few multiplications (the teacher runs inside the actor's hot loop).
#pragma once

#include <array>
#include <optional>

#include "common/core/geometry.h"
#include "common/soccer/server_params.h"
#include "common/world/action.h"
#include "common/world/world_state.h"

namespace mimic::policies {

inline constexpr int kHorizon = 60;  // cycles of look-ahead

struct Interception {
  int cycles = -1;  // -1: not reachable within the horizon
  Vec2 point;       // where the ball is then (its resting point when unreachable)
};

class Motion {
 public:
  explicit Motion(const soccer::ServerParams& params);

  const soccer::ServerParams& params() const { return p_; }

  // The untouched ball after t cycles (0 <= t <= kHorizon).
  Vec2 BallAfter(Vec2 pos, Vec2 vel, int t) const { return pos + vel * ball_travel_[t]; }
  // Distance per unit of initial speed that an untouched ball rolls in t cycles.
  double BallTravel(int t) const { return ball_travel_[t]; }
  // Where the untouched ball comes to rest.
  Vec2 BallRest(Vec2 pos, Vec2 vel) const { return pos + vel / (1.0 - p_.ball_decay); }

  // Distance covered along a line in n cycles by a player whose velocity component along it is
  // u0 (as reported, after decay) and who dashes every cycle with acceleration `accel`.
  double DashDistance(double u0, double accel, int n) const {
    return u0 * player_drift_[n] + accel * dash_unit_[n];
  }
  // A player's motion state, prepared once for many reach queries in one cycle.
  struct Mover {
    Vec2 pos;
    Vec2 vel;
    Vec2 facing;  // unit vector along the body
    double speed = 0.0;
    double accel = 0.0;  // full-power forward dash acceleration
    // The most the body can rotate (degrees) in k = 0..3 turn cycles, inertia included.
    std::array<double, 4> turn_limit{};
  };
  Mover Prepare(const world::PlayerState& player) const;

  // Full-power dash acceleration of `player` in direction `dir_deg` relative to its body.
  double DashAccel(const world::PlayerState& player, double dir_deg) const;

  // How far the player can get toward the direction `unit` in n cycles, the better of dashing
  // at once in that direction (the v19 dash at its direction rate) and turning first, then
  // dashing forward. Turns are limited by inertia: 180 / (1 + inertia_moment * speed) per cycle.
  struct Move {
    double distance = 0.0;
    bool turn_first = false;  // turning, then dashing forward, gets farther
  };
  Move BestMove(const Mover& mover, Vec2 unit, int n) const;
  double Reach(const Mover& mover, Vec2 unit, int n) const {
    return BestMove(mover, unit, n).distance;
  }

  // The earliest cycle at which the player can be within `radius` of the untouched ball, while
  // the ball is still at x >= min_x (a keeper cannot play it once it is past its goal line).
  Interception Intercept(const Mover& mover, Vec2 ball_pos, Vec2 ball_vel, double radius,
                         double min_x = -1e9) const;
  Interception Intercept(const world::PlayerState& player, Vec2 ball_pos, Vec2 ball_vel,
                         double radius, double min_x = -1e9) const {
    return Intercept(Prepare(player), ball_pos, ball_vel, radius, min_x);
  }

 private:
  soccer::ServerParams p_;
  std::array<double, kHorizon + 1> ball_travel_{};   // (1 - d^t) / (1 - d), ball decay d
  std::array<double, kHorizon + 1> player_drift_{};  // (1 - d^n) / (1 - d), player decay d
  std::array<double, kHorizon + 1> player_decay_pow_{};
  std::array<double, kHorizon + 1> dash_unit_{};  // sum over k = 1..n of (1 - d^k) / (1 - d)
};

// The direction of `v` relative to a body angle, degrees in (-180, 180].
inline double RelativeDeg(Vec2 v, double body_deg) {
  return NormalizeDeg(Rad2Deg(v.Angle()) - body_deg);
}

// A dribble kick's ball velocity: `speed` along `heading` (radians), turned away in steps of 20
// degrees (alternating sides, the ball's side first) until the ball, one cycle on, is at least
// `clearance` from where the player drifts to (`self_next`); the straight kick when none is.
inline Vec2 DribbleClearOfBody(Vec2 ball, Vec2 self, Vec2 self_next, double heading, double speed,
                               double clearance) {
  const double side = Vec2::Polar(1.0, heading).Cross(ball - self) >= 0.0 ? 1.0 : -1.0;
  for (int k = 0; k <= 8; ++k) {
    const double turn = (k % 2 == 1 ? side : -side) * Deg2Rad(20.0 * ((k + 1) / 2));
    const Vec2 v = Vec2::Polar(speed, heading + turn);
    if ((ball + v).DistanceTo(self_next) >= clearance) return v;
  }
  return Vec2::Polar(speed, heading);
}

// Without fullstate the ball can be out of sight (ball.pos_valid false, common/env/world_model.h):
// a policy that needs it turns its body to look for it, as agent2d's players search for the ball
// (the neck scans on its own): toward where it was last thought to be when that is off to the
// side or behind, else round to look behind. Nullopt while the ball's position is valid (always
// with fullstate, so the policies play as before there).
std::optional<world::Action> LookForBall(const world::WorldState& s);

}  // namespace mimic::policies
