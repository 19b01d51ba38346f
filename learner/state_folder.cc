#include "learner/state_folder.h"

#include <utility>

#include "common/storage/atomic_file.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

constexpr uint32_t kActorIdsContent = storage::ContentTag("AIDS");

}  // namespace

Result<StateFolder> StateFolder::Create(const std::string& dir, bool fsync,
                                        storage::FileSystem* fs) {
  if (fs == nullptr) fs = storage::FileSystem::Default();
  MIMIC_RETURN_IF_ERROR(fs->CreateDirs(dir + "/snapshots"));
  return StateFolder(dir, fsync, fs);
}

Result<std::optional<proto::Checkpoint>> StateFolder::ReadCheckpoint() const {
  const std::string path = checkpoint();
  auto bytes =
      storage::ReadFramedFile(path, storage::kCheckpointContent, proto::kMaxCheckpointBytes, fs_);
  if (bytes.status().code() == Status::Code::kNotFound) return std::optional<proto::Checkpoint>();
  if (!bytes.ok()) return bytes.status();
  auto decoded = proto::Decode<proto::Checkpoint>(*bytes, proto::kMaxCheckpointBytes);
  if (!decoded.ok()) return Status::Corruption(path + ": " + decoded.status().message());
  return std::optional<proto::Checkpoint>(std::move(*decoded));
}

Status StateFolder::WriteCheckpoint(const proto::Checkpoint& c) const {
  std::string bytes;
  MIMIC_RETURN_IF_ERROR(proto::Encode(c, &bytes, proto::kMaxCheckpointBytes));
  storage::AtomicFileOptions o;
  o.sync = fsync_;
  return storage::WriteFramedFile(checkpoint(), storage::kCheckpointContent, bytes, o, fs_);
}

Status StateFolder::WriteSnapshot(std::string_view encoded, bool final) const {
  storage::AtomicFileOptions o;
  o.sync = fsync_;
  MIMIC_RETURN_IF_ERROR(storage::ReplaceFileAtomically(latest_snapshot(), encoded, o, fs_));
  if (final)
    MIMIC_RETURN_IF_ERROR(storage::ReplaceFileAtomically(final_snapshot(), encoded, o, fs_));
  return Status::Ok();
}

Status StateFolder::AppendTrainLine(const nlohmann::json& line) const {
  return storage::AppendJsonLine(train_log(), line, fs_);
}

Result<storage::JsonLines> StateFolder::ReadTrainLog() const {
  return storage::ReadJsonLines(train_log(), fs_);
}

Status StateFolder::ReplaceTrainLog(const std::vector<std::string>& lines) const {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  storage::AtomicFileOptions o;
  o.sync = fsync_;
  return storage::ReplaceFileAtomically(train_log(), text, o, fs_);
}

Status StateFolder::AppendReport(const nlohmann::json& line) const {
  return storage::AppendJsonLine(reports_log(), line, fs_);
}

Result<uint64_t> StateFolder::ReadLastAssignedActorId() const {
  const std::string path = actor_ids();
  auto bytes = storage::ReadFramedFile(path, kActorIdsContent, 1u << 16, fs_);
  if (bytes.status().code() == Status::Code::kNotFound) return uint64_t{0};
  if (!bytes.ok()) return bytes.status();
  auto decoded = proto::Decode<proto::ActorIdState>(*bytes);
  if (!decoded.ok()) return Status::Corruption(path + ": " + decoded.status().message());
  return decoded->last_assigned();
}

Status StateFolder::WriteLastAssignedActorId(uint64_t id) const {
  proto::ActorIdState state;
  state.set_schema_version(proto::kSchemaVersion);
  state.set_last_assigned(id);
  std::string bytes;
  MIMIC_RETURN_IF_ERROR(proto::Encode(state, &bytes));
  storage::AtomicFileOptions o;
  o.sync = fsync_;
  return storage::WriteFramedFile(actor_ids(), kActorIdsContent, bytes, o, fs_);
}

proto::Checkpoint MakeCheckpoint(net::TrainerState state, const CommitPoint& committed,
                                 uint64_t snapshot_version, proto::WeightSnapshot* average) {
  proto::Checkpoint c;
  c.set_schema_version(proto::kSchemaVersion);
  *c.mutable_weights() = std::move(state.weights);
  *c.mutable_optimizer() = std::move(state.optimizer);
  c.set_epoch(state.epoch);
  c.set_epoch_position(state.epoch_position);
  c.set_epoch_dataset_size(state.epoch_dataset_size);
  *c.mutable_epoch_train_sums() = std::move(state.epoch_train_sums);
  c.set_trainer_seed(state.seed);
  c.set_dataset_records(committed.records);
  c.set_dataset_bytes(committed.bytes);
  for (const auto& [actor, sequence] : committed.cursors) {
    proto::Checkpoint::ActorCursor* cursor = c.add_actors();
    cursor->set_actor_id(actor);
    cursor->set_last_sequence(sequence);
  }
  c.set_snapshot_version(snapshot_version);
  if (average != nullptr) *c.mutable_average() = std::move(*average);
  return c;
}

net::TrainerState TrainerStateOf(const proto::Checkpoint& c) {
  net::TrainerState s;
  s.weights = c.weights();
  s.optimizer = c.optimizer();
  s.epoch = c.epoch();
  s.epoch_position = c.epoch_position();
  s.epoch_dataset_size = c.epoch_dataset_size();
  s.epoch_train_sums = c.epoch_train_sums();
  s.seed = c.trainer_seed();
  return s;
}

Status CheckCommitPoint(const StateFolder& folder, const proto::Checkpoint& c,
                        const storage::DatasetLog& log) {
  if (c.dataset_records() > log.record_count()) {
    return Status::FailedPrecondition(
        folder.checkpoint() + " covers " + std::to_string(c.dataset_records()) + " records; " +
        folder.dataset_log() + " holds only " + std::to_string(log.record_count()));
  }
  for (const auto& cursor : c.actors()) {
    if (log.CommittedSequence(cursor.actor_id()) < cursor.last_sequence()) {
      return Status::FailedPrecondition(
          folder.checkpoint() + ": actor " + std::to_string(cursor.actor_id()) + " had sequence " +
          std::to_string(cursor.last_sequence()) + " stored; the log ends at " +
          std::to_string(log.CommittedSequence(cursor.actor_id())));
    }
  }
  return Status::Ok();
}

}  // namespace mimic::learner
