// Trainer commands: round trips, the move forms of SPEC section 9 (and Q9), and the four error
// replies rcssserver distinguishes.
#include "common/rcss/trainer_commands.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/rcss/codec.h"
#include "tests/testing/status.h"

namespace mimic::rcss {
namespace {

using namespace trainer;  // NOLINT: test brevity

Command ParseOk(std::string_view text) {
  auto r = ParseTrainerCommand(text);
  EXPECT_OK(r) << text << ": " << r.status().ToString();
  return r.ok() ? *r : Command{};
}

ErrorReply ReplyFor(std::string_view text) {
  Rejection why;
  auto r = ParseTrainerCommand(text, &why);
  EXPECT_FALSE(r.ok()) << text;
  return why.reply;
}

TEST(TrainerCommands, EveryCommandRoundTrips) {
  const std::vector<Command> all = {
      Init{std::nullopt},
      Init{15.0},
      Start{},
      ChangeMode{PlayMode::kPlayOn},
      ChangeMode{PlayMode::kIllegalDefenseR},
      MoveBall{{1.5, -2}, std::nullopt, std::nullopt},
      MoveBall{{1.5, -2}, 45.0, std::nullopt},
      MoveBall{{1.5, -2}, 0.0, Vec2{0.3, -0.1}},
      MovePlayer{"base_left", 1, {-10, 5}, std::nullopt, std::nullopt},
      MovePlayer{"base_left", 11, {-10, 5}, 90.0, std::nullopt},
      MovePlayer{"x", 7, {0.123456789, 5}, -180.0, Vec2{1, 0}},
      Look{},
      Eye{true},
      Eye{false},
      Ear{true},
      Ear{false},
      Recover{},
      CheckBall{},
      TeamNames{},
      Say{"trial 3 (reset) done"},
      Done{},
      Compression{1},
      ChangePlayerType{"base", 4, 0},
  };
  for (const Command& c : all) {
    const std::string text = ToText(c);
    EXPECT_EQ(ParseOk(text), c) << text;
  }
  EXPECT_EQ(ToText(Command{MoveBall{{1, 2}, std::nullopt, Vec2{3, 4}}}), "(move (ball) 1 2 0 3 4)");
  EXPECT_EQ(ToText(Command{Init{15.0}}), "(init (version 15))");
  EXPECT_EQ(ToText(Command{MovePlayer{"T", 2, {1, 2}, 30.0, Vec2{0, 0}}}),
            "(move (player T 2) 1 2 30 0 0)");
}

TEST(TrainerCommands, MoveForms) {
  EXPECT_EQ(ParseOk("(move (ball) 0 0)"), Command(MoveBall{{0, 0}, std::nullopt, std::nullopt}));
  EXPECT_EQ(ParseOk("(move (ball) 10 -3.5 0 2.5 0)"),
            Command(MoveBall{{10, -3.5}, 0.0, Vec2{2.5, 0}}));
  EXPECT_EQ(ParseOk("(move (player HFO_offense 1) -30 0 0)"),
            Command(MovePlayer{"HFO_offense", 1, {-30, 0}, 0.0, std::nullopt}));
  EXPECT_EQ(ReplyFor("(move (ball) 1 2 3 4)"), ErrorReply::kIllegalCommandForm);  // Q9
  EXPECT_EQ(ReplyFor("(move (player T 1) 1 2 3 4)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(move (ball) 1 2 3 4 5 6)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(move (ball) 1)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (ball))"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move ball 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (bal) 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (ball 1) 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (player T 0) 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (player T 12) 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (player T) 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (player \"T\" 1) 1 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (ball) nan 2)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (ball) 1 inf)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (ball) 1 1e999)"), ErrorReply::kIllegalObjectForm);
  EXPECT_EQ(ReplyFor("(move (ball) 1 2 x)"), ErrorReply::kIllegalObjectForm);
}

TEST(TrainerCommands, ErrorReplies) {
  EXPECT_EQ(ReplyFor("(change_mode kick_off_x)"), ErrorReply::kIllegalMode);
  EXPECT_EQ(ReplyFor("(change_mode 5)"), ErrorReply::kIllegalMode);
  EXPECT_EQ(ReplyFor("(change_mode goalie_catch_ball_l)"), ErrorReply::kIllegalMode);
  EXPECT_EQ(ReplyFor("(change_mode)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(change_mode play_on now)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(fly)"), ErrorReply::kUnknownCommand);
  EXPECT_EQ(ReplyFor("(123)"), ErrorReply::kUnknownCommand);
  EXPECT_EQ(ReplyFor("(dash 100)"), ErrorReply::kUnknownCommand);
  EXPECT_EQ(ReplyFor("()"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("((look))"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(\"look\")"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("look"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor(""), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(look)(done)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(look now)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(eye maybe)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(ear)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(say \"hi\")"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(say)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(compression x)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(change_player_type T 1)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(change_player_type T 1 3.5)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(init (version 0.5))"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(init 15)"), ErrorReply::kIllegalCommandForm);
  EXPECT_EQ(ReplyFor("(look"), ErrorReply::kIllegalCommandForm);
}

TEST(TrainerCommands, SayKeepsRawText) {
  EXPECT_EQ(ParseOk("(say  hello   world )"), Command(Say{"hello   world"}));
  EXPECT_EQ(ParseOk("(say (a b))"), Command(Say{"(a b)"}));
}

TEST(TrainerCommands, EveryPlayModeRoundTrips) {
  for (int i = 0; i < soccer::kNumPlayModes; ++i) {
    const auto mode = static_cast<PlayMode>(i);
    const Command c = ChangeMode{mode};
    EXPECT_EQ(ParseOk(ToText(c)), c);
    EXPECT_EQ(ParsePlayMode(ToString(mode)), mode);
  }
  EXPECT_EQ(ToString(PlayMode::kBeforeKickOff), "before_kick_off");
  EXPECT_EQ(ToString(PlayMode::kFoulBallOutL), "foul_ballout_l");
  EXPECT_EQ(ToString(PlayMode::kIllegalDefenseR), "illegal_defense_r");
  EXPECT_FALSE(ParsePlayMode("").has_value());
}

}  // namespace
}  // namespace mimic::rcss
