// The online coach as rcssserver 19's OnlineCoach: init, change_player_type and its limits, say
// and when the players hear it, eye, look, team_names, team_graphic.
#include <gtest/gtest.h>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

std::string Z(std::string s) {
  return s + '\0';
}

class OnlineCoachTest : public ::testing::Test {
 protected:
  OnlineCoachTest() : match_(Params(), 5) {
    std::vector<Outgoing> out;
    for (int i = 0; i < 3; ++i) a_[i] = *match_.ConnectPlayer(Z("(init A (version 19))"), &out);
    b_ = *match_.ConnectPlayer(Z("(init B (version 19))"), &out);
    match_.ConnectTrainer(Z("(init (version 15))"), &out);
  }
  static soccer::ServerParams Params() {
    soccer::ServerParams p;
    p.DisableNoise();
    p.coach_w_referee = true;
    p.player.allow_mult_default_type = true;
    return p;
  }
  std::vector<Outgoing> Coach(const std::string& text) {
    std::vector<Outgoing> out;
    bool done = false;
    match_.HandleOnlineCoach(soccer::Side::kLeft, Z(text), &out, &done);
    return out;
  }
  static bool Has(const std::vector<Outgoing>& out, int to, const std::string& text) {
    for (const Outgoing& o : out) {
      if (o.to == to && o.text == text) return true;
    }
    return false;
  }
  void Trainer(const std::string& c) {
    std::vector<Outgoing> out;
    bool done = false;
    match_.HandleTrainer(Z(c), &out, &done);
  }
  Match match_;
  sim::PlayerId a_[3] = {-1, -1, -1};
  sim::PlayerId b_ = -1;
};

TEST_F(OnlineCoachTest, ConnectsForATeamThatHasPlayers) {
  std::vector<Outgoing> out;
  EXPECT_FALSE(match_.ConnectOnlineCoach(Z("(init Nobody (version 19))"), &out));
  EXPECT_TRUE(Has(out, kNewClient, "(error no_such_team)"));
  out.clear();
  const auto side = match_.ConnectOnlineCoach(Z("(init A Coachy (version 19))"), &out);
  ASSERT_TRUE(side);
  EXPECT_EQ(*side, soccer::Side::kLeft);
  ASSERT_GE(out.size(), 21u);
  EXPECT_EQ(out[0].text, "(init l ok)");
  EXPECT_EQ(out[0].to, kOnlineCoachLeft);
  EXPECT_EQ(out[1].text.rfind("(server_param ", 0), 0u);
  EXPECT_EQ(out[2].text.rfind("(player_param ", 0), 0u);
  EXPECT_EQ(out[20].text.rfind("(player_type (id 17)", 0), 0u);
  out.clear();
  EXPECT_FALSE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &out));
  EXPECT_TRUE(Has(out, kNewClient, "(error already_have_coach)"));
}

TEST_F(OnlineCoachTest, ChangesPlayerTypesWithinRcssserversLimits) {
  std::vector<Outgoing> init;
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &init));
  auto out = Coach("(change_player_type 2 3)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 2 3)"));
  EXPECT_TRUE(Has(out, a_[0], "(change_player_type 2 3)")) << "teammates hear the type";
  EXPECT_TRUE(Has(out, b_, "(change_player_type 2)")) << "opponents only the number";
  EXPECT_EQ(match_.world().player(a_[1]).type, 3);
  out = Coach("(change_player_type 3 3)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning max_of_that_type_on_field)")) << "pt_max 1";
  out = Coach("(change_player_type 3 18)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(error out_of_range_player_type)"));
  out = Coach("(change_player_type 9 4)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning no_such_player)"));
  Coach("(change_player_type 1 4)");
  Coach("(change_player_types (3 5))");
  EXPECT_EQ(match_.world().player(a_[2]).type, 5);
  out = Coach("(change_player_type 1 6)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 1 6)"))
      << "before the kick-off substitutions are not counted";
  Trainer("(change_mode play_on)");
  out = Coach("(change_player_type 1 7)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning cannot_sub_while_playon)"));
}

// rcssserver's Team::substitute counts a substitution (subs_max) and the type it brings on
// (pt_max, "no_left_of_that_type") only once the time is past 0: helios-base's coach changes all
// eleven players before the kick-off, and on rcssserver all eleven get their types.
TEST_F(OnlineCoachTest, SubstitutionsCountFromTheFirstKickOffOn) {
  std::vector<Outgoing> init;
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &init));
  for (const char* change : {"1 4", "2 5", "3 6", "1 7"}) {
    const auto out = Coach(std::string("(change_player_type ") + change + ")");
    EXPECT_TRUE(Has(out, kOnlineCoachLeft, std::string("(ok change_player_type ") + change + ")"))
        << change << ": not counted before the kick-off";
  }
  EXPECT_EQ(match_.world().player(a_[0]).type, 7);
  Trainer("(start)");
  std::vector<Outgoing> out;
  match_.Step(&out);
  ASSERT_GT(match_.world().time(), 0);
  ASSERT_NE(match_.world().play_mode(), soccer::PlayMode::kPlayOn);
  init.clear();
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init B (version 19))"), &init));
  out = Coach("(change_player_type 2 8)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 2 8)"));
  // Both coaches are told, as rcssserver's broadcastSubstitution tells them (helios-base's coach
  // guesses the opponents' types from these).
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(change_player_type 2 8)"));
  EXPECT_TRUE(Has(out, kOnlineCoachRight, "(change_player_type 2)"));
  out = Coach("(change_player_type 3 5)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning no_left_of_that_type)"))
      << "type 5 was on the field at the kick-off (pt_max 1), though no one plays it now";
  EXPECT_EQ(match_.world().player(a_[2]).type, 6);
  out = Coach("(change_player_type 3 9)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 3 9)"));
  out = Coach("(change_player_type 1 10)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 1 10)"));
  out = Coach("(change_player_type 1 11)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning no_subs_left)")) << "subs_max 3";
  // A coach that comes back finds the team's count as it was.
  match_.DisconnectOnlineCoach(soccer::Side::kLeft);
  init.clear();
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &init));
  out = Coach("(change_player_type 1 11)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning no_subs_left)"));
}

// rcssserver's change_player_types takes the whole assignment or none of it, only before the
// kick-off, and its own replies (mimic ran it pair by pair, as change_player_type).
TEST_F(OnlineCoachTest, ChangePlayerTypesIsCheckedWholeAndOnlyBeforeTheKickOff) {
  std::vector<Outgoing> out;
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &out));
  const sim::PlayerId keeper = *match_.ConnectPlayer(Z("(init A (version 19) (goalie))"), &out);
  out = Coach("(change_player_types (1 3) (2 3))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning max_of_type_3_on_field)"));
  EXPECT_EQ(match_.world().player(a_[0]).type, 0) << "nothing of a refused assignment applies";
  out = Coach("(change_player_types (1 3) (2 4) (1 5))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 1 3)"));
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok change_player_type 2 4)"));
  EXPECT_EQ(match_.world().player(a_[0]).type, 3) << "a player's first pair counts";
  EXPECT_EQ(match_.world().player(a_[1]).type, 4);
  out = Coach("(change_player_types (3 4))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning max_of_type_4_on_field)"))
      << "player 2 keeps type 4";
  out = Coach("(change_player_types (9 4))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(error no_such_player)"));
  out = Coach("(change_player_types (3 18))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(error out_of_range_player_type)"));
  out = Coach("(change_player_types (4 2))");
  EXPECT_EQ(match_.world().player(keeper).unum, 4);
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning cannot_change_goalie)"));
  out = Coach("(change_player_types)");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(error illegal_command_form)"));
  Trainer("(start)");
  match_.Step(&out);
  out = Coach("(change_player_types (3 6))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(warning only_before_kick_off)"));
}

// rcssserver's online coaches (and the trainer with its ear on) hear every player's say at once,
// wherever the player is: helios-base's coach heard 52,748 says in a game on rcssserver 19.0.0,
// none on mimic-server.
TEST_F(OnlineCoachTest, CoachesHearEveryPlayersSay) {
  std::vector<Outgoing> out;
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &out));
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init B (version 19))"), &out));
  const sim::PlayerId keeper = *match_.ConnectPlayer(Z("(init B (version 19) (goalie))"), &out);
  Trainer("(ear on)");
  Trainer("(move (player A 1) -50 30 0 0 0)");
  out.clear();
  bool done = false, bye = false;
  match_.HandlePlayer(a_[0], Z("(say hello)"), &out, &done, &bye);
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(hear 0 (p \"A\" 1) \"hello\")"));
  EXPECT_TRUE(Has(out, kOnlineCoachRight, "(hear 0 (p \"A\" 1) \"hello\")"));
  EXPECT_TRUE(Has(out, kTrainer, "(hear 0 (p \"A\" 1) \"hello\")"));
  out.clear();
  match_.HandlePlayer(keeper, Z("(say mine)"), &out, &done, &bye);
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(hear 0 (p \"B\" 2 goalie) \"mine\")"));
  EXPECT_TRUE(Has(out, kTrainer, "(hear 0 (p \"B\" 2 goalie) \"mine\")"));
  out.clear();
  match_.HandlePlayer(a_[1], Z("(say waytoolongmessage)"), &out, &done, &bye);
  EXPECT_FALSE(Has(out, kOnlineCoachLeft, "(hear 0 (p \"A\" 2) \"waytoolongmessage\")"))
      << "longer than say_msg_size: dropped for everyone";
}

TEST_F(OnlineCoachTest, SaysReachTheTeamOutsidePlayOnAndFreeformWaitsInPlayOn) {
  std::vector<Outgoing> init;
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &init));
  auto out = Coach("(say (freeform \"go\"))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok say)"));
  out.clear();
  match_.Step(&out);
  EXPECT_TRUE(Has(out, a_[0], "(hear 0 online_coach_left (freeform \"go\"))"));
  EXPECT_FALSE(Has(out, b_, "(hear 0 online_coach_left (freeform \"go\"))")) << "not the opponents";
  Trainer("(change_mode play_on)");
  out = Coach("(say (freeform \"now\"))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(error cannot_say_freeform_while_playon)"));
  out = Coach("(say (info (6000 (true) \"MY_DIR\")))");
  EXPECT_TRUE(Has(out, kOnlineCoachLeft, "(ok say)")) << "other messages queue in play_on";
  bool heard_early = false;
  for (int step = 0; step < 49; ++step) {
    out.clear();
    match_.Step(&out);
    for (const Outgoing& o : out)
      heard_early |= o.text.find("online_coach_left (info") != std::string::npos;
  }
  EXPECT_FALSE(heard_early) << "clang_mess_delay: 50 cycles in play_on";
  out.clear();
  match_.Step(&out);
  bool heard = false;
  for (const Outgoing& o : out)
    heard |= o.to == a_[0] && o.text.find("online_coach_left (info") != std::string::npos;
  EXPECT_TRUE(heard);
}

TEST_F(OnlineCoachTest, EyeLookTeamNamesTeamGraphicAndBadCommands) {
  std::vector<Outgoing> init;
  ASSERT_TRUE(match_.ConnectOnlineCoach(Z("(init A (version 19))"), &init));
  EXPECT_TRUE(Has(Coach("(eye on)"), kOnlineCoachLeft, "(ok eye on)"));
  std::vector<Outgoing> out;
  match_.CycleMessages(&out);
  bool seen = false;
  for (const Outgoing& o : out)
    seen |= o.to == kOnlineCoachLeft && o.text.rfind("(see_global ", 0) == 0;
  EXPECT_TRUE(seen) << "an eye-on coach gets see_global every cycle";
  out = Coach("(look)");
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out[0].text.rfind("(ok look ", 0), 0u);
  EXPECT_TRUE(
      Has(Coach("(team_names)"), kOnlineCoachLeft, "(ok team_names (team l A) (team r B))\n"))
      << "with rcssserver's newline";
  EXPECT_TRUE(Has(Coach("(team_graphic (0 0 \"8 8 1 1\" \". c None\" \"........\"))"),
                  kOnlineCoachLeft, "(ok team_graphic 0 0)"));
  EXPECT_TRUE(Has(Coach("(dance)"), kOnlineCoachLeft, "(error illegal_command_form)"));
  EXPECT_TRUE(Has(Coach("((("), kOnlineCoachLeft, "(error illegal_command_form)"));
  bool done = false;
  out.clear();
  match_.HandleOnlineCoach(soccer::Side::kLeft, Z("(done)"), &out, &done);
  EXPECT_TRUE(done);
}

}  // namespace
}  // namespace mimic::protocol
