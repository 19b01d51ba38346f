// The improvement mode's rewards, computed from the agent's HFO low-level features after each
// step (what an actor has), the trial's status and who holds the ball.
//
// Shaped (PA-DDPG's, Hausknecht & Stone 2016, as mhauskn/dqn-hfo's HFOGameState computes it):
//   r_t = dprox_ball_t + 1[first kickable] + 3 (-d(ball, goal)_t + d(ball, goal)_{t-1})
//         + 5 1[GOAL scored while the agent holds the ball]
// where, in feature units (a proximity feature is 1 - 2 d / D_max, so 1 - proximity = 2 d / D_max):
//   dprox_ball_t   = ball proximity_t - ball proximity_{t-1} (feature 53), counted while nobody
//                    or the agent holds the ball (HFO's playerOnBall)
//   first kickable = the kickable feature (12) rose by >= 1 (from -1 to 1), once per trial
//   d(ball, goal)  = the ball's distance to the goal centre by the law of cosines from the agent's
//                    distances to each (1 - proximity, features 53 and 15) and the angle between
//                    their body-relative directions (features 51-52 and 13-14); its decrease counts
//                    (x 3) while the agent holds the ball
// On the step that ends a trial the three deltas are 0 (HFOGameState zeroes them), so that step
// earns only the goal bonus. dqn-hfo's 1v0 agent played a first DASH(0, 0) to read the initial
// features; here BeginTrial takes the features Reset observed.
//
// Sparse: 1 on the step that ends a trial with GOAL, else 0.
#pragma once

#include <cstdint>
#include <string_view>

#include "common/core/status.h"
#include "common/soccer/types.h"
#include "common/world/action.h"

namespace mimic::improve {

enum class RewardKind : uint8_t { kShaped, kSparse };
// "shaped", "sparse"; and back (InvalidArgument naming both).
std::string_view RewardKindName(RewardKind kind);
Result<RewardKind> ParseRewardKind(std::string_view name);

// HFO's playerOnBall after the step: the last player within kickable distance of the ball.
enum class BallHolder : uint8_t { kNobody, kSelf, kOther };
// From the trial referee's holder side (env::TrialReferee::holder_side()): the agent plays left.
inline BallHolder HolderOf(soccer::Side side) {
  if (side == soccer::Side::kLeft) return BallHolder::kSelf;
  if (side == soccer::Side::kRight) return BallHolder::kOther;
  return BallHolder::kNobody;
}

// One step's reward and its terms (the terms as they enter the sum, weights applied).
struct RewardTerms {
  double move_to_ball = 0.0;  // dprox_ball (+ 1 for the first kickable)
  double kick_to_goal = 0.0;  // 3 x decrease of d(ball, goal)
  double goal = 0.0;          // 5 (shaped) or 1 (sparse)
  double total = 0.0;
};

// The ball's distance to the goal centre in feature units, from one state's features.
double BallGoalDistance(const float* features);

class Reward {
 public:
  explicit Reward(RewardKind kind) : kind_(kind) {}
  RewardKind kind() const { return kind_; }

  // A new trial whose first observation has these features (the mimic network's input).
  void BeginTrial(const float* features);
  // The reward of the step that led to `features` and ended with `status` (kInGame while the
  // trial goes on); `holder` is who holds the ball after it.
  RewardTerms Step(const float* features, world::TrialStatus status, BallHolder holder);

 private:
  RewardKind kind_;
  double old_ball_proximity_ = 0.0;
  double old_kickable_ = 0.0;
  double old_ball_goal_ = 0.0;
  bool got_kickable_reward_ = false;
};

}  // namespace mimic::improve
