// Referee behaviour: goals, out of bounds, set plays (SPEC.md section 7).
#include <gtest/gtest.h>

#include "sim/world.h"

namespace mimic::sim {
namespace {

ServerParams Quiet() {
  ServerParams p;
  p.DisableNoise();
  return p;
}

class RefereeTest : public ::testing::Test {
 protected:
  RefereeTest() : w(Quiet(), 3) {
    a = *w.AddPlayer(Side::kLeft, false);
    w.ChangePlayMode(PlayMode::kPlayOn);
    w.MovePlayer(Side::kLeft, 1, {-20, 20}, 0.0, Vec2{});
  }
  // Rolls the ball from `from` with velocity `vel` for `cycles` steps.
  void Roll(Vec2 from, Vec2 vel, int cycles) {
    w.MoveBall(from, vel);
    for (int i = 0; i < cycles; ++i) w.Step();
  }
  World w;
  PlayerId a;
};

TEST_F(RefereeTest, GoalInsideTheMouth) {
  // Crosses x = 52.585 at y = 6.9 <= 7.07, clear of the post circle (7.07 +- 0.145).
  Roll({51.5, 6.9}, {2.0, 0.0}, 1);
  EXPECT_EQ(w.play_mode(), PlayMode::kGoalL);
  EXPECT_EQ(w.score(Side::kLeft), 1);
  EXPECT_DOUBLE_EQ(w.ball().vel.x, 0.0);
  bool announced = false;
  for (const auto& m : w.TakeRefereeMessages()) announced |= m.text == "goal_l_1";
  EXPECT_TRUE(announced);
  // 50 cycles of stoppage (time frozen), then the other side kicks off from the centre.
  const int64_t t = w.time();
  for (int i = 0; i < 50; ++i) w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kGoalL);
  EXPECT_EQ(w.time(), t);
  w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kKickOffR);
  EXPECT_EQ(w.ball().pos, Vec2(0, 0));
  EXPECT_EQ(w.time(), t + 1);
}

TEST_F(RefereeTest, NoGoalOutsideTheMouth) {
  Roll({51.5, 7.3}, {2.0, 0.0}, 1);  // y = 7.3 > 7.07: wide (and past the post), a goal kick
  EXPECT_EQ(w.play_mode(), PlayMode::kGoalKickR);
  EXPECT_EQ(w.score(Side::kLeft), 0);
  EXPECT_DOUBLE_EQ(w.ball().pos.x, 52.5 - 5.5);
  EXPECT_DOUBLE_EQ(w.ball().pos.y, 9.16);
}

TEST_F(RefereeTest, GoalOnTheOtherSideAndNegativeY) {
  Roll({51.5, -6.9}, {2.0, 0.0}, 1);
  EXPECT_EQ(w.play_mode(), PlayMode::kGoalL);
  World v(Quiet(), 1);
  v.ChangePlayMode(PlayMode::kPlayOn);
  v.MoveBall({-51.5, 3.0}, {-2.0, 0.0});
  v.Step();
  EXPECT_EQ(v.play_mode(), PlayMode::kGoalR);
  EXPECT_EQ(v.score(Side::kRight), 1);
}

TEST_F(RefereeTest, GoalLineIsBallCentrePlusRadius) {
  Roll({50.0, 0.0}, {2.58, 0.0}, 1);  // 52.58 < 52.585: not yet
  EXPECT_EQ(w.play_mode(), PlayMode::kPlayOn);
  w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kGoalL);
}

TEST_F(RefereeTest, CornerWhenDefenderTouchedLast) {
  const PlayerId d = *w.AddPlayer(Side::kRight, false);
  w.MovePlayer(Side::kRight, 1, {50, 15}, 0.0, Vec2{});
  w.MoveBall({50.5, 15}, {});
  w.Kick(d, 100, 0);
  for (int i = 0; i < 3; ++i) w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kCornerKickL);
  EXPECT_EQ(w.ball().pos, Vec2(51.5, 33.0));
}

TEST_F(RefereeTest, KickInForTheOtherTeam) {
  w.MovePlayer(Side::kLeft, 1, {10, 33}, 90.0, Vec2{});
  w.MoveBall({10, 33.5}, {});
  w.Kick(a, 100, 0);  // toward +y, over the bottom touch line
  w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kKickInR);
  EXPECT_DOUBLE_EQ(w.ball().pos.y, 34.0);
}

TEST_F(RefereeTest, DropBallWhenNobodyTouched) {
  Roll({0, 33}, {0, 2}, 1);
  EXPECT_EQ(w.play_mode(), PlayMode::kPlayOn);  // drop ball, then play on at once
  EXPECT_DOUBLE_EQ(w.ball().pos.y, 34.0);
}

TEST_F(RefereeTest, KickOffTurnsIntoPlayOnWhenKicked) {
  w.KickOff();
  EXPECT_EQ(w.play_mode(), PlayMode::kKickOffL);
  w.MovePlayer(Side::kLeft, 1, {-0.5, 0}, 0.0, Vec2{});
  w.Kick(a, 20, 0);  // acts at receipt: play_on before the step (Q8)
  EXPECT_EQ(w.play_mode(), PlayMode::kPlayOn);
}

TEST(Referee, CoachModeHasNoReferee) {
  ServerParams p = Quiet();
  p.coach = true;
  World w(p, 1);
  w.ChangePlayMode(PlayMode::kPlayOn);
  w.MoveBall({51.5, 0}, {2, 0});
  w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kPlayOn);
  EXPECT_EQ(w.CheckBall(), BallPosition::kGoalR);
}

TEST(Referee, HalfTimeAndTimeOver) {
  ServerParams p = Quiet();
  p.half_time = 1;  // 10 cycles
  World w(p, 1);
  w.AddPlayer(Side::kLeft, false);
  w.KickOff();
  w.ChangePlayMode(PlayMode::kPlayOn);
  for (int i = 0; i < 10; ++i) w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kBeforeKickOff);
  EXPECT_EQ(w.time(), 10);
  w.KickOff();
  EXPECT_EQ(w.play_mode(), PlayMode::kKickOffR);
  w.ChangePlayMode(PlayMode::kPlayOn);
  for (int i = 0; i < 10; ++i) w.Step();
  EXPECT_EQ(w.play_mode(), PlayMode::kTimeOver);
}

}  // namespace
}  // namespace mimic::sim
