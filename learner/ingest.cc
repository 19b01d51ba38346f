#include "learner/ingest.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "common/core/logging.h"
#include "common/env/task.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

using transport::Message;
using transport::Wait;

constexpr std::chrono::milliseconds kPollTimeout{50};
// How often lapsed sessions are looked for (they may outlive the timeout by this much).
constexpr std::chrono::seconds kExpiryEvery{1};
// Lapsed sessions logged one by one per sweep; the rest are summed in one line.
constexpr size_t kLapsedLinesPerSweep = 20;

// The codec's error names what is wrong; the reason is the short kind of it.
std::string DecodeReason(const Status& st) {
  const std::string& m = st.message();
  if (m.find("exceeds the limit") != std::string::npos) return "oversized";
  if (m.find("schema_version") != std::string::npos) return "schema_version";
  return "malformed";
}

// "host=alpha pid=123", both as log values.
std::string PeerName(const Peer& peer) {
  return "host=" + LogValue(peer.host) + " pid=" + std::to_string(peer.pid);
}

const char* OutcomeName(SessionTable::Outcome outcome) {
  switch (outcome) {
    case SessionTable::Outcome::kOpened:
      return "opened";
    case SessionTable::Outcome::kResumed:
      return "resumed";
    case SessionTable::Outcome::kTakenOver:
      return "taken_over";
    case SessionTable::Outcome::kConflict:
      return "conflict";
    case SessionTable::Outcome::kFull:
      return "full";
  }
  return "?";
}

nlohmann::json ReportJson(const proto::EvalReport& r) {
  const double trials = r.trials() > 0 ? r.trials() : 1;
  return {{"snapshot_version", r.snapshot_version()},
          {"samples_seen", r.samples_seen()},
          {"epoch", r.epoch()},
          {"trials", r.trials()},
          {"goals", r.goals()},
          {"goal_pct", 100.0 * r.goals() / trials},
          {"captured", r.captured()},
          {"out_of_bounds", r.out_of_bounds()},
          {"out_of_time", r.out_of_time()},
          {"mean_steps", r.mean_steps()},
          {"mean_goal_steps", r.mean_goal_steps()},
          {"eval_seconds", r.eval_seconds()},
          {"evaluator_id", r.evaluator_id()},
          {"task", proto::Task_Name(r.task())}};
}

}  // namespace

Ingest::Ingest(const IngestOptions& options, const StateFolder* folder, storage::DatasetLog* log,
               net::Dataset* dataset, IngestState state, transport::Socket router,
               std::optional<transport::Socket> reports)
    : options_(options),
      folder_(folder),
      log_(log),
      dataset_(dataset),
      router_(std::move(router)),
      reports_(std::move(reports)),
      clock_(options.clock != nullptr ? options.clock : Clock::Steady()),
      sessions_(options.sessions),
      last_expiry_(clock_->Now()),
      stored_(std::move(state.stored)),
      next_trial_(std::move(state.next_trial_ids)),
      last_assigned_actor_id_(state.last_assigned_actor_id) {
  router_item_ = poller_.Add(router_);
  if (reports_) reports_item_ = poller_.Add(*reports_);
  group_.resize(static_cast<size_t>(options_.max_group_batches));
  feeding_.resize(group_.size());
  committed_.records = log_->record_count();
  committed_.bytes = log_->size_bytes();
  for (const auto& [actor, sequence] : log_->cursors()) committed_.cursors[actor] = sequence;
}

CommitPoint Ingest::committed() const {
  std::lock_guard lock(mu_);
  return committed_;
}

IngestCounters Ingest::counters() const {
  std::lock_guard lock(mu_);
  return counters_;
}

std::map<std::string, uint64_t> Ingest::refusals() const {
  std::lock_guard lock(mu_);
  return refusals_;
}

Status Ingest::Run(const std::atomic<bool>& stop) {
  last_stats_ = std::chrono::steady_clock::now();
  feeder_stop_ = false;
  std::thread feeder([this] { Feed(); });
  Status status = Serve(stop);
  // The Dataset holds everything committed once Run returns.
  WaitForFeeder();
  {
    std::lock_guard lock(feed_mu_);
    feeder_stop_ = true;
  }
  feed_cv_.notify_all();
  feeder.join();
  return status.ok() ? failure_ : status;
}

Status Ingest::Serve(const std::atomic<bool>& stop) {
  while (!stop.load() && failure_.ok()) {
    Result<int> ready = poller_.Wait(kPollTimeout);
    if (!ready.ok()) return ready.status();
    if (reports_ && poller_.Ready(reports_item_)) {
      while (true) {
        auto in = reports_->Recv(Wait::kDontWait);
        if (!in.ok()) {
          if (in.status().code() != Status::Code::kInvalidArgument) return in.status();
          Refuse(nullptr, 0, 0, false, {"report_frame", in.status().message()});
          continue;
        }
        if (!in->has_value()) break;
        HandleReport(**in);
      }
    }
    // Drain what has arrived (one group), commit it with one fdatasync, then acknowledge it.
    // Replies are bounded too, so a flood of duplicates or refusals is answered as it comes.
    while (failure_.ok() && staged_ < group_.size() && replies_.size() < 4 * group_.size() &&
           log_->staged_bytes() < options_.max_group_bytes) {
      auto in = router_.Recv(Wait::kDontWait);
      if (!in.ok()) {
        // Too many frames or a frame above the socket's limit: consumed and dropped by the
        // socket, with no routing id to answer.
        if (in.status().code() != Status::Code::kInvalidArgument) return in.status();
        Refuse(nullptr, 0, 0, false, {DecodeReason(in.status()) == "oversized" ? "oversized"
                                                                              : "frame_count",
                                      in.status().message()});
        continue;
      }
      if (!in->has_value()) break;
      HandleMessage(**in);
    }
    CommitGroup();
    const auto now = std::chrono::steady_clock::now();
    RollRefusalWindow(now);
    MaybeLogStats(now);
    if (const Clock::TimePoint t = clock_->Now(); t - last_expiry_ >= kExpiryEvery) {
      ExpireSessions(t);
      last_expiry_ = t;
    }
  }
  RollRefusalWindow(std::chrono::steady_clock::time_point::max());
  return failure_;
}

void Ingest::HandleMessage(const Message& message) {
  // Whatever a connection sends, even garbage, shows its process is there.
  if (!message.empty()) sessions_.Heard(std::string(message.frame(0)), clock_->Now());
  // ROUTER frames: routing id, then the one ActorToLearner payload.
  if (message.size() != 2) {
    std::string routing_id(message.frame(0));
    Refuse(&routing_id, 0, 0, false,
           {"frame_count", "expected 2 frames (routing id, payload), got " +
                               std::to_string(message.size())});
    return;
  }
  const std::string routing_id(message.frame(0));
  proto::ActorToLearner& decoded = group_[staged_];
  Status st = proto::DecodeInto(message.frame(1), &decoded, options_.max_message_bytes);
  if (!st.ok()) {
    const std::string reason = DecodeReason(st);
    // A wrong version still parsed: the Ack can say which batch it refuses.
    uint64_t actor = 0, sequence = 0;
    if (reason == "schema_version" && decoded.has_batch()) {
      actor = decoded.batch().actor_id();
      sequence = decoded.batch().sequence();
    } else if (const Session* session = sessions_.Find(routing_id)) {
      actor = session->actor_id;
    }
    Refuse(&routing_id, actor, sequence, reason == "schema_version" && decoded.has_hello(),
           {reason, st.message()});
    return;
  }
  switch (decoded.body_case()) {
    case proto::ActorToLearner::kHello:
      HandleHello(routing_id, decoded.hello());
      break;
    case proto::ActorToLearner::kBatch:
      HandleBatch(routing_id, decoded);
      break;
    case proto::ActorToLearner::kHeartbeat:
      // Heartbeats are never answered, not even a misplaced one (an Ack would look like a
      // batch's); it is only counted. A good one has kept its session live above.
      if (sessions_.Find(routing_id) == nullptr) {
        Refuse(nullptr, decoded.heartbeat().actor_id(), 0, false,
               {"unknown_actor", "heartbeat without a session on this connection"});
      }
      break;
    case proto::ActorToLearner::kBye:
      HandleBye(routing_id, decoded.bye());
      break;
    case proto::ActorToLearner::BODY_NOT_SET:
      break;  // the codec refuses it
  }
}

void Ingest::HandleHello(const std::string& routing_id, const proto::Hello& hello) {
  if (auto refusal = CheckHello(hello, options_.expect)) {
    sessions_.End(routing_id);  // a refused Hello leaves its connection without a session
    PublishSessionCounts();
    Refuse(&routing_id, hello.actor_id(), 0, true, *refusal);
    return;
  }
  const Peer peer{hello.host(), hello.pid(), hello.instance(), hello.role()};
  const Clock::TimePoint now = clock_->Now();
  uint64_t actor_id = hello.actor_id();
  const Session* held = actor_id == 0 ? sessions_.FindProcess(peer) : nullptr;
  // A process that asks again (its first reply was lost) gets the id it was given.
  if (held != nullptr) actor_id = held->actor_id;
  if ((actor_id == 0 || sessions_.FindActor(actor_id) == nullptr) &&
      sessions_.size() >= sessions_.options().max_sessions) {
    ExpireSessions(now);
    if (sessions_.size() >= sessions_.options().max_sessions) {
      Refuse(&routing_id, hello.actor_id(), 0, true,
             {"sessions_full", std::to_string(sessions_.size()) +
                                   " sessions are live, the most this learner keeps "
                                   "(--max-sessions); try again once one ends or lapses"});
      return;
    }
  }
  const bool assigned = actor_id == 0;
  if (assigned) {
    actor_id = AssignActorId();
    if (actor_id == 0) {
      Refuse(&routing_id, 0, 0, true, {"actor_id", "no actor id is left to assign"});
      return;
    }
  }
  const uint64_t stored = log_->StagedSequence(actor_id);
  SessionTable::OpenResult opened = sessions_.Open(routing_id, actor_id, peer, stored, now);
  PublishSessionCounts();
  if (opened.outcome == SessionTable::Outcome::kFull) {
    // Checked above; kept so a table that fills another way still refuses rather than crashes.
    Refuse(&routing_id, hello.actor_id(), 0, true,
           {"sessions_full",
            std::to_string(sessions_.size()) + " sessions are live (--max-sessions)"});
    return;
  }
  if (opened.outcome == SessionTable::Outcome::kConflict) {
    const Session& live = opened.previous;
    Refuse(&routing_id, actor_id, 0, true,
           {"session_conflict",
            "actor " + std::to_string(actor_id) + " has a live session from " +
                PeerName(live.peer) + " (heard " +
                std::to_string(
                    std::chrono::duration_cast<std::chrono::milliseconds>(now - live.last_heard)
                        .count()) +
                " ms ago; a session lapses after " +
                std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                   sessions_.options().timeout)
                                   .count()) +
                " ms without a message); this Hello came from " + PeerName(peer) +
                ": give each actor its own --actor-id, or none to have the learner assign one"});
    return;
  }
  if (opened.outcome == SessionTable::Outcome::kTakenOver) {
    spdlog::warn(
        "event=session_taken_over actor={} session={} {} from_session={} from_{} "
        "silent_ms={}",
        actor_id, opened.session->id, PeerName(peer), opened.previous.id,
        PeerName(opened.previous.peer),
        std::chrono::duration_cast<std::chrono::milliseconds>(now - opened.previous.last_heard)
            .count());
  }
  if (assigned) {
    std::lock_guard lock(mu_);
    ++counters_.actor_ids_assigned;
  }
  spdlog::info(
      "event=hello actor={} role={} host={} pid={} stored_sequence={} session={} "
      "session_start={} assigned={}",
      actor_id, LogValue(hello.role()), LogValue(hello.host()), hello.pid(), stored,
      opened.session->id, OutcomeName(opened.outcome), assigned);
  Reply reply;
  reply.routing_id = routing_id;
  reply.hello = true;
  reply.actor_id = actor_id;
  reply.session_id = opened.session->id;
  replies_.push_back(std::move(reply));
}

void Ingest::HandleBatch(const std::string& routing_id, proto::ActorToLearner& message) {
  const proto::TransitionBatch& batch = message.batch();
  Session* session = sessions_.Find(routing_id);
  if (session == nullptr) {
    // The actor says Hello again on a fresh connection and resends (actor/delivery.h). When the
    // actor has a session on another connection, this is most likely a batch its old
    // connection still carried after it reconnected: expected after a network cut, and the
    // batch is (or will be) stored through the new connection. Said so, for the operator.
    const bool elsewhere = sessions_.FindActor(batch.actor_id()) != nullptr;
    Refuse(&routing_id, batch.actor_id(), batch.sequence(), false,
           {"unknown_actor",
            elsewhere
                ? "no session on this connection, but actor " + std::to_string(batch.actor_id()) +
                      " has one on another: a batch from a connection it has since "
                      "replaced (expected after a reconnect; it resends on the new one)"
                : "no session on this connection (no Hello before the batch, or the "
                  "session ended or lapsed): say Hello again"});
    return;
  }
  if (session->actor_id != batch.actor_id()) {
    Refuse(&routing_id, batch.actor_id(), batch.sequence(), false,
           {"actor_mismatch", "batch.actor_id " + std::to_string(batch.actor_id()) +
                                  " is not the session's " + std::to_string(session->actor_id)});
    return;
  }
  {
    std::lock_guard lock(mu_);
    counters_.tuples_received += static_cast<uint64_t>(batch.transitions_size());
  }
  const uint64_t actor = batch.actor_id(), sequence = batch.sequence();
  if (sequence == 0) {
    Refuse(&routing_id, actor, 0, false, {"sequence", "batch.sequence is 0; sequences start at 1"});
    return;
  }
  Reply reply;
  reply.routing_id = routing_id;
  reply.actor_id = actor;
  reply.sequence = sequence;
  reply.session_id = session->id;
  const uint64_t stored = log_->StagedSequence(actor);
  const uint64_t window = options_.expect.sequence_window;
  switch (Admit(sequence, stored, stored_.Contains(actor, sequence), session->cursor, window)) {
    case Admission::kDuplicate: {
      // Delivery is at least once: a resent batch is acknowledged again, stored once.
      reply.duplicate = true;
      replies_.push_back(std::move(reply));
      std::lock_guard lock(mu_);
      ++counters_.duplicates;
      return;
    }
    case Admission::kBehind:
      Refuse(&routing_id, actor, sequence, false,
             {"sequence_behind", "batch " + std::to_string(sequence) + " of actor " +
                                     std::to_string(actor) + " is at or below its stored cursor " +
                                     std::to_string(stored) +
                                     " but was never stored (refused or skipped earlier); the "
                                     "log takes each actor's batches in ascending order only"});
      return;
    case Admission::kOutOfWindow:
      Refuse(&routing_id, actor, sequence, false,
             {"sequence_out_of_window",
              "batch " + std::to_string(sequence) + " of actor " + std::to_string(actor) +
                  " is more than " + std::to_string(window) + " above the session's cursor " +
                  std::to_string(std::max(stored, session->cursor)) +
                  " (--sequence-window); a restarted actor goes on from the Hello's sequence"});
      return;
    case Admission::kAdmit:
      break;
  }
  // From here the sequence is answered, stored or refused: the window moves past it.
  session->cursor = std::max(session->cursor, sequence);
  if (auto refusal = CheckBatch(batch, options_.expect)) {
    Refuse(&routing_id, batch.actor_id(), batch.sequence(), false, *refusal);
    return;
  }
  // The log's records are the Dataset's samples (it may still be copying the last group in).
  const uint64_t after = log_->record_count() + log_->staged_records() +
                         static_cast<uint64_t>(batch.transitions_size());
  if (after > dataset_->capacity()) {
    Refuse(&routing_id, batch.actor_id(), batch.sequence(), false,
           {"dataset_full", "the dataset holds its capacity of " +
                                std::to_string(dataset_->capacity()) +
                                " tuples; a learner with a larger --capacity or --memory-budget "
                                "takes more"});
    return;
  }
  const uint64_t before = after - static_cast<uint64_t>(batch.transitions_size());
  if (options_.collect_until > 0 && before >= options_.collect_until) {
    Refuse(
        &routing_id, batch.actor_id(), batch.sequence(), false,
        {"collection_done", "the learner collected its " + std::to_string(options_.collect_until) +
                                " tuples (--stop-after-tuples) and takes no more"});
    return;
  }
  const bool stores = batch.transitions_size() > 0;  // an empty batch leaves no record
  Status st = log_->Stage(batch);
  if (st.code() == Status::Code::kOutOfRange) {
    // The group is full in bytes: commit it without this message (at index staged_), then
    // this batch starts the next group at index 0.
    proto::ActorToLearner current;
    current.Swap(&group_[staged_]);
    CommitGroup();
    if (!failure_.ok()) return;
    group_[0].Swap(&current);
    st = log_->Stage(group_[0].batch());
  }
  if (st.code() == Status::Code::kInvalidArgument) {
    Refuse(&routing_id, actor, sequence, false, {"stage", st.message()});
    return;
  }
  if (!st.ok()) {
    failure_ = st;
    return;
  }
  if (stores) stored_.Add(actor, sequence);
  ++staged_;
  replies_.push_back(std::move(reply));
}

void Ingest::HandleBye(const std::string& routing_id, const proto::Bye& bye) {
  const Session* session = sessions_.Find(routing_id);
  if (session == nullptr) {
    // Nothing to end; like a heartbeat, not answered.
    Refuse(nullptr, bye.actor_id(), 0, false,
           {"unknown_actor", "Bye without a session on this connection"});
    return;
  }
  Reply reply;
  reply.routing_id = routing_id;
  reply.actor_id = session->actor_id;
  reply.session_id = session->id;
  reply.session_ended = true;
  spdlog::info("event=bye actor={} session={} {}", session->actor_id, session->id,
               PeerName(session->peer));
  sessions_.End(routing_id);
  PublishSessionCounts();
  replies_.push_back(std::move(reply));
}

uint64_t Ingest::AssignActorId() {
  uint64_t id = last_assigned_actor_id_;
  do {
    ++id;
  } while (id != 0 && (id == env::kEvaluationStream || stored_.Knows(id) ||
                       sessions_.FindActor(id) != nullptr));
  if (id == 0) return 0;  // every id above the last assigned one is taken
  last_assigned_actor_id_ = id;
  actor_ids_dirty_ = true;
  return id;
}

void Ingest::ExpireSessions(Clock::TimePoint now) {
  const std::vector<Session> lapsed = sessions_.Expire(now);
  if (lapsed.empty()) return;
  for (size_t i = 0; i < lapsed.size() && i < kLapsedLinesPerSweep; ++i) {
    const Session& s = lapsed[i];
    spdlog::info("event=session_lapsed actor={} session={} {} silent_ms={}", s.actor_id, s.id,
                 PeerName(s.peer),
                 std::chrono::duration_cast<std::chrono::milliseconds>(now - s.last_heard).count());
  }
  if (lapsed.size() > kLapsedLinesPerSweep) {
    spdlog::info("event=sessions_lapsed count={} unlogged={} live={}", lapsed.size(),
                 lapsed.size() - kLapsedLinesPerSweep, sessions_.size());
  }
  {
    std::lock_guard lock(mu_);
    counters_.sessions_lapsed += lapsed.size();
  }
  PublishSessionCounts();
}

void Ingest::PublishSessionCounts() {
  std::lock_guard lock(mu_);
  counters_.sessions = sessions_.size();
  counters_.session_routes = sessions_.routes();
}

void Ingest::HandleReport(const Message& message) {
  proto::EvalReport report;
  Status st = message.size() == 1
                  ? proto::DecodeInto(message.frame(0), &report, options_.max_message_bytes)
                  : Status::InvalidArgument("EvalReport: expected 1 frame, got " +
                                            std::to_string(message.size()));
  if (!st.ok()) {
    Refuse(nullptr, 0, 0, false, {"report_" + DecodeReason(st), st.message()});
    return;
  }
  const double goal_pct = report.trials() > 0 ? 100.0 * report.goals() / report.trials() : 0.0;
  spdlog::info(
      "event=report version={} samples_seen={} epoch={} trials={} goal_pct={:.1f} captured={} "
      "out_of_bounds={} out_of_time={} evaluator={}",
      report.snapshot_version(), report.samples_seen(), report.epoch(), report.trials(), goal_pct,
      report.captured(), report.out_of_bounds(), report.out_of_time(),
      LogValue(report.evaluator_id()));
  if (Status written = folder_->AppendReport(ReportJson(report)); !written.ok()) {
    spdlog::warn("event=report_write_failed path={} error={}", folder_->reports_log(),
                 LogValue(written.ToString()));
  }
  std::lock_guard lock(mu_);
  ++counters_.reports;
}

void Ingest::CommitGroup() {
  if (staged_ == 0 && replies_.empty()) return;
  if (actor_ids_dirty_) {
    // Before any Ack names an assigned id: after a crash it is never handed out again.
    if (Status st = folder_->WriteLastAssignedActorId(last_assigned_actor_id_); !st.ok()) {
      spdlog::error("event=actor_ids_write_failed path={} error={}", LogValue(folder_->actor_ids()),
                    LogValue(st.ToString()));
      failure_ = st;
      staged_ = 0;
      replies_.clear();
      return;
    }
    actor_ids_dirty_ = false;
  }
  if (Status st = log_->Commit(); !st.ok()) {
    // Nothing of the group is on disk (the log rolled it back) and nothing was acknowledged.
    spdlog::error("event=commit_failed batches={} error={}", staged_, LogValue(st.ToString()));
    failure_ = st;
    staged_ = 0;
    replies_.clear();
    return;
  }
  // The commit point first: the Dataset never holds a tuple the published point does not cover,
  // so a checkpoint's dataset_records is never below what its epoch drew from.
  uint64_t tuples = 0;
  {
    std::lock_guard lock(mu_);
    committed_.records = log_->record_count();
    committed_.bytes = log_->size_bytes();
    for (size_t i = 0; i < staged_; ++i) {
      const uint64_t actor = group_[i].batch().actor_id();
      committed_.cursors[actor] = log_->CommittedSequence(actor);
      tuples += static_cast<uint64_t>(group_[i].batch().transitions_size());
    }
    counters_.tuples += tuples;
    counters_.batches += staged_;
    if (staged_ > 0) ++counters_.commits;
    if (options_.collect_until > 0 && !counters_.collection_done &&
        committed_.records >= options_.collect_until) {
      counters_.collection_done = true;
      spdlog::info("event=collection_done dataset={} stop_after_tuples={}", committed_.records,
                   options_.collect_until);
    }
  }
  for (size_t i = 0; i < staged_; ++i) {
    const proto::TransitionBatch& batch = group_[i].batch();
    uint64_t& next_trial = next_trial_[batch.actor_id()];
    for (const proto::Transition& t : batch.transitions()) {
      next_trial = std::max(next_trial, t.trial_id() + 1);
    }
  }
  // Durable now: acknowledge, then hand the tuples to the feeder thread, which copies them into
  // the Dataset (first touches of new memory, the slowest part of ingest) while this thread
  // receives, stages and fsyncs the next group.
  SendReplies();
  // The group goes to the feeder; its previous group's messages come back for reuse.
  WaitForFeeder();
  {
    std::lock_guard lock(feed_mu_);
    std::swap(group_, feeding_);
    feeding_count_ = staged_;
    feed_pending_ = true;
  }
  feed_cv_.notify_all();
  staged_ = 0;
}

void Ingest::WaitForFeeder() {
  std::unique_lock lock(feed_mu_);
  feed_cv_.wait(lock, [this] { return !feed_pending_; });
  if (!feed_status_.ok() && failure_.ok()) failure_ = feed_status_;
}

void Ingest::Feed() {
  std::unique_lock lock(feed_mu_);
  while (true) {
    feed_cv_.wait(lock, [this] { return feed_pending_ || feeder_stop_; });
    if (!feed_pending_) return;  // stopping, nothing left
    lock.unlock();
    Status status = Status::Ok();
    for (size_t i = 0; i < feeding_count_ && status.ok(); ++i) {
      for (const proto::Transition& t : feeding_[i].batch().transitions()) {
        status = dataset_->Add(t.features().data(), static_cast<int>(t.action()),
                               t.params().data());
        if (!status.ok()) break;
      }
      if (status.ok() && options_.on_stored) options_.on_stored(feeding_[i].batch());
    }
    lock.lock();
    if (!status.ok()) {
      // Validation admits only what the Dataset takes; a mismatch would misalign log and
      // Dataset, so the learner stops rather than train on the wrong indices.
      feed_status_ = Status::FailedPrecondition("dataset refused a validated tuple: " +
                                                status.message());
    }
    feed_pending_ = false;
    feed_cv_.notify_all();
  }
}

}  // namespace mimic::learner
