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
//
// The movement noises (player, ball, move, wind) are in noise_model_movement_test.cc; the checks
// and formulas both use are in noise_model_checks.h.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/sim/noise_model_checks.h"

namespace mimic::sim::noise_test {
namespace {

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
}  // namespace mimic::sim::noise_test
