// The learner's state folder: the one place that knows its files and how each is written.
//
//   dataset.log           every acknowledged tuple (common/storage/dataset_log.h); opened by
//                         Learner
//   checkpoint.pb         one Checkpoint (record file "CKPT"), replaced atomically
//   improve_checkpoint.pb --improve's learning state (record file "IMPC" of one
//                         ImproveCheckpoint; learner/improve_checkpoint.h, which names it),
//                         replaced atomically after every snapshot
//   train.jsonl           one JSON line per finished epoch
//   reports.jsonl         one JSON line per EvalReport received
//   snapshots/latest.pb   the newest WeightSnapshot, replaced atomically
//   snapshots/final.pb    the final one of a fixed-epoch run
//   actor_ids.pb          the last actor id assigned to an actor that asked for one (record file
//                         "AIDS" of one ActorIdState), replaced atomically
//
// The commit point: a checkpoint records how much of the dataset log it covers (records, bytes,
// each actor's highest stored sequence). The log is the truth about what was acknowledged, so a
// checkpoint that covers more than the log holds means acknowledged data went missing:
// CheckCommitPoint refuses it, for a person to look at.
//
// Every file goes through one storage::FileSystem, so tests can inject faults anywhere.
//
// Thread safety: the methods are const and may be called from several threads, each for its own
// files (Training writes checkpoints, snapshots and train.jsonl; Ingest appends reports.jsonl).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "common/core/status.h"
#include "common/net/trainer.h"
#include "common/storage/dataset_log.h"
#include "common/storage/file_system.h"
#include "common/storage/json_lines.h"
#include "proto/mimic.pb.h"

namespace mimic::learner {

// What is durable: the dataset log's committed records and bytes and each actor's highest stored
// sequence. A checkpoint records it.
struct CommitPoint {
  uint64_t records = 0;
  uint64_t bytes = 0;
  std::map<uint64_t, uint64_t> cursors;  // actor id -> highest committed batch sequence
};

class StateFolder {
 public:
  // Creates dir and dir/snapshots when missing. fsync: checkpoints and snapshots are synced
  // (only tests and benchmarks turn it off). fs: null for POSIX.
  static Result<StateFolder> Create(const std::string& dir, bool fsync,
                                    storage::FileSystem* fs = nullptr);

  const std::string& dir() const { return dir_; }
  std::string dataset_log() const { return dir_ + "/dataset.log"; }
  std::string checkpoint() const { return dir_ + "/checkpoint.pb"; }
  std::string train_log() const { return dir_ + "/train.jsonl"; }
  std::string reports_log() const { return dir_ + "/reports.jsonl"; }
  std::string latest_snapshot() const { return dir_ + "/snapshots/latest.pb"; }
  std::string final_snapshot() const { return dir_ + "/snapshots/final.pb"; }
  std::string actor_ids() const { return dir_ + "/actor_ids.pb"; }
  storage::FileSystem* fs() const { return fs_; }
  bool fsync() const { return fsync_; }

  // The checkpoint, nullopt when there is none yet; kCorruption for a damaged one.
  Result<std::optional<proto::Checkpoint>> ReadCheckpoint() const;
  Status WriteCheckpoint(const proto::Checkpoint& checkpoint) const;
  // An encoded WeightSnapshot to latest.pb and, when final, to final.pb.
  Status WriteSnapshot(std::string_view encoded, bool final) const;

  Status AppendTrainLine(const nlohmann::json& line) const;
  Result<storage::JsonLines> ReadTrainLog() const;
  // Replaces train.jsonl atomically by these lines (each without its newline).
  Status ReplaceTrainLog(const std::vector<std::string>& lines) const;
  Status AppendReport(const nlohmann::json& line) const;

  // The last actor id assigned (0 when none was, or there is no file yet); kCorruption for a
  // damaged file.
  Result<uint64_t> ReadLastAssignedActorId() const;
  // Replaces actor_ids.pb, synced (unless fsync is off) before it returns: an id is acknowledged
  // only once it can never be handed out again.
  Status WriteLastAssignedActorId(uint64_t id) const;

 private:
  StateFolder(std::string dir, bool fsync, storage::FileSystem* fs)
      : dir_(std::move(dir)), fsync_(fsync), fs_(fs) {}

  std::string dir_;
  bool fsync_;
  storage::FileSystem* fs_;
};

// A checkpoint of the trainer's state and the learner's own fields: what the dataset log held,
// the last snapshot version published and, when not null, the weight average (moved from).
proto::Checkpoint MakeCheckpoint(net::TrainerState state, const CommitPoint& committed,
                                 uint64_t snapshot_version, proto::WeightSnapshot* average);
// The trainer's part of a checkpoint.
net::TrainerState TrainerStateOf(const proto::Checkpoint& checkpoint);

// kFailedPrecondition when the checkpoint covers more than the log holds: more records, or a
// higher sequence of some actor. The messages name the folder's files.
Status CheckCommitPoint(const StateFolder& folder, const proto::Checkpoint& checkpoint,
                        const storage::DatasetLog& log);

}  // namespace mimic::learner
