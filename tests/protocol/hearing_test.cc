// Hearing as rcssserver 19 does it (AudioSenderPlayerv8): hear capacity per team, ear on/off for
// complete and partial messages, audio_cut_dist, the attention target first, say length.
#include <gtest/gtest.h>

#include <regex>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

std::string Z(std::string s) {
  return s + '\0';
}

// Left players A1-A3 and a right player B1, all within 10 m of A3; then play on.
class Hearing : public ::testing::Test {
 protected:
  Hearing() : match_(Params(), 3) {
    std::vector<Outgoing> out;
    for (int i = 0; i < 3; ++i) a_[i] = *match_.ConnectPlayer(Z("(init A (version 19))"), &out);
    b_ = *match_.ConnectPlayer(Z("(init B (version 19))"), &out);
    match_.ConnectTrainer(Z("(init (version 15))"), &out);
    Trainer("(move (player A 1) 0 0 0 0 0)");
    Trainer("(move (player A 2) 5 0 0 0 0)");
    Trainer("(move (player A 3) 0 5 0 0 0)");
    Trainer("(move (player B 1) 5 5 0 0 0)");
    Trainer("(change_mode play_on)");
  }
  static soccer::ServerParams Params() {
    soccer::ServerParams p;
    p.DisableNoise();
    p.coach_w_referee = true;
    return p;
  }
  void Trainer(const std::string& c) {
    std::vector<Outgoing> out;
    bool done = false;
    match_.HandleTrainer(Z(c), &out, &done);
  }
  std::vector<std::string> Player(sim::PlayerId id, const std::string& c) {
    std::vector<Outgoing> out;
    bool done = false, bye = false;
    match_.HandlePlayer(id, Z(c), &out, &done, &bye);
    std::vector<std::string> texts;
    for (const Outgoing& o : out) texts.push_back(o.text);
    return texts;
  }
  // A step, then what `listener` hears.
  std::vector<std::string> HeardBy(sim::PlayerId listener) {
    std::vector<Outgoing> out;
    match_.Step(&out);
    out.clear();
    match_.CycleMessages(&out);
    std::vector<std::string> heard;
    for (const Outgoing& o : out) {
      if (o.to == listener && o.text.rfind("(hear ", 0) == 0) heard.push_back(o.text);
    }
    return heard;
  }
  Match match_;
  sim::PlayerId a_[3] = {-1, -1, -1};
  sim::PlayerId b_ = -1;
};

TEST_F(Hearing, OneFullMessageATeamACycleTheRestDroppedUnlessPartial) {
  Player(a_[0], "(say one)");
  Player(a_[1], "(say two)");
  auto heard = HeardBy(a_[2]);
  ASSERT_EQ(heard.size(), 1u) << "hear_max 1: one teammate's message, the other dropped";
  EXPECT_TRUE(std::regex_match(heard[0], std::regex(R"(\(hear 1 -?\d+ our (1 "one"|2 "two")\))")))
      << heard[0];
  // The capacity is back the next step.
  Player(a_[0], "(say again)");
  heard = HeardBy(a_[2]);
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_TRUE(std::regex_match(heard[0], std::regex(R"(\(hear 2 -8\d our 1 "again"\))")))
      << heard[0];
  // With partial messages on, the second teammate is a notice without its words.
  EXPECT_TRUE(Player(a_[2], "(ear (on our partial))").empty());
  Player(a_[0], "(say one)");
  Player(a_[1], "(say two)");
  heard = HeardBy(a_[2]);
  ASSERT_EQ(heard.size(), 2u);
  const bool first_full = heard[0].find('"') != std::string::npos;
  const std::string& notice = first_full ? heard[1] : heard[0];
  EXPECT_TRUE(notice == "(hear 3 our 1)" || notice == "(hear 3 our 2)") << notice;
}

TEST_F(Hearing, EarOffForATeamHearsNothingOfIt) {
  Player(b_, "(say hi)");
  auto heard = HeardBy(a_[2]);
  ASSERT_EQ(heard.size(), 1u) << "opponents are heard by default, in full";
  EXPECT_EQ(heard[0].find("opp \"hi\")"), heard[0].size() - 9) << heard[0];
  Player(a_[2], "(ear (off opp))");
  Player(b_, "(say hi)");
  EXPECT_TRUE(HeardBy(a_[2]).empty()) << "(ear (off opp)): nothing of the opponents";
  Player(a_[0], "(say mate)");
  EXPECT_EQ(HeardBy(a_[2]).size(), 1u) << "teammates still heard";
  EXPECT_EQ(Player(a_[2], "(ear (off Nobody))"),
            std::vector<std::string>{"(error no team with name Nobody)"});
}

TEST_F(Hearing, TheAttentionTargetIsHeardFirst) {
  Player(a_[2], "(attentionto our 2)");
  for (int round = 0; round < 20; ++round) {
    Player(a_[0], "(say one)");
    Player(a_[1], "(say two)");
    const auto heard = HeardBy(a_[2]);
    ASSERT_EQ(heard.size(), 1u);
    EXPECT_NE(heard[0].find("our 2 \"two\""), std::string::npos) << heard[0];
  }
}

TEST_F(Hearing, WithoutAttentionEitherTeammateMayBeHeard) {
  int first = 0;
  for (int round = 0; round < 40; ++round) {
    Player(a_[0], "(say one)");
    Player(a_[1], "(say two)");
    const auto heard = HeardBy(a_[2]);
    ASSERT_EQ(heard.size(), 1u);
    if (heard[0].find("\"one\"") != std::string::npos) ++first;
  }
  EXPECT_GT(first, 5) << "a random pick, not always the first say";
  EXPECT_LT(first, 35);
}

TEST_F(Hearing, FarAwayAndTooLongSaysAreNotHeard) {
  Trainer("(move (player A 1) -51 0 0 0 0)");  // 51 m from A3 at (0, 5): beyond audio_cut_dist
  Player(a_[0], "(say far)");
  EXPECT_TRUE(HeardBy(a_[2]).empty());
  Player(a_[1], "(say elevenchars)");  // say_msg_size is 10
  EXPECT_TRUE(HeardBy(a_[2]).empty());
  EXPECT_TRUE(HeardBy(a_[1]).empty()) << "not even by its speaker";
  Player(a_[1], "(say tencharsok)");
  EXPECT_EQ(HeardBy(a_[1]), std::vector<std::string>{"(hear 4 self \"tencharsok\")"});
}

}  // namespace
}  // namespace mimic::protocol
