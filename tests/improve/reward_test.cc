#include "common/improve/reward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/env/embedded_environment.h"
#include "common/features/feature_extractor.h"
#include "common/features/feature_index.h"
#include "common/policies/deterministic_teacher.h"
#include "common/policies/factory.h"

namespace mimic::improve {
namespace {

using world::TrialStatus;

// Features with the ball at distance `ball` (feature units: 1 - proximity) and angle `ball_deg`,
// the goal centre at `goal` and `goal_deg`, kickable or not.
std::vector<float> Features(double ball, double ball_deg, double goal, double goal_deg,
                            bool kickable) {
  std::vector<float> f(features::kNumCoreFeatures, 0.0f);
  f[features::kBallProximity] = static_cast<float>(1.0 - ball);
  f[features::kBallSin] = static_cast<float>(std::sin(ball_deg * M_PI / 180));
  f[features::kBallCos] = static_cast<float>(std::cos(ball_deg * M_PI / 180));
  f[features::kGoalCenterProximity] = static_cast<float>(1.0 - goal);
  f[features::kGoalCenterSin] = static_cast<float>(std::sin(goal_deg * M_PI / 180));
  f[features::kGoalCenterCos] = static_cast<float>(std::cos(goal_deg * M_PI / 180));
  f[features::kKickable] = kickable ? 1.0f : -1.0f;
  return f;
}

TEST(Reward, NamesParse) {
  EXPECT_EQ(*ParseRewardKind("shaped"), RewardKind::kShaped);
  EXPECT_EQ(*ParseRewardKind("sparse"), RewardKind::kSparse);
  EXPECT_FALSE(ParseRewardKind("dense").ok());
  EXPECT_EQ(RewardKindName(RewardKind::kSparse), "sparse");
}

TEST(Reward, BallGoalDistanceByTheLawOfCosines) {
  // Ball and goal in the same direction: the difference of the distances.
  EXPECT_NEAR(BallGoalDistance(Features(0.2, 30, 0.7, 30, false).data()), 0.5, 1e-6);
  // At right angles: the hypotenuse; the angle's sign from the sine.
  EXPECT_NEAR(BallGoalDistance(Features(0.3, -45, 0.4, 45, false).data()), 0.5, 1e-6);
  // Opposite: the sum.
  EXPECT_NEAR(BallGoalDistance(Features(0.1, 170, 0.2, -10, false).data()), 0.3, 1e-5);
}

TEST(Reward, ShapedTermsByHand) {
  Reward r(RewardKind::kShaped);
  r.BeginTrial(Features(0.5, 0, 0.9, 0, false).data());
  // Toward the ball by 0.1, nobody holds it: the proximity's rise alone.
  RewardTerms t =
      r.Step(Features(0.4, 0, 0.9, 0, false).data(), TrialStatus::kInGame, BallHolder::kNobody);
  EXPECT_NEAR(t.move_to_ball, 0.1, 1e-6);
  EXPECT_EQ(t.kick_to_goal, 0.0);
  EXPECT_NEAR(t.total, 0.1, 1e-6);
  // Kickable: the bonus of 1, once.
  t = r.Step(Features(0.0, 0, 0.9, 0, true).data(), TrialStatus::kInGame, BallHolder::kSelf);
  EXPECT_NEAR(t.move_to_ball, 0.4 + 1.0, 1e-6);
  // The ball was 0.5 from the goal and is now 0.9 (it sits at the player): -3 x 0.4.
  EXPECT_NEAR(t.kick_to_goal, -3.0 * 0.4, 1e-5);
  // Kicked 0.3 toward the goal: +0.9, and the ball moved away by 0.3.
  t = r.Step(Features(0.3, 0, 0.9, 0, false).data(), TrialStatus::kInGame, BallHolder::kSelf);
  EXPECT_NEAR(t.kick_to_goal, 0.9, 1e-5);
  EXPECT_NEAR(t.move_to_ball, -0.3, 1e-6);
  // Kickable again: no second bonus.
  t = r.Step(Features(0.0, 0, 0.6, 0, true).data(), TrialStatus::kInGame, BallHolder::kSelf);
  EXPECT_NEAR(t.move_to_ball, 0.3, 1e-6);
  // The keeper holds it: neither term counts.
  t = r.Step(Features(0.8, 0, 0.6, 0, false).data(), TrialStatus::kInGame, BallHolder::kOther);
  EXPECT_EQ(t.move_to_ball, 0.0);
  EXPECT_EQ(t.kick_to_goal, 0.0);
  EXPECT_EQ(t.total, 0.0);
}

TEST(Reward, TheLastStepEarnsOnlyTheGoal) {
  Reward r(RewardKind::kShaped);
  r.BeginTrial(Features(0.0, 0, 0.3, 0, true).data());
  RewardTerms t =
      r.Step(Features(0.3, 0, 0.3, 0, false).data(), TrialStatus::kGoal, BallHolder::kSelf);
  EXPECT_EQ(t.move_to_ball, 0.0);
  EXPECT_EQ(t.kick_to_goal, 0.0);
  EXPECT_EQ(t.goal, 5.0);
  EXPECT_EQ(t.total, 5.0);
  // A goal the agent did not score (the last holder another player) earns nothing.
  r.BeginTrial(Features(0.0, 0, 0.3, 0, true).data());
  EXPECT_EQ(
      r.Step(Features(0.3, 0, 0.3, 0, false).data(), TrialStatus::kGoal, BallHolder::kOther).total,
      0.0);
  r.BeginTrial(Features(0.5, 0, 0.3, 0, false).data());
  EXPECT_EQ(
      r.Step(Features(0.2, 0, 0.3, 0, false).data(), TrialStatus::kOutOfBounds, BallHolder::kSelf)
          .total,
      0.0);
}

TEST(Reward, SparseIsOneForAGoal) {
  Reward r(RewardKind::kSparse);
  r.BeginTrial(Features(0.5, 0, 0.9, 0, false).data());
  EXPECT_EQ(
      r.Step(Features(0.0, 0, 0.9, 0, true).data(), TrialStatus::kInGame, BallHolder::kSelf).total,
      0.0);
  EXPECT_EQ(
      r.Step(Features(0.3, 0, 0.9, 0, false).data(), TrialStatus::kGoal, BallHolder::kSelf).total,
      1.0);
  EXPECT_EQ(
      r.Step(Features(0.3, 0, 0.9, 0, false).data(), TrialStatus::kOutOfTime, BallHolder::kSelf)
          .total,
      0.0);
}

// Scripted empty-goal trials: the paper's deterministic teacher from placements the trial rules
// draw, the ball placed by the embedded environment. The rewards must add up as the formula says.
TEST(Reward, ScriptedEmptyGoalTrials) {
  env::EmbeddedOptions options;
  options.task = env::Task::kEmptyGoal;
  options.trial.seed = 5;
  options.sim_seed = 6;
  env::EmbeddedEnvironment env(options, nullptr);
  policies::DeterministicTeacher teacher;
  const features::FeatureSpec spec =
      env::FeatureSpecOf(env::Task::kEmptyGoal, features::FeatureProfile::kPaper);
  features::FeatureExtractor extractor(spec);
  const double d_max = features::ConstantsOf(spec.profile).max_distance;
  std::vector<float> f(extractor.size());
  int goals = 0;
  for (int trial = 0; trial < 10; ++trial) {
    ASSERT_TRUE(env.Reset().ok());
    extractor.Extract(env.State(), f.data());
    Reward shaped(RewardKind::kShaped), sparse(RewardKind::kSparse);
    shaped.BeginTrial(f.data());
    sparse.BeginTrial(f.data());
    const double start_proximity = f[features::kBallProximity];
    double move = 0.0, kick = 0.0, goal = 0.0, sparse_sum = 0.0;
    int bonuses = 0;
    double proximity_before_last = start_proximity;
    TrialStatus status = TrialStatus::kInGame;
    while (status == TrialStatus::kInGame) {
      env.Act(teacher.Act(env.State()));
      status = env.Step();
      extractor.Extract(env.State(), f.data());
      // The features' ball-to-goal distance is the world's, in units of D_max / 2.
      const Vec2 ball = env.world().ball().pos;
      const double truth = std::hypot(ball.x - 52.5, ball.y) * 2.0 / d_max;
      if (f[features::kBallProximity] > -1.0f && f[features::kGoalCenterProximity] > -1.0f) {
        EXPECT_NEAR(BallGoalDistance(f.data()), truth, 2e-3);
      }
      const BallHolder holder = HolderOf(env.referee().holder_side());
      const RewardTerms t = shaped.Step(f.data(), status, holder);
      if (status == TrialStatus::kInGame) proximity_before_last = f[features::kBallProximity];
      if (t.move_to_ball > 0.5) ++bonuses;
      move += t.move_to_ball;
      kick += t.kick_to_goal;
      goal += t.goal;
      EXPECT_NEAR(t.total, t.move_to_ball + t.kick_to_goal + t.goal, 1e-12);
      sparse_sum += sparse.Step(f.data(), status, holder).total;
    }
    EXPECT_LE(bonuses, 1);
    if (status == TrialStatus::kGoal) {
      ++goals;
      EXPECT_EQ(goal, 5.0);
      EXPECT_EQ(sparse_sum, 1.0);
      EXPECT_EQ(bonuses, 1);
      // The teacher scores: its kicks brought the ball toward the goal.
      EXPECT_GT(kick, 0.0);
    } else {
      EXPECT_EQ(goal, 0.0);
      EXPECT_EQ(sparse_sum, 0.0);
    }
    // With no other player to hold the ball, the proximity's rises telescope: their sum is the
    // change from the first observation to the last one before the trial ended.
    EXPECT_NEAR(move - bonuses, proximity_before_last - start_proximity, 1e-4);
  }
  EXPECT_GE(goals, 8);  // the deterministic teacher scores almost always on the empty goal
}

// The keeper task with the paper's deterministic teacher, whose shots at the goal centre the
// keeper stops almost always: a captured trial's last step earns nothing (the deltas are zeroed,
// there is no goal), and the keeper holds the ball then. (In these trials the keeper holds it on
// the last step only, so the rule that the approach and the kick count only while nobody else
// holds the ball is checked by hand above, in ShapedTermsByHand.)
TEST(Reward, ScriptedKeeperTrials) {
  const features::FeatureSpec spec =
      env::FeatureSpecOf(env::Task::kKeeper, features::FeatureProfile::kPaper);
  features::FeatureExtractor extractor(spec);
  std::vector<float> f(extractor.size());
  policies::DeterministicTeacher teacher;
  int captured = 0;
  for (uint64_t trial = 0; trial < 10; ++trial) {
    std::unique_ptr<world::Policy> keeper = policies::MakeKeeper(100 + trial);
    env::EmbeddedOptions options;
    options.task = env::Task::kKeeper;
    options.trial.seed = 7 + trial;
    options.sim_seed = 8 + trial;
    env::EmbeddedEnvironment env(options, keeper.get());
    ASSERT_TRUE(env.Reset().ok());
    extractor.Extract(env.State(), f.data());
    Reward shaped(RewardKind::kShaped);
    shaped.BeginTrial(f.data());
    TrialStatus status = TrialStatus::kInGame;
    RewardTerms last;
    BallHolder holder = BallHolder::kNobody;
    while (status == TrialStatus::kInGame) {
      env.Act(teacher.Act(env.State()));
      status = env.Step();
      extractor.Extract(env.State(), f.data());
      holder = HolderOf(env.referee().holder_side());
      last = shaped.Step(f.data(), status, holder);
    }
    if (status != TrialStatus::kCapturedByDefense) continue;
    ++captured;
    EXPECT_EQ(holder, BallHolder::kOther);
    EXPECT_EQ(last.move_to_ball, 0.0);
    EXPECT_EQ(last.kick_to_goal, 0.0);
    EXPECT_EQ(last.goal, 0.0);
  }
  EXPECT_GE(captured, 5);
}

}  // namespace
}  // namespace mimic::improve
