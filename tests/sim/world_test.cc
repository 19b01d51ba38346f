// The World against hand-computed values (SPEC.md sections 4-6) and the determinism pin.
#include "sim/world.h"

#include <gtest/gtest.h>

#include "common/core/hash.h"
#include "tests/testing/scenarios.h"

namespace mimic::sim {
namespace {

ServerParams NoNoise() {
  ServerParams p;
  p.DisableNoise();
  return p;
}

// A world in play_on (referees off, as HFO runs) with one left player at `pos` facing `body_deg`.
struct Fixture {
  explicit Fixture(ServerParams p = NoNoise()) : world(p, 1) {
    player = *world.AddPlayer(Side::kLeft, false);
    world.ChangePlayMode(PlayMode::kPlayOn);
    world.MoveBall({20, 20}, {});  // out of the way unless a test places it
  }
  void Place(Vec2 pos, double body_deg) {
    world.MovePlayer(Side::kLeft, 1, pos, body_deg, Vec2{});
  }
  World world;
  PlayerId player;
};

ServerParams NoNoiseNoReferee() {
  ServerParams p = NoNoise();
  p.coach = true;
  return p;
}

TEST(World, ConnectPlacesPlayerOffTheField) {
  World w(ServerParams{}, 1);
  const PlayerId a = *w.AddPlayer(Side::kLeft, false);
  const PlayerId b = *w.AddPlayer(Side::kRight, true);
  EXPECT_EQ(w.player(a).unum, 1);
  EXPECT_DOUBLE_EQ(w.player(a).pos.x, -3.0);
  EXPECT_DOUBLE_EQ(w.player(a).pos.y, -37.0);
  EXPECT_DOUBLE_EQ(w.player(a).body_committed, 0.0);
  EXPECT_DOUBLE_EQ(w.player(b).pos.x, 3.0);
  EXPECT_DOUBLE_EQ(w.player(b).body_committed, 0.0);  // 19.0.0: both sides face +x
  EXPECT_FALSE(w.AddPlayer(Side::kRight, true).ok());  // a second goalie
  EXPECT_EQ(w.play_mode(), PlayMode::kBeforeKickOff);
}

TEST(World, KickFullPowerBallHalfMetreAhead) {
  Fixture f(NoNoiseNoReferee());
  f.Place({-10, 0}, 0);
  f.world.MoveBall({-9.5, 0}, {});
  f.world.Kick(f.player, 100, 0);
  f.world.Step();
  const double moved = f.world.ball().pos.x + 9.5;
  EXPECT_NEAR(moved, 2.589, 1e-3);
  EXPECT_NEAR(f.world.ball().vel.x, moved * 0.94, 1e-9);
  EXPECT_EQ(f.world.player(f.player).counts.kick, 1);
  EXPECT_TRUE(f.world.player(f.player).Kicked());
  f.world.Step();
  EXPECT_FALSE(f.world.player(f.player).Kicked());
}

TEST(World, KickFailsWhenBallNotKickable) {
  Fixture f(NoNoiseNoReferee());
  f.Place({0, 0}, 0);
  f.world.MoveBall({1.1, 0}, {});  // 1.1 > 1.085
  f.world.Kick(f.player, 100, 0);
  f.world.Step();
  EXPECT_DOUBLE_EQ(f.world.ball().pos.x, 1.1);
  EXPECT_EQ(f.world.player(f.player).counts.kick, 0);
}

TEST(World, KicksInOneCycleDoNotStack) {
  Fixture f(NoNoiseNoReferee());
  f.Place({0, 0}, 0);
  f.world.MoveBall({0.5, 0}, {});
  EXPECT_EQ(f.world.Kick(f.player, 100, 0), CommandReply::kOk);
  EXPECT_EQ(f.world.Kick(f.player, 100, 90), CommandReply::kIgnored);  // one main command
  f.world.Step();
  EXPECT_NEAR(f.world.ball().pos.y, 0.0, 1e-12);
}

TEST(World, DashFromRest) {
  Fixture f;
  f.Place({0, 0}, 0);
  f.world.Dash(f.player, 100, 0);
  f.world.Step();
  const Player& p = f.world.player(f.player);
  EXPECT_NEAR(p.pos.x, 0.6, 1e-12);                // accel 100 * 0.006 * effort 1
  EXPECT_NEAR(p.vel.x, 0.6 * 0.4, 1e-12);          // decay 0.4
  EXPECT_DOUBLE_EQ(p.stamina, 8000 - 100 + 45);    // 7945 (verified)
  EXPECT_EQ(p.counts.dash, 1);
}

TEST(World, SideAndBackDashRates) {
  for (const auto& [dir, rate, expect_dir] : {std::tuple{90.0, 0.4, 90.0}, std::tuple{-90.0, 0.4, -90.0},
                                              std::tuple{180.0, 0.7, 180.0}}) {
    Fixture f;
    f.Place({0, 0}, 0);
    f.world.Dash(f.player, 100, dir);
    f.world.Step();
    const Player& p = f.world.player(f.player);
    EXPECT_NEAR(p.pos.Length(), 0.6 * rate, 1e-12) << dir;
    EXPECT_NEAR(Rad2Deg(std::atan2(p.pos.y, p.pos.x)), expect_dir, 1e-9) << dir;
    EXPECT_DOUBLE_EQ(p.stamina, 7945) << dir;  // a 100-power dash costs 100 in any direction
    EXPECT_NEAR(p.body_committed, 0.0, 1e-12) << "equal legs do not rotate";
  }
}

TEST(World, TwoLegDashRotates) {
  Fixture f;
  f.Place({0, 0}, 0);
  f.world.DashLegs(f.player, World::LegDash{100, 0}, World::LegDash{50, 0});
  f.world.Step();
  const Player& p = f.world.player(f.player);
  // Left leg: consumed 50 -> power 100 -> accel 0.6; right: consumed 25 -> 0.3.
  EXPECT_NEAR(p.pos.x, (0.6 + 0.3) / 2, 1e-12);
  // omega = (0.6 - 0.3) / (2 * 0.3) rad
  EXPECT_NEAR(p.body_committed, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.stamina, 8000 - 75 + 45);
}

TEST(World, RightLegOnlyDashNeverRotates) {
  Fixture f;
  f.Place({0, 0}, 0);
  f.world.DashLegs(f.player, std::nullopt, World::LegDash{100, 0});
  f.world.Step();
  const Player& p = f.world.player(f.player);
  EXPECT_NEAR(p.pos.x, 0.3, 1e-12);  // half the accel: the idle leg averages in
  EXPECT_DOUBLE_EQ(p.body_committed, 0.0);
  Fixture g;
  g.Place({0, 0}, 0);
  g.world.DashLegs(g.player, World::LegDash{100, 0}, std::nullopt);
  g.world.Step();
  EXPECT_NEAR(g.world.player(g.player).body_committed, 0.6 / 0.6, 1e-12);
}

TEST(World, NegativeDashPowerHasNoEffectButCounts) {
  Fixture f;
  f.Place({0, 0}, 0);
  f.world.Dash(f.player, -100, 0);
  f.world.Step();
  const Player& p = f.world.player(f.player);
  EXPECT_DOUBLE_EQ(p.pos.x, 0.0);
  EXPECT_DOUBLE_EQ(p.stamina, 8000);
  EXPECT_EQ(p.counts.dash, 1);
}

TEST(World, TurnAtRestAndMoving) {
  Fixture f;
  f.Place({0, 0}, 0);
  f.world.Turn(f.player, 90);
  f.world.Step();
  EXPECT_NEAR(Rad2Deg(f.world.player(f.player).body_committed), 90, 1e-9);

  Fixture g;
  g.Place({0, 0}, 0);
  g.world.MovePlayer(Side::kLeft, 1, {0, 0}, 0.0, Vec2{0.2, 0});
  g.world.Turn(g.player, 90);  // inertia: 90 / (1 + 5 * 0.2)
  g.world.Step();
  EXPECT_NEAR(Rad2Deg(g.world.player(g.player).body_committed), 45, 1e-9);
}

TEST(World, TurnNoiseStaysWithinTenPercent) {
  ServerParams p;  // player_rand 0.1
  p.coach = true;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    World w(p, seed);
    const PlayerId id = *w.AddPlayer(Side::kLeft, false);
    w.ChangePlayMode(PlayMode::kPlayOn);
    w.MovePlayer(Side::kLeft, 1, {0, 0}, 0.0, Vec2{});
    w.Turn(id, 90);
    w.Step();
    const double turned = Rad2Deg(w.player(id).body_committed);
    EXPECT_GE(turned, 81.0);
    EXPECT_LE(turned, 99.0);
  }
}

TEST(World, TurnNeckClampsToRange) {
  Fixture f;
  f.world.TurnNeck(f.player, 60);
  EXPECT_EQ(f.world.TurnNeck(f.player, 10), CommandReply::kIgnored);  // once per cycle
  f.world.Step();
  f.world.TurnNeck(f.player, 60);
  f.world.Step();
  EXPECT_NEAR(Rad2Deg(f.world.player(f.player).neck_committed), 90, 1e-9);
}

TEST(World, SpeedAndAccelerationClamps) {
  Fixture f(NoNoiseNoReferee());
  f.world.MoveBall({0, 0}, {5, 0});  // faster than ball_speed_max, but no accel: no clamp
  f.world.Step();
  EXPECT_NEAR(f.world.ball().pos.x, 5.0, 1e-12);
  f.world.MoveBall({0, 0}, {2.9, 0});
  f.Place({-0.5, 0}, 0);
  f.world.Kick(f.player, 100, 0);  // accel 2.59 -> v = 5.49 -> clamped to 3.0
  f.world.Step();
  EXPECT_NEAR(f.world.ball().vel.x, 3.0 * 0.94, 1e-12);
}

TEST(World, BallPlayerCollisionFactor) {
  Fixture f(NoNoiseNoReferee());
  f.Place({0, 0}, 0);
  // The ball rolls into the standing player: overlap after the move.
  f.world.MoveBall({-2.0, 0}, {1.8, 0});
  f.world.Step();
  const Ball& b = f.world.ball();
  // After moving: ball at -0.2 (overlap 0.385), velocity decayed 1.8 * 0.94, then * -0.1.
  EXPECT_NEAR(b.vel.x, -0.1 * 1.8 * 0.94, 1e-12);
  EXPECT_NEAR(f.world.player(f.player).pos.x - b.pos.x, 0.385 + 1e-10, 1e-9);
  EXPECT_TRUE(f.world.sense_flags(f.player).ball);
  f.world.Step();
  EXPECT_FALSE(f.world.sense_flags(f.player).ball);
}

TEST(World, PlayerPlayerCollision) {
  World w(NoNoiseNoReferee(), 1);
  const PlayerId a = *w.AddPlayer(Side::kLeft, false);
  const PlayerId b = *w.AddPlayer(Side::kRight, false);
  w.ChangePlayMode(PlayMode::kPlayOn);
  w.MoveBall({20, 20}, {});
  w.MovePlayer(Side::kLeft, 1, {0, 0}, 0.0, Vec2{0.5, 0});
  w.MovePlayer(Side::kRight, 1, {1.0, 0}, 180.0, Vec2{});
  w.Step();
  // a moves to 0.5 (overlap with b at 1.0): both pushed apart to 0.6 around the midpoint 0.75.
  EXPECT_NEAR(w.player(b).pos.x - w.player(a).pos.x, 0.6 + 2e-10, 1e-9);
  EXPECT_NEAR(w.player(a).vel.x, -0.1 * 0.5 * 0.4, 1e-12);
  EXPECT_TRUE(w.sense_flags(a).player);
  EXPECT_TRUE(w.sense_flags(b).player);
}

TEST(World, GoalPostReflectsBall) {
  Fixture f(NoNoiseNoReferee());
  f.world.MoveBall({51.0, 7.07}, {1.5, 0});  // straight at the centre of the (52.44, 7.07) post
  f.world.Step();
  // Reflected back: moving to -x after touching the post.
  EXPECT_LT(f.world.ball().vel.x, 0.0);
  EXPECT_LT(f.world.ball().pos.x, 52.44 - 0.06 - 0.085 + 1e-6);
}

TEST(World, StaminaRecoveryAndEffortDecay) {
  Fixture f;
  f.Place({0, 0}, 0);
  // Dash until stamina is low, turning around so the player stays near the centre.
  for (int i = 0; i < 400; ++i) {
    if (i % 20 == 19) {
      f.world.Turn(f.player, 180);
    } else {
      f.world.Dash(f.player, 100, 0);
    }
    f.world.Step();
  }
  const Player& p = f.world.player(f.player);
  EXPECT_LT(p.stamina, 0.3 * 8000);
  EXPECT_LT(p.effort, 1.0);
  EXPECT_GE(p.effort, 0.6);
  EXPECT_LT(p.recovery, 1.0);
  EXPECT_LT(p.capacity, 130600.0);
  f.world.RecoverAll();
  EXPECT_DOUBLE_EQ(f.world.player(f.player).stamina, 8000);
  EXPECT_DOUBLE_EQ(f.world.player(f.player).effort, 1.0);
}

TEST(World, TackleLocksForNineCycles) {
  Fixture f(NoNoiseNoReferee());
  f.Place({0, 0}, 0);
  f.world.MoveBall({0.5, 0}, {});
  f.world.Tackle(f.player, 0, false);
  for (int i = 0; i < 9; ++i) {
    f.world.Step();
    EXPECT_TRUE(f.world.player(f.player).Tackling()) << i;
    EXPECT_EQ(f.world.Dash(f.player, 100, 0), CommandReply::kIgnored) << i;
  }
  f.world.Step();
  EXPECT_FALSE(f.world.player(f.player).Tackling());
  EXPECT_EQ(f.world.Dash(f.player, 100, 0), CommandReply::kOk);
}

TEST(World, TacklePushesBall) {
  Fixture f(NoNoiseNoReferee());
  f.Place({0, 0}, 0);
  f.world.MoveBall({0.5, 0}, {});  // straight ahead: failure probability (0.25)^6
  f.world.Tackle(f.player, 0, false);
  f.world.Step();
  // eff = 100 * 0.027 * (1 - 0) * (1 - 0.5 * 0 / pi) = 2.7
  EXPECT_NEAR(f.world.ball().pos.x, 0.5 + 2.7, 1e-9);
}

TEST(World, TackleSuccessFrequencyMatchesProbability) {
  ServerParams p = NoNoiseNoReferee();
  int success = 0;
  const int trials = 4000;
  World w(p, 7);
  const PlayerId id = *w.AddPlayer(Side::kLeft, false);
  w.ChangePlayMode(PlayMode::kPlayOn);
  for (int i = 0; i < trials; ++i) {
    w.MovePlayer(Side::kLeft, 1, {0, 0}, 0.0, Vec2{});
    w.MoveBall({1.8, 0.9}, {});  // failure (0.9)^6 + (0.72)^6 = 0.531 + 0.139
    w.Tackle(id, 0, false);
    const bool pushed = w.ball().accel.Length() > 0;
    success += pushed;
    for (int k = 0; k < 10; ++k) w.Step();
  }
  const double expected = 1.0 - (std::pow(0.9, 6) + std::pow(0.72, 6));
  EXPECT_NEAR(static_cast<double>(success) / trials, expected, 0.03);
}

TEST(World, GoalieCatchJumpsToBall) {
  World w(NoNoise(), 1);  // referees on
  const PlayerId g = *w.AddPlayer(Side::kRight, true);
  w.ChangePlayMode(PlayMode::kPlayOn);
  w.MovePlayer(Side::kRight, 1, {50, 0}, 180.0, Vec2{});
  w.MoveBall({49, 0}, {});
  w.Catch(g, 0);
  // Verified against rcssserver: the goalie jumps to (49.385, 0), the ball is kept.
  EXPECT_NEAR(w.player(g).pos.x, 49.385, 1e-9);
  EXPECT_EQ(w.play_mode(), PlayMode::kFreeKickR);
  ASSERT_TRUE(w.ball_catcher().has_value());
  EXPECT_EQ(*w.ball_catcher(), g);
  w.Step();
  EXPECT_NEAR(w.ball().pos.x, 49.0, 1e-9);
  // While holding: at most goalie_max_moves moves.
  EXPECT_EQ(w.Move(g, -48, 0), CommandReply::kOk);  // own frame: right side mirrors
  EXPECT_NEAR(w.player(g).pos.x, 48, 1e-12);
  w.Step();
  EXPECT_EQ(w.Move(g, -47, 0), CommandReply::kOk);
  w.Step();
  EXPECT_EQ(w.Move(g, -46, 0), CommandReply::kTooManyMoves);
}

TEST(World, CatchOutsideRectangleFailsAndBans) {
  World w(NoNoise(), 1);
  const PlayerId g = *w.AddPlayer(Side::kRight, true);
  w.ChangePlayMode(PlayMode::kPlayOn);
  w.MovePlayer(Side::kRight, 1, {50, 0}, 180.0, Vec2{});
  w.MoveBall({48.7, 0}, {});  // 1.3 m ahead: beyond catchable_area_l
  w.Catch(g, 0);
  EXPECT_FALSE(w.ball_catcher().has_value());
  EXPECT_DOUBLE_EQ(w.player(g).pos.x, 50.0);
  EXPECT_EQ(w.player(g).goalie_catch_ban, 5);  // Q4: the ban starts even on a miss
  w.Step();
  w.MoveBall({49.5, 0}, {});
  w.Catch(g, 0);
  EXPECT_FALSE(w.ball_catcher().has_value()) << "banned";
}

TEST(World, BeforeKickOffNobodyMovesButTurnsWork) {
  World w(NoNoise(), 1);
  const PlayerId a = *w.AddPlayer(Side::kLeft, false);
  EXPECT_EQ(w.Move(a, -10, 5), CommandReply::kOk);
  EXPECT_EQ(w.Turn(a, 30), CommandReply::kIgnored);  // move is this cycle's main command
  w.Step();
  w.Turn(a, 30);
  w.Step();
  w.Dash(a, 100, 0);
  w.Step();
  EXPECT_DOUBLE_EQ(w.player(a).pos.x, -10);
  EXPECT_NEAR(Rad2Deg(w.player(a).body_committed), 30, 1e-9);
  EXPECT_DOUBLE_EQ(w.player(a).stamina, 8000 - 100 + 45);  // Q7: costs stamina
  EXPECT_EQ(w.time(), 0);
  EXPECT_DOUBLE_EQ(w.player(a).vel.x, 0.0);
  EXPECT_EQ(w.Move(a, 10, 0), CommandReply::kWarnMovingToOpponentField);
}

TEST(World, MoveIgnoredInPlayOn) {
  Fixture f;
  EXPECT_EQ(f.world.Move(f.player, -10, 0), CommandReply::kIgnored);
}

TEST(World, TrainerMoveKeepsOrSetsVelocity) {
  Fixture f;
  f.Place({0, 0}, 0);
  f.world.Dash(f.player, 100, 0);
  f.world.Step();
  const Vec2 v = f.world.player(f.player).vel;
  f.world.MovePlayer(Side::kLeft, 1, {5, 5}, std::nullopt, std::nullopt);
  EXPECT_EQ(f.world.player(f.player).vel, v);
  f.world.MovePlayer(Side::kLeft, 1, {5, 5}, 45.0, Vec2{0.1, 0.2});
  EXPECT_EQ(f.world.player(f.player).vel, Vec2(0.1, 0.2));
  EXPECT_NEAR(f.world.player(f.player).body_committed, Deg2Rad(45), 1e-12);
  EXPECT_FALSE(f.world.MovePlayer(Side::kLeft, 7, {0, 0}, std::nullopt, std::nullopt));
}

// Pins a hash of 1000 noisy cycles: any change to the physics or to the random stream shows up.
uint64_t NoisyRunHash(uint64_t seed) {
  ServerParams p;  // all noise on
  p.coach = true;
  test::StrikerVsGoalie scene(p, seed, {32, 4});
  World& w = scene.world;
  const PlayerId a = scene.striker, g = scene.goalie;
  Fnv1a h;
  for (int t = 0; t < 1000; ++t) {
    scene.StrikerActs(60);
    const Vec2 gb = w.ball().pos - w.player(g).pos;
    if (gb.Length() < 1.0) {
      w.Catch(g, scene.GoalieToBall());
    } else {
      w.Dash(g, 60, scene.GoalieToBall());
    }
    if (t % 200 == 199) w.MoveBall({20 + t / 100.0, -5}, {});
    w.Step();
    for (const Vec2& v : {w.ball().pos, w.ball().vel, w.player(a).pos, w.player(a).vel, w.player(g).pos}) {
      h.Add(v.x);
      h.Add(v.y);
    }
    h.Add(w.player(a).body_committed);
    h.Add(w.player(a).stamina);
  }
  return h.value();
}

TEST(World, DeterminismPinnedHash) {
  EXPECT_EQ(NoisyRunHash(42), NoisyRunHash(42));
  EXPECT_NE(NoisyRunHash(42), NoisyRunHash(43));
  // Pinned: update only for an intended change of physics or of the random stream.
  EXPECT_EQ(NoisyRunHash(42), 0xa9f6fa26db9eb850ULL) << std::hex << NoisyRunHash(42);
}

}  // namespace
}  // namespace mimic::sim
