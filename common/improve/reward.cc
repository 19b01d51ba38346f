#include "common/improve/reward.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/features/feature_index.h"

namespace mimic::improve {

std::string_view RewardKindName(RewardKind kind) {
  return kind == RewardKind::kSparse ? "sparse" : "shaped";
}

Result<RewardKind> ParseRewardKind(std::string_view name) {
  if (name == "shaped") return RewardKind::kShaped;
  if (name == "sparse") return RewardKind::kSparse;
  return Status::InvalidArgument("reward must be shaped or sparse, not '" + std::string(name) +
                                 "'");
}

namespace {

// A body-relative angle (radians) from its sine and cosine features, as dqn-hfo reads it: acos
// of the cosine, negative when the sine is.
double AngleOf(float sin, float cos) {
  const double a = std::acos(std::clamp(double{cos}, -1.0, 1.0));
  return sin < 0.0f ? -a : a;
}

}  // namespace

double BallGoalDistance(const float* f) {
  const double ball = 1.0 - f[features::kBallProximity];
  const double goal = 1.0 - f[features::kGoalCenterProximity];
  const double ball_angle = AngleOf(f[features::kBallSin], f[features::kBallCos]);
  const double goal_angle = AngleOf(f[features::kGoalCenterSin], f[features::kGoalCenterCos]);
  const double alpha = std::max(ball_angle, goal_angle) - std::min(ball_angle, goal_angle);
  const double squared = ball * ball + goal * goal - 2.0 * ball * goal * std::cos(alpha);
  return std::sqrt(std::max(0.0, squared));
}

void Reward::BeginTrial(const float* f) {
  old_ball_proximity_ = f[features::kBallProximity];
  old_kickable_ = f[features::kKickable];
  old_ball_goal_ = BallGoalDistance(f);
  got_kickable_reward_ = false;
}

RewardTerms Reward::Step(const float* f, world::TrialStatus status, BallHolder holder) {
  const bool over = status != world::TrialStatus::kInGame;
  const double ball_proximity = f[features::kBallProximity];
  const double kickable = f[features::kKickable];
  const double ball_goal = BallGoalDistance(f);
  double ball_proximity_delta = ball_proximity - old_ball_proximity_;
  double kickable_delta = kickable - old_kickable_;
  double ball_goal_delta = ball_goal - old_ball_goal_;
  old_ball_proximity_ = ball_proximity;
  old_kickable_ = kickable;
  old_ball_goal_ = ball_goal;
  if (over) {
    ball_proximity_delta = 0.0;
    kickable_delta = 0.0;
    ball_goal_delta = 0.0;
  }
  RewardTerms r;
  const bool goal = status == world::TrialStatus::kGoal;
  if (kind_ == RewardKind::kSparse) {
    r.goal = goal ? 1.0 : 0.0;
    r.total = r.goal;
    return r;
  }
  if (holder != BallHolder::kOther) r.move_to_ball += ball_proximity_delta;
  if (kickable_delta >= 1.0 && !got_kickable_reward_) {
    r.move_to_ball += 1.0;
    got_kickable_reward_ = true;
  }
  if (holder == BallHolder::kSelf) r.kick_to_goal = 3.0 * -ball_goal_delta;
  if (goal && holder == BallHolder::kSelf) r.goal = 5.0;
  r.total = r.move_to_ball + r.kick_to_goal + r.goal;
  return r;
}

}  // namespace mimic::improve
