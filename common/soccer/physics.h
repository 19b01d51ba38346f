// The closed-form pieces of the action models (SPEC.md section 5), as pure functions so that
// tests and agents (which predict the server) use exactly what the World uses.
#pragma once

#include <algorithm>
#include <cmath>

#include "common/core/geometry.h"
#include "common/soccer/server_params.h"

namespace mimic::soccer {

// rcssserver's wind_weight: the wind's push on an object is divided by its weight times this
// (a constant there; no server parameter sets it).
inline constexpr double kWindWeight = 10000.0;

// rcssserver's normalize_angle, result in [-pi, pi]: -pi stays -pi. (mimic::NormalizeRad maps to
// (-pi, pi]; the difference flips the sign of sin(pi)-sized residues, which fullstate prints.)
inline double NormalizeAngle(double a) {
  if (std::fabs(a) > 2.0 * kPi) a = std::fmod(a, 2.0 * kPi);
  if (a < -kPi) a += 2.0 * kPi;
  if (a > kPi) a -= 2.0 * kPi;
  return a;
}

// Dash direction rate r(D) of the v19 model, D in degrees in [-180, 180]: 1 at 0, side_dash_rate
// at +-90, back_dash_rate at 180; clamped to [0, 1].
inline double DashDirectionRate(const ServerParams& p, double dir_deg) {
  const double a = std::fabs(dir_deg);
  const double r = a > 90.0 ? p.back_dash_rate -
                                  (p.back_dash_rate - p.side_dash_rate) * (1.0 - (a - 90.0) / 90.0)
                            : p.side_dash_rate + (1.0 - p.side_dash_rate) * (1.0 - a / 90.0);
  return std::clamp(r, 0.0, 1.0);
}

// The dash direction as the server applies it: clamped to [min_dash_angle, max_dash_angle] and
// rounded to a multiple of dash_angle_step.
inline double QuantizeDashDirection(const ServerParams& p, double dir_deg) {
  double d = std::clamp(dir_deg, p.min_dash_angle, p.max_dash_angle);
  if (p.dash_angle_step >= kEps) d = p.dash_angle_step * std::rint(d / p.dash_angle_step);
  return d;
}

// Kick effectiveness: the factor multiplying power * kick_power_rate, for the ball at angle
// `dir_diff` (radians, |relative to the body|) and `dist_ball` = distance - player_size -
// ball_size.
inline double KickEffectiveness(const ServerParams& p, double dir_diff, double dist_ball) {
  return 1.0 - 0.25 * dir_diff / kPi - 0.25 * dist_ball / p.kickable_margin;
}

// The ball acceleration (before noise and clamping) of `(kick power dir)` by a player at
// `player_pos` facing `body` (radians) with the ball at `ball_pos`. REQUIRES: kickable.
inline Vec2 KickAcceleration(const ServerParams& p, Vec2 player_pos, double body, Vec2 ball_pos,
                             double power, double dir_deg) {
  power = std::clamp(power, p.minpower, p.maxpower);
  const double dir = Deg2Rad(std::clamp(dir_deg, p.minmoment, p.maxmoment));
  const Vec2 rpos = ball_pos - player_pos;
  const double dir_diff = std::fabs(NormalizeAngle(rpos.Angle() - body));
  const double dist_ball = rpos.Length() - p.player_size - p.ball_size;
  return Vec2::Polar(power * p.kick_power_rate * KickEffectiveness(p, dir_diff, dist_ball),
                     dir + body);
}

// Tackle failure probability for the ball at `rel` in the tackler's body frame (x forward);
// >= 1 means the tackle cannot succeed.
inline double TackleFailureProbability(const ServerParams& p, Vec2 rel, double exponent) {
  const double reach = rel.x > 0.0 ? p.tackle_dist : p.tackle_back_dist;
  if (std::fabs(reach) <= 1.0e-5) return 1.0;
  return std::pow(std::fabs(rel.x) / reach, exponent) +
         std::pow(std::fabs(rel.y) / p.tackle_width, exponent);
}

// Goalie catch success probability for the ball at `rel` in the catch frame (x along the catch
// direction), for a type-0 goalie (catchable_area_l_stretch = 1): 0 outside the rectangle
// 0 <= x <= catchable_area_l, |y| <= catchable_area_w / 2.
inline double CatchProbability(const ServerParams& p, Vec2 rel, double stretch = 1.0) {
  const double delta = p.catchable_area_l * (stretch - 1.0);
  const double l_max = p.catchable_area_l + delta;
  const double l_min = p.catchable_area_l - delta;
  const double half_w = p.catchable_area_w * 0.5;
  if (!(rel.x >= 0.0 && rel.x <= l_max && rel.y >= -half_w && rel.y <= half_w)) return 0.0;
  if (rel.x <= l_min) return p.catch_probability;
  return std::clamp(p.catch_probability - p.catch_probability * ((rel.x - l_min) / (l_max - l_min)),
                    0.0, 1.0);
}

}  // namespace mimic::soccer
