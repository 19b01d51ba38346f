// HFO's trial placements (SPEC.md section 10; HFO's resetField): where the ball, the attackers
// and the defenders start. The statuses and their order are in trial_referee_test.cc.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "common/env/trial_referee.h"

namespace mimic::env {
namespace {

using soccer::Side;

// The smallest box holding every point added: where placements landed over many draws.
struct Extent {
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  void Add(Vec2 v) {
    lo_x = std::min(lo_x, v.x), hi_x = std::max(hi_x, v.x);
    lo_y = std::min(lo_y, v.y), hi_y = std::max(hi_y, v.y);
  }
};

// Where the ball of n placements (one attacker, no defenders) landed.
Extent BallExtent(TrialReferee& r, int n) {
  Extent e;
  for (int i = 0; i < n; ++i) e.Add(r.NextPlacement({11}, {}).ball);
  return e;
}

TEST(TrialReferee, PlacementsFollowHfoRanges) {
  TrialReferee r(TrialConfig{});
  for (int i = 0; i < 2000; ++i) {
    const Placement p = r.NextPlacement({11}, {{1, true}});
    EXPECT_GE(p.ball.x, 0.0);
    EXPECT_LE(p.ball.x, 10.5);
    EXPECT_GE(p.ball.y, -27.2);
    EXPECT_LE(p.ball.y, 27.2);
    ASSERT_EQ(p.players.size(), 2u);
    const Vec2 o = p.players[0].pos;
    EXPECT_GE(o.x, -0.1);
    EXPECT_LE(o.x, 52.5);
    EXPECT_LE(std::fabs(o.y), 27.2 + 1e-9);
    // Within one of the ten 10.5 m squares around the ball: at most 2 squares away on each axis.
    EXPECT_LE(std::fabs(o.x - p.ball.x), 31.5 + 1e-9);
    EXPECT_EQ(p.players[1].pos, Vec2(52.5, 0.0));  // the keeper on its goal line
  }
  EXPECT_EQ(r.episode(), 2000);
}

TEST(TrialReferee, SameSeedSamePlacements) {
  TrialConfig c;
  c.seed = 7;
  TrialReferee a(c), b(c);
  c.seed = 8;
  TrialReferee d(c);
  bool differs = false;
  for (int i = 0; i < 50; ++i) {
    const Placement pa = a.NextPlacement({1}, {}), pb = b.NextPlacement({1}, {}),
                    pd = d.NextPlacement({1}, {});
    EXPECT_EQ(pa.ball, pb.ball);
    EXPECT_EQ(pa.players[0].pos, pb.players[0].pos);
    differs |= !(pa.ball == pd.ball);
  }
  EXPECT_TRUE(differs);
}

TEST(TrialReferee, OffenseOnBall) {
  TrialConfig c;
  c.offense_on_ball = 1;
  TrialReferee r(c);
  const Placement p = r.NextPlacement({11, 7}, {});
  EXPECT_EQ(p.players[0].pos, p.ball - Vec2(0.1, 0.0));
}

// ---------------------------------------------------------------------------------------------
// Every rule of HFORef (HFO's patched rcssserver, referee.cpp: HFORef::analyse and resetField),
// one test or more each. Distances, lines and limits are written out as numbers rather than read
// from TrialReferee's constants, so that a changed constant fails a test.

// The 10.5 m square (in units of 0.1 * pitch length, on both axes) around the ball that an
// attacker was placed in: HFO's offset for that attacker, when no clamp moved it.
std::pair<int, int> Square(Vec2 pos, Vec2 ball) {
  return {static_cast<int>(std::floor((pos.x - ball.x) / 10.5)),
          static_cast<int>(std::floor((pos.y - ball.y) / 10.5))};
}

const std::set<std::pair<int, int>> kHfoSquares = {{-1, -1}, {-1, 1},  {1, 1},  {1, -1}, {0, 2},
                                                   {0, -2},  {-2, -2}, {-2, 2}, {2, 2},  {2, -2}};
const std::vector<int> kTenAttackers = {11, 7, 8, 9, 10, 6, 3, 2, 4, 5};

// Ball fractions that put the ball at (21, -5.1): all ten squares then fit inside the clamps
// (x from 0 to 52.5, y from -26.1 to 26.4), so every attacker shows its offset.
TrialConfig CentredBall(uint64_t seed) {
  TrialConfig c;
  c.min_ball_x = c.max_ball_x = 0.4;
  c.min_ball_y = c.max_ball_y = -0.15;
  c.seed = seed;
  return c;
}

// --- Placement (resetField) ---

TEST(TrialReferee, BallIsDrawnFromTheConfiguredFractionsOfTheHalfField) {
  TrialConfig fixed;
  fixed.min_ball_x = fixed.max_ball_x = 0.4;   // 0.4 * 52.5
  fixed.min_ball_y = fixed.max_ball_y = -0.5;  // -0.5 * 34
  TrialReferee f(fixed);
  for (int i = 0; i < 20; ++i) {
    const Placement p = f.NextPlacement({11}, {});
    EXPECT_NEAR(p.ball.x, 21.0, 1e-9);
    EXPECT_NEAR(p.ball.y, -17.0, 1e-9);
  }
  TrialConfig c;
  c.min_ball_x = 0.2, c.max_ball_x = 0.6;  // [10.5, 31.5]
  c.min_ball_y = 0.1, c.max_ball_y = 0.3;  // [3.4, 10.2]
  c.seed = 11;
  TrialReferee r(c);
  const Extent e = BallExtent(r, 2000);
  EXPECT_GE(e.lo_x, 10.5);
  EXPECT_LT(e.lo_x, 11.5);
  EXPECT_LE(e.hi_x, 31.5);
  EXPECT_GT(e.hi_x, 30.5);
  EXPECT_GE(e.lo_y, 3.4);
  EXPECT_LT(e.lo_y, 3.9);
  EXPECT_LE(e.hi_y, 10.2);
  EXPECT_GT(e.hi_y, 9.7);
}

TEST(TrialReferee, BallFractionsAreClampedToTheHalfField) {
  TrialConfig c;
  c.min_ball_x = -1.0, c.max_ball_x = 3.0;  // clamped to [0, 1] of 52.5
  c.min_ball_y = -2.0, c.max_ball_y = 2.0;  // clamped to [-1, 1] of 34
  c.seed = 12;
  TrialReferee r(c);
  const Extent e = BallExtent(r, 2000);
  EXPECT_GE(e.lo_x, 0.0);
  EXPECT_LT(e.lo_x, 2.5);
  EXPECT_LE(e.hi_x, 52.5);
  EXPECT_GT(e.hi_x, 50.0);
  EXPECT_GE(e.lo_y, -34.0);
  EXPECT_LT(e.lo_y, -32.0);
  EXPECT_LE(e.hi_y, 34.0);
  EXPECT_GT(e.hi_y, 32.0);
}

// HFORef raises the maximum to the minimum (max_ball_x = max(max_ball_x, min_ball_x), same for
// y), so the ball goes to the minimum (TrialReferee once drew from the inverted range).
TEST(TrialReferee, BallRangeWithTheMaximumBelowTheMinimumUsesTheMinimum) {
  TrialConfig c;
  c.min_ball_x = 0.5, c.max_ball_x = 0.2;
  c.min_ball_y = 0.5, c.max_ball_y = -0.5;
  TrialReferee r(c);
  const Placement p = r.NextPlacement({11}, {});
  EXPECT_NEAR(p.ball.x, 26.25, 1e-9);
  EXPECT_NEAR(p.ball.y, 17.0, 1e-9);
}

TEST(TrialReferee, AttackersStartInTheTenShuffledSquaresAroundTheBall) {
  TrialReferee r(CentredBall(3));
  std::set<std::pair<int, int>> first_attacker_squares;
  for (int i = 0; i < 300; ++i) {
    const Placement p = r.NextPlacement(kTenAttackers, {});
    ASSERT_EQ(p.players.size(), 10u);
    std::set<std::pair<int, int>> squares;
    for (size_t k = 0; k < p.players.size(); ++k) {
      EXPECT_EQ(p.players[k].side, Side::kLeft);
      EXPECT_EQ(p.players[k].unum, kTenAttackers[k]);  // roster order
      squares.insert(Square(p.players[k].pos, p.ball));
    }
    // Attacker k takes the k-th of the ten offsets: each square once. The square is 10.5 m on
    // both axes (0.1 * pitch length, also for y).
    ASSERT_EQ(squares, kHfoSquares) << "placement " << i;
    first_attacker_squares.insert(Square(p.players[0].pos, p.ball));
  }
  // The offsets are shuffled at every reset: the first attacker visits all ten squares.
  EXPECT_EQ(first_attacker_squares, kHfoSquares);
}

TEST(TrialReferee, AttackersAreClampedToTheHfoArea) {
  // Ball on the half line at the top of the y range: squares behind or above it get clamped to
  // x = -0.1 and y = 27.2.
  TrialConfig c;
  c.min_ball_x = c.max_ball_x = 0.0;
  c.min_ball_y = c.max_ball_y = 0.8;
  TrialReferee r(c);
  int at_x_min = 0, at_y_max = 0;
  for (int i = 0; i < 100; ++i) {
    for (const auto& pl : r.NextPlacement(kTenAttackers, {}).players) {
      EXPECT_GE(pl.pos.x, -0.1);
      EXPECT_LE(pl.pos.y, 27.2 + 1e-9);
      at_x_min += pl.pos.x == -0.1;
      at_y_max += std::fabs(pl.pos.y - 27.2) < 1e-9;
    }
  }
  EXPECT_GT(at_x_min, 0);
  EXPECT_GT(at_y_max, 0);
  // Ball on the goal line at the bottom: clamped to x = 52.5 and y = -27.2.
  c.min_ball_x = c.max_ball_x = 1.0;
  c.min_ball_y = c.max_ball_y = -0.8;
  TrialReferee s(c);
  int at_x_max = 0, at_y_min = 0;
  for (int i = 0; i < 100; ++i) {
    for (const auto& pl : s.NextPlacement(kTenAttackers, {}).players) {
      EXPECT_LE(pl.pos.x, 52.5);
      EXPECT_GE(pl.pos.y, -27.2 - 1e-9);
      at_x_max += pl.pos.x == 52.5;
      at_y_min += std::fabs(pl.pos.y + 27.2) < 1e-9;
    }
  }
  EXPECT_GT(at_x_max, 0);
  EXPECT_GT(at_y_min, 0);
}

TEST(TrialReferee, OffenseOnBallPutsTheKthAttackerJustBehindTheBall) {
  for (int k = 1; k <= 3; ++k) {
    TrialConfig c;
    c.offense_on_ball = k;
    c.seed = static_cast<uint64_t>(k);
    TrialReferee r(c);
    for (int i = 0; i < 50; ++i) {
      const Placement p = r.NextPlacement({11, 7, 8}, {});
      ASSERT_EQ(p.players.size(), 3u);
      for (int j = 0; j < 3; ++j) {
        const bool on_ball = p.players[static_cast<size_t>(j)].pos == p.ball - Vec2(0.1, 0.0);
        EXPECT_EQ(on_ball, j == k - 1) << "offense_on_ball " << k << ", attacker " << j;
      }
    }
  }
}

TEST(TrialReferee, OffenseOnBallBeyondTheRosterPicksOneAttackerAtRandom) {
  TrialConfig c;
  c.offense_on_ball = 4;  // only 3 attackers
  c.seed = 4;
  TrialReferee r(c);
  int chosen[3] = {0, 0, 0};
  for (int i = 0; i < 300; ++i) {
    const Placement p = r.NextPlacement({11, 7, 8}, {});
    int on_ball = 0;
    for (int j = 0; j < 3; ++j) {
      if (p.players[static_cast<size_t>(j)].pos == p.ball - Vec2(0.1, 0.0)) ++on_ball, ++chosen[j];
    }
    ASSERT_EQ(on_ball, 1) << "placement " << i;
  }
  for (int j = 0; j < 3; ++j) EXPECT_GT(chosen[j], 50) << "attacker " << j;
}

TEST(TrialReferee, NoAttackerStartsOnTheBallUnlessOffenseOnBallIsPositive) {
  for (int k : {0, -1}) {
    TrialConfig c;
    c.offense_on_ball = k;
    TrialReferee r(c);
    for (int i = 0; i < 200; ++i) {
      const Placement p = r.NextPlacement({11, 7, 8}, {});
      for (const auto& pl : p.players) EXPECT_FALSE(pl.pos == p.ball - Vec2(0.1, 0.0)) << k;
    }
  }
}

TEST(TrialReferee, AttackerOnTheBallStillTakesItsOffsetSlot) {
  // Same seed, with and without the first attacker on the ball: the ball and the shuffle are
  // drawn first, and attacker k keeps the k-th offset either way.
  TrialConfig on = CentredBall(5);
  on.offense_on_ball = 1;
  TrialReferee a(CentredBall(5)), b(on);
  for (int i = 0; i < 100; ++i) {
    const Placement pa = a.NextPlacement(kTenAttackers, {});
    const Placement pb = b.NextPlacement(kTenAttackers, {});
    ASSERT_EQ(pa.ball, pb.ball);
    EXPECT_EQ(pb.players[0].pos, pb.ball - Vec2(0.1, 0.0));
    for (size_t k = 1; k < 10; ++k) {
      EXPECT_EQ(Square(pa.players[k].pos, pa.ball), Square(pb.players[k].pos, pb.ball))
          << "placement " << i << ", attacker " << k;
    }
  }
}

TEST(TrialReferee, DefendersStartNearTheirGoalAndTheKeeperOnTheLine) {
  TrialReferee r(TrialConfig{});
  Extent e;
  for (int i = 0; i < 2000; ++i) {
    const Placement p = r.NextPlacement({11}, {{1, true}, {2, false}, {3, false}});
    ASSERT_EQ(p.players.size(), 4u);
    EXPECT_EQ(p.players[0].side, Side::kLeft);
    EXPECT_EQ(p.players[1].pos, Vec2(52.5, 0.0));
    for (size_t k = 1; k < 4; ++k) {
      EXPECT_EQ(p.players[k].side, Side::kRight);
      EXPECT_EQ(p.players[k].unum, static_cast<int>(k));
    }
    for (size_t k = 2; k < 4; ++k) e.Add(p.players[k].pos);
  }
  // Non-goalie defenders: x = U(42, 52.5), y = U(-27.2, 27.2).
  EXPECT_GE(e.lo_x, 42.0);
  EXPECT_LT(e.lo_x, 43.0);
  EXPECT_LE(e.hi_x, 52.5);
  EXPECT_GT(e.hi_x, 51.5);
  EXPECT_GE(e.lo_y, -27.2 - 1e-9);
  EXPECT_LT(e.lo_y, -25.0);
  EXPECT_LE(e.hi_y, 27.2 + 1e-9);
  EXPECT_GT(e.hi_y, 25.0);
}

TEST(TrialReferee, TheGoalieFlagPicksWhoStartsOnTheGoalLine) {
  // resetField places the defender that is a goalie on (52.5, 0), whatever its unum.
  TrialReferee r(TrialConfig{});
  for (int i = 0; i < 50; ++i) {
    const Placement p = r.NextPlacement({11}, {{5, true}, {1, false}});
    EXPECT_EQ(p.players[1].pos, Vec2(52.5, 0.0));
    EXPECT_FALSE(p.players[2].pos == Vec2(52.5, 0.0));
    EXPECT_GE(p.players[2].pos.x, 42.0);
  }
}
}  // namespace
}  // namespace mimic::env
