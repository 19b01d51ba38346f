// A network to and from a proto WeightSnapshot: architecture, tensors in ParamLayout order
// (row-major, PyTorch's [out, in] for weights), version, samples seen and a CRC32 checksum.
// The round trip is bit-exact. Reading validates everything before it allocates or copies, so a
// corrupt, truncated or mismatched snapshot comes back as a Status, never a crash.
#pragma once

#include <cstdint>
#include <string_view>

#include "common/core/status.h"
#include "common/net/network.h"

namespace mimic::proto {
class WeightSnapshot;
}

namespace mimic::net {

inline constexpr uint32_t kSnapshotSchemaVersion = 1;

// What the snapshot says about where the weights came from (the caller's bookkeeping).
struct SnapshotInfo {
  uint64_t version = 0;  // the learner's publication number: 1, 2, 3, ...
  uint64_t samples_seen = 0;
  uint32_t epoch = 0;
  uint64_t created_unix_ms = 0;  // the caller's clock; the library reads none
};

void WriteSnapshot(const Network& network, const SnapshotInfo& info, proto::WeightSnapshot* out);

// The network a snapshot holds. Errors (the message says what and where):
//   InvalidArgument  unknown schema version, architecture outside the limits, missing, extra,
//                    misnamed or misshapen tensors
//   Corruption       a tensor with the wrong number of values, a non-finite value, a checksum
//                    that does not match the tensors
Result<Network> ReadSnapshot(const proto::WeightSnapshot& snapshot);

// SnapshotInfo of a snapshot (no validation).
SnapshotInfo InfoOf(const proto::WeightSnapshot& snapshot);

// Parses serialized bytes; Corruption when they are not a WeightSnapshot (e.g. truncated). A
// parse that succeeds still needs ReadSnapshot to validate the contents.
Result<proto::WeightSnapshot> ParseSnapshot(std::string_view bytes);

// The checksum WriteSnapshot stores: CRC32 (zlib) over each tensor's name bytes, shape as
// little-endian uint32 and data as little-endian float32, in order.
uint32_t SnapshotChecksum(const proto::WeightSnapshot& snapshot);

}  // namespace mimic::net
