// HFO's agent API over mimic's environments, for the Python module (mimic_hfo.cc) and for C++
// tests: what LARG/HFO's HFOEnvironment does (connectToServer, getState, act, step, ...), on the
// embedded simulator in-process or on a mimic-server / rcssserver in synch mode. The numbers of
// HFO's enums (feature sets, actions, statuses, sides) are HFO's, so an agent written for HFO's
// `hfo` module runs on `mimic_hfo` by changing its import.
//
// connectToServer with server_addr "embedded" plays in-process; any other address connects a
// trainer, the agent and (keeper task) the keeper to that server, or, when an HFO launcher's
// trainer already holds the server's trainer port (mimic-hfo, as bin/HFO), the agent alone, as
// a player of the launcher's game (its task, seed and trials: RcssPlayerEnvironment).
// Trials follow HFO's loop: step() returns the trial's terminal status once, and the next
// getState() is already the next trial's first state (mimic plays the next trial's placement
// and dead cycle right away, as HFO's trainer does). Trial k of seed S is trial k of
// `mimic-evaluator --once --seed S` (the evaluation stream of common/env/task.h).
//
// Thread safety: one thread at a time per object.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/core/status.h"
#include "common/env/task.h"
#include "common/env/task_environment.h"
#include "common/features/feature_extractor.h"
#include "common/world/action.h"

namespace mimic::hfo {

// HFO's enums, with HFO's values (LARG/HFO src/common.hpp, hfo/hfo.py).
enum FeatureSet : int { kLowLevelFeatureSet = 0, kHighLevelFeatureSet = 1 };
enum HfoAction : int {
  kDash,
  kTurn,
  kTackle,
  kKick,
  kKickTo,
  kMoveTo,
  kDribbleTo,
  kIntercept,
  kMove,
  kShoot,
  kPass,
  kDribble,
  kCatch,
  kNoop,
  kQuit,
  kReduceAngleToGoal,
  kMarkPlayer,
  kDefendGoal,
  kGoToBall,
  kReorient,
  kNumHfoActions
};
enum HfoStatus : int { kInGame, kGoal, kCapturedByDefense, kOutOfBounds, kOutOfTime, kServerDown };
enum HfoSide : int { kRight = -1, kNeutral = 0, kLeft = 1 };

// HFO's parameter count of an action (-1 for a number that is no action).
int NumParams(int action);
// HFO's names ("Dash", "InGame", ...; "Unknown" for other numbers).
std::string ActionToString(int action);
std::string StatusToString(int status);
HfoStatus ToHfoStatus(world::TrialStatus status);

struct ConnectOptions {
  int feature_set = kLowLevelFeatureSet;
  int server_port = 6000;
  std::string server_addr = "embedded";  // "embedded", or a host of mimic-server / rcssserver
  std::string team_name = "base_left";
  bool play_goalie = false;
  env::Task task = env::Task::kEmptyGoal;  // with a launcher (mimic-hfo), the launcher's
  uint64_t seed = 1;
  bool no_noise = false;  // embedded only
};

struct OnBall {
  int side = kNeutral;
  int unum = 0;
};

class Agent {
 public:
  // The first trial starts at once: getState() is its first state. kUnimplemented for what mimic
  // does not have (high-level features, the goalie's seat), kInvalidArgument for a bad value
  // (another team name, a port), or the server's error.
  static Result<std::unique_ptr<Agent>> Connect(const ConnectOptions& options,
                                                uint64_t first_trial_id = 0,
                                                uint64_t trial_stride = 1);

  int state_size() const { return extractor_.size(); }
  // The current state's features (HFO's low-level set: mimic's paper profile).
  std::span<const float> state() const { return features_; }
  // Queues an action for step(). kInvalidArgument for a wrong parameter count or a parameter
  // that is not a number; kUnimplemented for an action mimic does not implement (named).
  Status Act(int action, std::span<const double> params);
  // Queues an action in mimic's six-slot form (world::Action): the batch environment's path.
  void ActRaw(const world::Action& action) { action_ = action; }
  // Plays one cycle; on a terminal status the next trial starts (its first state replaces the
  // terminal one). kServerDown once the server is gone or after QUIT.
  HfoStatus Step();

  int unum() const { return 1; }
  int num_teammates() const { return 0; }
  int num_opponents() const;
  // The task played (a launcher's, with one).
  env::Task task() const { return options_.task; }
  OnBall player_on_ball() const { return on_ball_; }
  // Trials finished so far, and the id of the one in play.
  uint64_t trials_done() const { return trials_done_; }
  uint64_t trial_id() const { return env_ ? env_->trial_id() : 0; }
  const Status& last_error() const { return error_; }

 private:
  Agent(const ConnectOptions& options, features::FeatureExtractor extractor);
  Status StartTrial();
  void Observe();

  ConnectOptions options_;
  features::FeatureExtractor extractor_;
  std::unique_ptr<env::TaskEnvironment> env_;
  std::vector<float> features_;
  world::Action action_;
  uint64_t next_trial_id_ = 0;
  uint64_t trial_stride_ = 1;
  uint64_t trials_done_ = 0;
  OnBall on_ball_;
  bool down_ = false;
  Status error_;
};

}  // namespace mimic::hfo
