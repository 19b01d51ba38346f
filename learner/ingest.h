// The learner's ingest: the one network adapter between actors and the dataset. It owns the
// actors' ROUTER (and the evaluators' PULL), validates what arrives, dedupes batches by
// (actor id, sequence), appends accepted batches to the dataset log with group commit (every
// batch drained from the socket in one go shares one fdatasync), and only then adds the tuples to
// the in-memory Dataset and sends the Acks. Bad input is refused, counted and logged
// (event=refused reason=..), never stored and never fatal. A failed commit is fatal: nothing of
// it was acknowledged, so Run returns the error and the learner exits; actors resend after the
// restart.
//
// Message order per connection (proto/mimic.proto): Hello first, which opens (or resumes) the
// actor id's session (learner/sessions.h: one live session per actor id, refused to any other
// process as session_conflict; released on Bye or after the session timeout); a batch from a
// connection without a session, or whose actor id is not the session's, is refused as
// unknown_actor or actor_mismatch. A batch's sequence must lie in the window above its session's
// cursor (sequence_out_of_window otherwise), and "duplicate" is answered only for a batch the log
// holds (sequence_behind for one below the cursor that it does not). A Hello with actor id 0 is
// given a free id, persisted in the state folder before the Hello's Ack goes out.
//
// Thread safety: Run is called by one thread (which then owns the sockets and the log; a feeder
// thread it starts is the Dataset's one writer); committed(), counters() and refusals() may be
// called from any thread. The Dataset may lag the Acks by one group while Run runs, and holds
// every committed tuple once Run returns.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/core/clock.h"
#include "common/core/status.h"
#include "common/net/dataset.h"
#include "common/storage/dataset_log.h"
#include "common/transport/zmq_socket.h"
#include "learner/dagger_schedule.h"
#include "learner/sessions.h"
#include "learner/state_folder.h"
#include "learner/validation.h"
#include "proto/mimic.pb.h"

namespace mimic::learner {

struct IngestOptions {
  Expectations expect;  // expect.sequence_window is the window batches are admitted in
  SessionOptions sessions;
  Clock* clock = nullptr;                // what sessions lapse by (null: Clock::Steady())
  size_t max_message_bytes = 64u << 20;  // larger messages are refused as oversized
  int max_group_batches = 256;           // batches staged before a commit, at most
  uint64_t max_group_bytes = 8u << 20;   // staged bytes that end a drain early
  double stats_every_s = 5;              // event=ingest lines; 0: none
  // DAgger: the schedule and the round being collected (the training thread's), told in every
  // Ack so actors know when a round's collection ends. Off when dagger.on() is false.
  DaggerSchedule dagger;
  std::function<uint32_t()> dagger_round;
  // --stop-after-tuples: batches arriving once the dataset holds this many tuples are refused as
  // collection_done (the one that crosses it is stored whole); told in every Ack. 0: no limit.
  uint64_t collect_until = 0;
  // Improvement mode: each stored batch, once durable, on the feeder thread (after the Dataset
  // took it). Null: none.
  std::function<void(const proto::TransitionBatch&)> on_stored;
};

struct IngestCounters {
  uint64_t tuples_received = 0;  // in the batches received, stored or not
  uint64_t tuples = 0;      // stored by this run
  uint64_t batches = 0;     // stored by this run
  uint64_t duplicates = 0;  // batches already stored (acknowledged again, not stored)
  uint64_t refused = 0;     // messages refused, all reasons
  uint64_t commits = 0;     // group commits (fdatasyncs)
  uint64_t acks_lost = 0;   // replies that could not be sent (peer gone or not reading)
  uint64_t reports = 0;     // EvalReports received
  uint64_t sessions = 0;    // live sessions now
  uint64_t session_routes = 0;   // routing ids with a session now (the same number, another map)
  uint64_t sessions_lapsed = 0;  // sessions released after the timeout
  uint64_t actor_ids_assigned = 0;
  bool collection_done = false;  // --stop-after-tuples reached
};

// What the Learner read from its state folder for ingest.
struct IngestState {
  // Per actor: one past the highest trial id in the log.
  std::unordered_map<uint64_t, uint64_t> next_trial_ids;
  // Per actor: the batch sequences in the log.
  StoredBatches stored;
  // The last actor id assigned to a Hello without one (actor_ids.pb).
  uint64_t last_assigned_actor_id = 0;
};

class Ingest {
 public:
  // router: bound ROUTER for actors; reports: bound PULL or nullopt (EvalReports are appended to
  // the folder's reports.jsonl). state: what the log and the folder hold (the Learner reads it at
  // open). REQUIRES folder, log and dataset outlive this object, and dataset and state hold
  // exactly the log's records.
  Ingest(const IngestOptions& options, const StateFolder* folder, storage::DatasetLog* log,
         net::Dataset* dataset, IngestState state, transport::Socket router,
         std::optional<transport::Socket> reports);

  // Serves until stop is set (checked at least every 50 ms), then returns OK with everything
  // drained so far committed and acknowledged. Returns the error of a failed commit (nothing
  // of that group acknowledged) or of a broken socket.
  Status Run(const std::atomic<bool>& stop);

  CommitPoint committed() const;
  IngestCounters counters() const;
  // Refusals per reason ("malformed", "unknown_actor", "non_finite_feature", ...).
  std::map<std::string, uint64_t> refusals() const;

 private:
  struct Reply {
    std::string routing_id;
    bool hello = false;  // a Hello's ack: cursor and next trial id are filled in at send time
    uint64_t actor_id = 0;
    uint64_t sequence = 0;
    uint64_t session_id = 0;
    bool accepted = true;
    bool duplicate = false;
    bool session_ended = false;  // a Bye's ack
    std::string error;
  };

  void HandleMessage(const transport::Message& message);
  void HandleHello(const std::string& routing_id, const proto::Hello& hello);
  void HandleBatch(const std::string& routing_id, proto::ActorToLearner& message);
  void HandleBye(const std::string& routing_id, const proto::Bye& bye);
  // A free actor id above the last assigned one (none with a session or in the log, never the
  // evaluations' stream); 0 when none is left.
  uint64_t AssignActorId();
  // Releases lapsed sessions (and logs them).
  void ExpireSessions(Clock::TimePoint now);
  void PublishSessionCounts();
  void HandleReport(const transport::Message& message);
  // Counts, logs (rate-limited) and, when there is a peer, queues a refusing Ack.
  void Refuse(const std::string* routing_id, uint64_t actor_id, uint64_t sequence, bool hello,
              const Refusal& refusal);
  // Commits what is staged, feeds the Dataset, publishes the commit point, sends the replies.
  void CommitGroup();
  void SendReplies();
  // The receive loop of Run.
  Status Serve(const std::atomic<bool>& stop);
  // The feeder thread: copies each committed group into the Dataset (its one writer).
  void Feed();
  // Blocks until the feeder has taken in the last group handed over.
  void WaitForFeeder();
  void MaybeLogStats(std::chrono::steady_clock::time_point now);
  // Starts a new one-second window of refusal lines once the last is over, first logging how
  // many refusals it left without a line.
  void RollRefusalWindow(std::chrono::steady_clock::time_point now);

  const IngestOptions options_;
  const StateFolder* const folder_;
  storage::DatasetLog* const log_;
  net::Dataset* const dataset_;
  transport::Socket router_;
  std::optional<transport::Socket> reports_;
  transport::Poller poller_;
  size_t router_item_ = 0, reports_item_ = 0;

  Clock* const clock_;
  SessionTable sessions_;
  Clock::TimePoint last_expiry_;
  StoredBatches stored_;                                 // actor id -> sequences in the log
  std::unordered_map<uint64_t, uint64_t> next_trial_;    // actor id -> next trial id
  uint64_t last_assigned_actor_id_ = 0;
  bool actor_ids_dirty_ = false;  // an id was assigned since actor_ids.pb was last written
  std::vector<proto::ActorToLearner> group_;             // decoded messages; [0, staged_) staged
  // The last committed group, being copied into the Dataset by the feeder thread.
  std::mutex feed_mu_;
  std::condition_variable feed_cv_;
  std::vector<proto::ActorToLearner> feeding_;  // guarded by feed_mu_ while feed_pending_
  size_t feeding_count_ = 0;
  bool feed_pending_ = false;
  bool feeder_stop_ = false;
  Status feed_status_;
  size_t staged_ = 0;
  std::vector<Reply> replies_;  // in arrival order, sent after the group's commit
  std::string scratch_;
  Status failure_;

  // Refusal log rate limit: at most kRefusalLinesPerSecond full lines per second.
  std::chrono::steady_clock::time_point refusal_window_;
  int refusal_lines_ = 0;
  // Stats interval.
  std::chrono::steady_clock::time_point last_stats_;
  uint64_t last_stats_tuples_ = 0;

  mutable std::mutex mu_;  // guards the three below
  CommitPoint committed_;
  IngestCounters counters_;
  std::map<std::string, uint64_t> refusals_;
};

}  // namespace mimic::learner
