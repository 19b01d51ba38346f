#include "common/policies/helios_teacher.h"

#include <algorithm>
#include <cmath>

#include "common/soccer/field.h"
#include "common/soccer/physics.h"

namespace mimic::policies {
namespace {

constexpr double kGoalX = soccer::kPitchHalfLength;  // the goal line attacked

// Ball acceleration per unit of kick power for a player at `self` facing `body_deg` with the ball
// at `ball` (kick effectiveness times kick_power_rate).
double KickRate(const soccer::ServerParams& p, Vec2 self, double body_deg, Vec2 ball) {
  const Vec2 rel = ball - self;
  const double dir_diff = std::fabs(NormalizeRad(rel.Angle() - Deg2Rad(body_deg)));
  const double dist_ball = rel.Length() - p.player_size - p.ball_size;
  return p.kick_power_rate * soccer::KickEffectiveness(p, dir_diff, dist_ball);
}

double MaxAccel(const soccer::ServerParams& p, double rate) {
  return std::max(0.0, std::min(p.maxpower * rate, p.ball_accel_max));
}

// The largest speed along `unit` that adding an acceleration of at most `max_accel` to the
// ball velocity `v` reaches (capped at ball_speed_max); negative when no such kick points the
// ball along `unit`.
double SpeedAlong(const soccer::ServerParams& p, Vec2 v, Vec2 unit, double max_accel) {
  const double along = v.Dot(unit);
  const double disc = along * along - v.SquaredLength() + max_accel * max_accel;
  if (disc < 0.0) return -1.0;
  return std::min(along + std::sqrt(disc), p.ball_speed_max);
}

}  // namespace

HeliosTeacher::HeliosTeacher(uint64_t seed) : HeliosTeacher(seed, Options{}) {}

HeliosTeacher::HeliosTeacher(uint64_t seed, const Options& options)
    : options_(options), motion_(options.params), rng_(seed) {
  BeginTrial();
}

void HeliosTeacher::BeginTrial() {
  phase_ = Phase::kApproach;
  shoot_distance_ = rng_.Uniform(options_.shoot_distance_min, options_.shoot_distance_max);
  engage_distance_ = rng_.Uniform(options_.engage_min, options_.engage_max);
  approach_y_ = rng_.Uniform(-3.0, 3.0);
  patient_ = rng_.Bernoulli(options_.patient_share);
  doubled_back_ = false;
  hold_left_ = 0;
  feint_left_ = 0;
  feint_side_ = 1.0;
  shot_kicks_ = 0;
  last_kick_cycle_ = -10;
}

world::Action HeliosTeacher::Act(const world::WorldState& s) {
  if (std::optional<world::Action> look = LookForBall(s)) return *look;
  const world::PlayerState* keeper = nullptr;
  for (int i = 0; i < s.num_opponents; ++i) {
    if (s.opponents[i].goalie || !keeper) keeper = &s.opponents[i];
  }
  if (s.ball.pos.DistanceTo(s.self.pos) <= options_.kickable_distance) return OnBall(s, keeper);
  return Chase(s);
}

double HeliosTeacher::FullDashPower() {
  return rng_.Uniform(options_.full_dash_power_min, options_.params.max_dash_power);
}

world::Action HeliosTeacher::TurnTo(const world::WorldState& s, double rel_deg) {
  // agent2d's turn: ask for more than the angle so that inertia leaves exactly the angle.
  const soccer::ServerParams& p = options_.params;
  const double moment = rel_deg * (1.0 + p.inertia_moment * s.self.vel.Length()) +
                        rng_.Uniform(-options_.turn_jitter_deg, options_.turn_jitter_deg);
  return world::Action::Turn(std::clamp(moment, p.minmoment, p.maxmoment));
}

world::Action HeliosTeacher::GoTo(const world::WorldState& s, Vec2 target, bool arrive) {
  const world::PlayerState& me = s.self;
  const Vec2 diff = target - me.pos;
  const double dist = diff.Length();
  const double rel = RelativeDeg(diff, me.body_deg);
  const double accel_per_power = motion_.DashAccel(me, 0.0) / options_.params.max_dash_power;
  double power = FullDashPower();
  if (arrive && accel_per_power > 0.0) {
    // Stop near the target instead of running past it.
    const double along = me.vel.Dot(diff.WithLength(1.0));
    const double wanted = dist - 0.5 * options_.control_radius - along;
    power = std::clamp(wanted / accel_per_power, 0.0, power);
  }
  // A target close behind: step back rather than turn round (agent2d's back dash).
  if (dist < options_.back_dash_distance && std::fabs(rel) > 135.0) {
    return world::Action::Dash(power, 180.0);
  }
  double threshold = 90.0;
  if (dist > options_.dist_tolerance) {
    threshold =
        std::max(options_.turn_threshold_deg, Rad2Deg(std::asin(options_.dist_tolerance / dist)));
  }
  if (std::fabs(rel) > threshold) return TurnTo(s, rel);
  return world::Action::Dash(power, 0.0);
}

world::Action HeliosTeacher::Chase(const world::WorldState& s) {
  const world::PlayerState& me = s.self;
  const Interception icpt = motion_.Intercept(me, s.ball.pos, s.ball.vel, options_.control_radius);
  // Already at the point with cycles to spare: face the goal for the next kick, as agent2d's
  // intercept does with its spare time.
  if (icpt.cycles >= 2 && me.pos.DistanceTo(icpt.point) <= options_.control_radius) {
    const double rel_goal = RelativeDeg(Vec2{kGoalX, 0.0} - me.pos, me.body_deg);
    if (std::fabs(rel_goal) > 20.0) return TurnTo(s, rel_goal);
  }
  return GoTo(s, icpt.point, icpt.cycles >= 0 && icpt.cycles <= 1);
}

world::Action HeliosTeacher::OnBall(const world::WorldState& s, const world::PlayerState* keeper) {
  // A shot in progress goes on with its own target.
  if (shot_kicks_ > 0 && last_kick_cycle_ == s.cycle - 1) return Shoot(s, shot_y_);
  shot_kicks_ = 0;
  if (keeper) return AgainstKeeper(s, *keeper);
  const Vec2 goal{kGoalX, 0.0};
  if (s.ball.pos.DistanceTo(goal) <= shoot_distance_) {
    const double limit = 0.5 * options_.params.goal_width - options_.post_margin;
    return Shoot(s, rng_.Uniform(-limit, limit));
  }
  const double heading = (Vec2{kGoalX, approach_y_} - s.ball.pos).Angle();
  return Dribble(s, heading, rng_.Uniform(options_.dribble_speed_min, options_.dribble_speed_max),
                 true);
}

world::Action HeliosTeacher::AgainstKeeper(const world::WorldState& s,
                                           const world::PlayerState& keeper) {
  const Vec2 ball = s.ball.pos;
  const double keeper_dist = keeper.pos.DistanceTo(ball);
  const double limit = 0.5 * options_.params.goal_width - options_.post_margin;
  double best_y = 0.0;
  double margin = -1e9;
  if (ball.DistanceTo(Vec2{kGoalX, 0.0}) <= options_.max_shot_distance) {
    BestShot(s, keeper, &best_y, &margin);
  }
  // Far shots need a wider opening: the ball's noise grows with the distance it travels.
  const double needed =
      rng_.Uniform(options_.open_margin_min, options_.open_margin_max) +
      options_.margin_per_metre * std::max(0.0, ball.DistanceTo(Vec2{kGoalX, 0.0}) - 12.0);
  // A patient trial passes up shots that are merely open until it has feinted and doubled
  // back, to draw the keeper out and beat it with the feint.
  const double patience = patient_ && !doubled_back_ ? options_.patience_margin : 0.0;
  if (margin >= needed + patience ||
      (keeper_dist < options_.keeper_danger_distance && margin > -1e8)) {
    return Shoot(s, best_y);
  }
  const double slow = std::clamp(0.04 * (keeper_dist - 3.0), 0.4, 1.0);
  switch (phase_) {
    case Phase::kApproach:
      if (keeper_dist >= engage_distance_) {
        const double heading = (Vec2{kGoalX, approach_y_} - ball).Angle();
        return Dribble(s, heading,
                       slow * rng_.Uniform(options_.dribble_speed_min, options_.dribble_speed_max),
                       true);
      }
      phase_ = Phase::kHold;
      hold_left_ = 1 + static_cast<int>(rng_.UniformInt(options_.hold_cycles_max));
      // Feint toward one side to draw the keeper, mostly the side it already leans to.
      feint_side_ = (keeper.pos.y >= ball.y) == rng_.Bernoulli(0.7) ? 1.0 : -1.0;
      [[fallthrough]];
    case Phase::kHold:
      if (hold_left_-- > 0) return Hold(s, keeper.pos);
      phase_ = Phase::kFeint;
      feint_left_ = 1 + static_cast<int>(rng_.UniformInt(options_.feint_kicks_max));
      [[fallthrough]];
    case Phase::kFeint:
      if (feint_left_-- > 0) {
        const double heading = feint_side_ * Deg2Rad(rng_.Uniform(55.0, 80.0));
        return Dribble(s, heading, rng_.Uniform(0.5, 0.8), false);
      }
      phase_ = Phase::kDoubleBack;
      [[fallthrough]];
    case Phase::kDoubleBack: {
      // Cut back across toward the edge the keeper was drawn away from, then hold again.
      const Vec2 edge{kGoalX, -feint_side_ * limit};
      phase_ = Phase::kHold;
      doubled_back_ = true;
      hold_left_ = static_cast<int>(rng_.UniformInt(2));
      feint_side_ = -feint_side_;
      return Dribble(s, (edge - ball).Angle(), rng_.Uniform(0.7, 1.0), false);
    }
  }
  return Hold(s, keeper.pos);
}

void HeliosTeacher::BestShot(const world::WorldState& s, const world::PlayerState& keeper,
                             double* best_y, double* best_margin) const {
  const double limit = 0.5 * options_.params.goal_width - options_.post_margin;
  const Motion::Mover mover = motion_.Prepare(keeper);
  *best_margin = -1e18;
  constexpr int kPoints = 11;
  for (int i = 0; i < kPoints; ++i) {
    const double y = -limit + 2.0 * limit * i / (kPoints - 1);
    const Vec2 vel = (Vec2{kGoalX, y} - s.ball.pos).WithLength(options_.shot_speed_wanted);
    double margin = -1e9;  // stays so when the ball stops short of the line
    double least = 1e9;
    for (int t = 1; t <= kHorizon; ++t) {
      const Vec2 b = motion_.BallAfter(s.ball.pos, vel, t);
      if (b.x > kGoalX) {
        margin = least;
        break;
      }
      const Vec2 diff = b - mover.pos;
      const double d = diff.Length();
      const int n = t - options_.keeper_reaction;
      const double reach = (n <= 0 || d <= 0.0) ? 0.0 : motion_.Reach(mover, diff / d, n);
      least = std::min(least, d - options_.keeper_radius - reach);
    }
    if (margin > *best_margin) {
      *best_margin = margin;
      *best_y = y;
    }
  }
}

world::Action HeliosTeacher::KickTo(const world::WorldState& s, Vec2 ball_vel) const {
  const soccer::ServerParams& p = options_.params;
  const double rate = KickRate(p, s.self.pos, s.self.body_deg, s.ball.pos);
  Vec2 accel = ball_vel - s.ball.vel;
  const double max_accel = MaxAccel(p, rate);
  if (accel.Length() > max_accel) accel = accel.WithLength(max_accel);
  const double power = rate > 0.0 ? std::min(accel.Length() / rate, p.maxpower) : p.maxpower;
  return world::Action::Kick(power, RelativeDeg(accel, s.self.body_deg));
}

world::Action HeliosTeacher::Shoot(const world::WorldState& s, double target_y) {
  const soccer::ServerParams& p = options_.params;
  const Vec2 target{kGoalX, target_y};
  const Vec2 unit = (target - s.ball.pos).WithLength(1.0);
  const double rate = KickRate(p, s.self.pos, s.self.body_deg, s.ball.pos);
  const double now = SpeedAlong(p, s.ball.vel, unit, MaxAccel(p, rate));
  last_kick_cycle_ = s.cycle;
  if (now < options_.shot_speed_wanted && shot_kicks_ + 1 < options_.max_shot_kicks) {
    // Multi-kick: place the ball (still kickable next cycle, clear of the body) where the next
    // kick reaches the highest speed toward the target, when that beats kicking now.
    const Vec2 self_next = s.self.pos + s.self.vel;
    const double max_now = MaxAccel(p, rate);
    double best = now + 0.1;
    Vec2 best_vel;
    bool found = false;
    for (const double r : {0.45, 0.65, 0.85}) {
      for (int k = 0; k < 12; ++k) {
        const Vec2 place = self_next + Vec2::Polar(r, Deg2Rad(s.self.body_deg + 30.0 * k));
        const Vec2 vel = place - s.ball.pos;
        if ((vel - s.ball.vel).Length() > max_now) continue;
        const double next_rate = KickRate(p, self_next, s.self.body_deg, place);
        const double speed = SpeedAlong(p, vel * p.ball_decay, (target - place).WithLength(1.0),
                                        MaxAccel(p, next_rate));
        if (speed > best) {
          best = speed;
          best_vel = vel;
          found = true;
        }
      }
    }
    if (found) {
      ++shot_kicks_;
      shot_y_ = target_y;
      return KickTo(s, best_vel);
    }
  }
  shot_kicks_ = 0;
  if (now < 0.0) return KickTo(s, unit * p.ball_speed_max);  // as near as this kick gets
  return KickTo(s, unit * now);
}

world::Action HeliosTeacher::Dribble(const world::WorldState& s, double heading, double speed,
                                     bool may_turn) {
  const soccer::ServerParams& p = options_.params;
  const Vec2 self_next = s.self.pos + s.self.vel;
  const double off = RelativeDeg(Vec2::Polar(1.0, heading), s.self.body_deg);
  if (may_turn && std::fabs(off) > options_.dribble_turn_deg) {
    // Turn with the ball when it stays kickable and clear of the body; else stop it in front.
    const double d = (s.ball.pos + s.ball.vel).DistanceTo(self_next);
    if (d < options_.kickable_distance - 0.25 && d > p.player_size + p.ball_size + 0.15) {
      return TurnTo(s, off);
    }
    const Vec2 place = self_next + Vec2::Polar(0.6, Deg2Rad(s.self.body_deg + 0.5 * off));
    return KickTo(s, place - s.ball.pos);
  }
  heading += Deg2Rad(rng_.Uniform(-options_.dribble_jitter_deg, options_.dribble_jitter_deg));
  // Keep the ball off the body: where the player drifts this cycle, the ball must not be.
  const double clearance = p.player_size + p.ball_size + 0.25;
  return KickTo(s,
                DribbleClearOfBody(s.ball.pos, s.self.pos, self_next, heading, speed, clearance));
}

world::Action HeliosTeacher::Hold(const world::WorldState& s, Vec2 threat) {
  const Vec2 self_next = s.self.pos + s.self.vel;
  // Shield: the ball goes to the side of the body away from the threat.
  const Vec2 away = (self_next - threat).WithLength(1.0);
  const Vec2 place = self_next + away * 0.55;
  const Vec2 ball_next = s.ball.pos + s.ball.vel;
  if (ball_next.DistanceTo(place) < 0.25) {
    // The ball is already shielded: turn toward the goal, ready for the shot.
    const double rel = RelativeDeg(Vec2{kGoalX, 0.0} - s.self.pos, s.self.body_deg);
    if (std::fabs(rel) > 10.0) return TurnTo(s, rel);
  }
  // Place the ball there; next cycle it is kicked again or played.
  return KickTo(s, place - s.ball.pos);
}

}  // namespace mimic::policies
