// Heterogeneous player types drawn as rcssserver 19.0.0 draws them: the same seed gives its very
// types (values from a real rcssserver's log, tests/data/rcss19/gamelog/scenario_v6.rcg.gz).
#include "common/soccer/player_types.h"

#include <gtest/gtest.h>

namespace mimic::soccer {
namespace {

TEST(PlayerTypes, TheSameSeedGivesRcssserversTypes) {
  ServerParams s;
  s.DisableNoise();  // the reference run had kick_rand 0, which changes which draws are kept
  const auto types = DrawPlayerTypes(s, s.player, 1798144362u);
  ASSERT_EQ(types.size(), 18u);
  // Type 0 is the default player.
  EXPECT_EQ(types[0].player_decay, s.player_decay);
  EXPECT_EQ(types[0].effort_max, s.effort_init);
  EXPECT_EQ(types[0].catchable_area_l_stretch, 1.0);
  // rcssserver's (player_type (id 1) ...) and (id 2) of that run, to its six printed digits.
  const PlayerType& t1 = types[1];
  EXPECT_NEAR(t1.stamina_inc_max, 48.5045, 5e-5);
  EXPECT_NEAR(t1.player_decay, 0.319841, 5e-7);
  EXPECT_NEAR(t1.inertia_moment, 2.99601, 5e-6);
  EXPECT_NEAR(t1.dash_power_rate, 0.00541592, 5e-9);
  EXPECT_NEAR(t1.kickable_margin, 0.778795, 5e-7);
  EXPECT_NEAR(t1.kick_rand, 0.0787948, 5e-8);
  EXPECT_NEAR(t1.extra_stamina, 60.1787, 5e-5);
  EXPECT_NEAR(t1.effort_max, 0.959285, 5e-7);
  EXPECT_NEAR(t1.effort_min, 0.559285, 5e-7);
  EXPECT_NEAR(t1.catchable_area_l_stretch, 1.19804, 5e-6);
  EXPECT_NEAR(types[2].player_decay, 0.402175, 5e-7);
  EXPECT_NEAR(types[2].kickable_margin, 0.708804, 5e-7);
  // Every type within its ranges, and a real top speed the checks accept.
  for (const PlayerType& t : types) {
    EXPECT_GE(t.player_decay, s.player_decay - 0.1 - 1e-12);
    EXPECT_LE(t.player_decay, s.player_decay + 0.1 + 1e-12);
    EXPECT_GE(t.kick_rand, 0.0);
    const double top = s.maxpower * t.dash_power_rate * t.effort_max / (1.0 - t.player_decay);
    EXPECT_GT(top, s.player_speed_max_min - 1e-10) << "type " << t.id;
    EXPECT_LT(top, t.player_speed_max + 1e-10) << "type " << t.id;
  }
  // Another seed, other types; the same seed, the same types.
  EXPECT_NE(DrawPlayerTypes(s, s.player, 7u)[1].player_decay, t1.player_decay);
  EXPECT_EQ(DrawPlayerTypes(s, s.player, 1798144362u)[17].extra_stamina, types[17].extra_stamina);
}

TEST(PlayerTypes, ParamsOfATypeCarryItsPhysics) {
  ServerParams s;
  const auto types = DrawPlayerTypes(s, s.player, 5u);
  const ServerParams p = ParamsOfType(s, types[3]);
  EXPECT_EQ(p.player_decay, types[3].player_decay);
  EXPECT_EQ(p.dash_power_rate, types[3].dash_power_rate);
  EXPECT_EQ(p.kickable_margin, types[3].kickable_margin);
  EXPECT_EQ(p.effort_init, types[3].effort_max);
  EXPECT_EQ(p.ball_decay, s.ball_decay) << "the rest is the server's";
}

TEST(PlayerParams, SetByNameAndCheckedWhenSet) {
  PlayerParams p;
  EXPECT_TRUE(SetPlayerParam(p, "random_seed", "42").ok());
  EXPECT_EQ(p.random_seed, 42);
  EXPECT_TRUE(SetPlayerParam(p, "allow_mult_default_type", "true").ok());
  EXPECT_TRUE(p.allow_mult_default_type);
  EXPECT_TRUE(SetPlayerParam(p, "player_decay_delta_max", "0.05").ok());
  EXPECT_EQ(p.player_decay_delta_max, 0.05);
  EXPECT_EQ(SetPlayerParam(p, "no_such", "1").code(), Status::Code::kNotFound);
  EXPECT_FALSE(SetPlayerParam(p, "pt_max", "0").ok());
  EXPECT_FALSE(SetPlayerParam(p, "player_types", "12").ok()) << "mimic has 18";
  EXPECT_FALSE(SetPlayerParam(p, "random_seed", "x").ok());
  EXPECT_FALSE(SetPlayerParam(p, "player_decay_delta_max", "nan").ok());
  EXPECT_EQ(p.pt_max, 1) << "a refused value changes nothing";
}

}  // namespace
}  // namespace mimic::soccer
