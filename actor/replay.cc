#include "actor/replay.h"

#include <spdlog/spdlog.h>

#include <utility>

#include "actor/hello.h"
#include "actor/recorded_stream.h"
#include "common/core/logging.h"

namespace mimic::actor {
namespace {

using std::chrono::milliseconds;

void Relabel(uint64_t actor_id, proto::TransitionBatch* batch) {
  batch->set_actor_id(actor_id);
  for (proto::Transition& t : *batch->mutable_transitions()) t.set_actor_id(actor_id);
  for (proto::TrialEnd& e : *batch->mutable_trial_ends()) e.set_actor_id(actor_id);
}

}  // namespace

Result<ReplayResult> Replay(transport::Context& context, const ReplayOptions& options,
                            const StopFn& stop) {
  ReplayResult result;
  auto reader = StreamReader::Open(options.file);
  if (!reader.ok()) return reader.status();
  proto::TransitionBatch batch;
  auto more = (*reader)->Next(&batch);
  if (!more.ok()) return more.status();
  if (!*more) {
    result.complete = true;
    result.bad_frames = (*reader)->skipped();
    return result;  // an empty stream: nothing to deliver
  }
  const uint64_t actor_id = options.actor_id.value_or(batch.actor_id());
  if (actor_id == 0) {
    return Status::InvalidArgument(options.file +
                                   ": the recording's actor id is 0; give --actor-id");
  }

  DeliveryOptions d = options.delivery;
  d.endpoint = options.learner;
  d.max_queue = options.queue;
  // What the stream holds, read off its first transition.
  d.hello = MakeHello(actor_id, "replay",
                      batch.transitions_size() > 0 ? KindOf(batch.transitions(0)) : StreamKind{});
  auto delivery = Delivery::Create(context, std::move(d));
  if (!delivery.ok()) return delivery.status();
  auto reply = (*delivery)->ConnectUntil(stop);
  if (!reply.ok()) return reply.status();

  uint64_t last_sequence = reply->stored_sequence;
  bool stopped = false;
  while (*more || !(*delivery)->idle()) {
    if (stop && stop()) {
      stopped = true;
      break;
    }
    while (*more && !(*delivery)->full()) {
      ++result.batches;
      result.transitions += static_cast<uint64_t>(batch.transitions_size());
      if (batch.sequence() <= reply->stored_sequence) {
        ++result.stored;
      } else if (batch.sequence() <= last_sequence) {
        ++result.out_of_order;
        spdlog::warn("event=out_of_order sequence={} after={}", batch.sequence(), last_sequence);
      } else {
        if (options.actor_id) Relabel(actor_id, &batch);
        MIMIC_RETURN_IF_ERROR((*delivery)->Enqueue(batch));
        last_sequence = batch.sequence();
      }
      more = (*reader)->Next(&batch);
      if (!more.ok()) return more.status();
    }
    MIMIC_RETURN_IF_ERROR((*delivery)->Pump(milliseconds(100)));
  }
  if (stopped) {
    Clock* clock = (*delivery)->clock();
    const Clock::TimePoint deadline = clock->Now() + options.shutdown_grace;
    while (!(*delivery)->idle() && clock->Now() < deadline) {
      MIMIC_RETURN_IF_ERROR((*delivery)->Pump(milliseconds(50)));
    }
  }
  if (!(*reader)->stop_reason().empty()) {
    spdlog::warn("event=stream_truncated file={} reason={}", options.file,
                 LogValue((*reader)->stop_reason()));
  }
  result.bad_frames = (*reader)->skipped();
  result.complete = !stopped && (*delivery)->idle();
  result.delivery = (*delivery)->counters();
  (*delivery)->Close(milliseconds(200));  // the actor id is free again at once
  return result;
}

}  // namespace mimic::actor
