// Randomized robustness: thousands of mutations of valid messages and commands (byte flips,
// inserted parentheses / quotes / NULs / digits, deletions, duplications, truncations) go through
// every parser. Each must either accept, with a stable round trip, or reject cleanly (see
// stability.h); a crash or hang fails the test, and sanitizer builds make it thorough.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/rcss/stability.h"

namespace mimic::rcss {
namespace {

const std::vector<std::string>& Seeds() {
  static const std::vector<std::string> seeds = {
      "(dash 100)(done)",
      "(dash (l 100 0) (r 50 -45))",
      "(kick 100 -37.5)(turn_neck 30)",
      "(tackle 30 on)(catch -45)(move -10 5)",
      "(change_view wide low)(say \"hello (world)\")(say pass to 7)",
      "(pointto 12.5 -45)(attentionto our 5)(ear (on our partial))(clang (ver 7 8))",
      "(compression 3)(synch_see)(gaussian_see)(change_focus 20 -10)(sense_body)(score)(bye)",
      "(init HELIOS (version 19) (goalie))",
      "(reconnect base 7)",
      "(init (version 15))",
      "(move (ball) 10 -3.5 0 2.5 0)",
      "(move (player HFO_offense 1) -30 0 90 0.1 0)",
      "(change_mode play_on)",
      "(change_player_type base 4 0)",
      "(say trial 3 reset)",
      "(eye on)",
      "(sense_body 2 (view_mode high normal) (stamina 7945 1 130555) (speed 0.23 4) (head_angle "
      "0) (kick 0) (dash 1) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) "
      "(change_focus 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target l 3) "
      "(count 0)) (tackle (expires 0) (count 0)) (collision (ball) (post)) (foul (charged 0) "
      "(card none)) (focus_point 10 -5))",
      "(fullstate 2 (pmode goalie_catch_ball_l) (vmode high normal) (count 0 1 0 0 0 0 0 0 0) (arm "
      "(movable 0) (expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 0) ((p l 1 0) "
      "-9.42579 0.0428063 0.229683 0.0171225 0 0 3.5 -0.7 (focus_point 10 0) (stamina 7945 1 1 "
      "130555) t y) ((p r 1 g 0) 49.385 0 0 0 180 0 (stamina 8000 1 1 130600) f))",
      "(player_type (id 0)(player_speed_max 1.05)(stamina_inc_max 45)(kick_rand 0.1))",
      "(server_param (a 1)(b 1e+06)(c \"x y\")(d -0))",
      "(ok look 42 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 10.5 -3 0.2 0) ((p \"HFO_defense\" 1 "
      "goalie) 50 0 0 0 180 0) ((p \"a\" 7) 0.5 -0 0.01 0 -90 15 5 k r))",
      "(hear 12 -45 our 7 \"go (left)\")",
      "(hear referee 18 goal_r_1)",
      "(hear 7 (p \"base\" 3 goalie) \"hi\")",
      "(ok team_names (team l base) (team r HFO))\n",
      "(ok check_ball 42 in_field)",
      "(init l 1 before_kick_off)",
      "(error no team with name x)",
  };
  return seeds;
}

std::string Mutate(std::string s, std::mt19937_64& rng) {
  static const char kInteresting[] = "()\" \0\t\n-+.e0123456789lrgpk_";
  std::uniform_int_distribution<int> op(0, 7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<size_t> pick(0, sizeof kInteresting - 2);
  const int rounds = 1 + static_cast<int>(rng() % 4);
  for (int r = 0; r < rounds; ++r) {
    const size_t n = s.size();
    const size_t at = n == 0 ? 0 : rng() % (n + 1);
    switch (op(rng)) {
      case 0:
        if (at < n) s[at] = static_cast<char>(byte(rng));
        break;
      case 1:
        s.insert(at, 1, kInteresting[pick(rng)]);
        break;
      case 2:
        if (at < n) s.erase(at, 1 + rng() % std::min<size_t>(8, n - at));
        break;
      case 3:
        if (at < n) s.insert(at, s.substr(at, 1 + rng() % 16));
        break;
      case 4:
        s.resize(at);
        break;
      case 5:
        if (at < n) s[at] = kInteresting[pick(rng)];
        break;
      case 6:
        s.insert(at, std::string(1 + rng() % 40, '('));
        break;
      default:
        if (n > 1) std::swap(s[rng() % n], s[rng() % n]);
        break;
    }
  }
  return s;
}

TEST(Mutation, EveryParserSurvivesMutatedInput) {
  std::mt19937_64 rng(20240601);
  int accepted = 0;
  constexpr int kPerSeed = 2000;
  for (const std::string& seed : Seeds()) {
    ASSERT_EQ(testing::CheckAll(seed), "") << seed;
    for (int i = 0; i < kPerSeed; ++i) {
      const std::string input = Mutate(seed, rng);
      const std::string problem = testing::CheckAll(input);
      ASSERT_EQ(problem, "") << "input: " << input;
      if (ParsePlayerCommands(input).ok() || ParseServerMessage(input).ok() ||
          ParseTrainerCommand(input).ok()) {
        ++accepted;
      }
    }
  }
  // Some mutations must stay valid, or the test would only exercise the first error check.
  EXPECT_GT(accepted, 1000);
}

TEST(Mutation, RandomBytes) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 5000; ++i) {
    std::string s(rng() % 300, '\0');
    for (char& c : s) c = static_cast<char>(rng());
    ASSERT_EQ(testing::CheckAll(s), "");
  }
}

// The fuzzer's seed corpus and every input it ever found a bug with (tests/rcss/fuzz/).
TEST(Mutation, FuzzCorpusAndRegressions) {
  int files = 0;
  for (const char* dir : {"tests/rcss/fuzz/corpus", "tests/rcss/fuzz/regressions"}) {
    ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      std::stringstream bytes;
      bytes << in.rdbuf();
      EXPECT_EQ(testing::CheckAll(bytes.str()), "") << entry.path();
      ++files;
    }
  }
  EXPECT_GT(files, 20);
}

}  // namespace
}  // namespace mimic::rcss
