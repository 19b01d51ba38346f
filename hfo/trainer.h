// The HFO trainer of mimic-hfo (as bin/HFO's Trainer with HFO's in-server referee): a separate
// process on the server's trainer port that waits for the players, says HFO's setup, and runs
// HFO's trials with the TrialReferee every mimic environment uses: each trial placed by trainer
// moves (ball at rest, players at rest facing +x), (recover), one dead cycle, then ended by the
// referee on see_global; its status said to the players in HFO's words (common/env/
// hfo_messages.h), and after --trials (or --frames) HFO_FINISHED.
//
// Trial k of seed S is placed as trial k of the embedded back end and of mimic-evaluator --once
// --seed S (the evaluation stream of common/env/task.h): a fresh referee per trial, seeded from
// (S, stream, k); players face +x at every start, as in a fresh simulator.
//
// Thread safety: none; one Trainer per thread.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/core/status.h"
#include "common/env/rcss_client.h"
#include "common/env/trial_referee.h"

namespace mimic::launch {

struct TrainerOptions {
  std::string host = "127.0.0.1";
  int port = 6000;         // the players'; the trainer's is port + 1
  int defense_npcs = 0;    // 0: the empty goal (1v0); 1: the keeper (1v1)
  int64_t trials = -1;     // negative: unlimited
  int64_t frames = -1;     // frames of play in all; negative: unlimited
  env::TrialConfig trial;  // frames-per-trial, untouched-time, offense-on-ball, ball ranges
  uint64_t seed = 1;
  double wait_timeout_s = 0;  // for the players to connect; 0: forever, as HFO
  int timeout_ms = 5000;      // per cycle
  std::string offense_team = "base_left";
  std::string defense_team = "base_right";
};

struct TrialCounts {
  int64_t trials = 0, goals = 0, captured = 0, out_of_bounds = 0, out_of_time = 0;
  int64_t frames = 0, goal_frames = 0;
};

class Trainer {
 public:
  static Result<std::unique_ptr<Trainer>> Connect(const TrainerOptions& options);
  ~Trainer();

  // Waits for the players, then plays trials until --trials or --frames, a player leaves, the
  // server goes or stop() says so; then says HFO_FINISHED and leaves the trainer port.
  // `progress` gets HFO's lines (bin/Trainer.py's), e.g. "EndOfTrial: 3 / 4 1234 GOAL-1".
  Status Run(const std::function<bool()>& stop, std::FILE* progress);

  const TrialCounts& counts() const { return counts_; }
  // Why Run ended: "trials", "frames", "player_left", "stopped".
  const std::string& end_reason() const { return end_reason_; }
  // HFO's closing statistics (printStats).
  void PrintStats(std::FILE* out) const;

 private:
  explicit Trainer(const TrainerOptions& options);
  Status Cycle();
  bool PlayersPresent() const;
  Status Finish(const std::string& reason);
  Status PlaceTrial(uint64_t trial_id, std::optional<std::string> said_end);

  TrainerOptions options_;
  std::optional<env::RcssTrainer> trainer_;
  std::optional<env::TrialReferee> referee_;
  TrialCounts counts_;
  std::string end_reason_;
  int64_t trial_start_ = 0;
  int64_t first_frame_ = -1;
};

}  // namespace mimic::launch
