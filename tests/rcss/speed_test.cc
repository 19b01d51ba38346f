// Codec speed on the hot path of mimic-server and the UDP client: writing and parsing a fullstate
// (HFO 1v1: 2 players; full game: 22), a sense_body and a "(dash 100)(done)" datagram. Prints
// ns/op; fails only on a gross regression (bounds ~50x above the expected figures), so it stays
// meaningful on a loaded machine. Run: ctest -R rcss_test --verbose -R Speed
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "common/rcss/codec.h"

namespace mimic::rcss {
namespace {

// Sanitizer and unoptimized builds are many times slower: print, but do not judge.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || !defined(NDEBUG)
constexpr bool kJudge = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(undefined_behavior_sanitizer)
constexpr bool kJudge = false;
#else
constexpr bool kJudge = true;
#endif
#else
constexpr bool kJudge = true;
#endif

Fullstate MakeFullstate(int players) {
  Fullstate m;
  m.time = 1234;
  m.mode = PlayMode::kPlayOn;
  m.counts = {3, 120, 40, 0, 1, 10, 2, 0, 0};
  m.ball_pos = {12.3456, -7.65432};
  m.ball_vel = {1.23456, -0.0765432};
  m.num_players = players;
  for (int i = 0; i < players; ++i) {
    FullstatePlayer& p = m.players[i];
    p.side = i % 2 == 0 ? Side::kLeft : Side::kRight;
    p.unum = i / 2 + 1;
    p.goalie = i == 1;
    p.pos = {-9.42579 + i, 0.0428063 * i};
    p.vel = {0.229683, -0.0171225};
    p.body = -37.4567 + i;
    p.neck = 12.5;
    p.focus_point = FocusPoint{20.5, -3.25};
    p.stamina = 7945.25;
    p.effort = 0.998;
    p.recovery = 1;
    p.capacity = 130555;
  }
  return m;
}

// The best of ten batches, so that a busy machine disturbs the figure as little as possible.
template <typename F>
double NsPerOp(int iterations, F&& f) {
  double best = 1e300;
  for (int batch = 0; batch < 10; ++batch) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < iterations / 10; ++i) f();
    const auto end = std::chrono::steady_clock::now();
    best = std::min(
        best, std::chrono::duration<double, std::nano>(end - start).count() / (iterations / 10));
  }
  return best;
}

TEST(Speed, FullstateSenseBodyAndCommands) {
  SexpDocument scratch;
  ServerMessage message;
  std::string buffer;
  buffer.reserve(16384);
  for (int players : {2, 22}) {
    const Fullstate fs = MakeFullstate(players);
    const std::string text = ToText(fs);
    const double write_ns = NsPerOp(20000, [&] {
      buffer.clear();
      Write(fs, &buffer);
    });
    const double parse_ns = NsPerOp(20000, [&] {
      Status s = ParseServerMessage(text, &scratch, &message);
      if (!s.ok()) std::abort();
    });
    std::printf("fullstate %2d players (%zu bytes): write %.0f ns, parse %.0f ns\n", players,
                text.size(), write_ns, parse_ns);
    if (kJudge) {
      EXPECT_LT(write_ns, 2500.0 * players);
      EXPECT_LT(parse_ns, 5000.0 * players);
    }
  }

  SenseBody sb;
  sb.time = 1234;
  sb.stamina = 7945.25;
  sb.effort = 0.998;
  sb.capacity = 130555;
  sb.speed = 0.23;
  const std::string sb_text = ToText(sb);
  const double sb_write = NsPerOp(20000, [&] {
    buffer.clear();
    Write(sb, &buffer);
  });
  const double sb_parse = NsPerOp(20000, [&] {
    if (!ParseServerMessage(sb_text, &scratch, &message).ok()) std::abort();
  });
  std::printf("sense_body: write %.0f ns, parse %.0f ns\n", sb_write, sb_parse);

  std::vector<player::Command> commands;
  const double cmd_parse = NsPerOp(50000, [&] {
    if (!ParsePlayerCommands("(dash 100)(done)", &scratch, &commands).ok()) std::abort();
  });
  std::printf("(dash 100)(done): parse %.0f ns\n", cmd_parse);
  if (kJudge) {
    EXPECT_LT(cmd_parse, 20000.0);
  }
}

}  // namespace
}  // namespace mimic::rcss
