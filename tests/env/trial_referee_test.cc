// HFO's trial rules (SPEC.md section 10): statuses and their order. Placements are in
// trial_referee_placement_test.cc.
#include "common/env/trial_referee.h"

#include <gtest/gtest.h>

#include <ostream>
#include <vector>

namespace mimic::world {
// Failure messages name the status instead of printing its byte.
inline void PrintTo(TrialStatus s, std::ostream* os) {
  *os << TrialStatusName(s);
}
}  // namespace mimic::world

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

// ---------------------------------------------------------------------------------------------
// Every rule of HFORef (HFO's patched rcssserver, referee.cpp: HFORef::analyse and resetField),
// one test or more each. Distances, lines and limits are written out as numbers rather than read
// from TrialReferee's constants, so that a changed constant fails a test.

TEST(TrialReferee, GoalOnlyThroughTheMouth) {
  View v{{{Side::kLeft, 1, false, {40, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {52.5, 7.0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(2, {53.0, 7.06})), TrialStatus::kGoal);  // crosses at |y| <= 7.07
  r.BeginTrial(10, {52.0, 7.2});
  EXPECT_EQ(r.Analyse(v.At(11, {53.0, 7.3})), TrialStatus::kInGame);       // wide: not a goal...
  EXPECT_EQ(r.Analyse(v.At(12, {53.5, 7.3})), TrialStatus::kOutOfBounds);  // ...out, one cycle late
}

TEST(TrialReferee, OutOfBoundsUsesThePreviousBallPosition) {
  View v{{{Side::kLeft, 1, false, {20, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {20, 33.9});
  EXPECT_EQ(r.Analyse(v.At(1, {20, 34.5})), TrialStatus::kInGame);  // out now, counted next cycle
  EXPECT_EQ(r.Analyse(v.At(2, {20, 34.9})), TrialStatus::kOutOfBounds);
  r.BeginTrial(3, {0.5, 0});
  EXPECT_EQ(r.Analyse(v.At(4, {-0.2, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(5, {-0.4, 0})), TrialStatus::kOutOfBounds);  // behind the half line
}

TEST(TrialReferee, KeeperNearTheBallCapturesAtOnce) {
  View v{{{Side::kLeft, 1, false, {30, 0}}, {Side::kRight, 1, true, {50, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {45, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {48.8, 0})), TrialStatus::kInGame);             // 1.2 away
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
  for (t = 1001; t <= 2000; ++t)
    ASSERT_EQ(r.Analyse(near.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(near.At(t, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, NothingEndsOutsidePlayOn) {
  View v{{{Side::kLeft, 1, false, {20, 0}}}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {20, 40});
  EXPECT_EQ(r.Analyse(v.At(1, {20, 40}, false)), TrialStatus::kInGame);
}

// --- Trial status (HFORef::analyse) ---

RefereePlayer Attacker(int unum, Vec2 pos) {
  return {Side::kLeft, unum, false, pos};
}
RefereePlayer Defender(int unum, Vec2 pos) {
  return {Side::kRight, unum, false, pos};
}
RefereePlayer Keeper(Vec2 pos) {
  return {Side::kRight, 1, true, pos};
}

// --- Who is near the ball ---

TEST(TrialReferee, NearTheBallMeansStrictlyWithinTheKickableArea) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {30, 0});
  View on_edge{{Keeper({30, 1.085})}};  // exactly kickable_area away: not near
  EXPECT_EQ(r.Analyse(on_edge.At(1, {30, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_side(), Side::kNeutral);
  View inside{{Keeper({30, 1.08})}};
  EXPECT_EQ(r.Analyse(inside.At(2, {30, 0})), TrialStatus::kCapturedByDefense);

  r.BeginTrial(10, {30, 0});
  View outside{{Attacker(11, {30, -1.09})}};
  EXPECT_EQ(r.Analyse(outside.At(11, {30, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_unum(), -1);
  View near{{Attacker(11, {30, -1.08})}};
  EXPECT_EQ(r.Analyse(near.At(12, {30, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_side(), Side::kLeft);
  EXPECT_EQ(r.holder_unum(), 11);
}

// --- GOAL ---

TEST(TrialReferee, GoalNeedsTheBallPastTheLineByItsRadius) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  // 0.05 m over the goal line, less than the ball radius 0.085: not a goal...
  EXPECT_EQ(r.Analyse(View{}.At(1, {52.55, 0})), TrialStatus::kInGame);
  // ...and a ball that stops there has left the HFO area.
  EXPECT_EQ(r.Analyse(View{}.At(2, {52.55, 0})), TrialStatus::kOutOfBounds);
}

TEST(TrialReferee, GoalIsTestedBeforeOutOfBounds) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  EXPECT_EQ(r.Analyse(View{}.At(1, {52.55, 0})), TrialStatus::kInGame);
  // The previous position (52.55) is out of the HFO area, but the ball crossed x = 52.585 in the
  // mouth this cycle: GOAL.
  EXPECT_EQ(r.Analyse(View{}.At(2, {53.0, 0})), TrialStatus::kGoal);
}

TEST(TrialReferee, BallExactlyOnTheGoalLineHasNotCrossedIt) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  EXPECT_EQ(r.Analyse(View{}.At(1, {52.585, 0})), TrialStatus::kInGame);  // x > 52.585 needed
  EXPECT_EQ(r.Analyse(View{}.At(2, {53.0, 0})), TrialStatus::kGoal);      // from x <= 52.585
}

TEST(TrialReferee, BallAlreadyPastTheGoalLineCannotScore) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.7, 0});
  EXPECT_EQ(r.Analyse(View{}.At(1, {53.2, 0})), TrialStatus::kOutOfBounds);
}

TEST(TrialReferee, GoalMouthReachesSevenPointZeroSevenOnBothSides) {
  TrialReferee r(TrialConfig{});
  for (double y : {7.07, -7.07, 0.0}) {  // on the edge of the mouth: a goal
    r.BeginTrial(0, {52.0, y});
    EXPECT_EQ(r.Analyse(View{}.At(1, {53.0, y})), TrialStatus::kGoal) << y;
  }
  for (double y : {7.08, -7.08}) {
    r.BeginTrial(0, {52.0, y});
    EXPECT_EQ(r.Analyse(View{}.At(1, {53.0, y})), TrialStatus::kInGame) << y;
  }
}

TEST(TrialReferee, GoalIsJudgedWhereTheBallCrossesTheLine) {
  struct Case {
    Vec2 prev, ball;
    TrialStatus expected;
  };
  const Case cases[] = {
      // Crosses x = 52.585 at y = 7.0, ends wide of the post.
      {{52.085, 6.0}, {53.085, 8.0}, TrialStatus::kGoal},
      // Starts wide of the post (in front of the line), crosses at y = 6.5.
      {{52.085, 7.5}, {53.085, 5.5}, TrialStatus::kGoal},
      // Would be inside at x = 52.5 (y = 7.0) but crosses x = 52.585 at y = 7.17.
      {{52.0, 6.0}, {53.0, 8.0}, TrialStatus::kInGame},
      {{52.0, -6.0}, {53.0, -8.0}, TrialStatus::kInGame},
  };
  TrialReferee r(TrialConfig{});
  for (const Case& c : cases) {
    r.BeginTrial(0, c.prev);
    EXPECT_EQ(r.Analyse(View{}.At(1, c.ball)), c.expected)
        << "(" << c.prev.x << ", " << c.prev.y << ") -> (" << c.ball.x << ", " << c.ball.y << ")";
  }
}

TEST(TrialReferee, BallFromBeyondTheEndLineWideOfThePostIsNotAGoal) {
  // From (52.55, 7.5) to (53, 0) the segment meets x = 52.585 at y = 6.92, inside the mouth, but
  // crossGoalLine rejects a previous position past x = 52.5 and wide of the post.
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.55, 7.5});
  EXPECT_EQ(r.Analyse(View{}.At(1, {53.0, 0.0})), TrialStatus::kOutOfBounds);
}

// --- OUT_OF_BOUNDS ---

TEST(TrialReferee, HfoAreaIncludesItsEdges) {
  TrialReferee r(TrialConfig{});
  for (Vec2 edge : {Vec2(0, 0), Vec2(52.5, 20), Vec2(20, 34), Vec2(20, -34), Vec2(52.5, -34)}) {
    r.BeginTrial(0, edge);
    EXPECT_EQ(r.Analyse(View{}.At(1, edge)), TrialStatus::kInGame) << edge.x << ", " << edge.y;
    EXPECT_EQ(r.Analyse(View{}.At(2, edge)), TrialStatus::kInGame) << edge.x << ", " << edge.y;
  }
}

TEST(TrialReferee, BallOverTheEndLineOrTheFarTouchlineIsOutOfBounds) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.4, 20});
  EXPECT_EQ(r.Analyse(View{}.At(1, {52.6, 20})), TrialStatus::kInGame);  // wide: no goal
  EXPECT_EQ(r.Analyse(View{}.At(2, {52.6, 20})), TrialStatus::kOutOfBounds);
  r.BeginTrial(10, {20, -33.9});
  EXPECT_EQ(r.Analyse(View{}.At(11, {20, -34.5})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(View{}.At(12, {20, -34.5})), TrialStatus::kOutOfBounds);
}

// --- The order GOAL, OUT_OF_BOUNDS, CAPTURED_BY_DEFENSE, OUT_OF_TIME ---

TEST(TrialReferee, OutOfBoundsIsTestedBeforeCapture) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 33.5});
  View v1{{Defender(2, {40, 33.0})}};
  EXPECT_EQ(r.Analyse(v1.At(1, {40, 33.5})), TrialStatus::kInGame);  // contact 1
  View v2{{Defender(2, {40, 33.6})}};
  EXPECT_EQ(r.Analyse(v2.At(2, {40, 34.2})), TrialStatus::kInGame);  // contact 2, ball out
  EXPECT_EQ(r.Analyse(v2.At(3, {40, 34.2})), TrialStatus::kOutOfBounds);
}

TEST(TrialReferee, GoalIsTestedBeforeCapture) {
  View v{{Defender(2, {51.5, 0})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {52.0, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(2, {52.0, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(3, {53.0, 0})), TrialStatus::kGoal);
}

TEST(TrialReferee, CaptureIsTestedBeforeOutOfTime) {
  TrialConfig c;
  c.max_trial_time = 2;
  View v{{Defender(2, {40, 0.5})}};
  TrialReferee r(c);
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(2, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(3, {40, 0})), TrialStatus::kCapturedByDefense);  // 3 - 0 > 2 as well
}

TEST(TrialReferee, GoalAndOutOfBoundsAreTestedBeforeOutOfTime) {
  TrialConfig c;
  c.max_trial_time = 1;
  TrialReferee r(c);
  r.BeginTrial(0, {51.0, 0});
  EXPECT_EQ(r.Analyse(View{}.At(1, {52.0, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(View{}.At(2, {53.0, 0})), TrialStatus::kGoal);
  r.BeginTrial(10, {20, 33.9});
  EXPECT_EQ(r.Analyse(View{}.At(11, {20, 34.5})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(View{}.At(12, {20, 34.5})), TrialStatus::kOutOfBounds);
}

// The four statuses are tested before this cycle's players are scanned.

TEST(TrialReferee, OutOfTimeComesBeforeTheKeeperReachingTheBall) {
  TrialConfig c;
  c.max_trial_time = 1;
  TrialReferee r(c);
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(View{{Keeper({45, 0})}}.At(1, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(View{{Keeper({40, 0.5})}}.At(2, {40, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, UntouchedTimeEndsTheTrialEvenIfTheBallIsReachedThatCycle) {
  TrialConfig c;
  c.max_untouched_time = 2;
  TrialReferee r(c);
  r.BeginTrial(0, {30, 0});
  for (int t = 1; t <= 3; ++t) ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame);
  View near{{Attacker(11, {30, 0.5})}};
  EXPECT_EQ(r.Analyse(near.At(4, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, CaptureAfterTwoContactCyclesEvenIfAnAttackerAloneReachesTheBallNext) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 0});
  View defender{{Attacker(11, {30, 0}), Defender(2, {40, 0.5})}};
  EXPECT_EQ(r.Analyse(defender.At(1, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(defender.At(2, {40, 0})), TrialStatus::kInGame);
  View attacker{{Attacker(11, {40, -0.5}), Defender(2, {42, 0})}};
  EXPECT_EQ(r.Analyse(attacker.At(3, {40, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, GoalCountsEvenWithTheKeeperAtTheBallAndKeepsTheShooterAsHolder) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {51.0, 0});
  View shot{{Attacker(11, {50.5, 0}), Keeper({54.0, 0})}};
  EXPECT_EQ(r.Analyse(shot.At(1, {51.0, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_unum(), 11);
  View keeper_at_ball{{Attacker(11, {50.5, 0}), Keeper({53.3, 0})}};
  EXPECT_EQ(r.Analyse(keeper_at_ball.At(2, {53.0, 0})), TrialStatus::kGoal);
  EXPECT_EQ(r.holder_side(), Side::kLeft);  // GOAL-11: the scan did not run
  EXPECT_EQ(r.holder_unum(), 11);
}

// --- CAPTURED_BY_DEFENSE: non-keeper defenders (TURNOVER_TIME) and the keeper ---

TEST(TrialReferee, NonKeeperDefenderNearTheBallCapturesAfterTurnoverTimeEvenWithAnAttackerNear) {
  // HFORef scans the offense first, then the defense; the first defender near the ball sets
  // offense possession back to false, counts one cycle of contact and ends the scan. So a
  // contested ball counts toward the capture and does not reset it.
  View both{{Attacker(11, {40, 0.5}), Defender(2, {40, -0.5})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(both.At(1, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_side(), Side::kRight);
  EXPECT_EQ(r.holder_unum(), 2);
  EXPECT_EQ(r.Analyse(both.At(2, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(both.At(3, {40, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, ContestedBallDoesNotResetEarlierDefenceContact) {
  View defender{{Attacker(11, {30, 0}), Defender(2, {40, -0.5})}};
  View both{{Attacker(11, {40, 0.5}), Defender(2, {40, -0.5})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(defender.At(1, {40, 0})), TrialStatus::kInGame);  // contact 1
  EXPECT_EQ(r.Analyse(both.At(2, {40, 0})), TrialStatus::kInGame);      // contact 2
  EXPECT_EQ(r.Analyse(both.At(3, {40, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, TwoDefendersNearTheBallCountOneCycleOfContact) {
  View two{{Attacker(11, {30, 0}), Defender(2, {40, 0.5}), Defender(3, {40, -0.5})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(two.At(1, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_unum(), 2);  // the scan stops at the first defender
  EXPECT_EQ(r.Analyse(two.At(2, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(two.At(3, {40, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, CyclesWithNobodyNearTheBallKeepTheDefenceContact) {
  View v{{Attacker(11, {20, 0}), Defender(2, {40, 0})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40.5, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {40.5, 0})), TrialStatus::kInGame);  // contact 1
  for (int t = 2; t <= 5; ++t) {
    ASSERT_EQ(r.Analyse(v.At(t, {30, 0})), TrialStatus::kInGame) << t;  // nobody near
  }
  EXPECT_EQ(r.Analyse(v.At(6, {40.5, 0})), TrialStatus::kInGame);  // contact 2
  EXPECT_EQ(r.Analyse(v.At(7, {40.5, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, DefenderNearTheBallResetsUntouchedTime) {
  TrialConfig c;
  c.max_untouched_time = 3;
  View v{{Defender(2, {40, 0})}};
  TrialReferee r(c);
  r.BeginTrial(0, {30, 0});
  for (int t = 1; t <= 3; ++t) ASSERT_EQ(r.Analyse(v.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(v.At(4, {40.5, 0})), TrialStatus::kInGame);  // touched: untouched = 0
  for (int t = 5; t <= 8; ++t) ASSERT_EQ(r.Analyse(v.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(v.At(9, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, KeeperIsTheDefenderWithUnumOne) {
  // HFORef's goalie_has_ball: holder side R and unum 1, whatever the player's goalie flag.
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 0});
  View unum_one{{RefereePlayer{Side::kRight, 1, false, {40, 0.5}}}};
  EXPECT_EQ(r.Analyse(unum_one.At(1, {40, 0})), TrialStatus::kCapturedByDefense);

  r.BeginTrial(10, {40, 0});
  View flagged{{RefereePlayer{Side::kRight, 2, true, {40, 0.5}}}};
  EXPECT_EQ(r.Analyse(flagged.At(11, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(flagged.At(12, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(flagged.At(13, {40, 0})), TrialStatus::kCapturedByDefense);

  r.BeginTrial(20, {40, 0});
  View offense_one{{Attacker(1, {40, 0.5})}};
  EXPECT_EQ(r.Analyse(offense_one.At(21, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_side(), Side::kLeft);
  EXPECT_EQ(r.holder_unum(), 1);
}

TEST(TrialReferee, KeeperCapturesAtOnceEvenWithAnAttackerNear) {
  View both{{Attacker(11, {49, 0.5}), Keeper({49, -0.5})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {49, 0});
  EXPECT_EQ(r.Analyse(both.At(1, {49, 0})), TrialStatus::kCapturedByDefense);
  EXPECT_EQ(r.holder_side(), Side::kRight);
  EXPECT_EQ(r.holder_unum(), 1);
}

// --- The holder (playerOnBall) ---

TEST(TrialReferee, HolderIsTheLastAttackerNearTheBall) {
  View two{{Attacker(7, {30, 0.5}), Attacker(11, {30, -0.5})}};  // scan order: 7, then 11
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {30, 0});
  EXPECT_EQ(r.Analyse(two.At(1, {30, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_side(), Side::kLeft);
  EXPECT_EQ(r.holder_unum(), 11);
}

TEST(TrialReferee, HolderIsKeptWhileNobodyIsNearTheBall) {
  View v{{Attacker(11, {30, 0.5}), Defender(2, {45, 0})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {30, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {30, 0})), TrialStatus::kInGame);
  for (int t = 2; t <= 4; ++t) {
    EXPECT_EQ(r.Analyse(v.At(t, {35, 0})), TrialStatus::kInGame);
    EXPECT_EQ(r.holder_side(), Side::kLeft) << t;
    EXPECT_EQ(r.holder_unum(), 11) << t;
  }
}

TEST(TrialReferee, HolderStartsUnknownAndEveryTrialForgetsIt) {
  TrialReferee r(TrialConfig{});
  EXPECT_EQ(r.holder_side(), Side::kNeutral);
  EXPECT_EQ(r.holder_unum(), -1);
  View v{{Attacker(11, {30, 0.5})}};
  r.BeginTrial(0, {30, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {30, 0})), TrialStatus::kInGame);
  ASSERT_EQ(r.holder_unum(), 11);
  r.BeginTrial(5, {30, 0});
  EXPECT_EQ(r.holder_side(), Side::kNeutral);
  EXPECT_EQ(r.holder_unum(), -1);
}

// --- BeginTrial (the counters of resetField) ---

TEST(TrialReferee, BeginTrialResetsTheDefenceContact) {
  View v{{Defender(2, {40, 0.5})}};
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(v.At(1, {40, 0})), TrialStatus::kInGame);  // contact 1 in the old trial
  r.BeginTrial(10, {40, 0});
  EXPECT_EQ(r.Analyse(v.At(11, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(12, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(v.At(13, {40, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, BeginTrialResetsTheUntouchedTime) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {30, 0});
  for (int t = 1; t <= 60; ++t) ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame);
  r.BeginTrial(100, {30, 0});
  int t = 101;
  for (; t <= 201; ++t) ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, TrialTimeCountsFromTheStartOfEachTrial) {
  TrialConfig c;
  c.max_trial_time = 10;
  c.max_untouched_time = -1;
  TrialReferee r(c);
  for (int64_t start : {500, 600}) {
    r.BeginTrial(start, {30, 0});
    EXPECT_EQ(r.trial_start(), start);
    for (int64_t t = start + 1; t <= start + 10; ++t) {
      ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame) << t;
    }
    EXPECT_EQ(r.Analyse(View{}.At(start + 11, {30, 0})), TrialStatus::kOutOfTime);
  }
}

TEST(TrialReferee, BeginTrialSetsThePreviousBallPosition) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {52.0, 0});
  EXPECT_EQ(r.Analyse(View{}.At(1, {53.0, 0})), TrialStatus::kGoal);
  // The new trial's ball replaces the one behind the goal line.
  r.BeginTrial(10, {52.0, 0});
  EXPECT_EQ(r.Analyse(View{}.At(11, {53.0, 0})), TrialStatus::kGoal);
}

// --- Episodes ---

TEST(TrialReferee, EpisodeCountsPlacementsNotCycles) {
  View v{{Attacker(11, {20, 0})}};
  TrialReferee r(TrialConfig{});
  EXPECT_EQ(r.episode(), 0);
  r.NextPlacement({11}, {});
  EXPECT_EQ(r.episode(), 1);
  r.BeginTrial(0, {20, 0});
  for (int t = 1; t <= 5; ++t) r.Analyse(v.At(t, {20, 0.5}));
  r.BeginTrial(10, {20, 0});
  EXPECT_EQ(r.episode(), 1);
  r.NextPlacement({11}, {});
  EXPECT_EQ(r.episode(), 2);
}

// --- OUT_OF_TIME limits ---

TEST(TrialReferee, UntouchedTimeLimitIsTheConfiguredOne) {
  TrialConfig c;
  c.max_untouched_time = 5;
  TrialReferee r(c);
  r.BeginTrial(0, {30, 0});
  for (int t = 1; t <= 6; ++t)
    ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(View{}.At(7, {30, 0})), TrialStatus::kOutOfTime);  // 6 > 5
}

TEST(TrialReferee, ZeroOrNegativeLimitsMeanUnlimited) {
  for (int limit : {0, -1}) {
    TrialConfig c;
    c.max_trial_time = limit;
    c.max_untouched_time = limit;
    TrialReferee r(c);
    r.BeginTrial(0, {30, 0});
    for (int t = 1; t <= 3000; ++t) {
      ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame) << limit << " at " << t;
    }
  }
}

// --- Outside play_on ---

TEST(TrialReferee, OutsidePlayOnNoStatusIsTested) {
  View defender{{Defender(2, {40, 0.5})}};
  TrialConfig c;
  c.max_trial_time = 3;
  TrialReferee r(c);
  r.BeginTrial(0, {40, 0});
  EXPECT_EQ(r.Analyse(defender.At(1, {40, 0})), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(defender.At(2, {40, 0})), TrialStatus::kInGame);
  // Two cycles of contact (and, at 4, the trial time is over): nothing until play is on again.
  EXPECT_EQ(r.Analyse(defender.At(3, {40, 0}, false)), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(defender.At(4, {40, 0}, false)), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(defender.At(5, {40, 0})), TrialStatus::kCapturedByDefense);
  // A ball crossing into the goal while play is off is no goal.
  r.BeginTrial(10, {52.0, 0});
  EXPECT_EQ(r.Analyse(View{}.At(11, {53.0, 0}, false)), TrialStatus::kInGame);
}

TEST(TrialReferee, OutsidePlayOnNobodyIsNearTheBall) {
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {49, 0});
  View keeper{{Keeper({49, 0.5})}};
  EXPECT_EQ(r.Analyse(keeper.At(1, {49, 0}, false)), TrialStatus::kInGame);
  EXPECT_EQ(r.holder_side(), Side::kNeutral);
  EXPECT_EQ(r.holder_unum(), -1);
  // Contact while play is off does not count toward the capture.
  View defender{{Defender(2, {40, 0.5})}};
  r.BeginTrial(10, {40, 0});
  for (int t = 11; t <= 15; ++t)
    ASSERT_EQ(r.Analyse(defender.At(t, {40, 0}, false)), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(defender.At(16, {40, 0})), TrialStatus::kInGame);  // contact 1
  EXPECT_EQ(r.Analyse(defender.At(17, {40, 0})), TrialStatus::kInGame);  // contact 2
  EXPECT_EQ(r.Analyse(defender.At(18, {40, 0})), TrialStatus::kCapturedByDefense);
}

TEST(TrialReferee, UntouchedTimeCountsOnlyPlayOnCycles) {
  TrialConfig c;
  c.max_untouched_time = 2;
  TrialReferee r(c);
  r.BeginTrial(0, {30, 0});
  for (int t = 1; t <= 10; ++t)
    ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0}, false)), TrialStatus::kInGame);
  for (int t = 11; t <= 13; ++t)
    ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0})), TrialStatus::kInGame) << t;
  EXPECT_EQ(r.Analyse(View{}.At(14, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, TrialTimeCountsEveryCycle) {
  TrialConfig c;
  c.max_trial_time = 5;
  c.max_untouched_time = -1;
  TrialReferee r(c);
  r.BeginTrial(0, {30, 0});
  for (int t = 1; t <= 10; ++t)
    ASSERT_EQ(r.Analyse(View{}.At(t, {30, 0}, false)), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(View{}.At(11, {30, 0})), TrialStatus::kOutOfTime);
}

TEST(TrialReferee, BallPositionIsRecordedOutsidePlayOn) {
  // HFORef stores the previous ball position every cycle, whatever the play mode.
  TrialReferee r(TrialConfig{});
  r.BeginTrial(0, {20, 0});
  EXPECT_EQ(r.Analyse(View{}.At(1, {20, 40}, false)), TrialStatus::kInGame);
  EXPECT_EQ(r.Analyse(View{}.At(2, {20, 0})), TrialStatus::kOutOfBounds);
}

}  // namespace
}  // namespace mimic::env
