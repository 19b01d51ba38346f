// A learner's dataset.log as columns, for numpy (mimic_hfo.load_dataset): every committed record
// in log order, read with the dataset log's own reader (checksums, commit markers, a torn tail
// cut as the learner cuts it), so people can train on mimic's data in PyTorch or anything else.
//
// Thread safety: a pure function.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/core/status.h"

namespace mimic::python {

struct DatasetArrays {
  int feature_size = 0;
  uint64_t records = 0;
  std::vector<float> features;   // records x feature_size, row-major
  std::vector<uint8_t> actions;  // 0 Dash, 1 Turn, 2 Tackle, 3 Kick
  std::vector<float>
      params;  // records x 6: dash power, dash direction, turn, tackle, kick power, kick direction
  std::vector<uint64_t> actor_ids, trial_ids, acting_versions, batch_sequences;
  std::vector<uint32_t> steps;
  std::vector<uint8_t> executors;  // proto Executor: who executed the step (DAgger)
  uint64_t dropped_bytes = 0;      // a torn tail the reader cut (the file is not changed)
};

// kNotFound for a missing file; kCorruption for damage the learner would not start on without
// recovering (named); kInvalidArgument for records of different feature sizes.
Result<DatasetArrays> ReadDatasetArrays(const std::string& path);

// A recorded stream (mimic-actor --record, what mimic-replay sends) as the same columns: every
// transition of every valid batch in file order (batch_sequences: the batch's sequence). A frame
// that is not a TransitionBatch is skipped and counted in skipped_batches; a torn tail ends the
// stream (dropped_bytes). kNotFound, kCorruption (not a record file), kInvalidArgument (a record
// file of other content, or transitions of different feature sizes).
Result<DatasetArrays> ReadStreamArrays(const std::string& path, uint64_t* skipped_batches);

}  // namespace mimic::python
