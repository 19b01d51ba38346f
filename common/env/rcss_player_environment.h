// RcssPlayerEnvironment: one player of an HFO game that a separate trainer runs (mimic-hfo's
// trainer, as bin/HFO's): it connects as a player only, and learns the game's setup, each
// trial's start and the end of the run from what the trainer says (hfo_messages.h).
//
// The trainer says how a trial ended in the cycle it sees the end, and mimic-server delivers a
// trainer's say with the next cycle's messages, one cycle late.
// To end a trial in the cycle it ends, as the embedded and the all-in-one server environments do
// (and as HFO's in-server referee does), the player runs the same TrialReferee on its own
// fullstate, with the frames-per-trial and untouched-time the trainer announced: the trainer and
// the player see the same numbers (fullstate and see_global print them alike), so they agree.
// The player then plays the trial's dead cycle without a command, as RcssEnvironment does, and
// hears the trainer's status (checked against its own; a disagreement is counted and logged) and
// the next trial's start. Should the trainer end a trial the player's referee did not, the
// player takes the trainer's word one cycle late (counted as late_statuses()).
//
// Without fullstate (RcssPlayerOptions::fullstate false) the player builds its WorldState from
// see and sense_body with a WorldModel (world_model.h) and has no true state to judge a trial
// by, so the trainer's word decides, as for HFO's agents: a trial ends in the cycle the player
// hears the trainer's status with the next trial's start, one cycle after it ended (the player
// acts once more in a trial that is over; late_statuses() counts these, as expected here).
//
// The offense (base_left) or, with `goalie`, the defense's keeper (base_right). The server must
// run in synch mode, with the player's side in fullstate unless fullstate is off.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/env/environment.h"
#include "common/env/hfo_messages.h"
#include "common/env/rcss_client.h"
#include "common/env/trial_referee.h"
#include "common/env/world_model.h"

namespace mimic::env {

struct RcssPlayerOptions {
  std::string host = "127.0.0.1";
  int port = 6000;
  bool goalie = false;             // the keeper (defense) instead of the offense player
  std::string team;                // empty: base_left, or base_right for the goalie
  int timeout_ms = 5000;           // per cycle; a silent server ends with kServerDown
  int trainer_timeout_ms = 30000;  // for the trainer's setup and each trial's start; <= 0: forever
  bool fullstate = true;           // false: see and sense_body through a WorldModel (above)
};

class RcssPlayerEnvironment final : public Environment {
 public:
  // Connects and waits for the trainer's HFO_SETUP (every player on the field).
  static Result<std::unique_ptr<RcssPlayerEnvironment>> Create(const RcssPlayerOptions& options);
  // Says (bye).
  ~RcssPlayerEnvironment() override;

  // Plays the dead cycle after a trial and waits for the trainer's next trial. kUnavailable once
  // the trainer said HFO_FINISHED (finished() is then true) or went silent.
  Status Reset() override;
  const world::WorldState& State() const override { return state_; }
  void Act(const world::Action& action) override { action_ = action; }
  world::TrialStatus Step() override;
  int trial_steps() const override { return trial_steps_; }
  const Status& last_error() const override { return error_; }
  const world::WorldState* KeeperState() const override { return nullptr; }

  const HfoSetup& setup() const { return setup_; }
  // The trainer's id of the trial in play (its seeding: common/env/task.h).
  uint64_t trial_id() const { return trial_id_; }
  bool finished() const { return finished_; }
  const soccer::ServerParams& server_params() const { return params_; }
  // Trials the trainer ended before this player's referee did; announced statuses that differed
  // from the player's own.
  int64_t late_statuses() const { return late_statuses_; }
  int64_t disagreements() const { return disagreements_; }

 private:
  explicit RcssPlayerEnvironment(const RcssPlayerOptions& options);
  Status Connect();
  // Answers the cycle in hand with `command` and reads the next one.
  Status Cycle(const std::string& command);
  // Takes in what the trainer said this cycle.
  void Listen();
  Status Observe();
  void BeginTrial();
  world::TrialStatus Fail(Status st);

  RcssPlayerOptions options_;
  std::optional<RcssPlayer> player_;
  soccer::ServerParams params_;
  std::optional<TrialReferee> referee_;
  std::optional<WorldModel> model_;  // without fullstate
  HfoSetup setup_;
  bool have_setup_ = false;
  std::optional<TrialStart> pending_start_;      // heard, not begun
  std::optional<world::TrialStatus> heard_end_;  // the trainer's word on the last trial
  std::optional<world::TrialStatus> own_end_;    // ours, awaiting the trainer's
  bool finished_ = false;
  bool dead_cycle_due_ = false;
  world::WorldState state_;
  world::Action action_;
  std::vector<RefereePlayer> referee_players_;
  uint64_t trial_id_ = 0;
  int trial_steps_ = 0;
  bool in_trial_ = false;
  int64_t late_statuses_ = 0;
  int64_t disagreements_ = 0;
  int64_t resyncs_ = 0;
  Status error_;
};

}  // namespace mimic::env
