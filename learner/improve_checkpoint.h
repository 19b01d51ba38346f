// The improvement mode's checkpoint (issue 17): the state folder's improve_checkpoint.pb, one
// ImproveCheckpoint (proto/improve.proto) in a record file tagged "IMPC", replaced atomically
// (and synced unless the folder's fsync is off) as the imitation learner's checkpoint.pb is.
//
// It holds PA-DDPG's whole learning state (common/improve/pa_ddpg.h PaDdpgState: the actor, the
// critics, their targets, the three Adams' moments and steps, the noise Rng, the update counts)
// and the learner's own counters (ImproveLearnerState). It is derived state: the dataset log
// still holds every acknowledged transition whatever becomes of this file.
//
// Thread safety: free functions; a PaDdpg is one thread's.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/core/status.h"
#include "common/improve/pa_ddpg.h"
#include "learner/state_folder.h"
#include "proto/improve.pb.h"

namespace mimic::learner {

inline constexpr uint32_t kImproveCheckpointSchema = 1;

// The learner's part of the checkpoint (learner/improvement.h).
struct ImproveLearnerState {
  std::array<uint64_t, 4> sample_rng{};  // the replay sampler's Rng
  uint64_t updates = 0;
  uint64_t snapshot_version = 0;
  bool pretrained = false;
  uint64_t rate_base = 0;     // the rate limit: replay inserts at the pretraining's end
  uint64_t rate_sampled = 0;  // and draws since
};

proto::ImproveCheckpoint MakeImproveCheckpoint(const improve::PaDdpg& ddpg,
                                               const ImproveLearnerState& learner);

// Restores ddpg and fills *learner from c. kInvalidArgument, naming what differs, when c does not
// fit ddpg (schema version, feature size, critic widths, twin critics, any buffer's size);
// kCorruption when an Rng's state is not four words or is all zero. Nothing is changed on error.
Status RestoreImproveCheckpoint(const proto::ImproveCheckpoint& c, improve::PaDdpg* ddpg,
                                ImproveLearnerState* learner);

std::string ImproveCheckpointPath(const StateFolder& folder);
// nullopt when there is no file; kCorruption (naming the file) for a damaged one.
Result<std::optional<proto::ImproveCheckpoint>> ReadImproveCheckpoint(const StateFolder& folder);
Status WriteImproveCheckpoint(const StateFolder& folder, const proto::ImproveCheckpoint& c);

}  // namespace mimic::learner
