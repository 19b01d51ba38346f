#include "python/dataset_arrays.h"

#include "common/storage/dataset_log.h"
#include "common/storage/file_system.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"
#include "proto/mimic.pb.h"

namespace mimic::python {
namespace {

// Appends one transition's columns; kInvalidArgument when its sizes do not fit the first's.
Status Append(const proto::Transition& t, uint64_t batch_sequence, const std::string& where,
              DatasetArrays* out) {
  if (out->records == 0) out->feature_size = t.features_size();
  if (t.features_size() != out->feature_size) {
    return Status::InvalidArgument(where + " has " + std::to_string(t.features_size()) +
                                   " features, the first " + std::to_string(out->feature_size));
  }
  if (t.params_size() != 6) {
    return Status::InvalidArgument(where + " has " + std::to_string(t.params_size()) +
                                   " parameters, not 6");
  }
  out->features.insert(out->features.end(), t.features().begin(), t.features().end());
  out->params.insert(out->params.end(), t.params().begin(), t.params().end());
  out->actions.push_back(static_cast<uint8_t>(t.action()));
  out->actor_ids.push_back(t.actor_id());
  out->trial_ids.push_back(t.trial_id());
  out->steps.push_back(t.step());
  out->acting_versions.push_back(t.acting_version());
  out->executors.push_back(static_cast<uint8_t>(t.executor()));
  out->batch_sequences.push_back(batch_sequence);
  ++out->records;
  return Status::Ok();
}

}  // namespace

Result<DatasetArrays> ReadDatasetArrays(const std::string& path) {
  DatasetArrays out;
  storage::DatasetLogRecovery recovery;
  const Status st = storage::ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& r) {
        return Append(r.transition(), r.batch_sequence(), "record " + std::to_string(r.index()),
                      &out);
      },
      &recovery);
  if (!st.ok()) return st;  // a missing file is the reader's kNotFound
  if (recovery.tail_is_damage) {
    return Status::Corruption(path + ": " + recovery.tail_damage +
                              " (the learner recovers such a log at its next start, keeping the "
                              "intact records; read it after that)");
  }
  out.dropped_bytes = recovery.dropped_bytes;
  return out;
}

Result<DatasetArrays> ReadStreamArrays(const std::string& path, uint64_t* skipped_batches) {
  storage::RecordFileOptions options;
  options.content = storage::kTransitionStreamContent;
  auto reader = storage::RecordReader::Open(path, options, storage::FileSystem::Default());
  if (!reader.ok()) return reader.status();
  DatasetArrays out;
  *skipped_batches = 0;
  proto::TransitionBatch batch;
  while (true) {
    std::string_view payload;
    auto more = (*reader)->Next(&payload);
    if (!more.ok()) return more.status();
    if (!*more) break;
    if (!proto::DecodeInto(payload, &batch).ok()) {
      ++*skipped_batches;
      continue;
    }
    for (const proto::Transition& t : batch.transitions()) {
      MIMIC_RETURN_IF_ERROR(Append(
          t, batch.sequence(),
          "batch " + std::to_string(batch.sequence()) + " step " + std::to_string(t.step()), &out));
    }
  }
  auto size = storage::FileSystem::Default()->FileSize(path);
  if (size.ok() && *size > (*reader)->valid_bytes())
    out.dropped_bytes = *size - (*reader)->valid_bytes();
  return out;
}

}  // namespace mimic::python
