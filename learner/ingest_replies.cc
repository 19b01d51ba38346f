// Ingest's side of the conversation that goes back out or to the log: refusals (counted, and
// logged at most kRefusalLinesPerSecond a second), the Acks of a committed group, and the
// periodic event=ingest line. learner/ingest.cc receives, stages and commits.
#include <spdlog/spdlog.h>

#include "common/core/logging.h"
#include "learner/ingest.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

using transport::Wait;

constexpr int kRefusalLinesPerSecond = 20;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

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

void Ingest::Refuse(const std::string* routing_id, uint64_t actor_id, uint64_t sequence, bool hello,
                    const Refusal& refusal) {
  {
    std::lock_guard lock(mu_);
    ++counters_.refused;
    ++refusals_[refusal.reason];
  }
  const auto now = std::chrono::steady_clock::now();
  RollRefusalWindow(now);
  // The batches in flight when a collection ends are expected, not a fault (counted all the same).
  if (refusal.reason == "collection_done") {
    spdlog::debug("event=refused reason={} actor={} sequence={}", refusal.reason, actor_id,
                  sequence);
  } else if (++refusal_lines_ <= kRefusalLinesPerSecond) {
    spdlog::warn("event=refused reason={} actor={} sequence={} detail={}", refusal.reason, actor_id,
                 sequence, LogValue(refusal.detail));
  }
  if (routing_id == nullptr) return;
  Reply reply;
  reply.routing_id = *routing_id;
  if (const Session* session = sessions_.Find(*routing_id)) reply.session_id = session->id;
  reply.hello = hello;
  reply.actor_id = actor_id;
  reply.sequence = sequence;
  reply.accepted = false;
  reply.error = refusal.reason + ": " + refusal.detail;
  replies_.push_back(std::move(reply));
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
    ack.set_session_id(r.session_id);
    ack.set_session_ended(r.session_ended);
    ack.set_collect_until(options_.collect_until);
    if (options_.dagger.on() && options_.dagger_round) {
      const uint32_t round = options_.dagger_round();
      ack.set_dagger_round(round);
      ack.set_round_collect_until(options_.dagger.CollectUntil(round));
    }
    if (r.hello) {
      ack.set_session_timeout_ms(static_cast<uint32_t>(
          std::chrono::duration_cast<std::chrono::milliseconds>(sessions_.options().timeout)
              .count()));
    }
    if (r.hello && r.accepted) {
      ack.set_sequence_window(options_.expect.sequence_window);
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
  spdlog::info(
      "event=ingest tuples={} tuples_per_s={:.0f} actors={} refused={} duplicates={} batches={} "
      "commits={} dataset={} acks_lost={}",
      c.tuples, static_cast<double>(c.tuples - last_stats_tuples_) / elapsed, sessions_.size(),
      c.refused, c.duplicates, c.batches, c.commits, log_->record_count(), c.acks_lost);
  last_stats_ = now;
  last_stats_tuples_ = c.tuples;
}

}  // namespace mimic::learner
