// Whatever numbers players and the trainer send (the parser takes any finite value up to 1e300),
// every number mimic-server writes stays finite: sense_body, fullstate, the trainer's see_global
// and hear lines, cycle after cycle; and so does the World's state. Arguments rcssserver clamps
// to a range (dash, turn, kick, tackle, catch) are clamped there; coordinates, velocities and the
// arm's distance, which rcssserver leaves unbounded, are clamped to +-sim::kMaxCommandMagnitude.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "sim/protocol/match.h"
#include "tests/testing/non_finite.h"

namespace mimic::protocol {
namespace {

std::string Z(std::string s) {
  return s + '\0';
}

bool Finite(Vec2 v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}

using test::NonFiniteToken;

struct Hostile {
  std::string name;
  std::vector<std::string> player;  // run by the left player before the first step
  std::vector<std::string>
      trainer;             // run by the trainer before the first step (after the player's)
  std::string each_cycle;  // the left player's command every cycle after
};

void PrintTo(const Hostile& h, std::ostream* os) {
  *os << h.name;
}

class FiniteOutput : public ::testing::TestWithParam<Hostile> {};

TEST_P(FiniteOutput, EveryNumberWrittenStaysFinite) {
  const Hostile& h = GetParam();
  soccer::ServerParams params;  // rcssserver's noise on
  params.coach = true;
  params.fullstate_l = true;
  params.fullstate_r = true;
  Match m(params, 3);
  std::vector<Outgoing> out;
  const sim::PlayerId a = *m.ConnectPlayer(Z("(init A (version 19))"), &out);
  const sim::PlayerId b = *m.ConnectPlayer(Z("(init B (version 19) (goalie))"), &out);
  ASSERT_TRUE(m.ConnectTrainer(Z("(init (version 19))"), &out));
  bool done = false, bye = false;
  m.HandleTrainer(Z("(eye on)"), &out, &done);
  m.HandleTrainer(Z("(ear on)"), &out, &done);
  for (const std::string& c : h.player) m.HandlePlayer(a, Z(c), &out, &done, &bye);
  for (const std::string& c : h.trainer) m.HandleTrainer(Z(c), &out, &done);
  out.clear();
  for (int cycle = 0; cycle < 8; ++cycle) {
    m.Step(&out);
    m.CycleMessages(&out);
    for (const std::string& c : {std::string("(sense_body)"), h.each_cycle}) {
      if (!c.empty()) m.HandlePlayer(a, Z(c), &out, &done, &bye);
    }
    m.HandlePlayer(b, Z("(catch 1e300)"), &out, &done, &bye);
    m.HandleTrainer(Z("(look)"), &out, &done);
    for (const Outgoing& o : out) {
      ASSERT_EQ(NonFiniteToken(o.text), "") << h.name << ", cycle " << cycle << ": " << o.text;
    }
    out.clear();
    const sim::World& w = m.world();
    ASSERT_TRUE(Finite(w.ball().pos) && Finite(w.ball().vel)) << h.name << ", cycle " << cycle;
    for (sim::PlayerId id : {a, b}) {
      const sim::Player& p = w.player(id);
      ASSERT_TRUE(Finite(p.pos) && Finite(p.vel) && Finite(p.arm_target) && std::isfinite(p.body) &&
                  std::isfinite(p.neck))
          << h.name << ", cycle " << cycle << ", player " << id;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    HostileNumbers, FiniteOutput,
    ::testing::Values(
        // The two cases.
        Hostile{"pointto far", {"(pointto 1e300 0)"}, {}, ""},
        Hostile{"ball moved at 1e300 m/cycle",
                {},
                {"(change_mode play_on)", "(move (ball) 0 0 0 1e300 0)"},
                ""},
        // The arm: distance and direction, both signs.
        Hostile{"pointto far back", {"(pointto -1e300 1e300)"}, {}, ""},
        Hostile{"pointto far, wide", {"(pointto 1e300 -1e300)"}, {}, ""},
        // Player moves before kick-off go anywhere rcssserver lets them.
        Hostile{"move far", {"(move 1e300 -1e300)"}, {}, "(dash 100)"},
        Hostile{"move far, then point", {"(move -1e300 1e300)"}, {}, "(pointto 1e300 1e300)"},
        // Trainer moves: positions and velocities of the ball and of players, each sign.
        Hostile{"ball far and fast",
                {},
                {"(change_mode play_on)", "(move (ball) 1e300 -1e300 0 -1e300 1e300)"},
                "(kick 100 0)"},
        Hostile{"ball fast, then kicked",
                {},
                {"(change_mode play_on)", "(move (ball) -51 -37 0 1e300 1e300)"},
                "(kick 1e300 1e300)"},
        Hostile{"player fast",
                {},
                {"(change_mode play_on)", "(move (player A 1) 0 0 0 1e300 -1e300)"},
                "(turn 1e300)"},
        Hostile{"player far and fast",
                {},
                {"(change_mode play_on)", "(move (player A 1) -1e300 1e300 1e300 -1e300 -1e300)"},
                "(dash -1e300 1e300)"},
        Hostile{"player and ball far apart",
                {},
                {"(change_mode play_on)", "(move (player A 1) 1e300 1e300)"},
                "(tackle 1e300 true)"},
        // Arguments rcssserver clamps to their ranges.
        Hostile{"clamped arguments",
                {"(turn_neck 1e300)", "(change_view wide high)"},
                {"(start)"},
                "(dash (l 1e300 -1e300) (r -1e300 1e300))"}),
    [](const ::testing::TestParamInfo<Hostile>& param) {
      std::string name;
      for (char c : param.param.name) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

TEST(FiniteOutput, CoordinatesVelocitiesAndTheArmAreClampedWithinTheirBound) {
  soccer::ServerParams params;
  params.coach = true;
  params.DisableNoise();
  Match m(params, 3);
  std::vector<Outgoing> out;
  const sim::PlayerId a = *m.ConnectPlayer(Z("(init A (version 19))"), &out);
  ASSERT_TRUE(m.ConnectTrainer(Z("(init (version 19))"), &out));
  bool done = false, bye = false;
  const double bound = sim::kMaxCommandMagnitude;
  m.HandleTrainer(Z("(move (ball) 1e300 -1e300 0 1e300 -2e9)"), &out, &done);
  EXPECT_EQ(m.world().ball().pos, Vec2(bound, -bound));
  EXPECT_EQ(m.world().ball().vel, Vec2(bound, -bound));
  m.HandleTrainer(Z("(move (player A 1) -1e300 7 0 3 1e300)"), &out, &done);
  EXPECT_EQ(m.world().player(a).pos, Vec2(-bound, 7));
  EXPECT_EQ(m.world().player(a).vel, Vec2(3, bound));
  m.HandleTrainer(Z("(move (player A 1) 0 0)"), &out, &done);
  m.HandlePlayer(a, Z("(pointto 1e300 0)"), &out, &done, &bye);
  EXPECT_NEAR(m.world().player(a).arm_target.Length(), bound, 1e-6 * bound);
  // Within the bound nothing changes: what rcssserver does with such values, mimic does.
  m.HandleTrainer(Z("(move (ball) 1e5 -2e5 0 -3e5 4e5)"), &out, &done);
  EXPECT_EQ(m.world().ball().pos, Vec2(1e5, -2e5));
  EXPECT_EQ(m.world().ball().vel, Vec2(-3e5, 4e5));
}

}  // namespace
}  // namespace mimic::protocol
