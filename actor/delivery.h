// Delivery: at-least-once transport of TransitionBatches to the learner over a ZeroMQ DEALER.
//
// Every fresh socket starts with a Hello, which opens (or resumes) the actor's session at the
// learner; its Ack says which sequences the learner already stores (sequence = the highest) and
// which trial id to go on from, and, for a Hello with actor id 0, the id the learner assigned
// (used from then on, reconnections included). Then every queued batch goes out in sequence order
// and stays queued until its Ack:
//   accepted           stored: dropped from the queue
//   duplicate          stored earlier: dropped (counted)
//   accepted = false   refused: dropped and never resent (counted, logged with the reason), but
//     unknown_actor            the learner has no session for this connection (it restarted, or
//                              the session lapsed): a fresh socket says Hello and resends
//     collection_done          the learner's --stop-after-tuples is reached: dropped, counted
//                              apart from refusals (the actor stops playing; not an error)
//     sequence_out_of_window   the actor's numbering ran ahead of the learner's cursor (many
//                              refusals, then a learner restart): Pump fails, so the actor exits
//                              and a restart goes on from the learner's cursor
// A Hello refused as session_conflict (another process holds a live session for the actor id)
// is tried again every hello_timeout for as long as such a session could still lapse (the Ack's
// session_timeout_ms, plus two retries): a restarted actor whose predecessor was killed gets in
// once that one's session lapses; a real clash fails with the learner's reason, naming both
// processes. Any other refused Hello fails at once. Close() says Bye, which ends the session, so
// the next process on the actor id need not wait.
// When the oldest sent batch has waited ack_timeout for its Ack (or the Hello hello_timeout for
// its reply) the socket is thrown away and a new one says Hello and resends the whole queue
// ("lazy pirate"). libzmq's own reconnection is off, so every connection the learner sees begins
// with a Hello and carries ascending sequences from the oldest unacknowledged one: the learner
// stores a prefix of each actor's stream and never sees a gap, even with a high-water-mark dedupe.
//
// The queue is bounded (max_queue batches); the caller stops producing while full().
// Anything the learner sends that does not decode (or names another actor) is counted in
// `garbage`, logged, and ignored.
//
// Thread safety: one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/core/clock.h"
#include "common/core/status.h"
#include "common/transport/zmq_socket.h"
#include "proto/mimic.pb.h"

namespace mimic::actor {

struct DeliveryOptions {
  std::string endpoint = "tcp://127.0.0.1:5555";
  // Said first on every connection (MakeHello in hello.h fills one in), with max_queue; actor id
  // 0 asks the learner for one.
  proto::Hello hello;
  size_t max_queue = 64;  // unacknowledged batches held in memory
  // How long the oldest sent batch may wait for its Ack before the connection is renewed and the
  // queue resent. Above the learner's worst fsync + commit time; a false alarm costs duplicates.
  // Each renewal for want of an Ack doubles the wait (up to 8x) until an Ack comes, so a slow
  // learner is not buried in resends.
  std::chrono::milliseconds ack_timeout{5000};
  // How long a Hello waits for its reply before it is tried again on a fresh socket.
  std::chrono::milliseconds hello_timeout{1000};
  // A Heartbeat goes out when nothing else was sent for this long.
  std::chrono::milliseconds heartbeat_interval{2000};
  // Pump fails (kUnavailable, naming the endpoint) once Hellos have gone unanswered this long,
  // at the start or after a lost connection; 0: wait for the learner forever.
  std::chrono::milliseconds connect_timeout{0};
  // Pump() also wakes on SIGINT/SIGTERM (mimic::ShutdownFd) until a shutdown is requested.
  bool wake_on_shutdown = false;
  // Every timer above runs on this clock (null: Clock::Steady()); tests move a ManualClock.
  Clock* clock = nullptr;
  transport::CurveOptions curve;
};

// The learner's reply to a Hello.
struct HelloReply {
  uint64_t stored_sequence = 0;  // highest sequence stored for this actor id (0: none)
  uint64_t next_trial_id = 0;
  uint64_t actor_id = 0;  // the Hello's, or the one the learner assigned
  uint64_t session_id = 0;
  uint64_t sequence_window = 0;  // 0 from a learner that does not say
  uint32_t session_timeout_ms = 0;
};

// What the learner said of itself in its latest Ack: how many tuples it stores, and under DAgger
// the round it collects and where that round's collection ends (proto Ack).
struct LearnerView {
  uint64_t dataset_size = 0;
  uint32_t dagger_round = 0;
  uint64_t round_collect_until = 0;  // 0: not a DAgger learner
  uint64_t collect_until = 0;        // the learner's --stop-after-tuples (0: none)
};

struct DeliveryCounters {
  uint64_t sent = 0;            // batches sent the first time
  uint64_t resent = 0;          // sends after the first
  uint64_t acked = 0;           // batches stored (accepted, including duplicates)
  uint64_t acked_transitions = 0;
  uint64_t duplicates = 0;
  uint64_t refused = 0;
  uint64_t reconnects = 0;      // fresh sockets after the first
  uint64_t garbage = 0;         // messages from the learner that did not decode or fit
  uint64_t stale_acks = 0;      // acks of batches no longer queued (e.g. after a resend)
  uint64_t heartbeats = 0;
  uint64_t sessions_lost = 0;    // unknown_actor replies: the connection was renewed
  uint64_t hello_conflicts = 0;  // Hellos refused as session_conflict and tried again
  uint64_t collection_done = 0;  // batches refused as collection_done (not in refused)
  // event=no_learner warnings: Hellos unanswered for kNoLearnerWarnAfter, then every
  // kNoLearnerWarnEvery (a learner that is down, or an endpoint that names none).
  uint64_t no_learner_warnings = 0;
};

inline constexpr std::chrono::seconds kNoLearnerWarnAfter{5};
inline constexpr std::chrono::seconds kNoLearnerWarnEvery{30};

// Asked between waits whether to give up; the daemons pass mimic::ShutdownRequested.
using StopFn = std::function<bool()>;

class Delivery {
 public:
  // kInvalidArgument for a malformed endpoint or CURVE key. Nothing is sent before Connect().
  static Result<std::unique_ptr<Delivery>> Create(transport::Context& context,
                                                  DeliveryOptions options);

  // Says Hello (again every hello_timeout on a fresh socket) until the learner accepts it or
  // timeout passes (kUnavailable) or a shutdown is requested with wake_on_shutdown (kUnavailable).
  // kFailedPrecondition when the learner refuses the Hello (a session_conflict only once it has
  // outlasted the other session's timeout).
  Result<HelloReply> Connect(std::chrono::milliseconds timeout);

  // Connect, retried until the learner replies, stop() says give up or connect_timeout passes
  // (kUnavailable).
  Result<HelloReply> ConnectUntil(const StopFn& stop);

  // Queues a batch and sends it when connected. REQUIRES !full(), and a sequence above every
  // earlier batch's. kInvalidArgument when the batch does not encode.
  Status Enqueue(const proto::TransitionBatch& batch);

  // Waits up to `wait` for the learner (less when a timer is due), handles every message it sent,
  // then resends, reconnects or heartbeats as due. An error only when the socket breaks, the
  // learner refuses a Hello, or a batch is out of the learner's sequence window.
  Status Pump(std::chrono::milliseconds wait);

  // Says Bye when connected and waits up to `timeout` for the learner to end the session (what is
  // still queued stays unacknowledged). Best effort: true when the learner confirmed.
  bool Close(std::chrono::milliseconds timeout);

  bool full() const { return queue_.size() >= options_.max_queue; }
  bool idle() const { return queue_.empty(); }
  size_t queued() const { return queue_.size(); }
  // Transitions in the queued batches (sent or not, not yet acknowledged).
  uint64_t queued_transitions() const;
  const LearnerView& learner_view() const { return learner_view_; }
  bool connected() const { return state_ == State::kReady; }
  const DeliveryCounters& counters() const { return counters_; }
  // The actor id batches must carry: the Hello's, or the learner's assignment once it came.
  uint64_t actor_id() const { return options_.hello.actor_id(); }
  Clock* clock() const { return clock_; }
  // The reply to the latest Hello, if any came.
  const std::optional<HelloReply>& hello_reply() const { return hello_reply_; }
  // connect_timeout passed without a reply from the learner (Pump failed for it).
  bool gave_up() const { return gave_up_; }

 private:
  enum class State { kHandshaking, kReady };
  struct Pending {
    uint64_t sequence = 0;
    int transitions = 0;
    std::string encoded;  // the ActorToLearner message
    int sends = 0;
    Clock::TimePoint sent_at;
  };

  Delivery(transport::Context& context, DeliveryOptions options);
  // A new socket, a Hello on it; the queue waits for the reply.
  Status Renew();
  Status SendHello();
  // Sends every queued batch not yet sent on this socket.
  Status SendQueued();
  Status SendEncoded(const std::string& bytes, bool* sent);
  Status Receive();
  Status HandleAck(const proto::Ack& ack);
  Status HandleHelloAck(const proto::Ack& ack);
  Status HandleTimers();
  std::chrono::milliseconds AckTimeout() const { return options_.ack_timeout * ack_timeout_scale_; }

  transport::Context& context_;
  DeliveryOptions options_;
  Clock* const clock_;
  std::optional<transport::Socket> socket_;
  State state_ = State::kHandshaking;
  std::deque<Pending> queue_;
  size_t unsent_from_ = 0;  // queue_[unsent_from_..] not yet sent on this socket
  Clock::TimePoint hello_sent_at_;
  Clock::TimePoint last_send_;
  // Since when a batch could not even be handed to the socket (no connection, with libzmq's
  // reconnection off): renewed after ack_timeout like a missing Ack.
  std::optional<Clock::TimePoint> stalled_since_;
  std::optional<HelloReply> hello_reply_;
  // Since when Hellos go unanswered (reset by any reply), and when to warn of it next.
  std::optional<Clock::TimePoint> unanswered_since_;
  Clock::TimePoint next_no_learner_warning_;
  // Since when Hellos are refused as session_conflict (reset by an accepted one).
  std::optional<Clock::TimePoint> conflict_since_;
  bool session_ended_ = false;  // the learner answered Close's Bye
  bool gave_up_ = false;        // connect_timeout passed without a reply
  int ack_timeout_scale_ = 1;  // 1, 2, 4, 8: see DeliveryOptions::ack_timeout
  DeliveryCounters counters_;
  LearnerView learner_view_;
};

}  // namespace mimic::actor
