#include "common/policies/keeper.h"

#include <algorithm>
#include <cmath>

#include "common/soccer/field.h"
#include "common/soccer/physics.h"

namespace mimic::policies {
namespace {

// Own frame (SPEC.md section 2): the keeper's goal line is x = -52.5.
constexpr double kGoalLineX = -soccer::kPitchHalfLength;
using soccer::kPenaltyAreaHalfWidth;
using soccer::kPenaltyAreaLength;
constexpr int kNoReach = kHorizon + 1;

bool InPenaltyArea(Vec2 p, double margin) {
  return p.x <= kGoalLineX + kPenaltyAreaLength - margin && p.x >= kGoalLineX - 1.0 &&
         std::fabs(p.y) <= kPenaltyAreaHalfWidth - margin;
}

double Sign(double v) {
  return v < 0.0 ? -1.0 : 1.0;
}

}  // namespace

struct Keeper::View {
  const world::WorldState& s;
  Vec2 ball;
  Vec2 ball_vel;
  double ball_dist;
  const world::PlayerState* kicker;  // the attacker nearest the ball, if any
  Interception mine;                 // the earliest cycle the keeper gets near the ball
  int mine_cycles;                   // mine.cycles, kNoReach when unreachable
  int kicker_reach;                  // cycles the kicker needs to control it, kNoReach if none
};

Keeper::Keeper(uint64_t seed) : Keeper(seed, Options{}) {}

Keeper::Keeper(uint64_t seed, const Options& options)
    : options_(options),
      motion_(options.params),
      rng_(seed),
      guard_x_(options.guard_line_x),
      aim_x_(kGoalLineX - options.aim_behind_goal) {}

void Keeper::BeginTrial() {
  last_catch_cycle_ = -1000;
  guard_x_ =
      options_.guard_line_x + rng_.Uniform(-options_.guard_line_jitter, options_.guard_line_jitter);
  aim_x_ = kGoalLineX - options_.aim_behind_goal +
           rng_.Uniform(-options_.aim_behind_jitter, options_.aim_behind_jitter);
}

Vec2 Keeper::GuardPoint(Vec2 ball) const {
  const double half_goal = 0.5 * options_.params.goal_width;
  // The line from the ball to the aim point behind the goal, met with the guard line.
  const double span = ball.x - aim_x_;
  double y = span > 1e-6 ? ball.y * (guard_x_ - aim_x_) / span : 0.0;
  const double limit = half_goal - options_.post_margin;
  y = std::clamp(y, -limit, limit);
  return {guard_x_, y};
}

world::Action Keeper::Act(const world::WorldState& s) {
  if (s.Frozen()) return world::Action::Noop();
  if (std::optional<world::Action> look = LookForBall(s)) return *look;
  const soccer::ServerParams& p = options_.params;
  View v{s,       s.ball.pos, s.ball.vel, s.ball.pos.DistanceTo(s.self.pos),
         nullptr, {},         kNoReach,   kNoReach};
  double nearest = 1e9;
  for (int i = 0; i < s.num_opponents; ++i) {
    const double d = s.opponents[i].pos.DistanceTo(v.ball);
    if (d < nearest) {
      nearest = d;
      v.kicker = &s.opponents[i];
    }
  }
  v.mine = motion_.Intercept(s.self, v.ball, v.ball_vel, options_.capture_radius, kGoalLineX);
  v.mine_cycles = v.mine.cycles >= 0 ? v.mine.cycles : kNoReach;
  if (v.kicker) {
    const Interception k =
        motion_.Intercept(*v.kicker, v.ball, v.ball_vel, p.kickable_area() - p.ball_size);
    v.kicker_reach = k.cycles >= 0 ? k.cycles : kNoReach;
  }

  const bool play_on = s.mode == world::GameMode::kPlayOn;
  double dir = 0.0;
  if (play_on && s.cycle - last_catch_cycle_ > p.catch_ban_cycle && InPenaltyArea(v.ball, 1.0) &&
      CatchDirection(s, &dir)) {
    last_catch_cycle_ = s.cycle;
    return world::Action::Catch(dir);
  }
  if (v.ball_dist <= p.kickable_area()) {
    // Clear straight away from the goal (HFO has already ended the trial when this holds).
    const Vec2 away = v.ball - Vec2{aim_x_, 0.0};
    return world::Action::Kick(p.maxpower, RelativeDeg(away, s.self.body_deg));
  }
  if (play_on && ChaseSituation(v)) return Chase(v);
  return BasicMove(v);
}

bool Keeper::CatchDirection(const world::WorldState& s, double* dir_deg) const {
  const soccer::ServerParams& p = options_.params;
  const Vec2 to_ball = s.ball.pos - s.self.pos;
  const double d = to_ball.Length();
  const double length = p.catchable_area_l - 0.01;
  const double half_width = 0.5 * p.catchable_area_w - 0.01;
  // Beyond the rectangle's length, turn the catch off the ball so that it lies in a corner.
  double offset = 0.0;
  if (d > length) {
    const double lateral = std::sqrt(d * d - length * length);
    if (lateral > half_width) return false;
    offset = Rad2Deg(std::asin(lateral / d));
  }
  const double rel = RelativeDeg(to_ball, s.self.body_deg);
  const double dir =
      std::fabs(rel - offset) <= std::fabs(rel + offset) ? rel - offset : rel + offset;
  if (dir < p.min_catch_angle || dir > p.max_catch_angle) return false;
  *dir_deg = dir;
  return true;
}

bool Keeper::TackleDirection(const world::WorldState& s, double* dir_deg) const {
  const soccer::ServerParams& p = options_.params;
  const double body = Deg2Rad(s.self.body_deg);
  const Vec2 rel = (s.ball.pos - s.self.pos).Rotated(-body);
  const double fail = soccer::TackleFailureProbability(p, rel, p.tackle_exponent);
  if (1.0 - fail < options_.tackle_min_probability) return false;
  // The direction that sends the ball farthest away from the goal.
  const Vec2 away = (s.ball.pos - Vec2{aim_x_, 0.0}).WithLength(1.0);
  const double position_factor = 1.0 - 0.5 * std::fabs(rel.Angle()) / kPi;
  double best_score = -1e9;
  for (int a = -180; a < 180; a += 15) {
    const double angle = Deg2Rad(a);
    const double power = (p.max_back_tackle_power + (p.max_tackle_power - p.max_back_tackle_power) *
                                                        (1.0 - std::fabs(angle) / kPi)) *
                         p.tackle_power_rate * position_factor;
    const Vec2 vel = s.ball.vel + Vec2::Polar(power, body + angle);
    const double score = vel.Dot(away);
    if (score > best_score) {
      best_score = score;
      *dir_deg = a;
    }
  }
  return true;
}

bool Keeper::ChaseSituation(const View& v) const {
  const double half_goal = 0.5 * options_.params.goal_width;
  const Vec2 next = motion_.BallAfter(v.ball, v.ball_vel, 1);
  // The ball about to be near the goal mouth: chase unless the kicker gets it much sooner.
  if (next.x < kGoalLineX + options_.chase_goal_distance && std::fabs(next.y) < half_goal + 3.0) {
    if (v.ball_dist < 3.0 && v.mine_cycles <= 3) return true;
    if (!(v.mine_cycles > v.kicker_reach + 3 && v.kicker_reach < 7)) return true;
  }
  // A shot: the ball's line crosses the mouth (+-2 m) and it comes to rest near or behind the
  // line, and the keeper gets to it first.
  if (v.ball.x < -40.0 && std::fabs(v.ball.y) < 15.0 && v.ball_vel.x < -1e-3 &&
      v.mine_cycles <= v.kicker_reach) {
    const double y_cross = v.ball.y + v.ball_vel.y * (kGoalLineX - v.ball.x) / v.ball_vel.x;
    const Vec2 rest = motion_.BallRest(v.ball, v.ball_vel);
    if (std::fabs(y_cross) < half_goal + 2.0 && rest.x < kGoalLineX + 1.0) return true;
  }
  // The keeper's own intercept point inside the penalty area, the kicker not clearly faster.
  if (v.mine_cycles < kNoReach && InPenaltyArea(v.mine.point, 0.1 * v.ball_dist + 1.0) &&
      v.kicker_reach > v.mine_cycles - 2) {
    if (!v.kicker) return true;
    const double my_dist = v.s.self.pos.DistanceTo(v.mine.point);
    const double kicker_dist = v.kicker->pos.DistanceTo(v.mine.point);
    if (!(kicker_dist < my_dist - 2.0)) return true;
  }
  return false;
}

world::Action Keeper::Chase(const View& v) {
  const world::WorldState& s = v.s;
  const double max_power = options_.params.max_dash_power;
  // Getting near the ball next cycle captures it for certain; a tackle only deflects.
  if (v.mine_cycles <= 1) return GoTo(s, v.mine.point, max_power, false, 1);
  double dir = 0.0;
  if (TackleDirection(s, &dir)) return world::Action::Tackle(dir);
  if (v.mine_cycles < kNoReach && InPenaltyArea(v.mine.point, 0.0)) {
    return GoTo(s, v.mine.point, max_power, false, v.mine_cycles);
  }
  // Otherwise meet the ball's path on the keeper's own vertical line.
  if (v.ball_vel.x < -1e-3) {
    const double half_goal = 0.5 * options_.params.goal_width;
    double y = v.ball.y + v.ball_vel.y * (s.self.pos.x - v.ball.x) / v.ball_vel.x;
    if (v.ball.x > -35.0) y *= 0.5;  // far away: lean toward the centre
    y = std::clamp(y, -half_goal, half_goal);
    const world::Action a = GoTo(s, {s.self.pos.x, y}, max_power, true);
    if (a.type != world::ActionType::kNoop) return a;
  }
  return BasicMove(v);
}

world::Action Keeper::BasicMove(const View& v) {
  const world::WorldState& s = v.s;
  const soccer::ServerParams& p = options_.params;
  double dir = 0.0;
  if (TackleDirection(s, &dir)) return world::Action::Tackle(dir);

  const double half_goal = 0.5 * p.goal_width;
  // Where the ball will be when the kicker can next play it (at most 5 cycles ahead).
  const Vec2 ball = motion_.BallAfter(v.ball, v.ball_vel, std::min(5, v.kicker_reach));
  Vec2 target = GuardPoint(ball);
  const double wide = std::fabs(ball.y) - half_goal;
  const double depth = ball.x - kGoalLineX;
  if (wide > 3.0 && depth < wide * std::tan(Deg2Rad(35.0))) {
    target = {kGoalLineX + 1.0, Sign(ball.y) * (half_goal + 0.001)};  // near post, steep angle
  } else if (depth < options_.chase_goal_distance && wide > 2.0) {
    target = {guard_x_, Sign(ball.y) * (half_goal - 0.1)};
  } else if (v.kicker && v.kicker->pos.DistanceTo(v.ball) < 2.0 &&
             v.ball.DistanceTo({kGoalLineX, 0.0}) < 12.0) {
    // A kicker on the ball close to goal: block 2.5 m in front of it.
    target = v.ball + (Vec2{kGoalLineX, 0.0} - v.ball).WithLength(options_.block_distance);
  }

  const Vec2 me = s.self.pos;
  const double tolerance = std::max(0.5, 0.1 * v.ball_dist);
  // Depth first while there is time, so that lateral steps run along the sideways body.
  const bool depth_first = (v.kicker_reach > 4 || v.ball_dist > 18.0) &&
                           std::fabs(target.x - me.x) > options_.depth_tolerance;
  if (depth_first) target.y = me.y + std::clamp(target.y - me.y, -0.5, 0.5);
  if (depth_first || me.DistanceTo(target) > tolerance) {
    // Full power for long moves or a ball in the keeper's third; else about what stamina
    // recovers per cycle.
    const double power = (me.DistanceTo(target) > 3.0 || v.ball.x < -25.0)
                             ? p.max_dash_power
                             : p.stamina_inc_max * s.self.recovery;
    const world::Action a = GoTo(s, target, power, true);
    if (a.type != world::ActionType::kNoop) return a;
  }
  return Stance(v);
}

world::Action Keeper::GoTo(const world::WorldState& s, Vec2 target, double max_power, bool stop,
                           int horizon) const {
  const Vec2 diff = target - s.self.pos;
  const double dist = diff.Length();
  if (dist < 1e-3) return world::Action::Noop();
  const Vec2 unit = diff / dist;
  const double rel = RelativeDeg(diff, s.self.body_deg);
  if (horizon <= 0) horizon = static_cast<int>(std::ceil(dist)) + 1;
  horizon = std::clamp(horizon, 1, kHorizon);
  if (motion_.BestMove(motion_.Prepare(s.self), unit, horizon).turn_first)
    return world::Action::Turn(rel);
  double power = max_power;
  if (stop) {
    // The velocity after this dash keeps carrying the keeper 1 / (1 - decay) times as far.
    const double accel_per_power = motion_.DashAccel(s.self, rel) / options_.params.max_dash_power;
    const double needed = (1.0 - options_.params.player_decay) * dist - s.self.vel.Dot(unit);
    if (accel_per_power <= 0.0) return world::Action::Noop();
    power = std::min(max_power, needed / accel_per_power);
    if (power < 1.0) return world::Action::Noop();
  }
  return world::Action::Dash(power, rel);
}

world::Action Keeper::Stance(const View& v) const {
  // Sideways to the field, facing the ball's side, so lateral steps are forward or back dashes.
  const world::WorldState& s = v.s;
  const double dy = v.ball.y - s.self.pos.y;
  const bool facing_plus = std::fabs(NormalizeDeg(s.self.body_deg - 90.0)) < 90.0;
  const double side = facing_plus ? (dy < -1.0 ? -1.0 : 1.0) : (dy > 1.0 ? 1.0 : -1.0);
  const double turn = NormalizeDeg(90.0 * side - s.self.body_deg);
  if (std::fabs(turn) > 10.0) return world::Action::Turn(turn);
  return world::Action::Noop();
}

}  // namespace mimic::policies
