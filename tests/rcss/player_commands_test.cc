// Player commands: every command round-trips, every grammar form rcssserver accepts parses to the
// right values, and malformed datagrams are rejected with the reply rcssserver would give.
#include "common/rcss/player_commands.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/rcss/codec.h"
#include "tests/testing/status.h"

namespace mimic::rcss {
namespace {

using namespace player;  // NOLINT: test brevity

std::vector<Command> Parse(std::string_view text) {
  auto r = ParsePlayerCommands(text);
  EXPECT_OK(r) << text << ": " << r.status().ToString();
  return r.ok() ? *r : std::vector<Command>{};
}

Command ParseOne(std::string_view text) {
  std::vector<Command> v = Parse(text);
  EXPECT_EQ(v.size(), 1u) << text;
  return v.empty() ? Command{} : v[0];
}

Rejection Reject(std::string_view text) {
  Rejection why;
  auto r = ParsePlayerCommands(text, &why);
  EXPECT_FALSE(r.ok()) << text;
  if (!r.ok()) {
    EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  }
  return why;
}

std::vector<Command> AllCommands() {
  return {
      Dash{100, std::nullopt},
      Dash{-35.5, 90},
      BipedalDash{LegDash{100, 0}, LegDash{50, -45.25}},
      BipedalDash{std::nullopt, LegDash{80, 30}},
      BipedalDash{LegDash{1e-7, 180}, std::nullopt},
      Turn{-12.3456789},
      TurnNeck{90},
      Kick{100, -37.5},
      LongKick{50, 10},
      Tackle{30, std::nullopt},
      Tackle{-20, true},
      Tackle{0, false},
      Catch{-0.0},
      Move{-10.5, 3.25},
      ChangeView{ViewWidth::kWide, std::nullopt},
      ChangeView{ViewWidth::kNarrow, ViewQuality::kLow},
      Say{"hello (world) 1+2*3/4?<>_-.", true},
      Say{"pass to 7", false},
      SenseBodyRequest{},
      Score{},
      Bye{},
      Done{},
      PointTo{true, 12.5, -45},
      PointTo{false, 0, 0},
      AttentionTo{true, TeamRef::kOur, "", 5},
      AttentionTo{true, TeamRef::kOpp, "", 11},
      AttentionTo{true, TeamRef::kLeft, "", 1},
      AttentionTo{true, TeamRef::kRight, "", 2},
      AttentionTo{true, TeamRef::kNamed, "HELIOS", 3},
      AttentionTo{false, TeamRef::kNone, "", 0},
      Ear{true, TeamRef::kNone, "", EarMode::kUnspecified},
      Ear{false, TeamRef::kOur, "", EarMode::kPartial},
      Ear{true, TeamRef::kNamed, "base", EarMode::kComplete},
      Ear{true, TeamRef::kNone, "", EarMode::kComplete},
      Ear{true, TeamRef::kOpp, "", EarMode::kUnspecified},
      Clang{7, 8},
      Compression{9},
      SynchSee{},
      GaussianSee{},
      ChangeFocus{20.5, -10},
  };
}

TEST(PlayerCommands, EveryCommandRoundTrips) {
  for (const Command& c : AllCommands()) {
    const std::string text = ToText(c);
    const Command back = ParseOne(text);
    EXPECT_EQ(back, c) << text;
    EXPECT_EQ(ToText(back), text);
  }
}

TEST(PlayerCommands, AllInOneDatagramRoundTrips) {
  const std::vector<Command> all = AllCommands();
  std::string text;
  Write(all, &text);
  text.push_back('\0');
  EXPECT_EQ(Parse(text), all);
}

TEST(PlayerCommands, CanonicalText) {
  EXPECT_EQ(ToText(Command{Dash{100, std::nullopt}}), "(dash 100)");
  EXPECT_EQ(ToText(Command{Dash{-35.5, 90}}), "(dash -35.5 90)");
  EXPECT_EQ(ToText(Command{BipedalDash{LegDash{100, 0}, LegDash{50, -45}}}),
            "(dash (l 100 0) (r 50 -45))");
  EXPECT_EQ(ToText(Command{Tackle{30, true}}), "(tackle 30 on)");
  EXPECT_EQ(ToText(Command{Say{"hi", true}}), "(say \"hi\")");
  EXPECT_EQ(ToText(Command{Say{"hi", false}}), "(say hi)");
  EXPECT_EQ(ToText(Command{Ear{false, TeamRef::kOur, "", EarMode::kPartial}}),
            "(ear (off our partial))");
  EXPECT_EQ(ToText(Command{Clang{7, 8}}), "(clang (ver 7 8))");
  EXPECT_EQ(ToText(Command{PointTo{false, 0, 0}}), "(pointto off)");
  EXPECT_EQ(ToText(Command{Turn{12.3456789}}), "(turn 12.3456789)");  // exact, not 6 digits
}

TEST(PlayerCommands, GrammarForms) {
  EXPECT_EQ(Parse("(dash 100)(done)"), (std::vector<Command>{Dash{100, std::nullopt}, Done{}}));
  EXPECT_EQ(ParseOne("(dash (r 50 10) (l 80 -5))"),
            Command(BipedalDash{LegDash{80, -5}, LegDash{50, 10}}));
  EXPECT_EQ(ParseOne("(dash (left 1 2))"), Command(BipedalDash{LegDash{1, 2}, std::nullopt}));
  EXPECT_EQ(ParseOne("(dash (right 1 2))"), Command(BipedalDash{std::nullopt, LegDash{1, 2}}));
  EXPECT_EQ(ParseOne("(dash 1e2 +.5)"), Command(Dash{100, 0.5}));
  EXPECT_EQ(ParseOne("(tackle 10 true)"), Command(Tackle{10, true}));
  EXPECT_EQ(ParseOne("(tackle 10 false)"), Command(Tackle{10, false}));
  EXPECT_EQ(ParseOne("(tackle 10 off)"), Command(Tackle{10, false}));
  EXPECT_EQ(ParseOne("(change_view normal high)"),
            Command(ChangeView{ViewWidth::kNormal, ViewQuality::kHigh}));
  EXPECT_EQ(ParseOne("(say hello world)"), Command(Say{"hello world", false}));
  EXPECT_EQ(ParseOne("(say hi (there))"), Command(Say{"hi (there)", false}));
  EXPECT_EQ(ParseOne("(ear (on p))"), Command(Ear{true, TeamRef::kNone, "", EarMode::kPartial}));
  EXPECT_EQ(ParseOne("(ear (on left c))"),
            Command(Ear{true, TeamRef::kLeft, "", EarMode::kComplete}));
  EXPECT_EQ(ParseOne("(attentionto right 4)"), Command(AttentionTo{true, TeamRef::kRight, "", 4}));
  EXPECT_EQ(ParseOne("  ( turn\t30 )\n"), Command(Turn{30}));
  EXPECT_EQ(ParseOne("(move -0 0)"), Command(Move{-0.0, 0}));
  EXPECT_TRUE(std::signbit(std::get<Move>(ParseOne("(move -0 0)")).x));
  EXPECT_EQ(ParseOne(std::string_view("(done)\0\0", 8)), Command(Done{}));
}

TEST(PlayerCommands, ReusableScratch) {
  SexpDocument scratch;
  std::vector<Command> out;
  ASSERT_OK(ParsePlayerCommands("(turn 5)(done)", &scratch, &out));
  EXPECT_EQ(out.size(), 2u);
  ASSERT_FALSE(ParsePlayerCommands("(turn x)", &scratch, &out).ok());
  EXPECT_TRUE(out.empty());
  ASSERT_OK(ParsePlayerCommands("(kick 10 20)", &scratch, &out));
  EXPECT_EQ(out, (std::vector<Command>{Kick{10, 20}}));
}

TEST(PlayerCommands, RejectionsAreIllegalCommandForm) {
  struct Case {
    std::string text;
    uint32_t position;
    std::string_view reason;
  };
  const Case cases[] = {
      {"(kick 100)", 9, "missing number"},  // both args required
      {"(dash)", 5, "missing number"},
      {"(dash 1 2 3)", 10, "too many arguments"},
      {"(dash abc)", 6, "expected a number"},
      {"(dash nan)", 6, "expected a number"},
      {"(dash inf)", 6, "expected a number"},
      {"(dash 1.)", 6, "expected a number"},
      {"(dash 1e999)", 6, "number out of range"},  // huge numbers
      {"(dash 99999999999)", 6, "integer out of range"},
      {"(dash (l 1 2) (l 3 4))", 14, "leg given twice"},
      {"(dash (x 1 2))", 6, "expected a leg (l P D) or (r P D)"},
      {"(dash (l 1))", 10, "missing number"},
      {"(turn \"5\")", 7, "expected a number"},
      {"(tackle 10 maybe)", 11, "expected on, off, true or false"},
      {"(change_view wide medium)", 18, "expected high or low"},
      {"(change_view huge)", 13, "expected narrow, normal or wide"},
      {"(compression 1.5)", 13, "expected an integer"},
      {"(say)", 4, "missing message"},
      {"(say \"\")", 6, "invalid say message"},
      {"(say \"a,b\")", 6, "invalid say message"},
      {"(say a \"b\")", 8, "invalid say message"},
      {"(clang (ver 7))", 13, "missing integer"},
      {"(clang (version 7 8))", 8, "unexpected item"},
      {"(attentionto our)", 16, "missing integer"},
      {"(attentionto on 3)", 13, "expected a team"},
      {"(ear on)", 5, "expected a list"},
      {"(ear (maybe))", 6, "expected on or off"},
      {"(ear (on our full))", 13, "expected partial or complete"},
      {"(pointto 1)", 10, "missing number"},
      {"(fly 1 2)", 1, "unknown command"},    // rcssserver: illegal_command_form too
      {"(init team)", 1, "unknown command"},  // init is not a command on the player port
      {"()", 0, "empty command"},
      {"((dash) 1)", 1, "expected a command name"},
      {"(dash 100)(bad)", 11, "unknown command"},  // one bad command rejects the datagram
      {"(dash 100", 0, "unbalanced '('"},          // unbalanced parens
      {"(dash 100))", 10, "unbalanced ')'"},
      {"", 0, "empty message"},
      {std::string("(dash \0 100)", 12), 6, "embedded NUL"},
      {"(dash 100) x", 11, "token outside a list"},
  };
  for (const Case& c : cases) {
    const Rejection why = Reject(c.text);
    EXPECT_EQ(why.reply, ErrorReply::kIllegalCommandForm) << c.text;
    EXPECT_EQ(why.position, c.position) << c.text;
    EXPECT_EQ(why.reason, c.reason) << c.text;
  }
  auto r = ParsePlayerCommands("(kick 100)");
  EXPECT_EQ(r.status().message(), "illegal_command_form at byte 9: missing number");
}

TEST(PlayerCommands, HostileInputIsRejectedCleanly) {
  EXPECT_EQ(Reject(std::string(100000, '(')).reason, "message too long");
  EXPECT_EQ(Reject(std::string(60000, '(')).reason, "nesting too deep");
  std::string garbage(64 * 1024, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 131 + 7) % 256);
  EXPECT_EQ(Reject(garbage).reason, "message too long");
  garbage.resize(60000);
  EXPECT_FALSE(ParsePlayerCommands(garbage).ok());
  std::string many;
  for (int i = 0; i < 9000; ++i) many += "(done)";
  EXPECT_EQ(Reject(many).reason, "too many tokens");
  std::string long_atom = "(dash " + std::string(50000, '1') + ")";
  EXPECT_EQ(Reject(long_atom).reason, "integer out of range");
  std::string long_real = "(dash 0." + std::string(50000, '1') + ")";
  EXPECT_OK(ParsePlayerCommands(long_real));
}

TEST(PlayerConnect, InitAndReconnect) {
  auto r = ParsePlayerConnect("(init HELIOS (version 15))");
  ASSERT_OK(r);
  EXPECT_EQ(std::get<Init>(*r), (Init{"HELIOS", 15.0, false}));
  r = ParsePlayerConnect(std::string_view("(init base (version 19) (goalie))\0", 34));
  ASSERT_OK(r);
  EXPECT_EQ(std::get<Init>(*r), (Init{"base", 19.0, true}));
  r = ParsePlayerConnect("(init base (goalie) (version 18.5))");
  ASSERT_OK(r);
  EXPECT_EQ(std::get<Init>(*r), (Init{"base", 18.5, true}));
  r = ParsePlayerConnect("(init base)");
  ASSERT_OK(r);
  EXPECT_EQ(std::get<Init>(*r), (Init{"base", std::nullopt, false}));
  r = ParsePlayerConnect("(init 2024)");  // digits are team characters
  ASSERT_OK(r);
  EXPECT_EQ(std::get<Init>(*r).team, "2024");
  r = ParsePlayerConnect("(init a.b/c:d@[e]^_)");  // scanf's "+-_" range
  ASSERT_OK(r);
  r = ParsePlayerConnect("(reconnect base 7)");
  ASSERT_OK(r);
  EXPECT_EQ(std::get<Reconnect>(*r), (Reconnect{"base", 7}));

  for (const Connect& c : {Connect{Init{"HELIOS", 15.0, true}}, Connect{Init{"x", {}, false}},
                           Connect{Reconnect{"base", 3}}}) {
    std::string text;
    Write(c, &text);
    auto back = ParsePlayerConnect(text);
    ASSERT_OK(back) << text;
    EXPECT_EQ(*back, c);
  }
  EXPECT_EQ(ToText(Init{"HELIOS", 15.0, true}), "(init HELIOS (version 15) (goalie))");
}

TEST(PlayerConnect, ErrorsAsTheStadiumAnswers) {
  struct Case {
    std::string text;
    ErrorReply reply;
  };
  const Case cases[] = {
      {"(dash 100)", ErrorReply::kUnknownCommand},
      {"(init)", ErrorReply::kUnknownCommand},
      {"garbage", ErrorReply::kUnknownCommand},
      {"", ErrorReply::kUnknownCommand},
      {"(init (version 15))", ErrorReply::kIllegalTeamname},
      {"(init \"base\")", ErrorReply::kIllegalTeamname},
      {"(init !base)", ErrorReply::kIllegalTeamname},
      {"(init ba!se)", ErrorReply::kIllegalTeamnameOrTooLongTeamname},
      {"(init abcdefghijklmnop)", ErrorReply::kIllegalTeamnameOrTooLongTeamname},  // 16 chars
      {"(init base (version))", ErrorReply::kIllegalCommandForm},
      {"(init base (version x))", ErrorReply::kIllegalCommandForm},
      {"(init base (version nan))", ErrorReply::kIllegalCommandForm},
      {"(init base (keeper))", ErrorReply::kIllegalCommandForm},
      {"(init base junk)", ErrorReply::kIllegalCommandForm},
      {"(init base (version 15)", ErrorReply::kIllegalCommandForm},
      {"(init base)(done)", ErrorReply::kIllegalCommandForm},
      {"(reconnect base)", ErrorReply::kIllegalCommandForm},
      {"(reconnect base x)", ErrorReply::kIllegalCommandForm},
  };
  for (const Case& c : cases) {
    Rejection why;
    auto r = ParsePlayerConnect(c.text, &why);
    EXPECT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(why.reply, c.reply) << c.text << ": " << r.status().ToString();
  }
  EXPECT_OK(ParsePlayerConnect("(init abcdefghijklmno)"));  // 15 chars
}

}  // namespace
}  // namespace mimic::rcss
