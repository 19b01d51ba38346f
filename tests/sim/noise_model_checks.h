// Shared by the noise model tests (noise_model_test.cc, noise_model_movement_test.cc): the
// moment checks, rcssserver 19.0.0's formulas written out, and the sampling benches. The
// tolerances and the formulas' provenance are explained at the top of noise_model_test.cc.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sim/world.h"

// Everything here is internal to the tests that include it.
namespace mimic::sim::noise_test {

constexpr double kZ = 5.0;
constexpr int kSamples = 20000;

// ---- checks ----------------------------------------------------------------------------------

// `observed` is the mean of `n` independent draws of a quantity with mean `expected` and standard
// deviation `sd`; it may differ from `expected` by kZ standard errors.
inline void ExpectMean(const std::string& model, const std::string& moment, double observed,
                       double expected, double sd, int n) {
  const double tolerance = kZ * sd / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(observed, expected, tolerance)
      << model << ": " << moment << " is " << observed << ", rcssserver's formula gives "
      << expected << " +- " << tolerance << " (5 standard errors of " << n << " samples)";
}

// `xs` are draws of rcssserver's drand(lo, hi), uniform on [lo, hi] (random.h).
inline void ExpectUniform(const std::string& model, const std::string& quantity,
                          const std::vector<double>& xs, double lo, double hi) {
  ASSERT_LT(lo, hi) << model;
  ASSERT_FALSE(xs.empty()) << model;
  const int n = static_cast<int>(xs.size());
  const double mid = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo);
  const double width = hi - lo;
  double sum = 0.0, squares = 0.0;
  int upper = 0, inner = 0;
  double min = std::numeric_limits<double>::infinity();
  double max = -min;
  for (double x : xs) {
    const double d = x - mid;
    sum += x;
    squares += d * d;
    upper += d > 0.0;
    inner += std::fabs(d) < 0.5 * half;
    min = std::min(min, x);
    max = std::max(max, x);
  }
  // Mean: U(lo, hi) has standard deviation width / sqrt(12).
  ExpectMean(model, quantity + " mean", sum / n, mid, width / std::sqrt(12.0), n);
  // Variance about the known midpoint: (X - mid)^2 has mean half^2 / 3 and variance
  // E(X - mid)^4 - (half^2 / 3)^2 = half^4 / 5 - half^4 / 9 = 4 half^4 / 45.
  ExpectMean(model, quantity + " variance", squares / n, half * half / 3.0,
             half * half * std::sqrt(4.0 / 45.0), n);
  // Shape: both halves are hit equally, and the inner half of the range holds half of the draws
  // (a peaked law such as a triangle or a normal holds more). Indicators of probability 1/2 have
  // standard deviation 1/2.
  ExpectMean(model, quantity + " fraction above the midpoint", static_cast<double>(upper) / n, 0.5,
             0.5, n);
  ExpectMean(model, quantity + " fraction in the inner half of the range",
             static_cast<double>(inner) / n, 0.5, 0.5, n);
  // Range: never outside [lo, hi] (up to the rounding of the measurement), and both ends are
  // approached: no draw within 15 width / n of an end has probability (1 - 15 / n)^n < e^-15.
  const double rounding = 1e-9 * width + 1e-12;
  EXPECT_GE(min, lo - rounding) << model << ": " << quantity << " minimum " << min
                                << " is below rcssserver's bound " << lo;
  EXPECT_LE(max, hi + rounding) << model << ": " << quantity << " maximum " << max
                                << " is above rcssserver's bound " << hi;
  EXPECT_LT(min, lo + 15.0 * width / n)
      << model << ": " << quantity << " never comes near rcssserver's lower bound " << lo
      << " (minimum " << min << ")";
  EXPECT_GT(max, hi - 15.0 * width / n)
      << model << ": " << quantity << " never comes near rcssserver's upper bound " << hi
      << " (maximum " << max << ")";
}

// `noise` are draws of rcssserver's noise vector PVector::fromPolar(drand(0, a), drand(-pi, pi))
// (MPObject::noise in object.cpp; the kick and tackle noise of Player::kick and Player::tackle in
// player.cpp): a radius uniform on [0, a] in a uniform direction, independent of each other.
inline void ExpectPolarNoise(const std::string& model, const std::vector<Vec2>& noise, double a) {
  ASSERT_GT(a, 0.0) << model;
  std::vector<double> radius, direction;
  double sx = 0.0, sy = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (const Vec2& v : noise) {
    radius.push_back(std::hypot(v.x, v.y));
    direction.push_back(std::atan2(v.y, v.x));
    sx += v.x;
    sy += v.y;
    sxx += v.x * v.x;
    syy += v.y * v.y;
    sxy += v.x * v.y;
  }
  const int n = static_cast<int>(noise.size());
  ExpectUniform(model, "noise radius", radius, 0.0, a);
  ExpectUniform(model, "noise direction (rad)", direction, -kPi, kPi);
  // Per axis, with R ~ U(0, a) and a uniform direction th: the mean is 0 with standard deviation
  // sqrt(E R^2 E cos^2 th) = sqrt(a^2/3 * 1/2) = a / sqrt(6); the mean square is a^2 / 6 with
  // standard deviation sqrt(E R^4 E cos^4 th - a^4/36) = sqrt(3 a^4/40 - a^4/36) = a^2
  // sqrt(17/360); the covariance of the axes is 0 with standard deviation sqrt(E R^4 E cos^2 sin^2)
  // = a^2/sqrt(40).
  const double a2 = a * a;
  ExpectMean(model, "mean noise x", sx / n, 0.0, a / std::sqrt(6.0), n);
  ExpectMean(model, "mean noise y", sy / n, 0.0, a / std::sqrt(6.0), n);
  ExpectMean(model, "variance of noise x", sxx / n, a2 / 6.0, a2 * std::sqrt(17.0 / 360.0), n);
  ExpectMean(model, "variance of noise y", syy / n, a2 / 6.0, a2 * std::sqrt(17.0 / 360.0), n);
  ExpectMean(model, "covariance of noise x and y", sxy / n, 0.0, a2 / std::sqrt(40.0), n);
}

// ---- rcssserver 19.0.0's formulas, written out -----------------------------------------------

// normalize_angle (utility.h): into [-pi, pi].
inline double WrapRad(double a) {
  return std::remainder(a, 2.0 * kPi);
}

inline Vec2 FromPolar(double r, double th) {
  return {r * std::cos(th), r * std::sin(th)};
}

inline Vec2 RotateBy(Vec2 v, double th) {
  return {v.x * std::cos(th) - v.y * std::sin(th), v.x * std::sin(th) + v.y * std::cos(th)};
}

// Player::kick (player.cpp) for a type-0 player: the noiseless acceleration and the kick noise's
// maximum radius max_rand (negative for a negative power).
struct RcssKick {
  Vec2 accel;
  double max_rand;
};
inline RcssKick KickFormula(const ServerParams& sp, double body_deg, Vec2 ball_rel, Vec2 ball_vel,
                            double power, double dir_deg) {
  const double body = Deg2Rad(body_deg);
  const double dir_diff = std::fabs(WrapRad(std::atan2(ball_rel.y, ball_rel.x) - body));
  const double dist_ball = std::hypot(ball_rel.x, ball_rel.y) - sp.player_size - sp.ball_size;
  const double eff_power = power * sp.kick_power_rate *
                           (1.0 - 0.25 * dir_diff / kPi - 0.25 * dist_ball / sp.kickable_margin);
  const double pos_rate = 0.5 + 0.25 * (dir_diff / kPi + dist_ball / sp.kickable_margin);
  const double speed_rate =
      0.5 + 0.5 * std::hypot(ball_vel.x, ball_vel.y) / (sp.ball_speed_max * sp.ball_decay);
  const double max_rand = sp.kick_rand * (power / sp.maxpower) * (pos_rate + speed_rate);
  return {FromPolar(eff_power, Deg2Rad(dir_deg) + body), max_rand};
}

// Player::tackle, protocol >= 12 (player.cpp), for the ball at `ball_in_body` in the tackler's body
// frame (x forward, ahead of the player): failure probability, acceleration, noise radius.
struct RcssTackle {
  double fail;
  Vec2 accel;
  double max_rand;
};
inline RcssTackle TackleFormula(const ServerParams& sp, double body_deg, Vec2 ball_in_body,
                                Vec2 ball_vel, double dir_deg) {
  const double fail = std::pow(std::fabs(ball_in_body.x) / sp.tackle_dist, sp.tackle_exponent) +
                      std::pow(std::fabs(ball_in_body.y) / sp.tackle_width, sp.tackle_exponent);
  const double angle = Deg2Rad(dir_deg);
  double eff_power = (sp.max_back_tackle_power + (sp.max_tackle_power - sp.max_back_tackle_power) *
                                                     (1.0 - std::fabs(angle) / kPi)) *
                     sp.tackle_power_rate;
  eff_power *= 1.0 - 0.5 * std::fabs(std::atan2(ball_in_body.y, ball_in_body.x)) / kPi;
  const double pos_rate = 0.5 + 0.5 * (1.0 - fail);
  const double speed_rate =
      0.5 + 0.5 * std::hypot(ball_vel.x, ball_vel.y) / (sp.ball_speed_max * sp.ball_decay);
  // power_rate is 1 in the protocol >= 12 model.
  const double max_rand = sp.kick_rand * sp.tackle_rand_factor * (pos_rate + speed_rate);
  return {fail, FromPolar(eff_power, angle + Deg2Rad(body_deg)), max_rand};
}

// Leg::calcDashAccel (leg.cpp) for a rested type-0 player (effort 1, stamina not limiting, so the
// leg's power is its commanded power), power >= 0, y >= 0 (no slowness on top).
inline Vec2 LegDashAccel(const ServerParams& sp, double body_deg, double power, double dir_deg) {
  const double a = std::fabs(dir_deg);
  double dir_rate = a > 90.0 ? sp.back_dash_rate - (sp.back_dash_rate - sp.side_dash_rate) *
                                                       (1.0 - (a - 90.0) / 90.0)
                             : sp.side_dash_rate + (1.0 - sp.side_dash_rate) * (1.0 - a / 90.0);
  dir_rate = std::clamp(dir_rate, 0.0, 1.0);
  return FromPolar(std::fabs(1.0 * power * dir_rate * sp.dash_power_rate),
                   Deg2Rad(body_deg) + Deg2Rad(dir_deg));
}

// Player::applyDashEffect (player.cpp): the body rotation before noise, in radians, of a dash
// whose legs push `left` and `right`.
inline double DashOmega(const ServerParams& sp, double body_deg, Vec2 left, Vec2 right) {
  const Vec2 body_unit = FromPolar(1.0, Deg2Rad(body_deg));
  return (body_unit.Dot(left) - body_unit.Dot(right)) / (2.0 * sp.player_size);
}

// MPObject::_inc (object.cpp) before the noise: the acceleration clamped to max_accel, added, the
// speed clamped to max_speed.
inline Vec2 VelocityBeforeNoise(Vec2 vel, Vec2 accel, double max_accel, double max_speed) {
  if (accel.x != 0.0 || accel.y != 0.0) {
    const double a = std::hypot(accel.x, accel.y);
    if (a > max_accel) accel = accel * (max_accel / a);
    vel = vel + accel;
    const double s = std::hypot(vel.x, vel.y);
    if (s > max_speed) vel = vel * (max_speed / s);
  }
  return vel;
}

// ---- sampling ----------------------------------------------------------------------------------

// rcssserver's defaults (every noise on) with the referees off, as the other World tests run.
inline ServerParams Noisy() {
  ServerParams p;
  p.coach = true;
  return p;
}

constexpr Vec2 kPlayerPos{-20.0, 10.0};
constexpr Vec2 kBallAway{20.0, -20.0};
constexpr Vec2 kBallStart{0.0, -10.0};

// One left player in play_on; the ball out of the way.
struct Bench {
  Bench(const ServerParams& params, uint64_t seed) : world(params, seed) {
    player = *world.AddPlayer(Side::kLeft, false);
    world.ChangePlayMode(PlayMode::kPlayOn);
    world.PlacePlayer(player, kPlayerPos);
    world.PlaceBall(kBallAway);
  }
  World world;
  PlayerId player;
};

struct KickCase {
  std::string label;
  ServerParams params;
  double body_deg;
  Vec2 ball_rel;  // ball - player, global frame
  Vec2 ball_vel;
  double power;
  double dir_deg;
};

inline std::string KickModel(const KickCase& c) {
  return "kick noise [" + c.label + "]";
}

// The ball acceleration of each kick minus rcssserver's noiseless acceleration.
inline std::vector<Vec2> KickNoise(const KickCase& c, uint64_t seed, int n) {
  Bench b(c.params, seed);
  const Vec2 noiseless =
      KickFormula(c.params, c.body_deg, c.ball_rel, c.ball_vel, c.power, c.dir_deg).accel;
  std::vector<Vec2> noise;
  for (int i = 0; i < n; ++i) {
    b.world.PlacePlayer(b.player, kPlayerPos);
    b.world.SetBodyAngle(b.player, c.body_deg);
    b.world.MoveBall(kPlayerPos + c.ball_rel, c.ball_vel);
    const int kicks = b.world.player(b.player).counts.kick;
    b.world.Kick(b.player, c.power, c.dir_deg);
    if (b.world.player(b.player).counts.kick != kicks + 1) {
      ADD_FAILURE() << KickModel(c) << ": the kick was refused";
      break;
    }
    noise.push_back(b.world.ball().accel - noiseless);
    b.world.Step();
  }
  return noise;
}

inline void ExpectKickNoise(const KickCase& c, uint64_t seed) {
  const double max_rand =
      KickFormula(c.params, c.body_deg, c.ball_rel, c.ball_vel, c.power, c.dir_deg).max_rand;
  ExpectPolarNoise(KickModel(c), KickNoise(c, seed, kSamples), std::fabs(max_rand));
}

inline KickCase BallAheadFullPower() {
  return {"power 100, ball 0.5 m ahead at rest", Noisy(), 0.0, {0.5, 0.0}, {}, 100.0, 0.0};
}

// Samples of the multiplicative noise (1 + drand(-player_rand, player_rand)) * nominal: uniform on
// nominal * [1 - player_rand, 1 + player_rand].
inline void ExpectScaledUniform(const std::string& model, const std::string& quantity,
                                const std::vector<double>& xs, double nominal, double rand) {
  const double lo = nominal * (1.0 - rand), hi = nominal * (1.0 + rand);
  ExpectUniform(model, quantity, xs, std::min(lo, hi), std::max(lo, hi));
}

}  // namespace mimic::sim::noise_test
