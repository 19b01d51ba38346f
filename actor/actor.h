// mimic-actor's loop: plays trials with a teacher (Collector), batches the transitions (Batcher),
// delivers the batches to the learner (Delivery) and/or records them (StreamRecorder).
//
// Numbering: with a learner, the Ack of the Hello says where to go on (sequence + 1, and
// next_trial_id); record-only, the record file does. Without an actor id (collect.actor_id 0) the
// learner assigns one in that Ack, and the actor plays and delivers as that id: its batches and
// its trials' seed stream (env/task.h), so actors started alike play different trials. A
// record-only actor has no one to assign it an id and needs one given. Play pauses while the
// delivery queue is full. With a trial limit the actor is done when trials 0 .. trials-1 of its id
// are played and every batch is answered, so a restarted actor plays only the trials that are left.
//
// Thread safety: one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "actor/batcher.h"
#include "actor/collector.h"
#include "actor/delivery.h"
#include "actor/recorded_stream.h"
#include "common/core/status.h"
#include "common/metrics/metrics.h"
#include "common/transport/snapshot_feed.h"
#include "common/transport/zmq_socket.h"

namespace mimic::actor {

// DAgger (issue 12; docs/SERVICE.md "DAgger"): the actor subscribes to the learner's snapshots and
// plays each trial with the newest round's mimic beside the teacher (collector.h MimicMix), with
// beta_i = beta_p^i in round i. Under a learner run with --dagger-rounds it starts trials only
// while the round's collection is open (Ack.round_collect_until), so each round's tuples come
// from that round's snapshot, and it is done once the final snapshot is out.
struct DaggerOptions {
  std::string snapshots;   // the learner's snapshot (XPUB) endpoint; empty: the teacher alone
  double beta_p = 0.5;     // in [0, 1]
  bool per_trial = false;  // one teacher-or-mimic draw per trial instead of per step
  policies::MimicPrecision precision = policies::FastestMimicPrecision();
};

// Improvement mode (collect.improve.on; docs/IMPROVEMENT.md "The daemons' improvement mode"):
// every newer snapshot from dagger.snapshots becomes the acting network at the next trial, and
// each trial's batch is handed on at its end. lockstep (for determinism tests with one actor and
// a learner with --improve-lockstep): a trial starts only once the snapshot the learner publishes
// after every batch handed so far is in (version >= batches + 1), so the version that acts in
// each trial is fixed by the data alone. Without lockstep, the learner's rate limit: a trial
// starts only while fewer tuples than the newest snapshot's improve_tuples_per_version were
// played since it arrived (event=stats throttles= counts the waits).
struct ImproveActorOptions {
  bool lockstep = false;
};

struct ActorOptions {
  CollectorOptions collect;                      // collect.actor_id 0: assigned by the learner
  std::string learner = "tcp://127.0.0.1:5555";  // empty: no learner (record only)
  int batch_size = 512;                           // transitions per TransitionBatch
  size_t queue = 64;                              // unacknowledged batches held in memory
  std::string record;                             // also append every batch to this file
  uint64_t trials = 0;                            // trial ids 0 .. trials-1; 0 plays forever
  double stats_every_s = 5.0;                     // seconds between event=stats lines; 0: none
  // After a stop: how long to go on delivering what is queued.
  std::chrono::milliseconds shutdown_grace{2000};
  // Timeouts and the like; endpoint, hello and max_queue are filled in from the fields above.
  DeliveryOptions delivery;
  // The file system under the record file (null: POSIX).
  storage::FileSystem* file_system = nullptr;
  DaggerOptions dagger;
  ImproveActorOptions improve;
  // --metrics: the board the counters are copied to, every second and at the end (null: none).
  std::shared_ptr<metrics::Board> metrics;
};

class Actor {
 public:
  // Checks the options; connects nothing yet. kInvalidArgument naming what is wrong.
  static Result<std::unique_ptr<Actor>> Create(transport::Context& context,
                                               const ActorOptions& options);
  ~Actor();

  // Says Hello until the learner replies (or stop() says give up: kUnavailable), takes the
  // numbering (and an assigned actor id) from the reply, or the numbering from the record file,
  // and sets up the collector.
  Status Start(const StopFn& stop);

  // One turn of the loop: plays up to `cycles` cycles while the queue has room, hands full
  // batches on, then lets the delivery work, waiting up to `wait` when play is paused or over.
  Status Turn(int cycles, std::chrono::milliseconds wait);

  // The trial limit (or the learner's collection limit) is reached and every batch is answered.
  bool done() const;
  // The learner said its dataset holds its --stop-after-tuples: it takes no more.
  bool CollectionOver() const;

  // Hands the partial batch on (when there is room) and delivers for up to `grace`; syncs the
  // record file.
  Status Drain(std::chrono::milliseconds grace);

  // Start, turns until done() or stop(), Drain, then a Bye that ends the session; event=stats
  // lines along the way.
  Status Run(const StopFn& stop);

  // REQUIRES Start() succeeded.
  const Collector& collector() const { return *collector_; }
  // nullptr without a learner.
  const Delivery* delivery() const { return delivery_.get(); }
  uint64_t next_sequence() const { return batcher_.next_sequence(); }
  // The id it plays and delivers as (the learner's assignment after Start, when it asked).
  uint64_t actor_id() const { return options_.collect.actor_id; }
  uint64_t batches() const { return batches_; }
  // DAgger: the snapshot playing beside the teacher (0: none yet) and its round.
  uint64_t mimic_version() const { return mimic_version_; }
  uint32_t mimic_round() const { return mimic_round_; }
  // The round's collection is over and the actor waits for the next round's snapshot.
  bool waiting_for_round() const { return waiting_for_round_; }

 private:
  explicit Actor(const ActorOptions& options)
      : options_(options),
        clock_(options.delivery.clock ? options.delivery.clock : Clock::Steady()),
        batcher_(options.collect.actor_id, options.batch_size, 1) {}
  bool Room() const { return !delivery_ || !delivery_->full(); }
  bool TrialsPlayed() const;
  // No more trials: the trial limit is reached, a DAgger run's final snapshot is out, or the
  // learner's --stop-after-tuples is reached (or will be, with what this actor holds).
  bool NoMoreTrials() const;
  // What this actor holds would fill the learner's collection: no new trial starts.
  bool CollectionFull() const;
  // The learner's dataset once what this actor holds is in: its last Ack's size, the queued
  // batches and the batch being filled. REQUIRES a delivery.
  uint64_t ProjectedDatasetSize() const;
  // DAgger: takes the newest snapshot; a later round's becomes the collector's mimic.
  Status TakeSnapshots();
  // Improvement: a newer snapshot becomes the acting network (from the next trial).
  Status TakeActingSnapshot(const proto::WeightSnapshot& snapshot);
  // Improvement: the next trial waits for a newer snapshot: with lockstep, the learner's snapshot
  // after every handed batch is not in yet; otherwise, the learner's rate limit (its snapshots'
  // improve_tuples_per_version) is played with the current version.
  bool WaitingForLearner();
  // DAgger: the current round's collection is full (or the learner is a round ahead).
  bool RoundCollected() const;
  // Records and queues one batch. REQUIRES Room().
  Status Hand(proto::TransitionBatch batch);
  void LogStats(double seconds);
  void ExportMetrics();

  ActorOptions options_;
  Clock* const clock_;  // the delivery's: options_.delivery.clock, or the steady clock
  std::unique_ptr<Delivery> delivery_;
  std::unique_ptr<StreamRecorder> recorder_;
  std::unique_ptr<Collector> collector_;
  Batcher batcher_;
  uint64_t batches_ = 0;
  std::optional<transport::SnapshotFeed> feed_;
  uint64_t mimic_version_ = 0;
  uint32_t mimic_round_ = 0;
  uint64_t mimic_collect_until_ = 0;
  bool final_seen_ = false;
  bool waiting_for_round_ = false;
  uint64_t bad_snapshots_ = 0;
  // Improvement's rate limit: the current version's cap, the tuple count when it arrived, and
  // how often play waited for it.
  uint64_t tuples_per_version_ = 0;
  uint64_t version_tuples_from_ = 0;
  bool throttled_ = false;
  uint64_t throttles_ = 0;
  // Counts at the last stats line, for the rates.
  uint64_t last_trials_ = 0;
  uint64_t last_tuples_ = 0;
};

}  // namespace mimic::actor
