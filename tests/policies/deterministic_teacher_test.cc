#include "common/policies/deterministic_teacher.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/policies/trials.h"

namespace mimic::policies {
namespace {

world::WorldState State(Vec2 self, double body_deg, Vec2 ball, Vec2 ball_vel = {}) {
  return testing::PlayOnState(self, body_deg, ball, ball_vel);
}

TEST(DeterministicTeacherTest, TurnsTowardABallMoreThanTenDegreesOff) {
  DeterministicTeacher teacher;
  // Ball at (10, 10) from (0, 0) facing 0: 45 degrees to the right (+y).
  const world::Action a = teacher.Act(State({0, 0}, 0.0, {10, 10}));
  ASSERT_EQ(a.type, world::ActionType::kTurn);
  EXPECT_NEAR(a.params[world::kTurnDirection], 45.0, 1e-9);
  // Facing 100 degrees, ball straight along +x: turn -100.
  const world::Action b = teacher.Act(State({0, 0}, 100.0, {20, 0}));
  ASSERT_EQ(b.type, world::ActionType::kTurn);
  EXPECT_NEAR(b.params[world::kTurnDirection], -100.0, 1e-9);
}

TEST(DeterministicTeacherTest, DashesAtFullPowerWhenFacingTheBall) {
  DeterministicTeacher teacher;
  // 9 degrees off is within the threshold.
  const double off = Deg2Rad(9.0);
  const world::Action a = teacher.Act(State({0, 0}, 0.0, {10 * std::cos(off), 10 * std::sin(off)}));
  ASSERT_EQ(a.type, world::ActionType::kDash);
  EXPECT_EQ(a.params[world::kDashPower], 100.0);
  EXPECT_EQ(a.params[world::kDashDirection], 0.0);
}

TEST(DeterministicTeacherTest, KicksAtFullPowerTowardTheGoalCentreWhenKickable) {
  DeterministicTeacher teacher;
  // Player at (42.5, 10) facing 0, ball 0.8 m ahead: the goal centre is at atan2(-10, 10) = -45.
  const world::Action a = teacher.Act(State({42.5, 10.0}, 0.0, {43.3, 10.0}));
  ASSERT_EQ(a.type, world::ActionType::kKick);
  EXPECT_EQ(a.params[world::kKickPower], 100.0);
  EXPECT_NEAR(a.params[world::kKickDirection], -45.0, 1e-9);
  // Facing 90 at (52.5 - 20, 0): the goal is 90 degrees to the left. Kickability beats facing.
  const world::Action b = teacher.Act(State({32.5, 0.0}, 90.0, {32.5, 1.0}));
  ASSERT_EQ(b.type, world::ActionType::kKick);
  EXPECT_NEAR(b.params[world::kKickDirection], -90.0, 1e-9);
  // 1.05 m away is beyond the kickable feature's 1.03: approach instead.
  const world::Action c = teacher.Act(State({0, 0}, 0.0, {1.05, 0.0}));
  EXPECT_EQ(c.type, world::ActionType::kDash);
}

}  // namespace
}  // namespace mimic::policies
