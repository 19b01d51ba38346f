// RcssEnvironment: HFO trials against any rcssserver-compatible server in synch mode. One process
// holds the trainer connection, the offense player and, for the keeper task, the keeper. The
// trial rules are the same TrialReferee the embedded environment uses, driven through the
// trainer port as SPEC.md 10.9 describes: placements by (move ...) with the current body angle
// and zero velocity, (recover), one dead cycle, statuses from see_global.
//
// The server must run with server::synch_mode=true, server::coach=true (no referees: the trial
// rules end trials), server::fullstate_l=true and, for the keeper task, server::fullstate_r=true;
// Create() checks the announced parameters and says which one is wrong.
//
// Without fullstate (RcssOptions::fullstate false) the players ask for see messages instead
// (rcss_client.h) and each builds its WorldState with a WorldModel (world_model.h), turning its
// neck to the ball beside the policy's command; the server's fullstate settings do not matter.
// The trial rules then judge from the trainer's see_global (its true, unquantised view, as
// HFO's trainer judges), and the play mode is the one the players heard.
#pragma once

#include <memory>
#include <string>

#include "common/env/command_layer.h"
#include "common/env/environment.h"
#include "common/env/observe.h"
#include "common/env/rcss_client.h"
#include "common/env/task.h"
#include "common/env/trial_referee.h"
#include "common/env/world_model.h"
#include "common/world/policy.h"

namespace mimic::env {

struct RcssOptions {
  Task task = Task::kEmptyGoal;
  std::string host = "127.0.0.1";
  int port = 6000;        // players
  int coach_port = 6001;  // trainer
  TrialConfig trial;
  int timeout_ms = 5000;  // per cycle; a silent server ends with kServerDown
  std::string offense_team = "base_left";
  std::string defense_team = "base_right";
  bool fullstate = true;  // false: see and sense_body through a WorldModel (above)
};

// Parses "host:port" (the trainer port is port + 1, as rcssserver's defaults).
Status ParseServerAddress(std::string_view text, RcssOptions* options);

class RcssEnvironment final : public Environment {
 public:
  // `keeper` is required for Task::kKeeper; not owned, must outlive this. The trainer connects
  // first; with `trainer_taken`, *trainer_taken says whether another trainer (an HFO launcher's)
  // held the trainer port, in which case nothing else was connected.
  static Result<std::unique_ptr<RcssEnvironment>> Create(const RcssOptions& options,
                                                         world::Policy* keeper,
                                                         bool* trainer_taken = nullptr);
  // Says (bye) on every connection, so the server is free for the next run.
  ~RcssEnvironment() override;

  Status Reset() override;
  const world::WorldState& State() const override { return state_; }
  void Act(const world::Action& action) override { action_ = action; }
  world::TrialStatus Step() override;
  int trial_steps() const override { return trial_steps_; }
  const Status& last_error() const override { return error_; }
  const world::WorldState* KeeperState() const override { return keeper_ ? &keeper_state_ : nullptr; }

 private:
  RcssEnvironment(const RcssOptions& options, world::Policy* keeper);
  Status Connect(bool* trainer_taken);
  // Sends every client's commands and (done), then reads the next cycle up to each (think).
  Status Cycle(const std::string& offense_cmd, const std::string& keeper_cmd);
  Status Observe();
  world::TrialStatus Fail(Status st);
  // What the trial rules judge: the offense player's fullstate, or without it the trainer's
  // see_global.
  RefereeView Truth();

  RcssOptions options_;
  world::Policy* keeper_;
  std::optional<RcssPlayer> offense_;
  std::optional<RcssPlayer> goalie_;
  std::optional<RcssTrainer> trainer_;
  std::optional<WorldModel> offense_model_;  // without fullstate
  std::optional<WorldModel> keeper_model_;
  soccer::ServerParams params_;  // as the server announced them
  TrialReferee referee_;
  world::WorldState state_;
  world::WorldState keeper_state_;
  world::Action action_;
  std::vector<RefereePlayer> referee_players_;
  int trial_steps_ = 0;
  int64_t resyncs_ = 0;  // cycles the server started without waiting for us (see Cycle)
  bool in_trial_ = false;
  bool playing_ = false;
  Status error_;
};

}  // namespace mimic::env
