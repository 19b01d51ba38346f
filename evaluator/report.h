// What the evaluator daemon says about one snapshot: the log line, the JSONL record in
// evaluations.jsonl, and the EvalReport it pushes to the learner. One EvalRecord feeds all three
// (and the learning curve), so they always agree.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/status.h"
#include "common/storage/file_system.h"
#include "evaluator/evaluation.h"
#include "proto/mimic.pb.h"

namespace mimic::evaluator {

// The losses of the learner's last finished epoch, as the snapshot carries them.
struct EpochLosses {
  double softmax_loss = 0.0;
  double euclidean_loss = 0.0;
  double accuracy = 0.0;
  bool operator==(const EpochLosses&) const = default;
};

struct EvalRecord {
  uint64_t version = 0;
  uint64_t samples_seen = 0;
  uint32_t epoch = 0;
  bool final = false;
  uint32_t dagger_round = 0;  // the snapshot's DAgger round (0: not a DAgger run)
  EvalSummary summary;
  double eval_s = 0.0;  // wall time of the evaluation
  std::optional<EpochLosses> train;    // unset before the first epoch
  std::optional<EpochLosses> heldout;
  uint64_t unix_ms = 0;  // when the evaluation finished
};

// The snapshot's own fields (version, samples, epoch, final, losses) of a record.
EvalRecord RecordOf(const proto::WeightSnapshot& snapshot);

// "event=eval version=.. samples_seen=.. epoch=.. goal_pct=.. captured=.. out_of_bounds=..
// out_of_time=.. mean_steps=.. mean_goal_steps=.. eval_s=.. trials=.. final=.."
std::string LogLine(const EvalRecord& record);

// One JSON object on one line (no newline): the log line's fields plus goals, unix_ms and the
// train / heldout losses (null when unset).
std::string JsonLine(const EvalRecord& record);
// The inverse of JsonLine; kInvalidArgument for anything else.
Result<EvalRecord> ParseJsonLine(std::string_view line);

// Appends JsonLine + '\n' to path (created when missing).
Status AppendRecord(const std::string& path, const EvalRecord& record,
                    storage::FileSystem* fs = storage::FileSystem::Default());
// The records of a JSONL file in file order; unreadable lines (a torn last line) are skipped and
// counted in *bad_lines. A missing file is no records.
Result<std::vector<EvalRecord>> LoadRecords(
    const std::string& path, int* bad_lines,
    storage::FileSystem* fs = storage::FileSystem::Default());

proto::EvalReport ToEvalReport(const EvalRecord& record, proto::Task task,
                               const std::string& evaluator_id);

}  // namespace mimic::evaluator
