#include "actor/delivery.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <string_view>
#include <utility>

#include "common/core/logging.h"
#include "common/core/signals.h"
#include "proto/codec.h"

namespace mimic::actor {
namespace {

using std::chrono::duration_cast;
using std::chrono::milliseconds;

uint64_t UnixMs() {
  return static_cast<uint64_t>(duration_cast<milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

// Garbage is logged, but a flood of it must not flood the log: the first ten, then every 1000th.
bool WorthLogging(uint64_t count) { return count <= 10 || count % 1000 == 0; }

// An Ack's error is "reason: detail".
bool HasReason(const proto::Ack& ack, std::string_view reason) {
  const std::string& e = ack.error();
  return e.size() > reason.size() && e.compare(0, reason.size(), reason) == 0 &&
         e[reason.size()] == ':';
}

}  // namespace

Delivery::Delivery(transport::Context& context, DeliveryOptions options)
    : context_(context),
      options_(std::move(options)),
      clock_(options_.clock ? options_.clock : Clock::Steady()) {}

Result<std::unique_ptr<Delivery>> Delivery::Create(transport::Context& context,
                                                   DeliveryOptions options) {
  auto endpoint = transport::ResolveEndpoint(options.endpoint);
  if (!endpoint.ok()) return endpoint.status();
  options.endpoint = *endpoint;
  if (options.max_queue == 0) return Status::InvalidArgument("the delivery queue holds no batch");
  options.hello.set_max_queue(static_cast<uint32_t>(options.max_queue));
  if (options.curve.role == transport::CurveOptions::Role::kNone &&
      !transport::IsLoopbackOnly(options.endpoint)) {
    spdlog::warn("event=insecure_connect endpoint={} curve=off risk={}", options.endpoint,
                 LogValue("unencrypted, and whoever answers there gets the tuples"));
  }
  return std::unique_ptr<Delivery>(new Delivery(context, std::move(options)));
}

Status Delivery::Renew() {
  if (socket_) ++counters_.reconnects;
  socket_.reset();  // linger 0: whatever the old socket still held is dropped; the queue has it
  transport::SocketOptions o;
  // No libzmq reconnection: a connection that comes back by itself would carry batches without a
  // Hello first. Renew() is the only way back.
  o.reconnect_interval_ms = -1;
  o.send_hwm = static_cast<int>(options_.max_queue) + 16;
  o.curve = options_.curve;
  auto socket = transport::Socket::Create(context_, transport::SocketType::kDealer, o);
  if (!socket.ok()) return socket.status();
  MIMIC_RETURN_IF_ERROR(socket->Connect(options_.endpoint));
  socket_.emplace(std::move(*socket));
  state_ = State::kHandshaking;
  unsent_from_ = 0;
  stalled_since_.reset();
  return SendHello();
}

Status Delivery::SendEncoded(const std::string& bytes, bool* sent) {
  auto r = socket_->Send({bytes});
  if (!r.ok()) return r.status();
  *sent = *r;
  if (*sent) last_send_ = clock_->Now();
  return Status::Ok();
}

Status Delivery::SendHello() {
  proto::ActorToLearner message;
  *message.mutable_hello() = options_.hello;
  std::string bytes;
  MIMIC_RETURN_IF_ERROR(proto::Encode(message, &bytes));
  bool sent = false;
  MIMIC_RETURN_IF_ERROR(SendEncoded(bytes, &sent));
  // Sent or not, the Hello's timer runs: an unsendable Hello is retried on a fresh socket.
  hello_sent_at_ = clock_->Now();
  if (!unanswered_since_) {
    unanswered_since_ = hello_sent_at_;
    next_no_learner_warning_ = hello_sent_at_ + kNoLearnerWarnAfter;
  }
  spdlog::debug("event=hello endpoint={} actor_id={} sent={}", options_.endpoint,
                options_.hello.actor_id(), sent);
  return Status::Ok();
}

Status Delivery::SendQueued() {
  while (unsent_from_ < queue_.size()) {
    Pending& p = queue_[unsent_from_];
    bool sent = false;
    MIMIC_RETURN_IF_ERROR(SendEncoded(p.encoded, &sent));
    if (!sent) {
      // The pipe is full or the connection gone: try again on a later Pump.
      if (!stalled_since_) stalled_since_ = clock_->Now();
      break;
    }
    stalled_since_.reset();
    if (p.sends++ == 0) {
      ++counters_.sent;
    } else {
      ++counters_.resent;
    }
    p.sent_at = last_send_;
    ++unsent_from_;
  }
  return Status::Ok();
}

Status Delivery::Enqueue(const proto::TransitionBatch& batch) {
  assert(!full());
  assert(queue_.empty() || batch.sequence() > queue_.back().sequence);
  proto::ActorToLearner message;
  *message.mutable_batch() = batch;
  Pending p;
  p.sequence = batch.sequence();
  p.transitions = batch.transitions_size();
  MIMIC_RETURN_IF_ERROR(proto::Encode(message, &p.encoded));
  queue_.push_back(std::move(p));
  if (state_ == State::kReady) return SendQueued();
  return Status::Ok();
}

Result<HelloReply> Delivery::Connect(std::chrono::milliseconds timeout) {
  const Clock::TimePoint deadline = clock_->Now() + timeout;
  if (state_ == State::kReady) return *hello_reply_;
  if (!socket_) MIMIC_RETURN_IF_ERROR(Renew());
  while (state_ != State::kReady) {
    const auto left = duration_cast<milliseconds>(deadline - clock_->Now());
    if (left.count() <= 0) {
      return Status::Unavailable("no reply to Hello from " + options_.endpoint);
    }
    if (options_.wake_on_shutdown && ShutdownRequested()) {
      return Status::Unavailable("shutdown requested before the learner replied");
    }
    MIMIC_RETURN_IF_ERROR(Pump(std::min(left, milliseconds(100))));
  }
  return *hello_reply_;
}

Result<HelloReply> Delivery::ConnectUntil(const StopFn& stop) {
  while (true) {
    auto reply = Connect(milliseconds(200));
    if (reply.ok() || reply.status().code() != Status::Code::kUnavailable || gave_up_) {
      return reply;
    }
    if (stop && stop()) return reply.status();
  }
}

Status Delivery::Pump(std::chrono::milliseconds wait) {
  if (!socket_) MIMIC_RETURN_IF_ERROR(Renew());
  // Wake no later than the next timer.
  const Clock::TimePoint now = clock_->Now();
  Clock::TimePoint due = now + wait;
  if (state_ == State::kHandshaking) {
    due = std::min(due, hello_sent_at_ + options_.hello_timeout);
  } else {
    if (unsent_from_ > 0) due = std::min(due, queue_.front().sent_at + AckTimeout());
    if (stalled_since_) due = std::min(due, *stalled_since_ + AckTimeout());
    due = std::min(due, last_send_ + options_.heartbeat_interval);
  }
  const auto timeout = std::max(milliseconds(0), duration_cast<milliseconds>(due - now));

  transport::Poller poller;
  const size_t socket_item = poller.Add(*socket_);
  if (options_.wake_on_shutdown && !ShutdownRequested()) poller.AddFd(ShutdownFd());
  auto ready = poller.Wait(timeout);
  if (!ready.ok()) return ready.status();
  if (poller.Ready(socket_item)) MIMIC_RETURN_IF_ERROR(Receive());
  return HandleTimers();
}

Status Delivery::Receive() {
  while (true) {
    auto received = socket_->Recv(transport::Wait::kDontWait);
    if (!received.ok()) {
      if (received.status().code() != Status::Code::kInvalidArgument) return received.status();
      ++counters_.garbage;  // oversized or too many frames: already consumed and dropped
      if (WorthLogging(counters_.garbage)) {
        spdlog::warn("event=garbage garbage={} reason={}", counters_.garbage,
                     LogValue(received.status().message()));
      }
      continue;
    }
    if (!received->has_value()) return Status::Ok();
    const transport::Message& m = **received;
    // One frame is the contract; tolerate empty delimiter frames before it (REQ-style peers).
    bool shaped = !m.empty();
    for (size_t i = 0; shaped && i + 1 < m.size(); ++i) shaped = m.frame(i).empty();
    proto::LearnerToActor reply;
    Status st = shaped ? proto::DecodeInto(m.frame(m.size() - 1), &reply)
                       : Status::InvalidArgument("LearnerToActor: unexpected frames");
    // Before an assigned id is known, the Hello's reply may name any id.
    const bool any_id = state_ == State::kHandshaking && options_.hello.actor_id() == 0;
    if (st.ok() && !any_id && reply.ack().actor_id() != options_.hello.actor_id()) {
      st = Status::InvalidArgument("Ack for actor " + std::to_string(reply.ack().actor_id()));
    }
    if (!st.ok()) {
      ++counters_.garbage;
      if (WorthLogging(counters_.garbage)) {
        spdlog::warn("event=garbage garbage={} reason={}", counters_.garbage,
                     LogValue(st.message()));
      }
      continue;
    }
    MIMIC_RETURN_IF_ERROR(HandleAck(reply.ack()));
  }
}

Status Delivery::HandleHelloAck(const proto::Ack& ack) {
  // Nothing but the Hello went out on this socket, so this is its reply.
  unanswered_since_.reset();
  if (!ack.accepted()) {
    if (HasReason(ack, "session_conflict") && ack.session_timeout_ms() > 0) {
      // The other process may be gone without a Bye (killed): its session lapses within the
      // timeout. Until then the Hello timer tries again on a fresh socket.
      const Clock::TimePoint now = clock_->Now();
      const auto patience = milliseconds(ack.session_timeout_ms()) + 2 * options_.hello_timeout;
      if (!conflict_since_) {
        conflict_since_ = now;
        spdlog::warn("event=hello_refused retrying_ms={} reason={}", patience.count(),
                     LogValue(ack.error()));
      }
      ++counters_.hello_conflicts;
      if (now - *conflict_since_ < patience) return Status::Ok();
    }
    return Status::FailedPrecondition("the learner refused the Hello: " + ack.error());
  }
  conflict_since_.reset();
  if (options_.hello.actor_id() == 0) {
    if (ack.actor_id() == 0) {
      return Status::FailedPrecondition(
          "the learner assigned no actor id (a learner without actor id assignment?): give "
          "--actor-id");
    }
    options_.hello.set_actor_id(ack.actor_id());  // every later Hello and Heartbeat says it
  }
  hello_reply_ = HelloReply{ack.sequence(),   ack.next_trial_id(),   ack.actor_id(),
                            ack.session_id(), ack.sequence_window(), ack.session_timeout_ms()};
  state_ = State::kReady;
  // The learner stores a prefix of the stream: everything up to its highest is on disk, even
  // where the Ack was lost with the old connection.
  while (!queue_.empty() && queue_.front().sequence <= ack.sequence()) {
    ++counters_.acked;
    counters_.acked_transitions += static_cast<uint64_t>(queue_.front().transitions);
    queue_.pop_front();
  }
  spdlog::info(
      "event=connected endpoint={} actor_id={} session={} stored_sequence={} "
      "next_trial_id={} resending={}",
      options_.endpoint, options_.hello.actor_id(), ack.session_id(), ack.sequence(),
      ack.next_trial_id(), queue_.size());
  return SendQueued();
}

uint64_t Delivery::queued_transitions() const {
  uint64_t n = 0;
  for (const Pending& p : queue_) n += static_cast<uint64_t>(p.transitions);
  return n;
}

Status Delivery::HandleAck(const proto::Ack& ack) {
  if (ack.accepted() || HasReason(ack, "collection_done")) {
    learner_view_.dataset_size = ack.dataset_size();
    learner_view_.dagger_round = ack.dagger_round();
    learner_view_.round_collect_until = ack.round_collect_until();
    learner_view_.collect_until = ack.collect_until();
  }
  if (state_ == State::kHandshaking) return HandleHelloAck(ack);
  if (ack.session_ended()) {
    session_ended_ = true;  // the reply to Close's Bye
    return Status::Ok();
  }
  const auto it = std::find_if(queue_.begin(), queue_.end(), [&](const Pending& p) {
    return p.sequence == ack.sequence();
  });
  if (it == queue_.end() || it->sends == 0) {
    ++counters_.stale_acks;
    return Status::Ok();
  }
  if (!ack.accepted() && HasReason(ack, "unknown_actor")) {
    // Not stored: the learner lost this connection's session (it restarted, or the session
    // lapsed). A fresh socket says Hello and resends the queue.
    ++counters_.sessions_lost;
    spdlog::warn("event=session_lost sequence={} reason={}", it->sequence, LogValue(ack.error()));
    return Renew();
  }
  if (!ack.accepted() && HasReason(ack, "sequence_out_of_window")) {
    const uint64_t sequence = it->sequence;
    ++counters_.refused;
    const size_t index = static_cast<size_t>(it - queue_.begin());
    queue_.erase(it);
    if (index < unsent_from_) --unsent_from_;
    return Status::FailedPrecondition(
        "the learner refused batch " + std::to_string(sequence) + ": " + ack.error() +
        "; this actor's numbering ran ahead of what the learner stores (many refused batches, "
        "then a learner restart): restart the actor to go on from the learner's cursor");
  }
  if (!ack.accepted() && HasReason(ack, "collection_done")) {
    // The learner has all the tuples it wants: not stored, and nothing to resend.
    if (counters_.collection_done++ == 0) {
      spdlog::info("event=collection_done sequence={} dataset={} collect_until={}", it->sequence,
                   ack.dataset_size(), ack.collect_until());
    }
  } else if (!ack.accepted()) {
    ++counters_.refused;
    spdlog::warn("event=refused sequence={} transitions={} reason={}", it->sequence,
                 it->transitions, LogValue(ack.error().empty() ? "unknown" : ack.error()));
  } else {
    ++counters_.acked;
    counters_.acked_transitions += static_cast<uint64_t>(it->transitions);
    if (ack.duplicate()) ++counters_.duplicates;
  }
  ack_timeout_scale_ = 1;  // the learner answers again
  const size_t index = static_cast<size_t>(it - queue_.begin());
  queue_.erase(it);
  if (index < unsent_from_) --unsent_from_;
  return Status::Ok();
}

bool Delivery::Close(milliseconds timeout) {
  if (!socket_ || state_ != State::kReady) return false;
  proto::ActorToLearner message;
  proto::Bye* bye = message.mutable_bye();
  bye->set_schema_version(proto::kSchemaVersion);
  bye->set_actor_id(options_.hello.actor_id());
  std::string bytes;
  bool sent = false;
  if (!proto::Encode(message, &bytes).ok() || !SendEncoded(bytes, &sent).ok() || !sent) {
    return false;
  }
  // Counted in polls rather than on the clock: a shutdown wait, bounded even on a ManualClock.
  constexpr milliseconds kPoll{10};
  for (milliseconds waited{0}; !session_ended_ && waited < timeout; waited += kPoll) {
    transport::Poller poller;
    const size_t item = poller.Add(*socket_);
    auto ready = poller.Wait(kPoll);
    if (!ready.ok()) return false;
    if (poller.Ready(item) && !Receive().ok()) return false;
  }
  spdlog::debug("event=bye actor_id={} ended={}", options_.hello.actor_id(), session_ended_);
  return session_ended_;
}

Status Delivery::HandleTimers() {
  const Clock::TimePoint now = clock_->Now();
  if (state_ == State::kHandshaking) {
    // Said at the default log level: without it an actor whose learner is down (or whose
    // --learner names no learner) waits in silence.
    if (unanswered_since_ && now >= next_no_learner_warning_) {
      ++counters_.no_learner_warnings;
      spdlog::warn("event=no_learner endpoint={} waited_s={} queued_batches={} reason={}",
                   options_.endpoint,
                   duration_cast<std::chrono::seconds>(now - *unanswered_since_).count(),
                   queue_.size(), LogValue("no reply to the Hello; is the learner running there?"));
      next_no_learner_warning_ = now + kNoLearnerWarnEvery;
    }
    if (unanswered_since_ && options_.connect_timeout.count() > 0 &&
        now - *unanswered_since_ >= options_.connect_timeout) {
      gave_up_ = true;
      return Status::Unavailable(
          "no reply from the learner at " + options_.endpoint + " for " +
          std::to_string(duration_cast<std::chrono::seconds>(now - *unanswered_since_).count()) +
          " s (--connect-timeout); " + std::to_string(queue_.size()) +
          " batches unacknowledged. Is the learner running, and is the endpoint (and CURVE "
          "key) right?");
    }
    if (now - hello_sent_at_ >= options_.hello_timeout) return Renew();
    return Status::Ok();
  }
  if (unsent_from_ > 0 && now - queue_.front().sent_at >= AckTimeout()) {
    spdlog::warn("event=ack_timeout sequence={} waited_ms={} queued={}", queue_.front().sequence,
                 duration_cast<milliseconds>(now - queue_.front().sent_at).count(),
                 queue_.size());
    ack_timeout_scale_ = std::min(ack_timeout_scale_ * 2, 8);
    return Renew();
  }
  if (stalled_since_ && now - *stalled_since_ >= AckTimeout()) {
    spdlog::warn("event=send_stalled waited_ms={} queued={}",
                 duration_cast<milliseconds>(now - *stalled_since_).count(), queue_.size());
    return Renew();
  }
  MIMIC_RETURN_IF_ERROR(SendQueued());
  if (now - last_send_ >= options_.heartbeat_interval) {
    proto::ActorToLearner message;
    proto::Heartbeat* h = message.mutable_heartbeat();
    h->set_schema_version(proto::kSchemaVersion);
    h->set_actor_id(options_.hello.actor_id());
    h->set_unix_ms(UnixMs());
    h->set_transitions_sent(counters_.acked_transitions);
    std::string bytes;
    MIMIC_RETURN_IF_ERROR(proto::Encode(message, &bytes));
    bool sent = false;
    MIMIC_RETURN_IF_ERROR(SendEncoded(bytes, &sent));
    if (sent) ++counters_.heartbeats;
    last_send_ = now;  // an unsendable heartbeat is not retried before the next interval
  }
  return Status::Ok();
}

}  // namespace mimic::actor
