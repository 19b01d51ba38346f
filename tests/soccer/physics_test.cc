// The action-model formulas against values computed by hand from SPEC.md section 5.
#include "common/soccer/physics.h"

#include <gtest/gtest.h>

namespace mimic::soccer {
namespace {

TEST(DashDirectionRate, FrontSideBack) {
  ServerParams p;
  EXPECT_DOUBLE_EQ(DashDirectionRate(p, 0), 1.0);
  EXPECT_DOUBLE_EQ(DashDirectionRate(p, 90), 0.4);  // side_dash_rate
  EXPECT_DOUBLE_EQ(DashDirectionRate(p, -90), 0.4);
  EXPECT_DOUBLE_EQ(DashDirectionRate(p, 180), 0.7);  // back_dash_rate (19.0.0)
  EXPECT_DOUBLE_EQ(DashDirectionRate(p, 45), 0.4 + 0.6 * 0.5);
  EXPECT_DOUBLE_EQ(DashDirectionRate(p, 135), 0.7 - 0.3 * 0.5);
}

TEST(DashDirection, QuantizedToStep) {
  ServerParams p;
  EXPECT_DOUBLE_EQ(QuantizeDashDirection(p, 37.4), 37.0);
  EXPECT_DOUBLE_EQ(QuantizeDashDirection(p, -200), -180.0);
  p.dash_angle_step = 45;
  EXPECT_DOUBLE_EQ(QuantizeDashDirection(p, 37.4), 45.0);
  EXPECT_DOUBLE_EQ(QuantizeDashDirection(p, 20), 0.0);
}

TEST(Kick, FullPowerBallHalfMetreAhead) {
  ServerParams p;
  // dist_ball = 0.5 - 0.3 - 0.085 = 0.115; 100 * 0.027 * (1 - 0.25 * 0.115 / 0.7) = 2.58911
  const Vec2 a = KickAcceleration(p, {0, 0}, 0.0, {0.5, 0}, 100, 0);
  EXPECT_NEAR(a.x, 2.7 * (1 - 0.25 * 0.115 / 0.7), 1e-12);
  EXPECT_NEAR(a.x, 2.589, 1e-3);
  EXPECT_NEAR(a.y, 0.0, 1e-12);
}

TEST(Kick, BallBehindAndToTheSide) {
  ServerParams p;
  // Ball straight behind at 0.8 m: dir_diff = pi, dist_ball = 0.415.
  const Vec2 a = KickAcceleration(p, {0, 0}, 0.0, {-0.8, 0}, 50, 90);
  const double eff = 50 * 0.027 * (1 - 0.25 - 0.25 * 0.415 / 0.7);
  EXPECT_NEAR(a.x, 0.0, 1e-12);
  EXPECT_NEAR(a.y, eff, 1e-12);  // direction 90 = toward +y
}

TEST(Tackle, FailureProbability) {
  ServerParams p;
  // (1/2)^6 + (0.5/1.25)^6
  EXPECT_NEAR(TackleFailureProbability(p, {1.0, 0.5}, 6), 0.015625 + 0.004096, 1e-12);
  EXPECT_DOUBLE_EQ(TackleFailureProbability(p, {0.0001, 0.0}, 6), std::pow(0.00005, 6));
  // Behind the player the reach is tackle_back_dist = 0: no tackle.
  EXPECT_GE(TackleFailureProbability(p, {-0.5, 0.0}, 6), 1.0);
  // Beyond tackle_dist the failure probability exceeds 1.
  EXPECT_GT(TackleFailureProbability(p, {2.01, 0.0}, 6), 1.0);
  EXPECT_GT(TackleFailureProbability(p, {0.5, 1.26}, 6), 1.0);
}

TEST(Catch, Rectangle) {
  ServerParams p;  // l = 1.2, w = 1.0
  EXPECT_DOUBLE_EQ(CatchProbability(p, {0.6, 0.0}), 1.0);
  EXPECT_DOUBLE_EQ(CatchProbability(p, {1.2, 0.5}), 1.0);  // corner, inclusive
  EXPECT_DOUBLE_EQ(CatchProbability(p, {0.0, -0.5}), 1.0);
  EXPECT_DOUBLE_EQ(CatchProbability(p, {1.21, 0.0}), 0.0);
  EXPECT_DOUBLE_EQ(CatchProbability(p, {0.5, 0.51}), 0.0);
  EXPECT_DOUBLE_EQ(CatchProbability(p, {-0.01, 0.0}), 0.0);
  // A stretched (heterogeneous) goalie: linear fall-off between l_min and l_max.
  EXPECT_NEAR(CatchProbability(p, {1.2, 0.0}, 1.25), 0.5, 1e-12);
  p.catch_probability = 0.5;
  EXPECT_DOUBLE_EQ(CatchProbability(p, {0.6, 0.0}), 0.5);
}

}  // namespace
}  // namespace mimic::soccer
