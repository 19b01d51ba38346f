// HFO's trial rules (SPEC.md section 10): placements, statuses and their order.
#include "common/env/trial_referee.h"

#include <gtest/gtest.h>

namespace mimic::env {
namespace {

using soccer::Side;
using world::TrialStatus;

struct View {
  std::vector<RefereePlayer> players;
  RefereeView At(int64_t t, Vec2 ball, bool play_on = true) const {
    return {t, play_on, ball, players.data(), static_cast<int>(players.size())};
  }
};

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
    const Placement pa = a.NextPlacement({1}, {}), pb = b.NextPlacement({1}, {}), pd = d.NextPlacement({1}, {});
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

TEST(TrialReferee, GoalOnlyThroughTheMouth) {
  View v{{{Side::kLeft, 1, false, {40, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {52.5, 7.0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(2, {53.0, 7.06})), TrialStatus::kGoal);  // crosses at |y| <= 7.07
  r.BeginTrial(10, {52.0, 7.2});
  EXPECT_EQ(r.Analyse(v.At(11, {53.0, 7.3})), TrialStatus::kInGame);  // wide: not a goal...
  EXPECT_EQ(r.Analyse(v.At(12, {53.5, 7.3})), TrialStatus::kOutOfBounds);  // ...out, one cycle late
}

TEST(TrialReferee, OutOfBoundsUsesThePreviousBallPosition) {
  View v{{{Side::kLeft, 1, false, {20, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {20, 33.9});
  EXPECT_EQ(r.Analyse(v.At(1, {20, 34.5})), TrialStatus::kInGame);   // out now, counted next cycle
  EXPECT_EQ(r.Analyse(v.At(2, {20, 34.9})), TrialStatus::kOutOfBounds);
  r.BeginTrial(3, {0.5, 0});
  EXPECT_EQ(r.Analyse(v.At(4, {-0.2, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(5, {-0.4, 0})), TrialStatus::kOutOfBounds);  // behind the half line
}

TEST(TrialReferee, KeeperNearTheBallCapturesAtOnce) {
  View v{{{Side::kLeft, 1, false, {30, 0}}, {Side::kRight, 1, true, {50, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {45, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {48.8, 0})), TrialStatus::kInGame);              // 1.2 away
  EXPECT_EQ(r.Analyse(v.At(2, {49.0, 0})), TrialStatus::kCapturedByDefense);  // 1.0 < 1.085
  EXPECT_EQ(r.holder_side(), Side::kRight);
  EXPECT_EQ(r.holder_unum(), 1);
}

TEST(TrialReferee, DefenderCapturesAfterTwoCyclesOfContact) {
  View v{{{Side::kLeft, 11, false, {30, 0}}, {Side::kRight, 2, false, {40, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40.5, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {40.5, 0})), TrialStatus::kInGame);  // take_time 1
  EXPECT_EQ(r.Analyse(v.At(2, {40.5, 0})), TrialStatus::kInGame);  // take_time 2
  EXPECT_EQ(r.Analyse(v.At(3, {40.5, 0})), TrialStatus::kCapturedByDefense);
  // An attacker near the ball resets take_time.
  r.BeginTrial(10, {40.5, 0});
  EXPECT_EQ(r.Analyse(v.At(11, {40.5, 0})), TrialStatus::kInGame);
  View w{{{Side::kLeft, 11, false, {35, 0}}, {Side::kRight, 2, false, {40, 0}}}};
  EXPECT_EQ(r.Analyse(w.At(12, {35.5, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(w.At(13, {40.5, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(w.At(14, {40.5, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(w.At(15, {40.5, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, OutOfTime) {
  View v{{{Side::kLeft, 1, false, {0, 0}}}};
  TrialConfig c;
  TrialReferee r(c);
  r.BeginTrial(0, {30, 0});
  // Nobody touches the ball: more than 100 untouched cycles end the trial.
  int t = 1;
  for (; t <= 101; ++t) ASSERT_EQ(r.Analyse(v.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(v.At(t, {30, 0})), TrialStatus::kOutOfTime);
  // With touches, the trial still ends after frames-per-trial = 1000.
  View near{{{Side::kLeft, 1, false, {30, 0.5}}}};
  r.BeginTrial(1000, {30, 0});
  for (t = 1001; t <= 2000; ++t) ASSERT_EQ(r.Analyse(near.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(near.At(t, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, NothingEndsOutsidePlayOn) {
  View v{{{Side::kLeft, 1, false, {20, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {20, 40});
  EXPECT_EQ(r.Analyse(v.At(1, {20, 40}, false)), TrialStatus::kInGame);
}

}  // namespace
}  // namespace mimic::env
