#include "common/policies/stochastic_teacher.h"

#include <algorithm>
#include <cmath>

#include "common/soccer/field.h"
#include "common/soccer/physics.h"

namespace mimic::policies {
namespace {

constexpr double kGoalX = soccer::kPitchHalfLength;  // the goal line attacked

}  // namespace

StochasticTeacher::StochasticTeacher(uint64_t seed) : StochasticTeacher(seed, Options{}) {}

StochasticTeacher::StochasticTeacher(uint64_t seed, const Options& options)
    : options_(options), motion_(options.params), rng_(seed) {}

world::Action StochasticTeacher::Act(const world::WorldState& s) {
  if (std::optional<world::Action> look = LookForBall(s)) return *look;
  const world::PlayerState* keeper = nullptr;
  for (int i = 0; i < s.num_opponents; ++i) {
    if (s.opponents[i].goalie || !keeper) keeper = &s.opponents[i];
  }
  if (s.ball.pos.DistanceTo(s.self.pos) <= options_.kickable_distance) return OnBall(s, keeper);
  return Intercept(s);
}

double StochasticTeacher::FullDashPower() {
  return rng_.Uniform(options_.full_dash_power_min, options_.params.max_dash_power);
}

world::Action StochasticTeacher::Intercept(const world::WorldState& s) {
  const world::PlayerState& me = s.self;
  const Interception icpt = motion_.Intercept(me, s.ball.pos, s.ball.vel, options_.control_radius);
  const Vec2 target = icpt.point;
  const Vec2 diff = target - me.pos;
  const double dist = diff.Length();
  const double rel = RelativeDeg(diff, me.body_deg);
  if (std::fabs(rel) > options_.omni_dash_deg && dist > options_.control_radius) {
    // The jitter may carry a turn near 180 past it; wrap so the action stays in its legal range.
    return world::Action::Turn(
        NormalizeDeg(rel + rng_.Uniform(-options_.turn_jitter_deg, options_.turn_jitter_deg)));
  }
  double power = FullDashPower();
  if (icpt.cycles <= 1) {
    // Arrive with the ball at the control radius instead of running into it.
    const Vec2 next_ball = motion_.BallAfter(s.ball.pos, s.ball.vel, 1);
    const Vec2 to_next = next_ball - me.pos;
    const Vec2 unit = to_next.WithLength(1.0);
    const double wanted = to_next.Length() - options_.control_radius - me.vel.Dot(unit);
    const double accel_per_power = motion_.DashAccel(me, rel) / options_.params.max_dash_power;
    if (accel_per_power > 0.0) power = std::clamp(wanted / accel_per_power, 0.0, power);
  }
  return world::Action::Dash(power, rel);
}

world::Action StochasticTeacher::OnBall(const world::WorldState& s,
                                        const world::PlayerState* keeper) {
  const double half_goal = 0.5 * options_.params.goal_width;
  const double limit = half_goal - options_.post_margin;
  const Vec2 ball = s.ball.pos;
  const Vec2 goal{kGoalX, 0.0};
  if (!keeper) {
    const double x =
        (ball.DistanceTo(goal) - options_.shoot_distance) / options_.shoot_distance_width;
    // Random only inside the band of three widths; certain outside it.
    if (x < -3.0 || (x <= 3.0 && rng_.Bernoulli(1.0 / (1.0 + std::exp(x))))) {
      const double y =
          std::clamp(rng_.Uniform(-options_.shot_spread, options_.shot_spread), -limit, limit);
      return Shoot(s, y);
    }
    return Dribble(s, goal, rng_.Uniform(options_.dribble_speed_min, options_.dribble_speed_max));
  }
  // Against a keeper: the shot point it can least reach, and whether that is open enough.
  const double keeper_dist = keeper->pos.DistanceTo(ball);
  if (ball.DistanceTo(goal) <= options_.max_shot_distance) {
    const double rate = KickPowerRate(s);
    const Motion::Mover keeper_mover = motion_.Prepare(*keeper);
    double best_y = 0.0;
    double best_margin = -1e18;
    constexpr int kPoints = 13;
    for (int i = 0; i < kPoints; ++i) {
      const double y = -limit + 2.0 * limit * i / (kPoints - 1);
      const double m = ShotMargin(s, rate, keeper_mover, y);
      if (m > best_margin) {
        best_margin = m;
        best_y = y;
      }
    }
    const double needed = rng_.Uniform(options_.open_margin_min, options_.open_margin_max);
    if (best_margin >= needed ||
        (keeper_dist < options_.keeper_danger_distance && best_margin > -1e8)) {
      // Spread the shot inside the open part around the best point.
      const double y = std::clamp(best_y + rng_.Uniform(-0.75, 0.75), -limit, limit);
      const bool open = ShotMargin(s, rate, keeper_mover, y) >= std::min(needed, best_margin);
      return Shoot(s, open ? y : best_y);
    }
  }
  const double speed = std::clamp(options_.near_dribble_scale * (keeper_dist - 2.0), 0.5, 1.0) *
                       rng_.Uniform(options_.dribble_speed_min, options_.dribble_speed_max);
  return Dribble(s, goal, speed);
}

double StochasticTeacher::KickPowerRate(const world::WorldState& s) const {
  const soccer::ServerParams& p = options_.params;
  const Vec2 rel = s.ball.pos - s.self.pos;
  const double dir_diff = std::fabs(NormalizeRad(rel.Angle() - Deg2Rad(s.self.body_deg)));
  const double dist_ball = rel.Length() - p.player_size - p.ball_size;
  return p.kick_power_rate * soccer::KickEffectiveness(p, dir_diff, dist_ball);
}

Vec2 StochasticTeacher::FullSpeed(const world::WorldState& s, double rate, Vec2 unit) const {
  const soccer::ServerParams& p = options_.params;
  const double max_accel = std::min(p.maxpower * rate, p.ball_accel_max);
  // The largest speed along `unit` that an acceleration of at most max_accel reaches.
  const Vec2 v = s.ball.vel;
  const double along = v.Dot(unit);
  const double disc = along * along - v.SquaredLength() + max_accel * max_accel;
  if (disc < 0.0) return v + unit * max_accel;
  const double speed = std::min(along + std::sqrt(disc), p.ball_speed_max);
  return unit * speed;
}

world::Action StochasticTeacher::KickTo(const world::WorldState& s, Vec2 ball_vel) const {
  const soccer::ServerParams& p = options_.params;
  const double rate = KickPowerRate(s);
  Vec2 accel = ball_vel - s.ball.vel;
  const double max_accel = std::min(p.maxpower * rate, p.ball_accel_max);
  if (accel.Length() > max_accel) accel = accel.WithLength(max_accel);
  const double power = rate > 0.0 ? std::min(accel.Length() / rate, p.maxpower) : p.maxpower;
  return world::Action::Kick(power, RelativeDeg(accel, s.self.body_deg));
}

world::Action StochasticTeacher::Shoot(const world::WorldState& s, double target_y) {
  const Vec2 unit = (Vec2{kGoalX, target_y} - s.ball.pos).WithLength(1.0);
  return KickTo(s, FullSpeed(s, KickPowerRate(s), unit));
}

world::Action StochasticTeacher::Dribble(const world::WorldState& s, Vec2 toward, double speed) {
  const soccer::ServerParams& p = options_.params;
  const double heading =
      (toward - s.ball.pos).Angle() +
      Deg2Rad(rng_.Uniform(-options_.dribble_jitter_deg, options_.dribble_jitter_deg));
  // Keep the ball off the body: where the player drifts this cycle, the ball must not be.
  const Vec2 self_next = s.self.pos + s.self.vel;
  const double clearance = p.player_size + p.ball_size + 0.25;
  return KickTo(s,
                DribbleClearOfBody(s.ball.pos, s.self.pos, self_next, heading, speed, clearance));
}

double StochasticTeacher::ShotMargin(const world::WorldState& s, double rate,
                                     const Motion::Mover& keeper, double target_y) const {
  const Vec2 unit = (Vec2{kGoalX, target_y} - s.ball.pos).WithLength(1.0);
  const Vec2 vel = FullSpeed(s, rate, unit);
  double margin = 1e9;
  for (int t = 1; t <= kHorizon; ++t) {
    const Vec2 b = motion_.BallAfter(s.ball.pos, vel, t);
    if (b.x > kGoalX) return margin;
    const Vec2 diff = b - keeper.pos;
    const double d = diff.Length();
    const int n = t - options_.keeper_reaction;
    if (n <= 0 || d <= 0.0) {
      margin = std::min(margin, d - options_.keeper_radius);
      continue;
    }
    // The full-speed forward bound on the keeper's reach decides most cycles without the exact
    // reach: when even it leaves a gap wider than the margin so far, the margin stays.
    if (d - options_.keeper_radius - motion_.DashDistance(keeper.speed, keeper.accel, n) >=
        margin) {
      continue;
    }
    margin = std::min(margin, d - options_.keeper_radius - motion_.Reach(keeper, diff / d, n));
  }
  return -1e9;
}

}  // namespace mimic::policies
