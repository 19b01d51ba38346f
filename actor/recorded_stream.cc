#include "actor/recorded_stream.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "common/core/logging.h"
#include "proto/codec.h"

namespace mimic::actor {
namespace {

// Folds one batch into a stream's numbering: its highest sequence and one past its highest trial.
void NoteNumbering(const proto::TransitionBatch& batch, uint64_t* last_sequence,
                   uint64_t* next_trial_id) {
  *last_sequence = std::max(*last_sequence, batch.sequence());
  for (const proto::Transition& t : batch.transitions()) {
    *next_trial_id = std::max(*next_trial_id, t.trial_id() + 1);
  }
  for (const proto::TrialEnd& e : batch.trial_ends()) {
    *next_trial_id = std::max(*next_trial_id, e.trial_id() + 1);
  }
}

storage::RecordFileOptions StreamOptions() {
  storage::RecordFileOptions o;
  o.content = storage::kTransitionStreamContent;
  return o;
}

// The next frame of reader that is a valid TransitionBatch; frames that are not are skipped,
// counted and logged. false at the end of the valid prefix.
Result<bool> NextBatch(storage::RecordReader& reader, proto::TransitionBatch* batch,
                       uint64_t* skipped) {
  while (true) {
    std::string_view payload;
    auto more = reader.Next(&payload);
    if (!more.ok()) return more.status();
    if (!*more) return false;
    Status st = proto::DecodeInto(payload, batch);
    if (st.ok()) return true;
    ++*skipped;
    spdlog::warn("event=bad_record frame={} reason={}", reader.frames(), LogValue(st.message()));
  }
}

}  // namespace

Result<std::unique_ptr<StreamReader>> StreamReader::Open(const std::string& path,
                                                         storage::FileSystem* fs) {
  auto reader = storage::RecordReader::Open(path, StreamOptions(), fs);
  if (!reader.ok()) return reader.status();
  return std::unique_ptr<StreamReader>(new StreamReader(std::move(*reader)));
}

Result<bool> StreamReader::Next(proto::TransitionBatch* batch) {
  return NextBatch(*reader_, batch, &skipped_);
}

Result<std::unique_ptr<StreamRecorder>> StreamRecorder::Open(const std::string& path,
                                                             storage::FileSystem* fs) {
  // Continue the stream after its last valid frame, read through for its numbering.
  uint64_t last_sequence = 0;
  uint64_t next_trial_id = 0;
  storage::RecordFileRecovery recovery;
  auto writer = storage::ContinueRecordFile(
      path, StreamOptions(), /*create=*/true,
      [&](storage::RecordReader& reader) -> Result<uint64_t> {
        proto::TransitionBatch batch;
        uint64_t skipped = 0;
        while (true) {
          auto more = NextBatch(reader, &batch, &skipped);
          if (!more.ok()) return more.status();
          if (!*more) break;
          NoteNumbering(batch, &last_sequence, &next_trial_id);
        }
        if (!reader.stop_reason().empty()) {
          spdlog::warn("event=record_truncated path={} reason={}", path,
                       LogValue(reader.stop_reason()));
        }
        return reader.valid_bytes();
      },
      &recovery, /*lock=*/nullptr, fs);
  if (!writer.ok()) return writer.status();
  std::unique_ptr<StreamRecorder> recorder(new StreamRecorder(std::move(*writer)));
  recorder->last_sequence_ = last_sequence;
  recorder->next_trial_id_ = next_trial_id;
  return recorder;
}

Status StreamRecorder::Write(const proto::TransitionBatch& batch) {
  MIMIC_RETURN_IF_ERROR(writer_->AddMessage(batch));
  MIMIC_RETURN_IF_ERROR(writer_->Flush());
  NoteNumbering(batch, &last_sequence_, &next_trial_id_);
  return Status::Ok();
}

}  // namespace mimic::actor
