// The learner's training side: a common/net Trainer on the in-memory Dataset the ingest fills.
// It waits for --min-samples tuples, then trains minibatch after minibatch (epochs as the Trainer
// defines them, a fixed number or forever), writes one train.jsonl line per epoch, publishes a
// WeightSnapshot every --snapshot-every minibatches and at each epoch's end (PUB topic
// "snapshot", and snapshots/latest.pb; the last one of a fixed-epoch run is marked final and also
// written to snapshots/final.pb), and checkpoints every --checkpoint-every seconds and at each
// epoch's end (checkpoint.pb, atomic).
//
// DAgger (--dagger-rounds, dagger_schedule.h): each round's epochs wait until the dataset holds
// the round's tuples (event=round_wait), and one snapshot goes out per round, after its last
// epoch (event=round_done), carrying the round it collects; --snapshot-every is not used.
//
// Late subscribers: the publisher is an XPUB, and every new subscription is greeted with the
// latest snapshot at once (a last-value cache), so an evaluator that starts or restarts mid-run
// does not wait for the next one. With exit_when_done the run ends only once the final snapshot
// went out while someone was subscribed, or --final-wait seconds after it was published.
//
// Thread safety: Run is called by one thread, which owns the trainer and the publisher; Checkpoint
// is called only when Run is not running. snapshot_version() and done() from any thread.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "common/core/status.h"
#include "common/net/dataset.h"
#include "common/net/trainer.h"
#include "common/net/weight_average.h"
#include "common/transport/zmq_socket.h"
#include "learner/ingest.h"
#include "learner/options.h"
#include "learner/state_folder.h"
#include "proto/mimic.pb.h"

namespace mimic::learner {

class Training {
 public:
  // commit_point: what the dataset log holds durably, recorded in every checkpoint.
  // REQUIRES dataset and folder outlive the object.
  static Result<std::unique_ptr<Training>> Create(const LearnerOptions& options,
                                                  const StateFolder* folder,
                                                  const net::Dataset* dataset,
                                                  transport::Socket publisher,
                                                  std::function<CommitPoint()> commit_point);

  // Resumes from a checkpoint (weights, optimizer, epoch position, snapshot numbering) and keeps
  // the train.jsonl lines of the epochs it covers (later ones are trained again, and the last
  // kept line's metrics go into the next snapshots). Without a checkpoint the run starts fresh
  // and train.jsonl is emptied.
  Status Resume(const std::optional<proto::Checkpoint>& checkpoint);

  // Trains until stop is set or, with exit_when_done, the final snapshot is out (then done()).
  // Returns a trainer, publish or file error.
  Status Run(const std::atomic<bool>& stop);

  // Writes checkpoint.pb (StateFolder::WriteCheckpoint).
  Status Checkpoint();

  uint64_t snapshot_version() const { return snapshot_version_.load(); }
  // Progress for the metrics, from any thread: samples trained and epochs done so far.
  uint64_t samples_trained() const { return samples_trained_.load(); }
  uint64_t epochs_trained() const { return epochs_trained_.load(); }
  // DAgger: the round being collected or trained (DaggerSchedule::RoundOf); 0 otherwise.
  uint32_t dagger_round() const { return dagger_round_.load(); }
  bool done() const { return done_.load(); }
  const net::Trainer& trainer() const { return *trainer_; }

 private:
  Training(const LearnerOptions& options, const StateFolder* folder, const net::Dataset* dataset,
           std::unique_ptr<net::Trainer> trainer, transport::Socket publisher,
           std::function<CommitPoint()> commit_point);
  Status Publish(bool final);
  // Reads the publisher's (un)subscriptions and sends the latest snapshot to each new one.
  Status GreetSubscribers();
  // Folds the trainer's current weights into the average (exported: raw_ holds them already).
  void FoldAverage(bool exported);
  Status AppendEpochLine(const net::EpochReport& epoch);
  // Drops train.jsonl lines after epochs_done and takes the metrics of the last kept one.
  Status TrimTrainLog(uint32_t epochs_done);

  const LearnerOptions options_;
  const StateFolder* const folder_;
  const net::Dataset* dataset_;
  std::unique_ptr<net::Trainer> trainer_;
  transport::Socket publisher_;
  std::function<CommitPoint()> commit_point_;
  const DaggerSchedule dagger_;  // options_.Dagger(), off without --dagger-rounds

  // What the last checkpoint written holds, so that an unchanged state is not written again.
  struct WrittenCheckpoint {
    uint64_t steps, snapshot_version, records, bytes;
    std::map<uint64_t, uint64_t> cursors;
    bool operator==(const WrittenCheckpoint&) const = default;
  };
  std::optional<WrittenCheckpoint> last_checkpoint_;
  std::optional<net::EpochReport> last_epoch_;  // metrics carried by every snapshot
  net::WeightAverage average_;                   // what snapshots publish (decay 0: the raw weights)
  proto::WeightSnapshot raw_;                    // scratch: the trainer's current weights
  bool final_published_ = false;
  std::string last_published_;  // the latest snapshot as sent, for late subscribers
  bool subscribed_ = false;     // someone is subscribed (as far as XPUB tells)
  bool greet_pending_ = false;  // a subscription arrived that the latest snapshot has not answered
  std::optional<std::chrono::steady_clock::time_point> last_greet_;
  bool final_seen_ = false;  // the final snapshot went out while someone was subscribed
  std::atomic<uint64_t> snapshot_version_{0};
  std::atomic<uint64_t> samples_trained_{0};
  std::atomic<uint64_t> epochs_trained_{0};
  std::atomic<uint32_t> dagger_round_{0};
  std::atomic<bool> done_{false};
  std::string scratch_;
};

}  // namespace mimic::learner
