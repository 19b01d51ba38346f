// The one place that builds a task's environment, for the actors and the evaluators alike: the
// keeper of the keeper task, and either the embedded simulator or a connection to a server
// (mimic-server or rcssserver), every trial seeded by the scheme of task.h.
//
//   embedded   each trial gets a fresh simulator and keeper seeded from its TrialSeeds, so trial
//              k plays the same whatever came before it
//   --server   one connection for every trial: placements and the keeper are seeded once, from
//              the first trial's seeds, and the server's noise is the server's
//   --server with an HFO launcher's trainer on it (mimic-hfo: the trainer port is taken)
//              the agent plays as a player only (RcssPlayerEnvironment): the launcher's trainer
//              places and ends the trials, with the launcher's seed, and decides the task
//              (its HFO_SETUP: no defender is the empty goal, one is the keeper task)
//
// The acting policy is the caller's: seeds().policy is the trial's seed for it (an actor builds
// its teacher per trial from it; an evaluation plays one policy object on all its trials).
//
// Usage:
//   auto env = TaskEnvironment::Create({.task = Task::kKeeper, .seed = 1, .stream = actor_id});
//   (*env)->Reset();                      // trial 0 (next_trial_id() is then 1)
//   ... Act / Step until a terminal status ...
//
// Thread safety: one thread at a time.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/env/environment.h"
#include "common/env/rcss_environment.h"
#include "common/env/task.h"
#include "common/world/policy.h"
#include "sim/protocol/game_log.h"

namespace mimic::env {

class EmbeddedEnvironment;
class RcssPlayerEnvironment;

struct TaskOptions {
  Task task = Task::kEmptyGoal;
  uint64_t seed = 1;
  uint64_t stream = kEvaluationStream;  // an actor's id; kEvaluationStream for evaluations
  std::string server;                   // "host:port"; empty: the embedded simulator
  bool no_noise = false;                // embedded only: all simulator noise off
  // The agents observe without fullstate: from see and sense_body through a WorldModel
  // (world_model.h), embedded through the visual sensor in-process, with --server from the
  // server's see messages (the server need not send fullstate). Off: fullstate, as HFO's
  // --fullstate.
  bool no_fullstate = false;
  // Embedded only: every trial as an rcssserver 19 game log (.rcg, version 6) in this folder,
  // named "<record_prefix>trial-<id>-<status>.rcg" (status: goal, captured, out_of_bounds,
  // out_of_time), written whole when the trial ends. Empty: off.
  std::string record_games;
  std::string record_prefix;  // e.g. a snapshot's "snapshot-000012/" (a subfolder is made)
};

// kInvalidArgument for options that do not fit: a bad server address, --no-noise with a server.
Status CheckTaskOptions(const TaskOptions& options);

class TaskEnvironment final : public Environment {
 public:
  // CheckTaskOptions' error, or the server's when it cannot be reached or is misconfigured.
  static Result<std::unique_ptr<TaskEnvironment>> Create(const TaskOptions& options,
                                                         uint64_t first_trial_id = 0);
  ~TaskEnvironment() override;

  // Starts trial next_trial_id() (then counts it).
  Status Reset() override;
  const world::WorldState& State() const override { return env_->State(); }
  void Act(const world::Action& action) override { env_->Act(action); }
  world::TrialStatus Step() override;
  int trial_steps() const override { return env_->trial_steps(); }
  const Status& last_error() const override { return env_->last_error(); }
  const world::WorldState* KeeperState() const override { return env_->KeeperState(); }

  // The trial in progress (after Reset) and its seeds.
  uint64_t trial_id() const { return trial_id_; }
  const TrialSeeds& seeds() const { return seeds_; }
  uint64_t next_trial_id() const { return next_trial_id_; }
  void set_next_trial_id(uint64_t trial_id) { next_trial_id_ = trial_id; }
  // The options, with the task the launcher's trainer decides when player_only().
  const TaskOptions& options() const { return options_; }
  // The prefix of the next trials' game logs (with record_games).
  void set_record_prefix(std::string prefix) { options_.record_prefix = std::move(prefix); }
  // The game log the last finished trial went to ("" when not recording); the first write
  // error, which stops recording (the trials go on).
  const std::string& last_recording() const { return last_recording_; }
  const Status& recording_error() const { return recording_error_; }
  // True when an HFO launcher's trainer runs the trials (see above).
  bool player_only() const { return player_ != nullptr; }
  // Embedded only (null with a server): an independent copy of the trial in progress, its
  // simulator, trial rules, keeper and their generators, not recording. Played with the same
  // actions it steps exactly as this one would; stepping it leaves this one untouched. For
  // lookahead (common/rollout/rollout.h).
  std::unique_ptr<TaskEnvironment> Fork() const;
  // Embedded only (nothing with a server): the simulator's noise from here on from `seed`; on a
  // fork, another sample of the same future.
  void ReseedNoise(uint64_t seed);
  // The embedded simulator of the trial in progress (its trial rules: who holds the ball); null
  // with a server.
  const EmbeddedEnvironment* embedded() const;

 private:
  explicit TaskEnvironment(const TaskOptions& options, uint64_t first_trial_id);
  // Embedded: a simulator and keeper for a trial of these seeds.
  void Build(const TrialSeeds& seeds);

  // With record_games: the trial's log after Reset and after each step; written at its end.
  void RecordStep(world::TrialStatus status);
  protocol::TeamNames Teams() const;

  TaskOptions options_;
  RcssOptions rcss_;                       // the parsed server address, with --server
  std::unique_ptr<world::Policy> keeper_;  // declared first: it outlives the environment
  std::unique_ptr<Environment> env_;
  RcssPlayerEnvironment* player_ = nullptr;  // env_, when player_only()
  uint64_t next_trial_id_;
  uint64_t trial_id_ = 0;
  TrialSeeds seeds_;
  std::unique_ptr<protocol::GameLog> recording_;
  std::string last_recording_;
  Status recording_error_;
};

}  // namespace mimic::env
