// HFO's trial rules (SPEC.md section 10): where each trial starts, and how it ends:
// GOAL, OUT_OF_BOUNDS, CAPTURED_BY_DEFENSE, OUT_OF_TIME, tested in HFO's order with its
// definitions. One component, used in-process by the embedded environment and through the
// trainer port against a server: it only reads a global view of the game and returns
// placements; the caller applies them (World calls or trainer moves).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/core/geometry.h"
#include "common/core/rng.h"
#include "common/world/action.h"
#include "common/world/world_state.h"

namespace mimic::env {

struct TrialConfig {
  int max_trial_time = 1000;    // frames-per-trial; negative = unlimited
  int max_untouched_time = 100;  // untouched-time; negative = unlimited
  int offense_on_ball = 0;       // k >= 1: the k-th offense player starts on the ball
  // Ball placement ranges, fractions of the half length (x) and half width (y).
  double min_ball_x = 0.0, max_ball_x = 0.2;
  double min_ball_y = -0.8, max_ball_y = 0.8;
  uint64_t seed = 0;             // placements only
};

// One player as the referee sees it (global frame).
struct RefereePlayer {
  soccer::Side side;
  int unum;
  bool goalie;
  Vec2 pos;
};

// Puts players in the order RefereeView requires.
void SortForReferee(std::vector<RefereePlayer>* players);

// REQUIRES: players ordered left team first, then right, each by unum (HFORef's scan order).
struct RefereeView {
  int64_t time;
  bool play_on;
  Vec2 ball;
  const RefereePlayer* players;
  int num_players;
};

struct Placement {
  Vec2 ball;
  struct Player {
    soccer::Side side;
    int unum;
    Vec2 pos;
  };
  std::vector<Player> players;
};

class TrialReferee {
 public:
  explicit TrialReferee(const TrialConfig& config);

  // Where the next trial starts, for the given offense (in roster order) and defense players.
  // Draws from the referee's own seeded generator; body angles are kept by the caller.
  Placement NextPlacement(const std::vector<int>& offense_unums,
                          const std::vector<std::pair<int, bool>>& defense_unums_goalie);

  // Starts counting a trial whose first observed cycle is `time` with the ball at `ball`.
  void BeginTrial(int64_t time, Vec2 ball);

  // Analyses one cycle (after the step). Returns kInGame while the trial goes on, else how it
  // ended; a terminal status is returned once, after which BeginTrial must be called.
  world::TrialStatus Analyse(const RefereeView& view);

  int64_t trial_start() const { return trial_start_; }
  // The side and unum of the last player within kickable distance (HFO's playerOnBall).
  soccer::Side holder_side() const { return holder_side_; }
  int holder_unum() const { return holder_unum_; }
  int episode() const { return episode_; }

  static constexpr double kKickableArea = 1.085;
  static constexpr double kGoalLine = 52.585;   // 52.5 + ball_size
  static constexpr double kGoalMouth = 7.07;    // goal_width / 2 + post radius
  static constexpr int kTurnoverTime = 2;

 private:
  TrialConfig config_;
  Rng rng_;
  int64_t trial_start_ = 0;
  Vec2 prev_ball_;
  int untouched_ = 0;
  int take_time_ = 0;
  soccer::Side holder_side_ = soccer::Side::kNeutral;
  int holder_unum_ = -1;
  int episode_ = 0;
};

}  // namespace mimic::env
