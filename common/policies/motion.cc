#include "common/policies/motion.h"

#include <algorithm>
#include <cmath>

#include "common/soccer/physics.h"

namespace mimic::policies {
namespace {

// acos in degrees to within 0.004 degrees (Abramowitz and Stegun 4.4.45): a reach estimate needs
// no more, and this is several times cheaper than std::acos in the interception loop.
double AcosDeg(double x) {
  const double a = std::fabs(std::min(x, 1.0));
  const double r = std::sqrt(std::max(0.0, 1.0 - a)) *
                   (1.5707288 + a * (-0.2121144 + a * (0.0742610 - a * 0.0187293)));
  return Rad2Deg(x >= 0.0 ? r : kPi - r);
}

}  // namespace

Motion::Motion(const soccer::ServerParams& params) : p_(params) {
  double ball_pow = 1.0;
  double player_pow = 1.0;
  for (int t = 0; t <= kHorizon; ++t) {
    ball_travel_[t] = (1.0 - ball_pow) / (1.0 - p_.ball_decay);
    player_drift_[t] = (1.0 - player_pow) / (1.0 - p_.player_decay);
    player_decay_pow_[t] = player_pow;
    ball_pow *= p_.ball_decay;
    player_pow *= p_.player_decay;
  }
  // A dash's acceleration moves the player in the cycle it is given and, decaying, afterwards.
  dash_unit_[0] = 0.0;
  for (int n = 1; n <= kHorizon; ++n) dash_unit_[n] = dash_unit_[n - 1] + player_drift_[n];
}

Motion::Mover Motion::Prepare(const world::PlayerState& player) const {
  Mover m;
  m.pos = player.pos;
  m.vel = player.vel;
  m.facing = Vec2::Polar(1.0, Deg2Rad(player.body_deg));
  m.speed = player.vel.Length();
  m.accel = DashAccel(player, 0.0);
  double speed = m.speed;
  for (size_t k = 1; k < m.turn_limit.size(); ++k) {
    m.turn_limit[k] = m.turn_limit[k - 1] + p_.maxmoment / (1.0 + p_.inertia_moment * speed);
    speed *= p_.player_decay;
  }
  return m;
}

double Motion::DashAccel(const world::PlayerState& player, double dir_deg) const {
  return p_.max_dash_power * p_.dash_power_rate * player.effort *
         soccer::DashDirectionRate(p_, std::clamp(dir_deg, -180.0, 180.0));
}

Motion::Move Motion::BestMove(const Mover& m, Vec2 unit, int n) const {
  if (n <= 0) return {};
  n = std::min(n, kHorizon);
  const double off_deg = AcosDeg(m.facing.Dot(unit));
  const double u0 = m.vel.Dot(unit);
  Move best{DashDistance(u0, m.accel * soccer::DashDirectionRate(p_, off_deg), n), false};
  // Turning first: the player drifts while it turns, then dashes forward at the full rate.
  int k = 1;
  while (k < static_cast<int>(m.turn_limit.size()) - 1 && m.turn_limit[k] < off_deg) ++k;
  if (off_deg > 1e-6 && k < n) {
    const double turned =
        u0 * player_drift_[k] + DashDistance(u0 * player_decay_pow_[k], m.accel, n - k);
    if (turned > best.distance) best = {turned, true};
  }
  return best;
}

Interception Motion::Intercept(const Mover& m, Vec2 ball_pos, Vec2 ball_vel, double radius,
                               double min_x) const {
  // From cycle t on, reach grows per cycle by at most the dash top speed plus what is left of the
  // player's own speed, and the ball closes in by at most its decayed speed, so a gap of g metres
  // cannot close in fewer than g / (those speeds) cycles: skipping that many keeps the answer the
  // earliest cycle.
  const double ball_speed = ball_vel.Length();
  int t = 0;
  while (t <= kHorizon) {
    const double closing = 1.05 + m.speed * player_decay_pow_[t] +
                           ball_speed * (1.0 - (1.0 - p_.ball_decay) * ball_travel_[t]);
    const Vec2 b = BallAfter(ball_pos, ball_vel, t);
    if (b.x < min_x) return {-1, b};
    const Vec2 diff = b - m.pos;
    const double d = diff.Length();
    if (d <= radius) return {t, b};
    // Dashing forward at full speed from the current speed bounds any reach from above; the
    // exact reach (a square root and an arc cosine more) is needed only where that bound does.
    double gap = d - radius - DashDistance(m.speed, m.accel, t);
    if (gap <= 0.0) {
      gap = d - radius - (t > 0 ? Reach(m, diff / d, t) : 0.0);
      if (gap <= 0.0) return {t, b};
    }
    t += std::max(1, static_cast<int>(gap / closing));
  }
  return {-1, BallAfter(ball_pos, ball_vel, kHorizon)};
}

std::optional<world::Action> LookForBall(const world::WorldState& s) {
  if (s.ball.pos_valid) return std::nullopt;
  const double rel = NormalizeDeg(Rad2Deg((s.ball.pos - s.self.pos).Angle()) - s.self.body_deg);
  return world::Action::Turn(std::fabs(rel) > 60.0 ? rel : 180.0);
}

}  // namespace mimic::policies
