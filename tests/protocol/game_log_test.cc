// The game log, text log and monitor formats of protocol::GameLog, record by record, against
// rcssserver 19.0.0's (tests/data/rcss19/gamelog/ holds whole logs; tests/gamelog compares them).
#include "sim/protocol/game_log.h"

#include <gtest/gtest.h>

#include "common/rcss/codec.h"
#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

std::string Z(std::string s) {
  return s + '\0';
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// A match with a left player (A 1) and a right goalie (B 1), noise off, the log attached.
struct LoggedMatch {
  explicit LoggedMatch(int version = 6, bool record_messages = false)
      : match(Params(), 7), log(version, record_messages) {
    match.AttachLog(&log);
    std::vector<Outgoing> out;
    a = *match.ConnectPlayer(Z("(init A (version 19))"), &out);
    b = *match.ConnectPlayer(Z("(init B (version 19) (goalie))"), &out);
    match.ConnectTrainer(Z("(init (version 15))"), &out);
  }
  static soccer::ServerParams Params() {
    soccer::ServerParams p;
    p.DisableNoise();
    p.coach_w_referee = true;
    return p;
  }
  void Trainer(const std::string& command) {
    std::vector<Outgoing> out;
    bool done = false;
    match.HandleTrainer(Z(command), &out, &done);
  }
  void Player(sim::PlayerId id, const std::string& command) {
    std::vector<Outgoing> out;
    bool done = false, bye = false;
    match.HandlePlayer(id, Z(command), &out, &done, &bye);
  }
  void Step() {
    std::vector<Outgoing> out;
    match.Step(&out);
  }
  Match match;
  GameLog log;
  sim::PlayerId a = -1, b = -1;
};

TEST(GameLog, HeaderCarriesEveryParameterAsRcssserverLogsThem) {
  GameLog log(6, false);
  const soccer::ServerParams params;
  log.Begin(params, 42, soccer::DrawPlayerTypes(params, params.player, 42));
  const auto lines = Lines(log.TakeGame());
  ASSERT_EQ(lines.size(), 21u);  // ULG6, server_param, player_param, 18 player_type
  EXPECT_EQ(lines[0], "ULG6");
  EXPECT_EQ(lines[1].rfind("(server_param (audio_cut_dist 50)", 0), 0u);
  // Logs get the parameters no client gets (max_monitors, coach_msg_file), not random_seed.
  EXPECT_NE(lines[1].find("(max_monitors -1)"), std::string::npos);
  EXPECT_NE(lines[1].find("(coach_msg_file \"\")"), std::string::npos);
  EXPECT_EQ(lines[1].find("(random_seed"), std::string::npos);
  EXPECT_NE(lines[2].find("(random_seed 42)"), std::string::npos) << "player_param's seed";
  EXPECT_EQ(lines[3].rfind("(player_type (id 0)", 0), 0u);
  EXPECT_EQ(lines[20].rfind("(player_type (id 17)", 0), 0u);
  // Type records carry the v18 and v19 fields (a log is read by any monitor version).
  EXPECT_NE(lines[3].find("(land_focus_dist_noise_rate"), std::string::npos);
  GameLog v5(5, false);
  v5.Begin(params, 1, soccer::DrawPlayerTypes(params, params.player, 1));
  EXPECT_EQ(Lines(v5.TakeGame())[0], "ULG5");
}

TEST(GameLog, HeaderTypesAreTheOnesTheMatchPlaysWith) {
  // Seeds 7 and 8 draw different types; the header must carry the match's, whatever seed is
  // announced beside them.
  Match match(LoggedMatch::Params(), 7);
  const std::vector<soccer::PlayerType> other =
      soccer::DrawPlayerTypes(match.params(), match.params().player, match.player_param_seed() + 1);
  GameLog log(6, false);
  log.Begin(match.params(), match.player_param_seed(), match.player_types());
  const auto lines = Lines(log.TakeGame());
  ASSERT_EQ(lines.size(), 3 + match.player_types().size());
  bool differs = false;
  for (size_t id = 0; id < match.player_types().size(); ++id) {
    EXPECT_EQ(lines[3 + id], rcss::ToText(match.BuildPlayerType(static_cast<int>(id), 999))) << id;
    differs |= lines[3 + id] != rcss::ToText(PlayerTypeMessage(match.params(), other[id], 999));
  }
  EXPECT_TRUE(differs) << "another seed's types should not give the same header";
}

TEST(GameLog, NothingBeforeKickOffThenModeTeamAndShowOnChangeOnly) {
  LoggedMatch m;
  m.Step();
  EXPECT_EQ(m.log.TakeGame(), "") << "rcssserver writes no records before the kick-off";
  m.Trainer("(change_mode play_on)");
  m.Trainer("(move (ball) 30 0)");
  m.Trainer("(move (player A 1) 25 0 0 0 0)");
  m.Trainer("(move (player B 1) 50 0 0 0 0)");
  m.Step();
  auto lines = Lines(m.log.TakeGame());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "(playmode 1 play_on)");
  EXPECT_EQ(lines[1], "(team 1 A B 0 0)");
  // A 1 is a v19 client, so in synch_see mode: rcssserver 19.0.0 logs its cone as 120 degrees
  // (a v19 player of a real rcssserver's .rcg showed "(v h 120)"; a v15 player "(v h 90)").
  EXPECT_EQ(lines[2].rfind("(show 1 ((b) 30 0 0 0) ((l 1) 0 0x1 25 0 0 0 0 0 (v h 120) (fp 0 0) "
                           "(s 8000 1 1 130600) (c 0 0 0 0 0 0 0 0 0 0 0 0)) ((l 2) 0 0 -6 -37 ",
                           0),
            0u)
      << lines[2];
  // The goalie's state has the goalie bit; the other 20 are off the field at (+-3 unum, -37).
  EXPECT_NE(lines[2].find("((r 1) 0 0x9 50 0 "), std::string::npos);
  EXPECT_NE(lines[2].find("((r 11) 0 0 33 -37 0 0 0 0 "), std::string::npos);
  m.Step();
  lines = Lines(m.log.TakeGame());
  ASSERT_EQ(lines.size(), 1u) << "no mode or team change: a show alone";
  EXPECT_EQ(lines[0].rfind("(show 2 ", 0), 0u);
}

// The show has what rcssserver's Player has: its type id (0 was written for every player, so a
// replay of helios-base's game showed no heterogeneous player) and its visible angle, which in
// synch_see mode (protocols 18+, or after (synch_see)) is 60, 120 or 180 degrees, else 45, 90
// or 180 (helios-base's players showed 45/90 on mimic-server, 60/120 on rcssserver).
TEST(GameLog, ShowHasThePlayersTypeAndItsSynchSeeViewAngle) {
  LoggedMatch m;
  std::vector<Outgoing> out;
  const sim::PlayerId old = *m.match.ConnectPlayer(Z("(init A (version 15))"), &out);
  // One player's record of a show: "((l 1) TYPE STATE ... (v h ANGLE) ...)".
  const auto record = [](const std::string& show, const std::string& who) {
    const size_t at = show.find("((" + who + ")");
    if (at == std::string::npos) return std::string();
    return show.substr(at, show.find(" ((", at + 1) - at);
  };
  const auto view = [&](const std::string& show, const std::string& who) {
    const std::string r = record(show, who);
    const size_t v = r.find("(v ");
    return v == std::string::npos ? r : r.substr(v, r.find(')', v) - v + 1);
  };
  m.Trainer("(change_player_type A 1 3)");
  m.Trainer("(change_mode play_on)");
  m.Step();
  std::string show = Lines(m.log.TakeGame()).back();
  EXPECT_EQ(record(show, "l 1").rfind("((l 1) 3 0x1 ", 0), 0u) << show;
  EXPECT_EQ(record(show, "l 2").rfind("((l 2) 0 0x1 ", 0), 0u) << show;
  EXPECT_EQ(view(show, "l 1"), "(v h 120)") << "protocol 19: synch_see from the init";
  EXPECT_EQ(view(show, "r 1"), "(v h 120)");
  EXPECT_EQ(view(show, "l 2"), "(v h 90)") << "protocol 15: no synch_see";
  m.Player(m.a, "(change_view narrow)");
  m.Player(m.b, "(change_view wide)");
  m.Player(old, "(synch_see)");
  m.Step();
  show = Lines(m.log.TakeGame()).back();
  EXPECT_EQ(view(show, "l 1"), "(v h 60)");
  EXPECT_EQ(view(show, "r 1"), "(v h 180)");
  EXPECT_EQ(view(show, "l 2"), "(v h 120)") << "(synch_see) from protocol 15";
  // A monitor's show says the same.
  const std::string monitor = GameLog::MonitorShow(m.match.world(), m.match.teams(), 5);
  EXPECT_EQ(record(monitor, "l 1").rfind("((l 1) 3 0x1 ", 0), 0u) << monitor;
  EXPECT_EQ(view(monitor, "l 1"), "(v h 60)");
}

TEST(GameLog, StateBitsOfKicksAndFaults) {
  LoggedMatch m;
  m.Trainer("(change_mode play_on)");
  m.Trainer("(move (ball) 30 0)");
  m.Trainer("(move (player A 1) 29.5 0 0 0 0)");
  m.Trainer("(move (player B 1) 50 10 0 0 0)");
  m.Step();
  m.log.TakeGame();
  m.Player(m.a, "(kick 50 0)");
  m.Player(m.b, "(catch 0)");  // far from the ball: a failed catch
  m.Step();
  std::string show = m.log.TakeGame();
  EXPECT_NE(show.find("((l 1) 0 0x3 "), std::string::npos) << "stand | kick: " << show;
  EXPECT_NE(show.find("((r 1) 0 0x39 "), std::string::npos) << "catch | catch fault: " << show;
  m.Step();
  show = m.log.TakeGame();
  EXPECT_NE(show.find("((l 1) 0 0x1 "), std::string::npos) << "the state lasts one show";
  m.Player(m.a, "(kick 50 0)");  // the ball is gone: a kick fault
  m.Step();
  show = m.log.TakeGame();
  EXPECT_NE(show.find("((l 1) 0 0x7 "), std::string::npos) << "stand | kick | kick fault";
}

TEST(GameLog, NumbersAsRcssserverPrintsThem) {
  LoggedMatch m;
  m.Trainer("(change_mode play_on)");
  // Quantized to 0.0001 (half to even) and printed with six digits; negative zero stays "-0".
  m.Trainer("(move (ball) -0.00001 12.345678)");
  m.Step();
  const std::string show = Lines(m.log.TakeGame()).back();
  EXPECT_EQ(show.rfind("(show 1 ((b) -0 12.3457 0 0) ", 0), 0u) << show;
  EXPECT_EQ(GameLog::MonitorShow(m.match.world(), m.match.teams(), 5)
                .rfind("(show 1 (pm 3) (tm A B 0 0) ((b) -0 ", 0),
            0u);
}

TEST(GameLog, VersionFiveHasNoFocusPointAndElevenCounters) {
  LoggedMatch m(5);
  m.Trainer("(change_mode play_on)");
  m.Step();
  const std::string show = Lines(m.log.TakeGame()).back();
  EXPECT_EQ(show.find("(fp "), std::string::npos);
  EXPECT_NE(show.find("(s 8000 1 1 130600) (c 0 0 0 0 0 0 0 0 0 0 0))"), std::string::npos) << show;
}

TEST(GameLog, TextLogHasEveryDatagramAndRefereeAtItsTime) {
  LoggedMatch m;
  m.Player(m.a, "(turn 45)");
  m.Trainer("(change_mode play_on)");
  m.Step();
  m.Player(m.a, "(dash 100)(turn_neck 30)");
  const auto lines = Lines(m.log.TakeText());
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0], "0,0\tRecv A_1: (init A (version 19))");
  EXPECT_EQ(lines[1], "0,0\tRecv B_1: (init B (version 19) (goalie))");
  EXPECT_EQ(lines[2], "0,0\tRecv Coach: (init (version 15))");
  EXPECT_EQ(lines[3], "0,0\tRecv A_1: (turn 45)");
  EXPECT_EQ(lines[4], "0,0\tRecv Coach: (change_mode play_on)");
  EXPECT_EQ(lines[5], "0,0\t(referee play_on)");
  EXPECT_EQ(lines[6], "1,0\tRecv A_1: (dash 100)(turn_neck 30)");
  EXPECT_EQ(m.log.TakeGame().find("(msg"), std::string::npos) << "record_messages is off";
}

TEST(GameLog, RecordMessagesCopiesSaysRefereeAndDatagrams) {
  LoggedMatch m(6, true);
  m.Trainer("(change_mode play_on)");
  m.Step();
  m.Player(m.a, "(say hello)");
  const std::string game = m.log.TakeGame();
  EXPECT_NE(game.find("(msg 0 1 \"(referee play_on)\")"), std::string::npos) << game;
  EXPECT_NE(game.find("(msg 1 1 \"((player A 1) hello)\")"), std::string::npos) << game;
  EXPECT_NE(game.find("(msg 1 2 \"Recv A_1: (say hello)\")"), std::string::npos) << game;
}

TEST(GameLog, EndWritesTheResultAndTheNamesSayNullForAMissingTeam) {
  LoggedMatch m;
  m.Trainer("(change_mode play_on)");
  m.Step();
  m.log.TakeGame();
  m.log.End(m.match.world(), m.match.teams(), std::time_t{0});
  const auto lines = Lines(m.log.TakeGame());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("(msg 1 1 \"(result 19", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(" A_0-vs-B_0)\")"), std::string::npos);
  EXPECT_EQ(lines[1], "(team 1 A B 0 0)");
  m.log.End(m.match.world(), m.match.teams(), std::nullopt);
  EXPECT_EQ(m.log.TakeGame(), "(team 1 A B 0 0)\n") << "no result without a start time";
  EXPECT_EQ(ResultName(m.match.world(), {"A", ""}), "A_0-vs-null");
  EXPECT_EQ(ResultName(m.match.world(), {"", ""}), "null-vs-null");
}

}  // namespace
}  // namespace mimic::protocol
