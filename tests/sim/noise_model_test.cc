// The World's noise models against rcssserver 19.0.0's formulas (SPEC.md sections 4-6).
//
// Each test draws many samples of one noise source from a seeded World and compares their moments
// (mean, variance), their range and the shape of their distribution with what rcssserver's
// formulas give. The formulas are written out below from rcssserver's source (the function is named
// at each one), not taken from sim/physics.h, so that a change to the simulator cannot move the
// expectation along with it.
//
// Tolerances: every checked moment is the mean of n independent draws of a quantity whose standard
// deviation sd follows from the distribution rcssserver specifies (derived at each check). It may
// stray from its expectation by kZ = 5 standard errors, kZ * sd / sqrt(n): for any seed a check
// fails by chance with probability below 1e-6, so the fixed seeds are not tuned to pass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sim/world.h"

namespace mimic::sim {
namespace {

constexpr double kZ = 5.0;
constexpr int kSamples = 20000;

// ---- checks ----------------------------------------------------------------------------------

// `observed` is the mean of `n` independent draws of a quantity with mean `expected` and standard
// deviation `sd`; it may differ from `expected` by kZ standard errors.
void ExpectMean(const std::string& model, const std::string& moment, double observed,
                double expected, double sd, int n) {
  const double tolerance = kZ * sd / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(observed, expected, tolerance)
      << model << ": " << moment << " is " << observed << ", rcssserver's formula gives "
      << expected << " +- " << tolerance << " (5 standard errors of " << n << " samples)";
}

// `xs` are draws of rcssserver's drand(lo, hi), uniform on [lo, hi] (random.h).
void ExpectUniform(const std::string& model, const std::string& quantity,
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
void ExpectPolarNoise(const std::string& model, const std::vector<Vec2>& noise, double a) {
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
double WrapRad(double a) {
  return std::remainder(a, 2.0 * kPi);
}

Vec2 FromPolar(double r, double th) {
  return {r * std::cos(th), r * std::sin(th)};
}

Vec2 RotateBy(Vec2 v, double th) {
  return {v.x * std::cos(th) - v.y * std::sin(th), v.x * std::sin(th) + v.y * std::cos(th)};
}

// Player::kick (player.cpp) for a type-0 player: the noiseless acceleration and the kick noise's
// maximum radius max_rand (negative for a negative power).
struct RcssKick {
  Vec2 accel;
  double max_rand;
};
RcssKick KickFormula(const ServerParams& sp, double body_deg, Vec2 ball_rel, Vec2 ball_vel,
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
RcssTackle TackleFormula(const ServerParams& sp, double body_deg, Vec2 ball_in_body, Vec2 ball_vel,
                         double dir_deg) {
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
Vec2 LegDashAccel(const ServerParams& sp, double body_deg, double power, double dir_deg) {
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
double DashOmega(const ServerParams& sp, double body_deg, Vec2 left, Vec2 right) {
  const Vec2 body_unit = FromPolar(1.0, Deg2Rad(body_deg));
  return (body_unit.Dot(left) - body_unit.Dot(right)) / (2.0 * sp.player_size);
}

// MPObject::_inc (object.cpp) before the noise: the acceleration clamped to max_accel, added, the
// speed clamped to max_speed.
Vec2 VelocityBeforeNoise(Vec2 vel, Vec2 accel, double max_accel, double max_speed) {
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
ServerParams Noisy() {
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

std::string KickModel(const KickCase& c) {
  return "kick noise [" + c.label + "]";
}

// The ball acceleration of each kick minus rcssserver's noiseless acceleration.
std::vector<Vec2> KickNoise(const KickCase& c, uint64_t seed, int n) {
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

void ExpectKickNoise(const KickCase& c, uint64_t seed) {
  const double max_rand =
      KickFormula(c.params, c.body_deg, c.ball_rel, c.ball_vel, c.power, c.dir_deg).max_rand;
  ExpectPolarNoise(KickModel(c), KickNoise(c, seed, kSamples), std::fabs(max_rand));
}

KickCase BallAheadFullPower() {
  return {"power 100, ball 0.5 m ahead at rest", Noisy(), 0.0, {0.5, 0.0}, {}, 100.0, 0.0};
}

// Samples of the multiplicative noise (1 + drand(-player_rand, player_rand)) * nominal: uniform on
// nominal * [1 - player_rand, 1 + player_rand].
void ExpectScaledUniform(const std::string& model, const std::string& quantity,
                         const std::vector<double>& xs, double nominal, double rand) {
  const double lo = nominal * (1.0 - rand), hi = nominal * (1.0 + rand);
  ExpectUniform(model, quantity, xs, std::min(lo, hi), std::max(lo, hi));
}

// ---- kick ------------------------------------------------------------------------------------

TEST(NoiseModel, KickNoiseScalesWithPower) {
  ExpectKickNoise(BallAheadFullPower(), 101);
  ExpectKickNoise(
      {"power 40, dir 30, ball 0.5 m ahead at rest", Noisy(), 0.0, {0.5, 0.0}, {}, 40.0, 30.0},
      102);
}

TEST(NoiseModel, KickNoiseScalesWithDirectionDifferenceAndDistance) {
  // Facing +y with the ball behind the player: dir_diff 141 degrees, dist_ball 0.255.
  ExpectKickNoise({"power 100, dir -60, ball 0.64 m away at 141 degrees from the body",
                   Noisy(),
                   90.0,
                   {0.4, -0.5},
                   {},
                   100.0,
                   -60.0},
                  103);
  ExpectKickNoise(
      {"power 70, dir 0, ball 1.0 m away beside the body", Noisy(), 0.0, {0.0, 1.0}, {}, 70.0, 0.0},
      104);
}

TEST(NoiseModel, KickNoiseScalesWithBallSpeed) {
  ExpectKickNoise({"power 100, ball 0.58 m away 31 degrees off the body, rolling at 1.5",
                   Noisy(),
                   0.0,
                   {0.5, 0.3},
                   {1.2, 0.9},
                   100.0,
                   0.0},
                  105);
}

TEST(NoiseModel, KickNoiseScalesWithKickRand) {
  ServerParams p = Noisy();
  p.kick_rand = 0.3;
  ExpectKickNoise({"kick_rand 0.3, power 80, dir 45", p, -45.0, {0.3, -0.6}, {}, 80.0, 45.0}, 106);
}

// rcssserver's drand(0, max_rand) swaps its bounds when max_rand < 0 (random.h), so a negative
// power kick gets a radius uniform on [max_rand, 0], in a uniform direction: the same law as for
// |max_rand| (mimic's Rng::Uniform swaps as drand does; it used to return the midpoint).
TEST(NoiseModel, KickNoiseOfANegativePower) {
  ExpectKickNoise(
      {"power -100, ball 0.5 m ahead at rest", Noisy(), 0.0, {0.5, 0.0}, {}, -100.0, 0.0}, 107);
}

// Through the step: the kicked ball moves by the noisy kick acceleration plus the ball's movement
// noise, whose radius ball_rand * |v| follows the kicked speed (MPObject::_inc).
TEST(NoiseModel, KickedBallCarriesKickNoiseAndBallNoise) {
  const KickCase c = BallAheadFullPower();
  const RcssKick kick =
      KickFormula(c.params, c.body_deg, c.ball_rel, c.ball_vel, c.power, c.dir_deg);
  const double m = kick.max_rand;
  const double br = c.params.ball_rand;
  // |accel| <= 2.589 + 0.104 < ball_accel_max, so no clamp applies.
  ASSERT_LT(std::hypot(kick.accel.x, kick.accel.y) + m, c.params.ball_accel_max);
  Bench b(c.params, 108);
  std::vector<Vec2> dev;
  for (int i = 0; i < kSamples; ++i) {
    b.world.PlacePlayer(b.player, kPlayerPos);
    b.world.SetBodyAngle(b.player, c.body_deg);
    b.world.PlaceBall(kPlayerPos + c.ball_rel);
    b.world.Kick(b.player, c.power, c.dir_deg);
    b.world.Step();
    dev.push_back(b.world.ball().pos - (kPlayerPos + c.ball_rel) - kick.accel);
  }
  const int n = kSamples;
  // The deviation is kick noise k plus ball noise q, q of radius U(0, br |a + k|) in an independent
  // uniform direction. Per axis: mean 0, variance m^2/6 + br^2 (|a|^2 + m^2/3) / 6.
  const double a2 = kick.accel.SquaredLength();
  const double axis_var = m * m / 6.0 + br * br * (a2 + m * m / 3.0) / 6.0;
  double sx = 0.0, sy = 0.0, ss = 0.0, max_dev = 0.0;
  for (const Vec2& d : dev) {
    sx += d.x;
    sy += d.y;
    ss += d.SquaredLength();
    max_dev = std::max(max_dev, std::hypot(d.x, d.y));
  }
  const std::string model = "kicked ball displacement [" + c.label + "]";
  ExpectMean(model, "mean x deviation from the noiseless kick", sx / n, 0.0, std::sqrt(axis_var),
             n);
  ExpectMean(model, "mean y deviation from the noiseless kick", sy / n, 0.0, std::sqrt(axis_var),
             n);
  // |dev| <= M = m + br (|a| + m); |dev|^2 lies in [0, M^2], so its standard deviation is at most
  // M^2 / 2 (Popoviciu's bound), which is the (conservative) sd used here.
  const double bound = m + br * (std::sqrt(a2) + m);
  // Without the ball noise the mean square would be m^2/3; this check can tell the two apart.
  ASSERT_GT(2.0 * axis_var - m * m / 3.0, kZ * bound * bound / 2.0 / std::sqrt(n));
  ExpectMean(model, "mean squared deviation", ss / n, 2.0 * axis_var, bound * bound / 2.0, n);
  EXPECT_LE(max_dev, bound + 1e-12) << model << ": deviation beyond kick noise plus ball noise";
}

// ---- tackle ----------------------------------------------------------------------------------

struct TackleCase {
  std::string label;
  double body_deg;
  Vec2 ball_in_body;
  Vec2 ball_vel;
  double dir_deg;
};

void ExpectTackleNoise(const TackleCase& c, uint64_t seed) {
  const ServerParams sp = Noisy();
  const RcssTackle t = TackleFormula(sp, c.body_deg, c.ball_in_body, c.ball_vel, c.dir_deg);
  const std::string model = "tackle noise [" + c.label + "]";
  std::vector<Vec2> noise;
  // A fresh world per tackle: a tackle locks the player for tackle_cycles.
  for (int i = 0; i < kSamples; ++i) {
    Bench b(sp, seed + static_cast<uint64_t>(i));
    b.world.SetBodyAngle(b.player, c.body_deg);
    b.world.MoveBall(kPlayerPos + RotateBy(c.ball_in_body, Deg2Rad(c.body_deg)), c.ball_vel);
    b.world.Tackle(b.player, c.dir_deg, false);
    const Vec2 accel = b.world.ball().accel;
    if (accel.x != 0.0 || accel.y != 0.0) noise.push_back(accel - t.accel);
  }
  // Success is Bernoulli(1 - fail) (std::bernoulli_distribution in Player::tackle).
  ExpectMean(model, "success rate", static_cast<double>(noise.size()) / kSamples, 1.0 - t.fail,
             std::sqrt(t.fail * (1.0 - t.fail)), kSamples);
  ExpectPolarNoise(model, noise, t.max_rand);
}

TEST(NoiseModel, TackleNoise) {
  ExpectTackleNoise({"ball (0.9, 0.5) in the body frame, dir 40", -30.0, {0.9, 0.5}, {}, 40.0},
                    1000);
  ExpectTackleNoise(
      {"ball (1.4, -0.3) rolling at 1.41, dir -90", 120.0, {1.4, -0.3}, {1.0, -1.0}, -90.0},
      500000);
}

// ---- turn ------------------------------------------------------------------------------------

struct TurnCase {
  std::string label;
  ServerParams params;
  double body_deg;
  double speed;
  double moment_deg;
};

// Player::turn (player.cpp): the body turns by (1 + drand(-player_rand, player_rand)) * moment /
// (1 + inertia_moment * |v|), the moment clamped to [minmoment, maxmoment].
void ExpectTurnNoise(const TurnCase& c, uint64_t seed) {
  const ServerParams& sp = c.params;
  const double nominal =
      std::clamp(c.moment_deg, sp.minmoment, sp.maxmoment) / (1.0 + sp.inertia_moment * c.speed);
  Bench b(sp, seed);
  std::vector<double> turned;
  for (int i = 0; i < kSamples; ++i) {
    b.world.MovePlayer(Side::kLeft, 1, kPlayerPos, c.body_deg, Vec2(0.6 * c.speed, 0.8 * c.speed));
    b.world.Turn(b.player, c.moment_deg);
    b.world.Step();
    turned.push_back(
        Rad2Deg(WrapRad(b.world.player(b.player).body_committed - Deg2Rad(c.body_deg))));
  }
  ExpectScaledUniform("turn noise [" + c.label + "]", "actual turn (deg)", turned, nominal,
                      sp.player_rand);
}

TEST(NoiseModel, TurnNoiseAtRest) {
  ExpectTurnNoise({"moment 90 at rest", Noisy(), 10.0, 0.0, 90.0}, 201);
}

TEST(NoiseModel, TurnNoiseWhileMoving) {
  ExpectTurnNoise({"moment -150 at speed 0.3", Noisy(), -30.0, 0.3, -150.0}, 202);
  // The moment is clamped to 180 first; the body crosses +-180.
  ExpectTurnNoise({"moment 250 at speed 0.5", Noisy(), 170.0, 0.5, 250.0}, 203);
}

TEST(NoiseModel, TurnNoiseScalesWithPlayerRand) {
  ServerParams p = Noisy();
  p.player_rand = 0.3;
  ExpectTurnNoise({"player_rand 0.3, moment 60 at rest", p, 0.0, 0.0, 60.0}, 204);
}

// ---- dash ------------------------------------------------------------------------------------

struct DashTurnCase {
  std::string label;
  ServerParams params;
  double body_deg;
  World::LegDash left, right;
};

// Player::applyDashEffect (player.cpp): a dash with the left leg turns the body by
// (1 + drand(-player_rand, player_rand)) * omega.
void ExpectDashRotationNoise(const DashTurnCase& c, uint64_t seed) {
  const ServerParams& sp = c.params;
  const double omega =
      DashOmega(sp, c.body_deg, LegDashAccel(sp, c.body_deg, c.left.power, c.left.dir_deg),
                LegDashAccel(sp, c.body_deg, c.right.power, c.right.dir_deg));
  Bench b(sp, seed);
  std::vector<double> turned;
  for (int i = 0; i < kSamples; ++i) {
    b.world.RecoverAll();
    b.world.PlacePlayer(b.player, kPlayerPos);
    b.world.SetBodyAngle(b.player, c.body_deg);
    b.world.DashLegs(b.player, c.left, c.right);
    b.world.Step();
    turned.push_back(WrapRad(b.world.player(b.player).body_committed - Deg2Rad(c.body_deg)));
  }
  ExpectScaledUniform("dash rotation noise [" + c.label + "]", "body rotation (rad)", turned, omega,
                      sp.player_rand);
}

TEST(NoiseModel, DashRotationNoise) {
  ExpectDashRotationNoise({"left (100, 0), right (50, 0)", Noisy(), 20.0, {100, 0}, {50, 0}}, 301);
  ServerParams p = Noisy();
  p.player_rand = 0.25;
  ExpectDashRotationNoise(
      {"player_rand 0.25, left (80, 30), right (20, -30)", p, -100.0, {80, 30}, {20, -30}}, 302);
}

// ---- player movement -------------------------------------------------------------------------

struct PlayerMoveCase {
  std::string label;
  ServerParams params;
  double body_deg;
  Vec2 vel;                          // set by the trainer before the cycle
  std::optional<double> dash_power;  // (dash P 0) in the cycle
};

struct PlayerMoveSamples {
  Vec2 vel_before_noise;
  std::vector<Vec2> noise;
  int faster_than_before = 0;  // samples whose speed exceeds |vel_before_noise| (by 1e-9)
};

// MPObject::_inc (object.cpp) for a player: after the clamps, v += noise of radius player_rand |v|;
// then pos += v and v *= player_decay.
PlayerMoveSamples SamplePlayerMovement(const PlayerMoveCase& c, uint64_t seed) {
  const ServerParams& sp = c.params;
  Vec2 accel;
  if (c.dash_power) {
    // Both legs push the same, so the dash pushes one leg's acceleration (Player::applyDashEffect).
    accel = LegDashAccel(sp, c.body_deg, *c.dash_power, 0.0);
  }
  PlayerMoveSamples out;
  out.vel_before_noise =
      VelocityBeforeNoise(c.vel, accel, sp.player_accel_max, sp.player_speed_max);
  const double speed_before = std::hypot(out.vel_before_noise.x, out.vel_before_noise.y);
  const std::string model = "player movement noise [" + c.label + "]";
  Bench b(sp, seed);
  double worst_decay_error = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    b.world.RecoverAll();
    b.world.MovePlayer(Side::kLeft, 1, kPlayerPos, c.body_deg, c.vel);
    if (c.dash_power) b.world.Dash(b.player, *c.dash_power, 0.0);
    b.world.Step();
    const Player& p = b.world.player(b.player);
    const Vec2 moved = p.pos - kPlayerPos;
    out.noise.push_back(moved - out.vel_before_noise);
    // 1e-9: more than the rounding of a clamped speed; R < 1e-9 has probability 1e-9 / a.
    out.faster_than_before += std::hypot(moved.x, moved.y) > speed_before + 1e-9;
    worst_decay_error = std::max(worst_decay_error, (p.vel - moved * sp.player_decay).Length());
  }
  // The noise is added before the move, so the decayed velocity carries it too.
  EXPECT_LT(worst_decay_error, 1e-12) << model << ": velocity is not player_decay * displacement";
  return out;
}

void ExpectPlayerMovementNoise(const PlayerMoveCase& c, uint64_t seed) {
  const PlayerMoveSamples s = SamplePlayerMovement(c, seed);
  ExpectPolarNoise("player movement noise [" + c.label + "]", s.noise,
                   c.params.player_rand * s.vel_before_noise.Length());
}

TEST(NoiseModel, PlayerMovementNoiseWhileCoasting) {
  ExpectPlayerMovementNoise({"coasting at (0.5, -0.3)", Noisy(), 0.0, {0.5, -0.3}, std::nullopt},
                            401);
  ServerParams p = Noisy();
  p.player_rand = 0.3;
  ExpectPlayerMovementNoise(
      {"player_rand 0.3, coasting at (-0.2, 0.4)", p, 0.0, {-0.2, 0.4}, std::nullopt}, 402);
}

TEST(NoiseModel, PlayerMovementNoiseAfterDash) {
  ExpectPlayerMovementNoise({"dash 100 from rest, body 30", Noisy(), 30.0, {}, 100.0}, 403);
  ExpectPlayerMovementNoise({"dash 50 at speed 0.3, body -120",
                             Noisy(),
                             -120.0,
                             {0.3 * std::cos(Deg2Rad(-120.0)), 0.3 * std::sin(Deg2Rad(-120.0))},
                             50.0},
                            404);
}

// The noise comes after the speed clamp, so its radius is player_rand * player_speed_max and the
// speed may exceed the maximum (Q1).
TEST(NoiseModel, PlayerMovementNoiseAfterTheSpeedClamp) {
  const PlayerMoveCase c{"dash 100 at speed 1.0: clamped to 1.05", Noisy(), 0.0, {1.0, 0.0}, 100.0};
  const PlayerMoveSamples s = SamplePlayerMovement(c, 405);
  const std::string model = "player movement noise [" + c.label + "]";
  const double speed = c.params.player_speed_max;
  ASSERT_NEAR(s.vel_before_noise.Length(), speed, 1e-12);
  const double a = c.params.player_rand * speed;
  ExpectPolarNoise(model, s.noise, a);
  // |s e + n| > s exactly when cos th > -R / (2 s), which for a uniform direction has probability
  // 1/2 + arcsin(R / (2 s)) / pi. Averaged over R ~ U(0, a), with u = a / (2 s):
  // 1/2 + (u asin u + sqrt(1 - u^2) - 1) / (u pi). An indicator has sd sqrt(p (1 - p)).
  const double u = a / (2.0 * speed);
  const double p_faster = 0.5 + (u * std::asin(u) + std::sqrt(1.0 - u * u) - 1.0) / (u * kPi);
  ExpectMean(model, "fraction faster than player_speed_max",
             static_cast<double>(s.faster_than_before) / kSamples, p_faster,
             std::sqrt(p_faster * (1.0 - p_faster)), kSamples);
}

// ---- ball movement ---------------------------------------------------------------------------

struct BallMoveCase {
  std::string label;
  ServerParams params;
  Vec2 vel;
};

// MPObject::_inc (object.cpp) for the ball: v += noise of radius ball_rand |v|; pos += v;
// v *= ball_decay. Without an acceleration no clamp applies, even above ball_speed_max.
void ExpectBallMovementNoise(const BallMoveCase& c, uint64_t seed) {
  const ServerParams& sp = c.params;
  const std::string model = "ball movement noise [" + c.label + "]";
  Bench b(sp, seed);
  std::vector<Vec2> noise;
  double worst_decay_error = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    b.world.MoveBall(kBallStart, c.vel);
    b.world.Step();
    const Vec2 moved = b.world.ball().pos - kBallStart;
    noise.push_back(moved - c.vel);
    worst_decay_error =
        std::max(worst_decay_error, (b.world.ball().vel - moved * sp.ball_decay).Length());
  }
  EXPECT_LT(worst_decay_error, 1e-12) << model << ": velocity is not ball_decay * displacement";
  ExpectPolarNoise(model, noise, sp.ball_rand * std::hypot(c.vel.x, c.vel.y));
}

TEST(NoiseModel, BallMovementNoise) {
  ExpectBallMovementNoise({"rolling at (1.2, -0.9)", Noisy(), {1.2, -0.9}}, 501);
  ExpectBallMovementNoise({"rolling at 5, above ball_speed_max", Noisy(), {5.0, 0.0}}, 502);
  ServerParams p = Noisy();
  p.ball_rand = 0.15;
  ExpectBallMovementNoise({"ball_rand 0.15, rolling at (0, 2)", p, {0.0, 2.0}}, 503);
}

// The movement noise is proportional to the speed: nothing at rest moves, and equal legs do not
// turn the body however noisy the dash.
TEST(NoiseModel, NoMovementNoiseAtRest) {
  Bench b(Noisy(), 601);
  b.world.PlaceBall(kBallStart);
  b.world.SetBodyAngle(b.player, 45.0);
  for (int i = 0; i < 1000; ++i) {
    b.world.Step();
    ASSERT_EQ(b.world.ball().pos, kBallStart) << "ball movement noise at rest, cycle " << i;
    ASSERT_EQ(b.world.player(b.player).pos, kPlayerPos)
        << "player movement noise at rest, cycle " << i;
  }
  for (int i = 0; i < 1000; ++i) {
    b.world.RecoverAll();
    b.world.PlacePlayer(b.player, kPlayerPos);
    b.world.SetBodyAngle(b.player, 45.0);
    b.world.Dash(b.player, 100.0, 30.0);
    b.world.Step();
    ASSERT_NEAR(b.world.player(b.player).body_committed, Deg2Rad(45.0), 1e-12)
        << "dash rotation noise with equal legs, dash " << i;
  }
}

// ---- move ------------------------------------------------------------------------------------

// rcssserver's Player::move has no noise: the player lands exactly on (x, y) (its own frame). The
// one random choice is the collision pass that follows: Stadium::calcBallCollisionPos puts a player
// who lands on the ball (outside play_on) at ball_size + player_size + EPS from it, in the
// direction drand(-pi, pi); the ball stays.
TEST(NoiseModel, MoveOntoTheBallSeparatesInAUniformDirection) {
  const ServerParams sp = Noisy();
  World w(sp, 701);  // before_kick_off: players may move
  const PlayerId id = *w.AddPlayer(Side::kLeft, false);
  const Vec2 spot{-10.0, 5.0};
  const std::string model = "move onto the ball";
  std::vector<double> direction;
  double worst_distance_error = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    w.PlaceBall(spot);
    ASSERT_EQ(w.Move(id, spot.x, spot.y), CommandReply::kOk);
    ASSERT_EQ(w.ball().pos, spot) << model << ": the ball moved";
    const Vec2 off = w.player(id).pos - spot;
    direction.push_back(std::atan2(off.y, off.x));
    worst_distance_error = std::max(
        worst_distance_error, std::fabs(off.Length() - (sp.ball_size + sp.player_size + kEps)));
    w.Step();
  }
  EXPECT_LT(worst_distance_error, 1e-9) << model << ": separation distance";
  ExpectUniform(model, "separation direction (rad)", direction, -kPi, kPi);

  // Away from everything, a move is exact and the step (before_kick_off) leaves it there.
  w.PlaceBall(kBallAway);
  ASSERT_EQ(w.Move(id, -7.25, 3.5), CommandReply::kOk);
  EXPECT_EQ(w.player(id).pos, Vec2(-7.25, 3.5));
  w.Step();
  EXPECT_EQ(w.player(id).pos, Vec2(-7.25, 3.5));
}

// Stadium::calcCollisionPos: two players moved onto one spot are set apart about it at
// (2 player_size) / 2 + EPS each, the first in the direction drand(-pi, pi), the other opposite.
TEST(NoiseModel, MoveOntoAPlayerSeparatesInAUniformDirection) {
  const ServerParams sp = Noisy();
  World w(sp, 702);
  const PlayerId a = *w.AddPlayer(Side::kLeft, false);
  const PlayerId b = *w.AddPlayer(Side::kLeft, false);
  w.PlaceBall(kBallAway);
  const Vec2 spot{-10.0, 5.0};
  const std::string model = "move onto a player";
  std::vector<double> direction;
  double worst_distance_error = 0.0, worst_symmetry_error = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    w.PlacePlayer(b, {-30.0, 5.0});
    ASSERT_EQ(w.Move(a, spot.x, spot.y), CommandReply::kOk);
    ASSERT_EQ(w.Move(b, spot.x, spot.y), CommandReply::kOk);
    const Vec2 off_a = w.player(a).pos - spot;
    const Vec2 off_b = w.player(b).pos - spot;
    direction.push_back(std::atan2(off_a.y, off_a.x));
    worst_distance_error =
        std::max(worst_distance_error, std::fabs(off_a.Length() - (sp.player_size + kEps)));
    worst_symmetry_error = std::max(worst_symmetry_error, (off_a + off_b).Length());
    w.Step();
  }
  EXPECT_LT(worst_distance_error, 1e-9) << model << ": separation distance";
  EXPECT_LT(worst_symmetry_error, 1e-9) << model << ": the players are not opposite";
  ExpectUniform(model, "separation direction (rad)", direction, -kPi, kPi);
}

// ---- wind ------------------------------------------------------------------------------------

// MPObject::wind (object.cpp) is zero whenever the weather's wind_rand is below EPS, whatever the
// wind_force (Q11).
TEST(NoiseModel, WindIsOffWhileWindRandIsBelowEps) {
  ServerParams p = Noisy();
  p.ball_rand = 0.0;
  p.wind_force = 50.0;
  p.wind_dir = 90.0;
  p.wind_rand = 0.5 * kEps;
  Bench b(p, 801);
  b.world.MoveBall(kBallStart, {2.0, 0.0});
  b.world.Step();
  const Vec2 moved = b.world.ball().pos - kBallStart;
  EXPECT_EQ(moved, Vec2(2.0, 0.0)) << "wind with wind_rand < EPS deflected the ball to (" << moved.x
                                   << ", " << moved.y << ") instead of (2, 0)";
}

// MPObject::wind: each axis gets speed * (wind + drand(-wind_rand, wind_rand)) / (weight *
// wind_weight), wind = polar(wind_force, wind_dir) and wind_weight = ServerParam::WIND_WEIGHT =
// 10000 (serverparam.cpp; not a settable parameter; mimic once divided by the weight only).
TEST(NoiseModel, WindDividesByWeightTimesWindWeight) {
  ServerParams p = Noisy();
  p.ball_rand = 0.0;
  p.wind_force = 20.0;
  p.wind_dir = 90.0;
  p.wind_rand = 0.4;
  const double speed = 2.0;
  const double scale = speed / (p.ball_weight * 10000.0);
  Bench b(p, 802);
  std::vector<double> wx, wy;
  for (int i = 0; i < kSamples; ++i) {
    b.world.MoveBall(kBallStart, {speed, 0.0});
    b.world.Step();
    const Vec2 wind = b.world.ball().pos - kBallStart - Vec2(speed, 0.0);
    wx.push_back(wind.x);
    wy.push_back(wind.y);
  }
  const double push_y = scale * p.wind_force;  // wind_dir 90: all of the force along +y
  ExpectUniform("wind on the ball", "x deflection", wx, -scale * p.wind_rand, scale * p.wind_rand);
  ExpectUniform("wind on the ball", "y deflection", wy, push_y - scale * p.wind_rand,
                push_y + scale * p.wind_rand);
}

// ---- seeds -----------------------------------------------------------------------------------

TEST(NoiseModel, SameSeedSameNoise) {
  const KickCase c = BallAheadFullPower();
  const std::vector<Vec2> first = KickNoise(c, 901, 200);
  EXPECT_EQ(first, KickNoise(c, 901, 200));
  EXPECT_NE(first, KickNoise(c, 902, 200));
}

// With every rate at 0 (HFO's deterministic mode) the formulas above hold exactly: this checks that
// the noiseless parts the noise is measured against are rcssserver's.
TEST(NoiseModel, NoNoiseWhenTheRatesAreZero) {
  ServerParams p = Noisy();
  p.DisableNoise();
  KickCase kick = BallAheadFullPower();
  kick.params = p;
  for (const Vec2& n : KickNoise(kick, 903, 50)) EXPECT_NEAR(n.Length(), 0.0, 1e-12) << "kick";
  kick = {"", p, 90.0, {0.4, -0.5}, {1.2, 0.9}, 100.0, -60.0};
  for (const Vec2& n : KickNoise(kick, 904, 50)) EXPECT_NEAR(n.Length(), 0.0, 1e-12) << "kick";

  Bench b(p, 905);
  b.world.MovePlayer(Side::kLeft, 1, kPlayerPos, 170.0, Vec2(0.3, 0.4));
  b.world.Turn(b.player, 250.0);
  b.world.Step();
  EXPECT_NEAR(WrapRad(b.world.player(b.player).body_committed - Deg2Rad(170.0)),
              Deg2Rad(180.0 / 3.5), 1e-12)
      << "turn";

  b.world.RecoverAll();
  b.world.PlacePlayer(b.player, kPlayerPos);
  b.world.SetBodyAngle(b.player, -100.0);
  b.world.DashLegs(b.player, World::LegDash{80, 30}, World::LegDash{20, -30});
  b.world.Step();
  const Vec2 l = LegDashAccel(p, -100.0, 80, 30), r = LegDashAccel(p, -100.0, 20, -30);
  EXPECT_NEAR(WrapRad(b.world.player(b.player).body_committed - Deg2Rad(-100.0)),
              DashOmega(p, -100.0, l, r), 1e-12)
      << "dash rotation";
  EXPECT_NEAR((b.world.player(b.player).pos - kPlayerPos - (l + r) / 2.0).Length(), 0.0, 1e-12)
      << "dash movement";

  b.world.MovePlayer(Side::kLeft, 1, kPlayerPos, 0.0, Vec2(1.0, 0.0));
  b.world.Dash(b.player, 100.0, 0.0);
  b.world.Step();
  EXPECT_NEAR(b.world.player(b.player).pos.x - kPlayerPos.x, p.player_speed_max, 1e-12)
      << "speed clamp";

  const RcssTackle t = TackleFormula(p, -30.0, {0.9, 0.5}, {}, 40.0);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    Bench tb(p, 906 + seed);
    tb.world.SetBodyAngle(tb.player, -30.0);
    tb.world.PlaceBall(kPlayerPos + RotateBy({0.9, 0.5}, Deg2Rad(-30.0)));
    tb.world.Tackle(tb.player, 40.0, false);
    const Vec2 accel = tb.world.ball().accel;
    if (accel.x != 0.0 || accel.y != 0.0) {
      EXPECT_NEAR((accel - t.accel).Length(), 0.0, 1e-12) << "tackle";
    }
  }
}

}  // namespace
}  // namespace mimic::sim
