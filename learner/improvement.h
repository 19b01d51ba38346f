// mimic-learner --improve: PA-DDPG from a mimic (common/improve) in the learner's training thread,
// in place of imitation's Training (docs/IMPROVEMENT.md "The daemons' improvement mode").
//
//   ingest (unchanged: validated, stored in the dataset log, acknowledged)
//     -> Offer(batch), from the ingest's feeder thread, once the batch is durable
//     -> Run's thread: TrialPairer (next states, Monte Carlo returns) -> improve::Replay
//     -> critic pretraining on Monte Carlo returns once --pretrain-trials trials are in
//     -> PA-DDPG updates while the replay's samples-per-insert stays within the limit; batches
//        rejection-sampled to transitions at most --max-lag versions behind
//     -> a WeightSnapshot of the actor every --publish-every updates (XPUB, snapshots/latest.pb)
//
// The rate limit works both ways, counted from the end of the critic's pretraining (its own
// samples left out). Training samples only while sampled + batch <= samples_per_insert x
// inserted (Reverb's SampleToInsertRatio). Actors are told to wait: every snapshot after the
// pretraining carries improve_tuples_per_version = publish_every x batch / samples_per_insert
// (or --tuples-per-version), and an improvement actor plays at most that many tuples with one
// version before it waits for the next (actor.h), so one actor keeps the ratio near the limit and
// the learner never waits long (the version's updates need exactly those inserts). With K actors
// the ratio is limit / K. The cap holds from version 1 on; when the learner cannot update and
// nothing arrived for half a second (the actors wait on their cap, e.g. before the pretraining's
// trials are in), it publishes the same weights as a new version (republished=), so they play
// on. Draws refused by --max-lag count
// as sampled; a batch with no draw within the bound is skipped (lag_starved). Blocking the
// ingest instead would stall its heartbeats and Hellos (a first version of this did: sessions
// lapsed).
//
// Version 1 of a fresh run is the start mimic, published before any update. A restart goes on
// from snapshots/latest.pb (the policy it last published, when of --improve-from's
// architecture; event=improve_resume) and numbers its snapshots above that version and every
// acting_version in the dataset log. Lockstep
// (--improve-lockstep K): per batch received, exactly K updates (no rate limit) and one
// snapshot, so one actor with --improve-lockstep makes a run bit-identical under a seed.
//
// Checkpoint: after every snapshot and at a clean stop, the learning state (PA-DDPG's networks,
// targets, Adams and counts, the sample Rng, the update count, the rate limit's counters, the
// snapshot version, whether it pretrained) goes to the folder's improve_checkpoint.pb
// (learner/improve_checkpoint.h). A restart refills the replay from the dataset log and goes on
// from it (event=improve_resume_checkpoint; no second pretraining, the update count goes on); a
// damaged or mismatched one refuses the start, naming the file (move it aside to start afresh).
//
// Thread safety: Create, Refill and Attach before Run, from one thread; Offer from any thread;
// Run on one thread; the accessors from any.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/core/status.h"
#include "common/improve/pa_ddpg.h"
#include "common/improve/replay.h"
#include "common/transport/zmq_socket.h"
#include "learner/options.h"
#include "learner/state_folder.h"
#include "learner/trial_pairer.h"
#include "proto/mimic.pb.h"

namespace mimic::learner {

class Improvement {
 public:
  // Reads options.improve.from (a WeightSnapshot file, or a checkpoint.pb's weights when the
  // name ends in checkpoint.pb), checks it takes this learner's features, takes the folder's
  // snapshots/latest.pb instead when it is there with the same architecture (a restart), builds
  // the critic and the replay. kInvalidArgument / kNotFound / kCorruption naming the file.
  static Result<std::unique_ptr<Improvement>> Create(const LearnerOptions& options,
                                                     const StateFolder* folder);

  // A record of the dataset log at open (before Run): into the replay as Offer would.
  void Refill(const proto::Transition& t);
  // The publisher (bound XPUB) and the log line of what Refill put in.
  void Attach(transport::Socket publisher);

  // A stored batch (called by ingest once it is durable). Copied; Run takes it in order.
  void Offer(const proto::TransitionBatch& batch);

  // Trains until stop, or (options.improve.updates > 0 with exit_when_done) until the final
  // snapshot is out (then done(); Learner::Run then waits for the actors' sessions to end, so
  // their last batches are stored and acknowledged). Returns a publish or file error.
  Status Run(const std::atomic<bool>& stop);

  uint64_t snapshot_version() const { return snapshot_version_.load(); }
  uint64_t updates() const { return updates_.load(); }
  bool done() const { return done_.load(); }
  size_t replay_size() const { return replay_size_.load(); }

 private:
  Improvement(const LearnerOptions& options, const StateFolder* folder, improve::PaDdpg ddpg);
  void Take(const proto::TransitionBatch& batch);
  // A PA-DDPG update on a lag-bounded batch; false when no transition was within the lag.
  bool Update();
  void Pretrain();
  // Publishes, then checkpoints.
  Status Publish(bool final);
  // improve_checkpoint.pb (learner/improve_checkpoint.h) of the learning state now.
  Status Checkpoint();
  Status GreetSubscribers();
  void LogStats(double seconds);

  const LearnerOptions options_;
  const ImproveOptions o_;
  const StateFolder* const folder_;
  improve::PaDdpg ddpg_;
  improve::Replay replay_;
  TrialPairer pairer_;
  Rng sample_rng_;
  improve::ReplayBatch drawn_, batch_;
  std::optional<transport::Socket> publisher_;

  // Whether the rate limit lets `n` more samples be drawn.
  bool CanSample(int n) const;
  // The tuples an actor may play per version (0: no cap): see above.
  uint64_t TuplesPerVersion() const;

  std::mutex mu_;  // guards offered_
  std::vector<proto::TransitionBatch> offered_;
  // The rate limit's counts.
  std::atomic<bool> rate_on_{false};        // after the pretraining
  std::atomic<uint64_t> rate_base_{0};      // replay inserts at the pretraining's end
  std::atomic<uint64_t> rate_inserted_{0};  // replay inserts since
  std::atomic<uint64_t> rate_sampled_{0};   // draws since (lag-refused ones included)
  std::vector<proto::TransitionBatch> taking_;

  bool pretrained_ = false;
  improve::UpdateStats stats_;
  // Since the last stats line.
  uint64_t interval_updates_ = 0;
  double lag_sum_ = 0.0;
  uint64_t lag_max_ = 0;
  double update_seconds_ = 0.0;
  // The critic-chosen kick bins' counts since the last stats line (bin_q_weight > 0).
  improve::BinQCounts bin_q_;
  improve::QPushMeans q_push_;  // where the critic pushed the actor
  int64_t sil_kept_ = 0;        // self-imitation's samples, and the sum of their advantages
  double sil_advantage_ = 0.0;
  improve::ReplayBatch fresh_;  // the replay's latest transitions, for the value check
  uint64_t lag_rejected_ = 0, lag_starved_ = 0;
  uint64_t batches_ = 0;
  uint64_t republished_ = 0;  // starved republishes
  uint64_t refill_refused_ = 0;  // dataset log records whose played step fails CheckPlayed
  std::chrono::steady_clock::time_point last_insert_{}, last_publish_{};

  std::string last_published_, scratch_;
  bool greet_pending_ = false;
  std::optional<std::chrono::steady_clock::time_point> last_greet_;
  bool final_published_ = false;
  bool subscribed_ = false;  // someone is subscribed (as far as XPUB tells)
  bool final_seen_ = false;  // the final snapshot went out while someone was subscribed

  uint64_t resumed_version_ = 0;  // snapshots/latest.pb's version at a restart (0: none)
  std::atomic<uint64_t> snapshot_version_{0};
  std::atomic<uint64_t> updates_{0};
  std::atomic<bool> done_{false};
  std::atomic<size_t> replay_size_{0};
};

}  // namespace mimic::learner
