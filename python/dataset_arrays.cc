#include "python/dataset_arrays.h"

#include "common/storage/dataset_log.h"
#include "proto/mimic.pb.h"

namespace mimic::python {

Result<DatasetArrays> ReadDatasetArrays(const std::string& path) {
  DatasetArrays out;
  storage::DatasetLogRecovery recovery;
  const Status st = storage::ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& r) {
        const proto::Transition& t = r.transition();
        if (out.records == 0) out.feature_size = t.features_size();
        if (t.features_size() != out.feature_size) {
          return Status::InvalidArgument(
              "record " + std::to_string(r.index()) + " has " + std::to_string(t.features_size()) +
              " features, the first " + std::to_string(out.feature_size));
        }
        if (t.params_size() != 6) {
          return Status::InvalidArgument("record " + std::to_string(r.index()) + " has " +
                                         std::to_string(t.params_size()) + " parameters, not 6");
        }
        out.features.insert(out.features.end(), t.features().begin(), t.features().end());
        out.params.insert(out.params.end(), t.params().begin(), t.params().end());
        out.actions.push_back(static_cast<uint8_t>(t.action()));
        out.actor_ids.push_back(t.actor_id());
        out.trial_ids.push_back(t.trial_id());
        out.steps.push_back(t.step());
        out.acting_versions.push_back(t.acting_version());
        out.executors.push_back(static_cast<uint8_t>(t.executor()));
        out.batch_sequences.push_back(r.batch_sequence());
        ++out.records;
        return Status::Ok();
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

}  // namespace mimic::python
