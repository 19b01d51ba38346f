// The World's movement noises against rcssserver 19.0.0's formulas (SPEC.md sections 4-6): the
// player's and the ball's movement, move's separation, the wind. Tolerances as at the top of
// noise_model_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tests/sim/noise_model_checks.h"

namespace mimic::sim::noise_test {
namespace {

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

}  // namespace
}  // namespace mimic::sim::noise_test
