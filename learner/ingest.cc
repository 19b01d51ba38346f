#include "learner/ingest.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "common/core/logging.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

using transport::Message;
using transport::Wait;

constexpr int kRefusalLinesPerSecond = 20;
constexpr std::chrono::milliseconds kPollTimeout{50};

// The codec's error names what is wrong; the reason is the short kind of it.
std::string DecodeReason(const Status& st) {
  const std::string& m = st.message();
  if (m.find("exceeds the limit") != std::string::npos) return "oversized";
  if (m.find("schema_version") != std::string::npos) return "schema_version";
  return "malformed";
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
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
               net::Dataset* dataset, std::unordered_map<uint64_t, uint64_t> next_trial_ids,
               transport::Socket router, std::optional<transport::Socket> reports)
    : options_(options),
      folder_(folder),
      log_(log),
      dataset_(dataset),
      router_(std::move(router)),
      reports_(std::move(reports)),
      next_trial_(std::move(next_trial_ids)) {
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
  }
  RollRefusalWindow(std::chrono::steady_clock::time_point::max());
  return failure_;
}

void Ingest::HandleMessage(const Message& message) {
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
    } else if (auto s = sessions_.find(routing_id); s != sessions_.end()) {
      actor = s->second;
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
      // batch's); it is only counted.
      if (!sessions_.contains(routing_id)) {
        Refuse(nullptr, decoded.heartbeat().actor_id(), 0, false,
               {"unknown_actor", "heartbeat before Hello on this connection"});
      }
      break;
    case proto::ActorToLearner::BODY_NOT_SET:
      break;  // the codec refuses it
  }
}

void Ingest::HandleHello(const std::string& routing_id, const proto::Hello& hello) {
  if (auto refusal = CheckHello(hello, options_.expect)) {
    sessions_.erase(routing_id);
    Refuse(&routing_id, hello.actor_id(), 0, true, *refusal);
    return;
  }
  // One connection per actor: a Hello on a new connection retires the actor's older ones (an
  // actor renews its socket after an ack timeout), so the session table stays one per actor.
  std::erase_if(sessions_, [&](const auto& session) {
    return session.second == hello.actor_id() && session.first != routing_id;
  });
  sessions_[routing_id] = hello.actor_id();
  spdlog::info("event=hello actor={} role={} host={} pid={} stored_sequence={}", hello.actor_id(),
               LogValue(hello.role()), LogValue(hello.host()), hello.pid(),
               log_->StagedSequence(hello.actor_id()));
  Reply reply;
  reply.routing_id = routing_id;
  reply.hello = true;
  reply.actor_id = hello.actor_id();
  replies_.push_back(std::move(reply));
}

void Ingest::HandleBatch(const std::string& routing_id, proto::ActorToLearner& message) {
  const proto::TransitionBatch& batch = message.batch();
  const auto session = sessions_.find(routing_id);
  if (session == sessions_.end()) {
    Refuse(&routing_id, batch.actor_id(), batch.sequence(), false,
           {"unknown_actor", "no Hello on this connection before the batch"});
    return;
  }
  if (session->second != batch.actor_id()) {
    Refuse(&routing_id, batch.actor_id(), batch.sequence(), false,
           {"actor_mismatch", "batch.actor_id " + std::to_string(batch.actor_id()) +
                                  " is not the Hello's " + std::to_string(session->second)});
    return;
  }
  Reply reply;
  reply.routing_id = routing_id;
  reply.actor_id = batch.actor_id();
  reply.sequence = batch.sequence();
  if (batch.sequence() != 0 && batch.sequence() <= log_->StagedSequence(batch.actor_id())) {
    // Delivery is at least once: a resent batch is acknowledged again, stored once.
    reply.duplicate = true;
    replies_.push_back(std::move(reply));
    std::lock_guard lock(mu_);
    ++counters_.duplicates;
    return;
  }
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
                                std::to_string(dataset_->capacity()) + " tuples"});
    return;
  }
  const uint64_t actor = batch.actor_id(), sequence = batch.sequence();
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
  ++staged_;
  replies_.push_back(std::move(reply));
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

void Ingest::RollRefusalWindow(std::chrono::steady_clock::time_point now) {
  if (now - refusal_window_ < std::chrono::seconds(1)) return;
  if (refusal_lines_ > kRefusalLinesPerSecond) {
    // The refusals of a flood that got no line of their own are still accounted for.
    spdlog::warn("event=refused_unlogged count={} (at most {} event=refused lines a second)",
                 refusal_lines_ - kRefusalLinesPerSecond, kRefusalLinesPerSecond);
  }
  refusal_window_ = now;
  refusal_lines_ = 0;
}

void Ingest::Refuse(const std::string* routing_id, uint64_t actor_id, uint64_t sequence,
                    bool hello, const Refusal& refusal) {
  {
    std::lock_guard lock(mu_);
    ++counters_.refused;
    ++refusals_[refusal.reason];
  }
  const auto now = std::chrono::steady_clock::now();
  RollRefusalWindow(now);
  if (++refusal_lines_ <= kRefusalLinesPerSecond) {
    spdlog::warn("event=refused reason={} actor={} sequence={} detail={}", refusal.reason,
                 actor_id, sequence, LogValue(refusal.detail));
  }
  if (routing_id == nullptr) return;
  Reply reply;
  reply.routing_id = *routing_id;
  reply.hello = hello;
  reply.actor_id = actor_id;
  reply.sequence = sequence;
  reply.accepted = false;
  reply.error = refusal.reason + ": " + refusal.detail;
  replies_.push_back(std::move(reply));
}

void Ingest::CommitGroup() {
  if (staged_ == 0 && replies_.empty()) return;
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

void Ingest::SendReplies() {
  proto::LearnerToActor out;
  proto::Ack& ack = *out.mutable_ack();
  uint64_t lost = 0;
  for (const Reply& r : replies_) {
    ack.Clear();
    ack.set_schema_version(proto::kSchemaVersion);
    ack.set_actor_id(r.actor_id);
    ack.set_accepted(r.accepted);
    ack.set_duplicate(r.duplicate);
    ack.set_error(r.error);
    ack.set_dataset_size(log_->record_count());
    if (r.hello && r.accepted) {
      // Everything before the Hello in this connection's stream is committed by now.
      ack.set_sequence(log_->CommittedSequence(r.actor_id));
      auto next = next_trial_.find(r.actor_id);
      ack.set_next_trial_id(next == next_trial_.end() ? 0 : next->second);
    } else {
      ack.set_sequence(r.sequence);
    }
    if (Status st = proto::Encode(out, &scratch_); !st.ok()) {
      spdlog::error("event=ack_encode_failed error={}", LogValue(st.ToString()));
      ++lost;
      continue;
    }
    auto sent = router_.Send({r.routing_id, scratch_}, Wait::kDontWait);
    if (!sent.ok() || !*sent) ++lost;  // the peer is gone or not reading; it resends on reconnect
  }
  replies_.clear();
  if (lost > 0) {
    std::lock_guard lock(mu_);
    counters_.acks_lost += lost;
  }
}

void Ingest::MaybeLogStats(std::chrono::steady_clock::time_point now) {
  if (options_.stats_every_s <= 0) return;
  const double elapsed = Seconds(now - last_stats_);
  if (elapsed < options_.stats_every_s) return;
  IngestCounters c = counters();
  std::unordered_map<uint64_t, bool> actors;
  for (const auto& [routing_id, actor] : sessions_) actors[actor] = true;
  spdlog::info(
      "event=ingest tuples={} tuples_per_s={:.0f} actors={} refused={} duplicates={} batches={} "
      "commits={} dataset={} acks_lost={}",
      c.tuples, static_cast<double>(c.tuples - last_stats_tuples_) / elapsed, actors.size(),
      c.refused, c.duplicates, c.batches, c.commits, log_->record_count(), c.acks_lost);
  last_stats_ = now;
  last_stats_tuples_ = c.tuples;
}

}  // namespace mimic::learner
