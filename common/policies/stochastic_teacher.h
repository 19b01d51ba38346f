// The stochastic teacher: our own expert in the manner of Helios/agent2d (the paper's stochastic
// teacher, section 5), using only the four paper actions Dash, Turn, Tackle and Kick. Each cycle:
//   * ball not kickable: intercept it: predict the ball (decay 0.94) and the player's own reach,
//     and head for the earliest point it can get to, dashing off-axis for small angles and
//     turning for large ones;
//   * ball kickable: shoot or dribble. A shot goes at full speed to a point of the goal mouth:
//     drawn around the centre on an empty goal, or, against a keeper, the point it can least
//     reach (its reach is predicted with the same motion model) with some spread inside the
//     open part. Otherwise a short dribble kick puts the ball about a metre per cycle ahead
//     toward the goal, and the interception runs after it.
// The choices draw from a seeded mimic::Rng: the shoot-or-dribble choice near the shooting
// range, the dribble kick's speed and direction, the shot point, full-dash powers and turn
// angles. The actions are functions of the visible state plus that noise (no plan is kept), so
// that the mimic network, which only sees the current features, can learn them.
#pragma once

#include <cstdint>

#include "common/core/rng.h"
#include "common/policies/motion.h"
#include "common/soccer/server_params.h"
#include "common/world/policy.h"

namespace mimic::policies {

class StochasticTeacher final : public world::Policy {
 public:
  struct Options {
    soccer::ServerParams params;               // the values the server announced
    double kickable_distance = 1.085 - 0.055;  // what the kickable feature shows (SPEC 11.3)
    double control_radius = 0.7;               // intercept: have the ball this close
    double omni_dash_deg = 25.0;               // dash off-axis up to this angle, else turn
    double full_dash_power_min = 96.0;         // full dashes draw their power in [this, 100]
    double turn_jitter_deg = 2.0;              // turns are off by up to this
    // Dribbling: the ball's speed after a dribble kick and the spread of its direction.
    double dribble_speed_min = 0.9;
    double dribble_speed_max = 1.3;
    double dribble_jitter_deg = 4.0;
    // Empty goal: the chance to shoot falls off logistically with the distance to the goal,
    // over +-3 widths around shoot_distance (always inside, never beyond).
    double shoot_distance = 24.0;
    double shoot_distance_width = 1.5;
    double shot_spread = 2.5;  // empty-goal shot point around the centre, +-
    double post_margin = 1.0;  // shot points keep this far inside the posts
    // Keeper: how near it must get to stop a shot, and the cycles it needs to react.
    double keeper_radius = 1.3;
    int keeper_reaction = 1;
    // A shot is open when the keeper misses it by U(open_margin_min, open_margin_max) metres.
    double open_margin_min = -0.4;
    double open_margin_max = 0.6;
    // Near the keeper the dribble slows: its speed is scaled by this per metre of distance.
    double near_dribble_scale = 0.05;
    double keeper_danger_distance = 4.0;  // shoot at once when the keeper is this close
    double max_shot_distance = 28.0;      // no shot at a keeper from farther than this
  };

  explicit StochasticTeacher(uint64_t seed);
  StochasticTeacher(uint64_t seed, const Options& options);

  world::Action Act(const world::WorldState& state) override;
  std::string_view name() const override { return "stochastic"; }

 private:
  world::Action Intercept(const world::WorldState& s);
  world::Action OnBall(const world::WorldState& s, const world::PlayerState* keeper);
  world::Action Shoot(const world::WorldState& s, double target_y);
  world::Action Dribble(const world::WorldState& s, Vec2 toward, double speed);
  // The kick that changes the ball's velocity to `ball_vel` (or as near as the kick allows).
  world::Action KickTo(const world::WorldState& s, Vec2 ball_vel) const;
  // By how many metres the keeper misses a full-speed shot at (52.5, target_y): the least gap
  // between the ball and the keeper's reach before the ball crosses the line; negative when
  // it gets there, -1e9 when the shot would not reach the line.
  double ShotMargin(const world::WorldState& s, double kick_rate, const Motion::Mover& keeper,
                    double target_y) const;
  // The ball velocity of a full-speed kick toward `unit`.
  Vec2 FullSpeed(const world::WorldState& s, double kick_rate, Vec2 unit) const;
  // Ball acceleration per unit of kick power with the ball where it is (kick effectiveness).
  double KickPowerRate(const world::WorldState& s) const;
  double FullDashPower();

  Options options_;
  Motion motion_;
  Rng rng_;
};

}  // namespace mimic::policies
