// Expected values are computed here from SPEC.md 11.2's formulas (atan2 of the offset minus the
// body angle, then sin / cos), not with the extractor's own arithmetic.
#include "common/features/feature_extractor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "tests/testing/status.h"

namespace mimic::features {
namespace {

using world::PlayerState;
using world::WorldState;

constexpr double kTol = 1e-6;
const double kPaperDmax = std::sqrt(52.5 * 52.5 + 34.0 * 34.0);    // 62.548
const double kCurrentDmax = std::sqrt(52.5 * 52.5 + 68.0 * 68.0);  // 85.908

double Prox(double d, double dmax) {
  return 1.0 - 2.0 * std::clamp(d / dmax, 0.0, 1.0);
}

struct SinCos {
  double sin;
  double cos;
};
SinCos OfDeg(double deg) {
  return {std::sin(Deg2Rad(deg)), std::cos(Deg2Rad(deg))};
}
// theta = normAngle(atan2deg(P - S) - B).
SinCos RelAngle(Vec2 self, double body_deg, Vec2 p) {
  const double a = Rad2Deg(std::atan2(p.y - self.y, p.x - self.x));
  return OfDeg(NormalizeDeg(a - body_deg));
}

// Agent at `pos` facing `body_deg`, standing still with full stamina; ball 20 m away at (0, 0)
// unless a test moves it; every flag valid; nobody else on the pitch.
WorldState Agent(Vec2 pos, double body_deg) {
  WorldState ws;
  ws.mode = world::GameMode::kPlayOn;
  ws.self.unum = 11;
  ws.self.pos = pos;
  ws.self.vel = {0.0, 0.0};
  ws.self.body_deg = body_deg;
  ws.self.stamina = 8000.0;
  ws.ball.pos = {0.0, 0.0};
  ws.ball.vel = {0.0, 0.0};
  return ws;
}

PlayerState Player(int unum, Vec2 pos, double body_deg = 0.0, Vec2 vel = {0.0, 0.0}) {
  PlayerState p;
  p.unum = unum;
  p.pos = pos;
  p.body_deg = body_deg;
  p.vel = vel;
  return p;
}

void AddOpponent(WorldState& ws, const PlayerState& p) {
  ws.opponents[ws.num_opponents++] = p;
}
void AddTeammate(WorldState& ws, const PlayerState& p) {
  ws.teammates[ws.num_teammates++] = p;
}

std::vector<float> Extract(const FeatureSpec& spec, const WorldState& ws) {
  const FeatureExtractor fx(spec);
  std::vector<float> out(static_cast<size_t>(fx.size()), 42.0f);  // 42 exposes unwritten slots
  fx.Extract(ws, std::span<float>(out));
  return out;
}

void ExpectLandmark(const std::vector<float>& f, int idx, SinCos a, double prox) {
  EXPECT_NEAR(f[idx + kLandmarkSin], a.sin, kTol) << FeatureName(FeatureSpec{}, idx);
  EXPECT_NEAR(f[idx + kLandmarkCos], a.cos, kTol) << FeatureName(FeatureSpec{}, idx);
  EXPECT_NEAR(f[idx + kLandmarkProximity], prox, kTol) << FeatureName(FeatureSpec{}, idx);
}

void ExpectZeros(const std::vector<float>& f, int first, int count) {
  for (int i = first; i < first + count; ++i) EXPECT_EQ(f[i], 0.0f) << "index " << i;
}

TEST(FeatureProfileTest, ParsesAndNames) {
  ASSERT_OK(ParseFeatureProfile("paper"));
  EXPECT_EQ(*ParseFeatureProfile("paper"), FeatureProfile::kPaper);
  EXPECT_EQ(*ParseFeatureProfile("current"), FeatureProfile::kCurrent);
  EXPECT_EQ(ParseFeatureProfile("Paper").status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(ParseFeatureProfile("").status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(FeatureProfileName(FeatureProfile::kPaper), "paper");
  EXPECT_EQ(FeatureProfileName(FeatureProfile::kCurrent), "current");
  EXPECT_EQ(FeatureSpec{}.profile, FeatureProfile::kPaper);  // C3: paper is the default
}

TEST(FeatureProfileTest, Normalizers) {
  const ProfileConstants paper = ConstantsOf(FeatureProfile::kPaper);
  EXPECT_NEAR(paper.max_distance, 62.548, 1e-3);
  EXPECT_DOUBLE_EQ(paper.oob_x_normalizer, 52.5);
  EXPECT_DOUBLE_EQ(paper.oob_y_normalizer, 68.0);
  const ProfileConstants current = ConstantsOf(FeatureProfile::kCurrent);
  EXPECT_NEAR(current.max_distance, 85.908, 1e-3);
  EXPECT_DOUBLE_EQ(current.oob_x_normalizer, 57.75);
  EXPECT_DOUBLE_EQ(current.oob_y_normalizer, 71.4);
}

TEST(FeatureSpecTest, Sizes) {
  // SPEC.md 11.6.
  EXPECT_EQ((FeatureSpec{FeatureProfile::kPaper, 0, 0}).Size(), 58);
  EXPECT_EQ((FeatureSpec{FeatureProfile::kCurrent, 0, 0}).Size(), 59);
  EXPECT_EQ((FeatureSpec{FeatureProfile::kPaper, 0, 1}).Size(), 66);
  EXPECT_EQ((FeatureSpec{FeatureProfile::kCurrent, 0, 1}).Size(), 68);
  EXPECT_EQ((FeatureSpec{FeatureProfile::kPaper, 2, 3}).Size(), 58 + 8 * 5);
  EXPECT_EQ((FeatureSpec{FeatureProfile::kCurrent, 2, 3}).Size(), 58 + 9 * 5 + 1);
  const FeatureSpec spec{FeatureProfile::kCurrent, 2, 3};
  EXPECT_EQ(spec.TeammateBlock(1), 66);
  EXPECT_EQ(spec.OpponentBlock(0), 74);
  EXPECT_EQ(spec.TeammateUnum(0), 98);
  EXPECT_EQ(spec.OpponentUnum(2), 102);
  EXPECT_EQ(spec.LastActionSuccess(), 103);
  EXPECT_EQ(FeatureExtractor(spec).size(), spec.Size());
}

TEST(FeatureSpecTest, Validate) {
  EXPECT_OK((FeatureSpec{FeatureProfile::kPaper, 10, 11}).Validate());
  EXPECT_FALSE((FeatureSpec{FeatureProfile::kPaper, 11, 0}).Validate().ok());
  EXPECT_FALSE((FeatureSpec{FeatureProfile::kPaper, 0, 12}).Validate().ok());
  EXPECT_FALSE((FeatureSpec{FeatureProfile::kPaper, -1, 0}).Validate().ok());
  EXPECT_FALSE((FeatureSpec{FeatureProfile::kPaper, 0, 0, 0.1}).Validate().ok());
  EXPECT_FALSE((FeatureSpec{FeatureProfile::kPaper, 0, 0, NAN}).Validate().ok());
  EXPECT_EQ(FeatureExtractor::Create(FeatureSpec{FeatureProfile::kPaper, 0, 12}).status().code(),
            Status::Code::kInvalidArgument);
  ASSERT_OK(FeatureExtractor::Create(FeatureSpec{FeatureProfile::kCurrent, 1, 1}));
}

TEST(FeatureNameTest, Names) {
  const FeatureSpec paper{FeatureProfile::kPaper, 0, 1};
  EXPECT_EQ(FeatureName(paper, kSelfPosValid), "self_pos_valid");
  EXPECT_EQ(FeatureName(paper, kKickable), "kickable");
  EXPECT_EQ(FeatureName(paper, kGoalCenterSin), "goal_center_sin");
  EXPECT_EQ(FeatureName(paper, kCenterField + kLandmarkProximity), "center_field_proximity");
  EXPECT_EQ(FeatureName(paper, kOobBot), "oob_bot");
  EXPECT_EQ(FeatureName(paper, kBallSin), "ball_sin");
  EXPECT_EQ(FeatureName(paper, kBallVelAngCos), "ball_vel_ang_cos");
  EXPECT_EQ(FeatureName(paper, 58), "opponent0_angle_sin");
  EXPECT_EQ(FeatureName(paper, 65), "opponent0_vel_ang_cos");
  const FeatureSpec current{FeatureProfile::kCurrent, 1, 1};
  EXPECT_EQ(FeatureName(current, 60), "teammate0_proximity");
  EXPECT_EQ(FeatureName(current, 66), "opponent0_angle_sin");
  EXPECT_EQ(FeatureName(current, 74), "teammate0_unum");
  EXPECT_EQ(FeatureName(current, 75), "opponent0_unum");
  EXPECT_EQ(FeatureName(current, 76), "last_action_success");
  // Every name is distinct.
  const FeatureSpec big{FeatureProfile::kCurrent, 3, 4};
  std::vector<std::string> names;
  for (int i = 0; i < big.Size(); ++i) names.push_back(FeatureName(big, i));
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

// The brief's reference placement: agent at (40, 0) facing the goal, ball 1 m ahead.
TEST(FeatureExtractorTest, AgentFacingGoalWithBallAhead) {
  WorldState ws = Agent({40.0, 0.0}, 0.0);
  ws.ball.pos = {41.0, 0.0};
  const std::vector<float> f = Extract(FeatureSpec{}, ws);
  ASSERT_EQ(f.size(), 58u);

  EXPECT_EQ(f[kSelfPosValid], 1.0f);
  EXPECT_EQ(f[kSelfVelValid], 1.0f);
  // Standing still: the zero velocity has direction 0, so B - 0 = 0.
  EXPECT_NEAR(f[kSelfVelAngSin], 0.0, kTol);
  EXPECT_NEAR(f[kSelfVelAngCos], 1.0, kTol);
  EXPECT_EQ(f[kSelfVelMag], -1.0f);
  EXPECT_NEAR(f[kSelfAngSin], 0.0, kTol);
  EXPECT_NEAR(f[kSelfAngCos], 1.0, kTol);
  EXPECT_EQ(f[kStamina], 1.0f);
  EXPECT_EQ(f[kFrozen], -1.0f);
  EXPECT_EQ(f[kCollidingWithBall], -1.0f);
  EXPECT_EQ(f[kCollidingWithPlayer], -1.0f);
  EXPECT_EQ(f[kCollidingWithPost], -1.0f);
  EXPECT_EQ(f[kKickable], 1.0f);  // 1.0 <= 1.085 - 0.055

  // Goal centre straight ahead: sin 0, cos 1, proximity 1 - 2 * 12.5 / 62.548.
  ExpectLandmark(f, kGoalCenter, {0.0, 1.0}, 1.0 - 2.0 * 12.5 / kPaperDmax);
  EXPECT_NEAR(f[kGoalCenterProximity], 0.600307, 1e-5);
  // The top post (y = -7.01) is to the left of an agent facing +x, the bottom one to the right.
  const double post_d = std::hypot(12.5, 7.01);
  const double post_a = Rad2Deg(std::atan(7.01 / 12.5));
  ExpectLandmark(f, kGoalPostTop, OfDeg(-post_a), Prox(post_d, kPaperDmax));
  ExpectLandmark(f, kGoalPostBot, OfDeg(post_a), Prox(post_d, kPaperDmax));
  EXPECT_LT(f[kGoalPostTop + kLandmarkSin], 0.0f);
  EXPECT_GT(f[kGoalPostBot + kLandmarkSin], 0.0f);
  ExpectLandmark(f, kPenaltyBoxCenter, {0.0, -1.0}, Prox(4.0, kPaperDmax));  // behind
  const double box_a = Rad2Deg(std::atan2(20.16, -4.0));
  ExpectLandmark(f, kPenaltyBoxTop, OfDeg(-box_a), Prox(std::hypot(4.0, 20.16), kPaperDmax));
  ExpectLandmark(f, kPenaltyBoxBot, OfDeg(box_a), Prox(std::hypot(4.0, 20.16), kPaperDmax));
  // Centre field is (0, 0) (Q22): straight behind, 40 m.
  ExpectLandmark(f, kCenterField, {0.0, -1.0}, 1.0 - 2.0 * 40.0 / kPaperDmax);
  const double far_corner_a = Rad2Deg(std::atan2(34.0, -40.0));
  ExpectLandmark(f, kCornerTopLeft, OfDeg(-far_corner_a), Prox(std::hypot(40.0, 34.0), kPaperDmax));
  ExpectLandmark(f, kCornerBotLeft, OfDeg(far_corner_a), Prox(std::hypot(40.0, 34.0), kPaperDmax));
  const double near_corner_a = Rad2Deg(std::atan2(34.0, 12.5));
  ExpectLandmark(f, kCornerTopRight, OfDeg(-near_corner_a),
                 Prox(std::hypot(12.5, 34.0), kPaperDmax));
  ExpectLandmark(f, kCornerBotRight, OfDeg(near_corner_a),
                 Prox(std::hypot(12.5, 34.0), kPaperDmax));

  // OOB: left d = 40, right d = 12.5 over 52.5; top and bottom d = 34 over 68 -> 0.
  EXPECT_NEAR(f[kOobLeft], 1.0 - 2.0 * 40.0 / 52.5, kTol);
  EXPECT_NEAR(f[kOobRight], 1.0 - 2.0 * 12.5 / 52.5, kTol);
  EXPECT_NEAR(f[kOobTop], 0.0, kTol);
  EXPECT_NEAR(f[kOobBot], 0.0, kTol);

  EXPECT_EQ(f[kBallPosValid], 1.0f);
  ExpectLandmark(f, kBall, {0.0, 1.0}, 1.0 - 2.0 * 1.0 / kPaperDmax);
  EXPECT_EQ(f[kBallVelValid], 1.0f);
  EXPECT_EQ(f[kBallVelMag], -1.0f);
  EXPECT_NEAR(f[kBallVelAngSin], 0.0, kTol);
  EXPECT_NEAR(f[kBallVelAngCos], 1.0, kTol);
  EXPECT_TRUE(AllInRange(f));
}

TEST(FeatureExtractorTest, FacingBottomPutsGoalToTheLeft) {
  // Facing +90 (toward +y, the bottom of the screen): the goal at +x is on the agent's left.
  const WorldState ws = Agent({40.0, 0.0}, 90.0);
  const std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kSelfAngSin], 1.0, kTol);
  EXPECT_NEAR(f[kSelfAngCos], 0.0, kTol);
  ExpectLandmark(f, kGoalCenter, {-1.0, 0.0}, Prox(12.5, kPaperDmax));
  EXPECT_LT(f[kGoalCenterSin], 0.0f);
  // Centre field, straight behind along -x, is then on the right.
  ExpectLandmark(f, kCenterField, {1.0, 0.0}, Prox(40.0, kPaperDmax));
  // The bottom-right corner (12.5, 34) away is ahead and slightly left.
  ExpectLandmark(f, kCornerBotRight, RelAngle({40.0, 0.0}, 90.0, {52.5, 34.0}),
                 Prox(std::hypot(12.5, 34.0), kPaperDmax));
  EXPECT_LT(f[kCornerBotRight + kLandmarkSin], 0.0f);
  EXPECT_GT(f[kCornerBotRight + kLandmarkCos], 0.0f);
}

TEST(FeatureExtractorTest, FacingTopPutsGoalToTheRight) {
  const std::vector<float> f = Extract(FeatureSpec{}, Agent({40.0, 0.0}, -90.0));
  ExpectLandmark(f, kGoalCenter, {1.0, 0.0}, Prox(12.5, kPaperDmax));
}

TEST(FeatureExtractorTest, BallToTheRight) {
  // Facing +x, +y is on the agent's right: the ball 0.8 m toward +y gives theta = +90.
  WorldState ws = Agent({40.0, 0.0}, 0.0);
  ws.ball.pos = {40.0, 0.8};
  std::vector<float> f = Extract(FeatureSpec{}, ws);
  ExpectLandmark(f, kBall, {1.0, 0.0}, Prox(0.8, kPaperDmax));
  EXPECT_EQ(f[kKickable], 1.0f);

  // An oblique case: agent at (10, -5) facing 30, ball at (13, -1).
  ws = Agent({10.0, -5.0}, 30.0);
  ws.ball.pos = {13.0, -1.0};
  f = Extract(FeatureSpec{}, ws);
  // atan2(4, 3) = 53.13 deg, minus 30 = 23.13 deg to the right, 5 m.
  const double theta = Rad2Deg(std::atan2(4.0, 3.0)) - 30.0;
  ExpectLandmark(f, kBall, OfDeg(theta), 1.0 - 2.0 * 5.0 / kPaperDmax);
  EXPECT_GT(f[kBallSin], 0.0f);
  EXPECT_EQ(f[kKickable], -1.0f);
}

TEST(FeatureExtractorTest, AngleDifferenceWrapsAround) {
  // Facing 170; the point at direction -170 is 20 degrees to the right, not 340 to the left.
  const Vec2 self{10.0, 0.0};
  WorldState ws = Agent(self, 170.0);
  ws.ball.pos = self + Vec2::Polar(2.0, Deg2Rad(-170.0));
  const std::vector<float> f = Extract(FeatureSpec{}, ws);
  ExpectLandmark(f, kBall, OfDeg(20.0), Prox(2.0, kPaperDmax));
}

TEST(FeatureExtractorTest, ZeroOffsetHasDirectionZero) {
  // A ball exactly at the agent: atan2(0, 0) = 0, so theta = -B; proximity +1.
  WorldState ws = Agent({20.0, 5.0}, 30.0);
  ws.ball.pos = ws.self.pos;
  const std::vector<float> f = Extract(FeatureSpec{}, ws);
  ExpectLandmark(f, kBall, OfDeg(-30.0), 1.0);
}

TEST(FeatureExtractorTest, SelfVelocityAngleHasReversedSign) {
  // Body 0, moving toward +y (velocity direction +90, the agent's right): Self_Vel_Ang is
  // sin(B - velDir) = sin(-90) = -1, the opposite of the landmark convention (Q21).
  WorldState ws = Agent({20.0, 0.0}, 0.0);
  ws.self.vel = {0.0, 0.3};
  ws.ball.pos = {20.0, 0.3};  // a landmark in the same direction, for contrast
  std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kSelfVelAngSin], -1.0, kTol);
  EXPECT_NEAR(f[kSelfVelAngCos], 0.0, kTol);
  EXPECT_NEAR(f[kSelfVelMag], 2.0 * 0.3 / 0.46 - 1.0, kTol);
  EXPECT_NEAR(f[kBallSin], 1.0, kTol);

  // Body 60, velocity direction -45: sin / cos of 105.
  ws = Agent({20.0, 0.0}, 60.0);
  ws.self.vel = Vec2::Polar(0.2, Deg2Rad(-45.0));
  f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kSelfVelAngSin], std::sin(Deg2Rad(105.0)), kTol);
  EXPECT_NEAR(f[kSelfVelAngCos], std::cos(Deg2Rad(105.0)), kTol);
  EXPECT_NEAR(f[kSelfVelMag], 2.0 * 0.2 / 0.46 - 1.0, kTol);

  // Faster than the observed maximum 0.46 clamps to +1.
  ws.self.vel = {0.7, 0.0};
  f = Extract(FeatureSpec{}, ws);
  EXPECT_EQ(f[kSelfVelMag], 1.0f);

  // An invalid velocity zeroes 2-4.
  ws.self_vel_valid = false;
  f = Extract(FeatureSpec{}, ws);
  EXPECT_EQ(f[kSelfVelValid], -1.0f);
  ExpectZeros(f, kSelfVelAngSin, 3);
}

TEST(FeatureExtractorTest, StaminaFrozenAndCollisions) {
  WorldState ws = Agent({20.0, 0.0}, 0.0);
  ws.self.stamina = 2000.0;
  ws.tackle_expires = 3;
  ws.collision_ball = true;
  ws.collision_post = true;
  std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kStamina], 2.0 * 2000.0 / 8000.0 - 1.0, kTol);  // -0.5
  EXPECT_EQ(f[kFrozen], 1.0f);
  EXPECT_EQ(f[kCollidingWithBall], 1.0f);
  EXPECT_EQ(f[kCollidingWithPlayer], -1.0f);
  EXPECT_EQ(f[kCollidingWithPost], 1.0f);
  ws.tackle_expires = 0;
  ws.foul_charged_expires = 2;
  ws.self.stamina = 9000.0;  // above the observed maximum: clamped
  f = Extract(FeatureSpec{}, ws);
  EXPECT_EQ(f[kFrozen], 1.0f);
  EXPECT_EQ(f[kStamina], 1.0f);
}

TEST(FeatureExtractorTest, KickableBufferDependsOnBallSighting) {
  // Threshold 1.085 - 0.055 = 1.030 when seen this cycle, 1.085 - 0.155 = 0.930 otherwise (Q25).
  WorldState ws = Agent({20.0, 0.0}, 0.0);
  ws.ball.pos = {21.0, 0.0};
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kKickable], 1.0f);
  ws.ball.seen_this_cycle = false;
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kKickable], -1.0f);
  ws.ball.pos = {20.0, -0.92};
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kKickable], 1.0f);
  ws.ball.seen_this_cycle = true;
  ws.ball.pos = {20.0 + 1.029, 0.0};
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kKickable], 1.0f);
  ws.ball.pos = {20.0 + 1.031, 0.0};
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kKickable], -1.0f);
  // The kickable area comes from the spec (another player type).
  ws.ball.pos = {21.5, 0.0};
  EXPECT_EQ(Extract(FeatureSpec{FeatureProfile::kPaper, 0, 0, 1.6}, ws)[kKickable], 1.0f);
  // An unknown ball is never kickable.
  ws.ball.pos = {20.5, 0.0};
  ws.ball.pos_valid = false;
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kKickable], -1.0f);
}

TEST(FeatureExtractorTest, OutOfBoundsFeatures) {
  // Agent at (10, -30): left d = 10, right d = 42.5, top d = 4, bottom d = 64.
  WorldState ws = Agent({10.0, -30.0}, 0.0);
  std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kOobLeft], 1.0 - 2.0 * 10.0 / 52.5, kTol);
  EXPECT_NEAR(f[kOobRight], 1.0 - 2.0 * 42.5 / 52.5, kTol);
  EXPECT_NEAR(f[kOobTop], 1.0 - 2.0 * 4.0 / 68.0, kTol);
  EXPECT_NEAR(f[kOobBot], 1.0 - 2.0 * 64.0 / 68.0, kTol);
  // Current normalizers 57.75 / 71.4.
  f = Extract(FeatureSpec{FeatureProfile::kCurrent, 0, 0}, ws);
  EXPECT_NEAR(f[kOobLeft], 1.0 - 2.0 * 10.0 / 57.75, kTol);
  EXPECT_NEAR(f[kOobRight], 1.0 - 2.0 * 42.5 / 57.75, kTol);
  EXPECT_NEAR(f[kOobTop], 1.0 - 2.0 * 4.0 / 71.4, kTol);
  EXPECT_NEAR(f[kOobBot], 1.0 - 2.0 * 64.0 / 71.4, kTol);
  // Already over the left and top lines: negative d clamps to +1.
  ws = Agent({-1.0, -35.0}, 0.0);
  f = Extract(FeatureSpec{}, ws);
  EXPECT_EQ(f[kOobLeft], 1.0f);
  EXPECT_EQ(f[kOobTop], 1.0f);
  EXPECT_EQ(f[kOobRight], -1.0f);  // d = 53.5 > 52.5
  EXPECT_EQ(f[kOobBot], -1.0f);    // d = 69 > 68
}

TEST(FeatureExtractorTest, InvalidSelfPositionZeroesOobOnly) {
  // Q24: OOB tests the valid flag; landmarks still use the (stale) position.
  WorldState ws = Agent({40.0, 0.0}, 0.0);
  ws.ball.pos = {41.0, 0.0};
  ws.self_pos_valid = false;
  const std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_EQ(f[kSelfPosValid], -1.0f);
  ExpectZeros(f, kOobLeft, 4);
  ExpectLandmark(f, kGoalCenter, {0.0, 1.0}, Prox(12.5, kPaperDmax));
  ExpectLandmark(f, kBall, {0.0, 1.0}, Prox(1.0, kPaperDmax));
}

TEST(FeatureExtractorTest, InvalidatedSelfZeroesLandmarksOnly) {
  // Q24: the invalidated sentinel zeroes every landmark (13-45, the ball's and the players'
  // 3 floats) but not OOB while the valid flag is set.
  WorldState ws = Agent({40.0, 0.0}, 0.0);
  ws.ball.pos = {41.0, 0.0};
  ws.self_invalidated = true;
  AddOpponent(ws, Player(1, {50.0, 0.0}, 180.0, {0.3, 0.4}));
  const std::vector<float> f = Extract(FeatureSpec{FeatureProfile::kPaper, 0, 1}, ws);
  ExpectZeros(f, kFirstLandmark, kNumLandmarks * kFeaturesPerLandmark);
  EXPECT_NEAR(f[kOobLeft], 1.0 - 2.0 * 40.0 / 52.5, kTol);
  EXPECT_EQ(f[kBallPosValid], 1.0f);
  ExpectZeros(f, kBall, 3);
  ExpectZeros(f, 58, 3);
  EXPECT_NEAR(f[58 + kPlayerBodySin], 0.0, kTol);
  EXPECT_NEAR(f[58 + kPlayerBodyCos], -1.0, kTol);
  EXPECT_NEAR(f[58 + kPlayerVelMag], 2.0 * 0.5 / 0.75 - 1.0, kTol);
  EXPECT_TRUE(AllInRange(f));
}

TEST(FeatureExtractorTest, InvalidBall) {
  WorldState ws = Agent({40.0, 0.0}, 0.0);
  ws.ball.pos = {40.5, 0.0};
  ws.ball.vel = {1.0, 1.0};
  ws.ball.pos_valid = false;
  ws.ball.vel_valid = false;
  const std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_EQ(f[kBallPosValid], -1.0f);
  ExpectZeros(f, kBall, 3);
  EXPECT_EQ(f[kBallVelValid], -1.0f);
  ExpectZeros(f, kBallVelMag, 3);
  EXPECT_EQ(f[kKickable], -1.0f);
}

TEST(FeatureExtractorTest, BallVelocityIsGlobal) {
  // Speed 5 = the observed maximum -> +1; the direction atan2(-4, 3) ignores the body angle.
  WorldState ws = Agent({30.0, 0.0}, 45.0);
  ws.ball.pos = {32.0, 0.0};
  ws.ball.vel = {3.0, -4.0};
  std::vector<float> f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kBallVelMag], 1.0, kTol);
  EXPECT_NEAR(f[kBallVelAngSin], -0.8, kTol);
  EXPECT_NEAR(f[kBallVelAngCos], 0.6, kTol);
  ExpectLandmark(f, kBall, OfDeg(-45.0), Prox(2.0, kPaperDmax));
  ws.ball.vel = {1.2, -1.6};  // speed 2
  f = Extract(FeatureSpec{}, ws);
  EXPECT_NEAR(f[kBallVelMag], 2.0 * 2.0 / 5.0 - 1.0, kTol);
  ws.ball.vel = {9.0, 0.0};  // clamped
  EXPECT_EQ(Extract(FeatureSpec{}, ws)[kBallVelMag], 1.0f);
}

TEST(FeatureExtractorTest, KeeperBlockIn1v1) {
  // 1v1 against the goalie: 66 features, 58-65 the goalie block.
  const Vec2 self{40.0, 3.0};
  WorldState ws = Agent(self, 30.0);
  ws.ball.pos = {40.6, 3.0};
  const Vec2 goalie_pos{50.0, -1.0};
  const Vec2 goalie_vel{-0.12, 0.16};  // speed 0.2, direction atan2(0.16, -0.12)
  PlayerState goalie = Player(1, goalie_pos, -150.0, goalie_vel);
  goalie.goalie = true;
  AddOpponent(ws, goalie);
  const std::vector<float> f = Extract(FeatureSpec{FeatureProfile::kPaper, 0, 1}, ws);
  ASSERT_EQ(f.size(), 66u);
  const SinCos rel = RelAngle(self, 30.0, goalie_pos);
  ExpectLandmark(f, 58, rel, Prox(std::hypot(10.0, 4.0), kPaperDmax));
  // atan2(-4, 10) = -21.8 deg, minus 30: 51.8 deg to the left.
  EXPECT_NEAR(f[58 + kPlayerAngleSin], std::sin(Deg2Rad(Rad2Deg(std::atan2(-4.0, 10.0)) - 30.0)),
              kTol);
  EXPECT_LT(f[58 + kPlayerAngleSin], 0.0f);
  EXPECT_NEAR(f[58 + kPlayerBodySin], std::sin(Deg2Rad(-150.0)), kTol);
  EXPECT_NEAR(f[58 + kPlayerBodyCos], std::cos(Deg2Rad(-150.0)), kTol);
  EXPECT_NEAR(f[58 + kPlayerVelMag], 2.0 * 0.2 / 0.75 - 1.0, kTol);
  EXPECT_NEAR(f[58 + kPlayerVelAngSin], 0.8, kTol);
  EXPECT_NEAR(f[58 + kPlayerVelAngCos], -0.6, kTol);
  EXPECT_TRUE(AllInRange(f));

  // An invalid goalie velocity zeroes +5..+7 but keeps the body angle.
  ws.opponents[0].vel_valid = false;
  const std::vector<float> g = Extract(FeatureSpec{FeatureProfile::kPaper, 0, 1}, ws);
  ExpectZeros(g, 58 + kPlayerVelMag, 3);
  EXPECT_NEAR(g[58 + kPlayerBodySin], std::sin(Deg2Rad(-150.0)), kTol);
}

TEST(FeatureExtractorTest, CurrentProfileTail1v1) {
  const Vec2 self{40.0, 0.0};
  WorldState ws = Agent(self, 0.0);
  ws.ball.pos = {41.0, 0.0};
  AddOpponent(ws, Player(1, {51.0, 0.0}, 180.0));
  const FeatureSpec spec{FeatureProfile::kCurrent, 0, 1};
  std::vector<float> f = Extract(spec, ws);
  ASSERT_EQ(f.size(), 68u);
  // Dmax 85.908 for every proximity.
  ExpectLandmark(f, kGoalCenter, {0.0, 1.0}, 1.0 - 2.0 * 12.5 / kCurrentDmax);
  ExpectLandmark(f, kBall, {0.0, 1.0}, 1.0 - 2.0 * 1.0 / kCurrentDmax);
  ExpectLandmark(f, 58, {0.0, 1.0}, 1.0 - 2.0 * 11.0 / kCurrentDmax);
  EXPECT_NEAR(f[66], 0.01, kTol);  // goalie unum 1
  EXPECT_EQ(f[67], -1.0f);         // the initial last-action status is false
  ws.last_action_success = true;
  f = Extract(spec, ws);
  EXPECT_EQ(f[67], 1.0f);
  // The paper profile has no tail, whatever last_action_success says.
  EXPECT_EQ(Extract(FeatureSpec{FeatureProfile::kPaper, 0, 1}, ws).size(), 66u);
}

TEST(FeatureExtractorTest, FiltersAndPadsPlayers) {
  // Q23: only x > 0 and unum > 0; missing slots are zeros (and -1 in the unum tail).
  const Vec2 self{10.0, 0.0};
  WorldState ws = Agent(self, 0.0);
  AddTeammate(ws, Player(7, {-0.1, 0.0}));  // reset clamp position: dropped
  AddTeammate(ws, Player(0, {12.0, 0.0}));  // unknown unum: dropped
  AddTeammate(ws, Player(9, {20.0, 5.0}, 90.0));
  AddTeammate(ws, Player(8, {0.0, 1.0}));  // x = 0 is not > 0: dropped
  AddOpponent(ws, Player(1, {-5.0, 0.0}));
  const FeatureSpec spec{FeatureProfile::kCurrent, 2, 2};
  const std::vector<float> f = Extract(spec, ws);
  ASSERT_EQ(f.size(), static_cast<size_t>(58 + 9 * 4 + 1));
  // Teammate slot 0 is unum 9.
  ExpectLandmark(f, spec.TeammateBlock(0), RelAngle(self, 0.0, {20.0, 5.0}),
                 Prox(std::hypot(10.0, 5.0), kCurrentDmax));
  EXPECT_NEAR(f[spec.TeammateBlock(0) + kPlayerBodySin], 1.0, kTol);
  EXPECT_EQ(f[spec.TeammateBlock(0) + kPlayerVelMag], -1.0f);  // standing still
  ExpectZeros(f, spec.TeammateBlock(1), 8);
  ExpectZeros(f, spec.OpponentBlock(0), 16);
  EXPECT_NEAR(f[spec.TeammateUnum(0)], 0.09, kTol);
  EXPECT_EQ(f[spec.TeammateUnum(1)], -1.0f);
  EXPECT_EQ(f[spec.OpponentUnum(0)], -1.0f);
  EXPECT_EQ(f[spec.OpponentUnum(1)], -1.0f);
  EXPECT_TRUE(AllInRange(f));

  // The paper profile pads the same way, with no tail.
  const FeatureSpec paper{FeatureProfile::kPaper, 2, 2};
  const std::vector<float> p = Extract(paper, ws);
  ASSERT_EQ(p.size(), static_cast<size_t>(58 + 8 * 4));
  ExpectZeros(p, paper.TeammateBlock(1), 8 * 3);
}

TEST(FeatureExtractorTest, SortsPlayersByDistance) {
  const Vec2 self{20.0, 0.0};
  WorldState ws = Agent(self, 0.0);
  AddOpponent(ws, Player(5, {40.0, 0.0}));   // 20 m
  AddOpponent(ws, Player(2, {20.0, -3.0}));  // 3 m
  AddOpponent(ws, Player(1, {30.0, 0.0}));   // 10 m
  AddOpponent(ws, Player(4, {25.0, 0.0}));   // 5 m
  AddTeammate(ws, Player(10, {26.0, 8.0}));  // 10 m
  AddTeammate(ws, Player(9, {23.0, 0.0}));   // 3 m
  const FeatureSpec spec{FeatureProfile::kCurrent, 2, 3};
  const std::vector<float> f = Extract(spec, ws);
  EXPECT_NEAR(f[spec.TeammateBlock(0) + kPlayerProximity], Prox(3.0, kCurrentDmax), kTol);
  EXPECT_NEAR(f[spec.TeammateBlock(1) + kPlayerProximity], Prox(10.0, kCurrentDmax), kTol);
  EXPECT_NEAR(f[spec.OpponentBlock(0) + kPlayerProximity], Prox(3.0, kCurrentDmax), kTol);
  EXPECT_NEAR(f[spec.OpponentBlock(1) + kPlayerProximity], Prox(5.0, kCurrentDmax), kTol);
  EXPECT_NEAR(f[spec.OpponentBlock(2) + kPlayerProximity], Prox(10.0, kCurrentDmax), kTol);
  // The closest opponent is straight to the left.
  EXPECT_NEAR(f[spec.OpponentBlock(0) + kPlayerAngleSin], -1.0, kTol);
  EXPECT_NEAR(f[spec.TeammateUnum(0)], 0.09, kTol);
  EXPECT_NEAR(f[spec.TeammateUnum(1)], 0.10, kTol);
  EXPECT_NEAR(f[spec.OpponentUnum(0)], 0.02, kTol);
  EXPECT_NEAR(f[spec.OpponentUnum(1)], 0.04, kTol);
  EXPECT_NEAR(f[spec.OpponentUnum(2)], 0.01, kTol);  // the farthest (unum 5) is left out
}

TEST(FeatureExtractorTest, EqualDistancesKeepListOrder) {
  const Vec2 self{20.0, 0.0};
  WorldState ws = Agent(self, 0.0);
  AddOpponent(ws, Player(3, {25.0, 0.0}));
  AddOpponent(ws, Player(6, {20.0, 5.0}));
  const FeatureSpec spec{FeatureProfile::kCurrent, 0, 2};
  const std::vector<float> f = Extract(spec, ws);
  EXPECT_NEAR(f[spec.OpponentUnum(0)], 0.03, kTol);
  EXPECT_NEAR(f[spec.OpponentUnum(1)], 0.06, kTol);
}

TEST(FeatureExtractorTest, PointerAndSpanOverloadsAgree) {
  WorldState ws = Agent({30.0, 4.0}, -20.0);
  ws.ball.pos = {33.0, 2.0};
  AddOpponent(ws, Player(1, {50.0, 0.0}));
  const FeatureExtractor fx(FeatureSpec{FeatureProfile::kCurrent, 0, 1});
  std::vector<float> a(static_cast<size_t>(fx.size())), b(a.size());
  fx.Extract(ws, std::span<float>(a));
  fx.Extract(ws, b.data());
  EXPECT_EQ(a, b);
}

TEST(FeatureExtractorTest, RandomStatesStayInRange) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto U = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  auto B = [&]() { return u(rng) < 0.5; };
  auto RandomPlayer = [&]() {
    PlayerState p;
    p.unum = static_cast<int>(U(0.0, 12.0));
    p.pos = {U(-70.0, 70.0), U(-50.0, 50.0)};
    p.vel = {U(-3.0, 3.0), U(-3.0, 3.0)};
    if (u(rng) < 0.05) p.vel = {0.0, 0.0};
    p.vel_valid = B();
    p.body_deg = U(-720.0, 720.0);
    return p;
  };
  std::vector<float> out;
  for (int iter = 0; iter < 20000; ++iter) {
    const FeatureSpec spec{iter % 2 ? FeatureProfile::kCurrent : FeatureProfile::kPaper,
                           static_cast<int>(U(0.0, 11.0)), static_cast<int>(U(0.0, 12.0)),
                           U(0.2, 3.0)};
    WorldState ws;
    ws.self = RandomPlayer();
    if (u(rng) < 0.05) ws.self.pos = {U(-1e4, 1e4), U(-1e4, 1e4)};
    ws.self.stamina = U(-500.0, 9000.0);
    ws.self_pos_valid = B();
    ws.self_vel_valid = B();
    ws.self_invalidated = u(rng) < 0.2;
    ws.collision_ball = B();
    ws.collision_player = B();
    ws.collision_post = B();
    ws.tackle_expires = static_cast<int>(U(0.0, 3.0));
    ws.foul_charged_expires = static_cast<int>(U(0.0, 3.0));
    ws.ball.pos = u(rng) < 0.1 ? ws.self.pos : Vec2{U(-70.0, 70.0), U(-50.0, 50.0)};
    ws.ball.vel = {U(-8.0, 8.0), U(-8.0, 8.0)};
    ws.ball.pos_valid = B();
    ws.ball.vel_valid = B();
    ws.ball.seen_this_cycle = B();
    ws.last_action_success = B();
    ws.num_teammates = static_cast<int>(U(0.0, 11.0));
    ws.num_opponents = static_cast<int>(U(0.0, 12.0));
    for (int i = 0; i < ws.num_teammates; ++i) ws.teammates[i] = RandomPlayer();
    for (int i = 0; i < ws.num_opponents; ++i) ws.opponents[i] = RandomPlayer();
    if (ws.num_opponents > 0 && u(rng) < 0.1) ws.opponents[0].pos = ws.self.pos;

    const FeatureExtractor fx(spec);
    out.assign(static_cast<size_t>(fx.size()), 42.0f);
    fx.Extract(ws, std::span<float>(out));
    ASSERT_TRUE(AllInRange(out)) << "iteration " << iter;
  }
}

TEST(AllInRangeTest, RejectsOutOfRangeAndNan) {
  EXPECT_TRUE(AllInRange(std::vector<float>{-1.0f, 0.0f, 1.0f}));
  EXPECT_FALSE(AllInRange(std::vector<float>{1.0001f}));
  EXPECT_FALSE(AllInRange(std::vector<float>{-2.0f}));
  EXPECT_FALSE(AllInRange(std::vector<float>{NAN}));
}

}  // namespace
}  // namespace mimic::features
