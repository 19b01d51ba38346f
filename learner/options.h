// What a mimic-learner is told: where its state lives, where it listens, what it trains and how
// often it publishes and checkpoints. One field per flag of docs/SERVICE.md (section mimic-learner),
// with the same defaults, plus a few knobs that only tests and benchmarks turn.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/clock.h"
#include "common/core/status.h"
#include "common/env/task.h"
#include "common/features/feature_extractor.h"
#include "common/metrics/metrics.h"
#include "common/net/spec.h"
#include "common/net/trainer.h"
#include "common/storage/file_system.h"
#include "learner/dagger_schedule.h"
#include "learner/improve_options.h"
#include "proto/mimic.pb.h"

namespace mimic::learner {

struct LearnerOptions {
  // State folder: dataset.log, checkpoint.pb, train.jsonl, reports.jsonl, snapshots/.
  std::string dir;
  // ROUTER for actors, PUB for snapshots, PULL for EvalReports (empty: no reports). Endpoints
  // as ResolveEndpoint accepts them; port "*" picks a free one (Learner reports the real one).
  std::string ingest_endpoint = "tcp://127.0.0.1:5555";
  std::string publish_endpoint = "tcp://127.0.0.1:5556";
  std::string reports_endpoint = "tcp://127.0.0.1:5557";
  // CURVE on all three sockets when the learner's secret key (Z85) is set; empty: plain TCP, as
  // without flags. Only the listed client public keys (Z85) complete the handshake: actors on
  // ingest, evaluators on publish and reports. A list may be empty (that socket admits nobody).
  std::string curve_secret_key;
  std::vector<std::string> curve_actor_keys;
  std::vector<std::string> curve_evaluator_keys;

  // What is learned: the task and profile fix the input size (58 or 66 for the paper profile).
  env::Task task = env::Task::kEmptyGoal;
  features::FeatureProfile profile = features::FeatureProfile::kPaper;
  net::NetworkKind network = net::NetworkKind::kUnified;
  std::vector<int> hidden = {1000, 512, 200, 64};

  // Training, as common/net TrainerOptions.
  int epochs = 30;  // 0: train on forever
  int batch = 32;
  int threads = 2;
  double holdout = 0.1;
  // The paper's protocol (deploy/reproduce.sh): minibatches in file order, the file's last
  // --holdout held out (common/net/trainer.h).
  net::EpochOrder epoch_order = net::EpochOrder::kShuffled;
  net::HoldoutSplit holdout_split = net::HoldoutSplit::kBlocks;
  uint64_t seed = 1;
  // Learning-rate steps in epochs (TrainerOptions::lr_step_epochs, lr_gamma); 0: the paper's
  // fixed rate, under which the weights drift for as long as training lasts (docs/RESULTS.md,
  // "The late-epoch collapse").
  int lr_step_epochs = 5;
  double lr_gamma = 0.1;
  // The dual loss's parameter term (net::LossOptions): a weight per slot on its squared error
  // (dash power, dash direction, turn, tackle, kick power, kick direction) and whether
  // directions are measured on the circle. All ones and raw are the paper's.
  std::array<float, net::kNumParams> param_loss_weights = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
  bool circular_directions = true;
  // The kick direction as one of this many bins plus a residual (net::OutputLayout); 0
  // regresses it, as the paper.
  int kick_direction_bins = 0;
  // The kick power as one of this many bins of [0, 100] plus a residual; 0 regresses it.
  int kick_power_bins = 0;
  // The frame the kick direction is learned in (net::KickDirectionFrame); body is the paper's.
  net::KickDirectionFrame kick_direction_frame = net::KickDirectionFrame::kBody;
  uint64_t min_samples = 10000;   // training starts when the dataset holds this many tuples
  int64_t snapshot_every = 2000;  // minibatches between snapshots (and one at each epoch's end)
  // Snapshots carry a moving average of the weights (common/net/weight_average.h) with this
  // per-step decay, folded in every average_every minibatches; 0 publishes the raw weights, as
  // the paper did.
  double average_decay = 0.9999;
  int64_t average_every = 200;
  double checkpoint_every_s = 30;
  bool exit_when_done = false;    // with epochs > 0: stop after the final snapshot
  // Stop conditions (ApplyStopConditions): collect this many tuples, then refuse further batches
  // as collection_done, train --epochs on them and exit; or exit after this many epochs while
  // taking tuples all along. 0: none (the learner serves until it is signalled).
  uint64_t stop_after_tuples = 0;
  int stop_after_epochs = 0;
  // With exit_when_done: how long to wait, after the final snapshot is out, for a subscriber to
  // get it (learner/training.h).
  double final_wait_s = 30;
  // DAgger (learner/dagger_schedule.h): rounds after behaviour cloning (0: off), new tuples per
  // round, epochs per round (--epochs is then behaviour cloning's). Each round restarts the
  // learning-rate steps.
  int dagger_rounds = 0;
  uint64_t round_tuples = 20000;
  int round_epochs = 3;
  // Improvement mode (--improve; learner/improvement.h): PA-DDPG from a mimic instead of
  // imitation. The network comes from improve.from, not from --hidden and --network.
  ImproveOptions improve;

  // Ingest.
  // Tuples the in-memory dataset can hold (at most 2^32 - 1); 0: as many as memory_budget holds
  // (learner/capacity.h). Batches beyond it are refused as dataset_full.
  size_t capacity = 0;
  // Bytes the dataset may take when capacity is 0; 0: half of the machine's memory (MemTotal).
  uint64_t memory_budget = 0;
  // Sessions (learner/sessions.h): a session lapses after this long without a message from its
  // connection (5 of the actors' 2 s heartbeats); at most max_sessions are open at once.
  double session_timeout_s = 10;
  size_t max_sessions = 10000;
  // A batch's sequence is admitted up to this far above its session's cursor (16 times the
  // actors' default --queue of 64; a Hello with a larger queue is refused).
  uint64_t sequence_window = 1024;
  size_t max_message_bytes = 64u << 20;  // larger ActorToLearner messages are refused
  int max_group_batches = 256;           // batches staged before one group commit at most
  double stats_every_s = 5;              // seconds between event=ingest lines
  bool fsync = true;                     // only tests and benchmarks turn this off
  // Refuse to start on a dataset log damaged anywhere but a torn last commit (the file is left
  // exactly as found, for a person to look at) instead of recovering every intact record.
  bool paranoid = false;
  // The file system under every file of the state folder (null: POSIX). Tests inject faults here.
  storage::FileSystem* file_system = nullptr;
  // The clock sessions lapse by (null: Clock::Steady()). Tests move a ManualClock.
  Clock* clock = nullptr;
  // --metrics: the board the learner copies its counters to (null: no metrics).
  std::shared_ptr<metrics::Board> metrics;

  // The feature layout the inputs follow (teammates and opponents follow from the task).
  features::FeatureSpec Features() const;
  DaggerSchedule Dagger() const;
  // The network the trainer builds, carrying the profile and player counts to snapshots.
  net::NetworkSpec Network() const;
  proto::FeatureProfile ProtoProfile() const;
  // kInvalidArgument naming the first bad field.
  Status Validate() const;
  // Turns the stop conditions into the options that carry them out, before Validate:
  // stop_after_epochs N trains N epochs and exits (epochs = N, exit_when_done); stop_after_tuples
  // N starts training at N tuples unless min_samples was given, and exits after --epochs. Given:
  // whether --epochs and --min-samples were set by a flag or config key. kInvalidArgument for a
  // combination that cannot stop as asked.
  Status ApplyStopConditions(bool epochs_given, bool min_samples_given);
  // capacity, or (when 0) what memory_budget holds, or half of MemTotal; where it came from in
  // *source ("--capacity", "--memory-budget", "MemTotal/2", "cgroup/2") when not null.
  Result<size_t> DatasetCapacity(std::string* source = nullptr) const;
};

// "shuffled" | "file", and "blocks" | "tail"; the Name functions give them back.
Result<net::EpochOrder> ParseEpochOrder(std::string_view name);
Result<net::HoldoutSplit> ParseHoldoutSplit(std::string_view name);
const char* EpochOrderName(net::EpochOrder order);
const char* HoldoutSplitName(net::HoldoutSplit split);
// "1000,512,200,64" -> {1000, 512, 200, 64}; "" -> {} (linear heads).
Result<std::vector<int>> ParseHiddenSizes(std::string_view text);
// Six comma-separated weights in [0, 1e6], "1,1,1,1,10,10".
Result<std::array<float, net::kNumParams>> ParseParamLossWeights(std::string_view text);
// "all", or a comma-separated list of parameter slots (dash_power, dash_direction,
// turn_direction, tackle_direction, kick_power, kick_direction): which the Q term's gradient
// reaches. QParamsName gives the list back.
Result<std::array<bool, net::kNumParams>> ParseQParams(std::string_view text);
std::string QParamsName(const std::array<bool, net::kNumParams>& slots);
// "circular" -> true, "raw" -> false; DirectionsName gives them back.
Result<bool> ParseDirections(std::string_view name);
const char* DirectionsName(bool circular);

}  // namespace mimic::learner
