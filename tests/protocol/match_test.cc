// Protocol behaviour of Match (init handshake, replies, errors), as recorded from rcssserver 19.
#include "sim/protocol/match.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace mimic::protocol {
namespace {

std::string Z(std::string s) {
  return s + '\0';
}

TEST(Match, PlayerInitBurst) {
  Match m(soccer::ServerParams{}, 1);
  std::vector<Outgoing> out;
  auto id = m.ConnectPlayer(Z("(init TeamA (version 15))"), &out);
  ASSERT_TRUE(id.has_value());
  ASSERT_EQ(out.size(), 21u);  // init, server_param, player_param, 18 player_type
  EXPECT_EQ(out[0].text, "(init l 1 before_kick_off)");
  EXPECT_EQ(
      out[1].text.rfind("(server_param (audio_cut_dist 50)(auto_mode 0)(back_dash_rate 0.7)", 0),
      0u);
  EXPECT_EQ(out[3].text,
            "(player_type (id 0)(player_speed_max 1.05)(stamina_inc_max 45)(player_decay "
            "0.4)(inertia_moment 5)"
            "(dash_power_rate 0.006)(player_size 0.3)(kickable_margin 0.7)(kick_rand "
            "0.1)(extra_stamina 50)"
            "(effort_max 1)(effort_min 0.6)(kick_power_rate 0.027)(foul_detect_probability 0.5)"
            "(catchable_area_l_stretch 1))");
  out.clear();
  auto b = m.ConnectPlayer(Z("(init TeamB (version 19) (goalie))"), &out);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(out[0].text, "(init r 1 before_kick_off)");
  EXPECT_EQ(out.back().text, "(ok synch_see)");
  out.clear();
  EXPECT_FALSE(m.ConnectPlayer(Z("(init TeamC (version 15))"), &out).has_value());
  EXPECT_EQ(out[0].text, "(error no_more_team)");
  out.clear();
  EXPECT_FALSE(m.ConnectPlayer(Z("(init TeamB (version 15) (goalie))"), &out).has_value());
  EXPECT_EQ(out[0].text, "(error no_more_player_or_goalie_or_illegal_client_version)");
  out.clear();
  EXPECT_FALSE(m.ConnectPlayer(Z("(dash 100)"), &out).has_value());
  EXPECT_EQ(out[0].text, "(error unknown_command)");
}

TEST(Match, ServerParamListsMatchRcssserver) {
  Match m(soccer::ServerParams{}, 1);
  // 188 parameters for a v15 client, 200 for v19 (counted on rcssserver 19.0.0).
  EXPECT_EQ(m.BuildServerParam(15).params.size(), 188u);
  EXPECT_EQ(m.BuildServerParam(19).params.size(), 200u);
}

TEST(Match, PlayerErrorsAndPartialExecution) {
  soccer::ServerParams p;
  p.DisableNoise();
  Match m(p, 1);
  std::vector<Outgoing> out;
  const sim::PlayerId a = *m.ConnectPlayer(Z("(init A (version 15))"), &out);
  out.clear();
  bool done = false, bye = false;
  m.HandlePlayer(a, Z("(dash 100)(bogus)"), &out, &done, &bye);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].text, "(error illegal_command_form)");
  m.Step(&out);
  EXPECT_EQ(m.world().player(a).counts.dash, 1) << "the dash before the error ran";
  out.clear();
  m.HandlePlayer(a, "(turn 10)", &out, &done, &bye);  // no NUL
  EXPECT_EQ(out[0].text, "(warning message_not_null_terminated)");
  out.clear();
  m.HandlePlayer(a, Z("(dash 5)(done)"), &out, &done, &bye);
  EXPECT_TRUE(done);
  EXPECT_TRUE(out.empty());
  out.clear();
  m.HandlePlayer(a, Z("(score)"), &out, &done, &bye);
  EXPECT_EQ(out[0].text, "(score 0 0 0)");
  out.clear();
  m.HandlePlayer(a, std::string("\x01\x02\xff garbage\0", 13), &out, &done, &bye);
  EXPECT_EQ(out.back().text, "(error illegal_command_form)");
  EXPECT_GE(m.counters().rejected_datagrams, 2u);
}

TEST(Match, TrainerCommandsAndErrors) {
  soccer::ServerParams p;
  Match refused(p, 1);
  std::vector<Outgoing> out;
  EXPECT_FALSE(refused.ConnectTrainer(Z("(init (version 15))"), &out));
  EXPECT_EQ(out[0].text, "(error connected_offline_coach_without_coach_mode)");

  p.coach_w_referee = true;
  Match m(p, 1);
  out.clear();
  m.ConnectPlayer(Z("(init A (version 15))"), &out);
  out.clear();
  ASSERT_TRUE(m.ConnectTrainer(Z("(init (version 15))"), &out));
  EXPECT_EQ(out[0].text, "(init ok)");
  EXPECT_EQ(out.size(), 21u);
  bool done = false;
  auto reply = [&](const std::string& cmd) {
    out.clear();
    m.HandleTrainer(Z(cmd), &out, &done);
    return out.empty() ? std::string() : out.back().text;
  };
  EXPECT_EQ(reply("(team_names)"), "(ok team_names (team l A))\n");
  EXPECT_EQ(reply("(change_mode bogus_mode)"), "(error illegal_mode)");
  EXPECT_EQ(reply("(change_mode)"), "(error illegal_command_form)");
  EXPECT_EQ(reply("(move (ball) 1 2 0.5 -0.5)"), "(error illegal_command_form)");  // Q9
  EXPECT_EQ(reply("(move (ball) 1)"), "(error illegal_object_form)");
  EXPECT_EQ(reply("(move (ball) nan 2)"), "(error illegal_object_form)");
  EXPECT_EQ(reply("(move (player A 12) 0 0)"), "(error illegal_object_form)");
  EXPECT_EQ(reply("(move (player Z 1) 0 0)"), "(ok move)");
  EXPECT_EQ(reply("(move (ball) 1 2 30 0.5 -0.5)"), "(ok move)");
  EXPECT_EQ(m.world().ball().vel, Vec2(0.5, -0.5));
  EXPECT_EQ(reply("(recover)"), "(ok recover)\n");  // Q12
  EXPECT_EQ(reply("(eye on)"), "(ok eye on)");
  EXPECT_EQ(reply("(unknowncmd)"), "(error unknown_command)");
  EXPECT_EQ(reply("(check_ball)"), "(ok check_ball 0 in_field)");
  EXPECT_EQ(reply("(team_names)(look)"),
            "(ok team_names (team l A))\n");  // one command per datagram
  // Only whitespace: no command, refused like any other bad form (match_fuzz found it read the
  // first command of none).
  EXPECT_EQ(reply(" "), "(error illegal_command_form)");
  EXPECT_EQ(reply(" \r\n\t "), "(error illegal_command_form)");
  out.clear();
  m.HandleTrainer(Z("(start)"), &out, &done);
  ASSERT_GE(out.size(), 2u);
  EXPECT_EQ(out[0].text, "(hear 0 referee kick_off_l)");
  EXPECT_EQ(out.back().text, "(ok start)");
  EXPECT_EQ(m.world().play_mode(), soccer::PlayMode::kKickOffL);
  out.clear();
  m.HandleTrainer(Z("(done)"), &out, &done);
  EXPECT_TRUE(done);
  EXPECT_TRUE(out.empty());
}

TEST(Match, SplitTopLevel) {
  auto parts = SplitTopLevel("(dash 100) (say \"a)b\")(turn (x)) junk");
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[0], "(dash 100)");
  EXPECT_EQ(parts[1], "(say \"a)b\")");
  EXPECT_EQ(parts[2], "(turn (x))");
  EXPECT_EQ(parts[3], "junk");
  EXPECT_EQ(SplitTopLevel("(dash (").size(), 1u);
}

}  // namespace
}  // namespace mimic::protocol

namespace mimic::protocol {
namespace {

// server::auto_mode, as rcssserver's checkAutoMode: kick-off connect_wait cycles after the start
// with fewer than 22 players (kick_off_wait with all of them), the second half's kick-off
// kick_off_wait cycles after half time, game over game_over_wait cycles after time_over.
TEST(AutoMode, KicksOffAfterTheWaitsAndEndsTheGame) {
  soccer::ServerParams p;
  p.DisableNoise();
  p.auto_mode = true;
  p.connect_wait = 5;
  p.kick_off_wait = 3;
  p.game_over_wait = 2;
  p.half_time = 2;  // seconds: 20 cycles a half
  p.nr_normal_halfs = 2;
  p.nr_extra_halfs = 0;
  Match m(p, 1);
  std::vector<Outgoing> out;
  m.ConnectPlayer("(init A (version 19))", &out);
  for (int step = 1; step <= 4; ++step) {
    m.Step(&out);
    EXPECT_EQ(m.world().play_mode(), soccer::PlayMode::kBeforeKickOff) << "step " << step;
  }
  out.clear();
  m.Step(&out);
  EXPECT_EQ(m.world().play_mode(), soccer::PlayMode::kKickOffL) << "connect_wait is over";
  bool heard = false;
  for (const Outgoing& o : out) heard |= o.text == "(hear 0 referee kick_off_l)";
  EXPECT_TRUE(heard) << "the referee announces it";
  // Through the first half, then the second half's kick-off after kick_off_wait.
  std::vector<soccer::PlayMode> modes;
  for (int step = 0; step < 200 && !m.game_over(); ++step) {
    m.Step(&out);
    if (modes.empty() || modes.back() != m.world().play_mode())
      modes.push_back(m.world().play_mode());
  }
  EXPECT_TRUE(m.game_over());
  EXPECT_NE(std::find(modes.begin(), modes.end(), soccer::PlayMode::kKickOffR), modes.end())
      << "the second half kicks off from the right";
  EXPECT_EQ(modes.back(), soccer::PlayMode::kTimeOver);
  EXPECT_EQ(m.world().time(), 40);

  soccer::ServerParams off;
  Match manual(off, 1);
  for (int step = 0; step < 400; ++step) manual.Step(&out);
  EXPECT_EQ(manual.world().play_mode(), soccer::PlayMode::kBeforeKickOff) << "auto_mode off";
}

}  // namespace
}  // namespace mimic::protocol

namespace mimic::protocol {
namespace {

// At the first kick-off without player::allow_mult_default_type, each team's players get
// types as rcssserver's assignPlayerTypes gives them (goalie first, then by number, each the
// lowest type not yet fielded pt_max times), told to every player; and a player plays its type.
TEST(PlayerTypes, KickOffAssignsTypesAndTellsEveryone) {
  soccer::ServerParams p;
  p.DisableNoise();
  p.coach_w_referee = true;
  Match m(p, 9);
  std::vector<Outgoing> out;
  const sim::PlayerId a1 = *m.ConnectPlayer("(init A (version 19))", &out);
  const sim::PlayerId a2 = *m.ConnectPlayer("(init A (version 19))", &out);
  const sim::PlayerId a3 = *m.ConnectPlayer("(init A (version 19) (goalie))", &out);
  const sim::PlayerId b1 = *m.ConnectPlayer("(init B (version 19))", &out);
  m.ConnectTrainer("(init (version 15))", &out);
  out.clear();
  bool done = false;
  m.HandleTrainer("(start)", &out, &done);
  EXPECT_EQ(m.world().player(a3).type, 0) << "the goalie first";
  EXPECT_EQ(m.world().player(a1).type, 1);
  EXPECT_EQ(m.world().player(a2).type, 2);
  EXPECT_EQ(m.world().player(b1).type, 0);
  const auto said = [&](sim::PlayerId to, const std::string& text) {
    for (const Outgoing& o : out) {
      if (o.to == to && o.text == text) return true;
    }
    return false;
  };
  EXPECT_TRUE(said(a3, "(change_player_type 1 1)")) << "teammates hear the type";
  EXPECT_TRUE(said(a1, "(change_player_type 2 2)"));
  EXPECT_TRUE(said(b1, "(change_player_type 1)")) << "opponents hear only the number";
  EXPECT_FALSE(said(a1, "(change_player_type 3 0)")) << "an unchanged type is not told";
  // A player plays its type: after one full dash from rest its speed is its type's.
  m.HandleTrainer("(change_mode play_on)", &out, &done);
  m.HandleTrainer("(move (player A 1) -10 0 0 0 0)", &out, &done);
  m.HandleTrainer("(move (player A 2) -10 10 0 0 0)", &out, &done);
  bool bye = false;
  m.HandlePlayer(a1, "(dash 100)", &out, &done, &bye);
  m.HandlePlayer(a2, "(dash 100)", &out, &done, &bye);
  m.Step(&out);
  const auto& types = m.player_types();
  const double v1 = m.world().player(a1).vel.x;
  const double v2 = m.world().player(a2).vel.x;
  EXPECT_NEAR(v1, 100 * types[1].dash_power_rate * types[1].effort_max * types[1].player_decay,
              1e-9);
  EXPECT_NEAR(v2, 100 * types[2].dash_power_rate * types[2].effort_max * types[2].player_decay,
              1e-9);
  // player_type messages carry the drawn types.
  EXPECT_NE(rcss::ToText(m.BuildPlayerType(1, 19)).find("(kickable_margin "), std::string::npos);
  EXPECT_NE(m.BuildPlayerType(1, 19).params, m.BuildPlayerType(2, 19).params);

  soccer::ServerParams same = p;
  same.player.allow_mult_default_type = true;
  Match n(same, 9);
  const sim::PlayerId c1 = *n.ConnectPlayer("(init A (version 19))", &out);
  const sim::PlayerId c2 = *n.ConnectPlayer("(init A (version 19))", &out);
  n.ConnectTrainer("(init (version 15))", &out);
  n.HandleTrainer("(start)", &out, &done);
  EXPECT_EQ(n.world().player(c1).type, 0) << "allow_mult_default_type: everyone stays type 0";
  EXPECT_EQ(n.world().player(c2).type, 0);
}

// CycleMessages writes a fullstate's ball and players once a cycle per protocol class and each
// receiver's own part apart: every receiver still gets exactly BuildFullstate's text, for
// either side, for protocol versions on both sides of 18 (focus points), with moving players.
TEST(Match, SharedFullstateTextIsEachReceiversOwnFullstate) {
  soccer::ServerParams p;
  p.synch_mode = true;
  p.coach_w_referee = true;
  p.fullstate_l = p.fullstate_r = true;
  Match m(p, 7);
  std::vector<Outgoing> out;
  const int versions[] = {15, 19, 18, 17};
  for (int i = 0; i < 8; ++i) {
    const std::string team = i % 2 == 0 ? "Left" : "Right";
    ASSERT_TRUE(
        m.ConnectPlayer(Z("(init " + team + " (version " + std::to_string(versions[i % 4]) + "))"),
                        &out)
            .has_value());
  }
  m.ConnectTrainer(Z("(init (version 15))"), &out);
  bool done = false;
  m.HandleTrainer(Z("(start)"), &out, &done);
  m.HandleTrainer(Z("(change_mode play_on)"), &out, &done);
  m.world().MoveBall({3.0, -2.0}, {0.8, 0.3});
  int checked = 0;
  for (int cycle = 0; cycle < 5; ++cycle) {
    bool bye = false;
    for (int i = 0; i < 8; ++i)
      m.HandlePlayer(i, Z("(dash 80 " + std::to_string(20 * i) + ")"), &out, &done, &bye);
    out.clear();
    m.Step(&out);
    out.clear();
    m.CycleMessages(&out);
    for (const Outgoing& o : out) {
      if (o.text.rfind("(fullstate ", 0) != 0) continue;
      EXPECT_EQ(o.text, rcss::ToText(m.BuildFullstate(o.to))) << "receiver " << o.to;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 5 * 8);
}

// change_focus moves a v18+ player's focus point within 40 m and half its cone; a narrower view
// bounds it again (rcssserver's Player::change_focus and change_view). The see replay of
// tests/data/rcss19/see/run3.capture checks the values against rcssserver 19.0.0 itself.
TEST(Match, FocusPointIsBoundedByDistanceAndByTheViewCone) {
  soccer::ServerParams p;
  p.synch_mode = true;
  Match m(p, 1);
  std::vector<Outgoing> out;
  const sim::PlayerId a = *m.ConnectPlayer(Z("(init A (version 19))"), &out);
  bool done = false, bye = false;
  const auto focus_point = [&] {
    const std::string text = rcss::ToText(m.BuildSenseBody(a));
    const size_t at = text.find("(focus_point ");
    return at == std::string::npos ? std::string("none")
                                   : text.substr(at, text.find(')', at) - at + 1);
  };
  EXPECT_EQ(focus_point(), "(focus_point 0 0)");
  m.HandlePlayer(a, Z("(change_focus 10 50)"), &out, &done, &bye);
  EXPECT_EQ(focus_point(), "(focus_point 10 50)") << "inside the 120-degree synch_see cone";
  m.HandlePlayer(a, Z("(change_focus 45 20)"), &out, &done, &bye);
  EXPECT_EQ(focus_point(), "(focus_point 40 60)") << "40 m at most, half the cone";
  m.HandlePlayer(a, Z("(change_view narrow)"), &out, &done, &bye);
  EXPECT_EQ(focus_point(), "(focus_point 40 30)") << "a 60-degree cone bounds it again";
  m.HandlePlayer(a, Z("(change_focus -50 -200)"), &out, &done, &bye);
  EXPECT_EQ(focus_point(), "(focus_point 0 -30)") << "-170 degrees, bounded to the cone";
  EXPECT_NE(rcss::ToText(m.BuildSenseBody(a)).find("(change_focus 3)"), std::string::npos);
}

}  // namespace
}  // namespace mimic::protocol
