#include "learner/capacity.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <sstream>

#include "common/net/spec.h"
#include "common/storage/file_system.h"

namespace mimic::learner {

uint64_t BytesPerTuple(int feature_size) {
  const uint64_t dataset =
      sizeof(float) * (static_cast<uint64_t>(feature_size) + net::kNumParams) + sizeof(uint8_t);
  // order_ and scratch_ of common/net Trainer: one uint32 per sample between them, doubled for the
  // vectors' growth.
  const uint64_t trainer = 2 * sizeof(uint32_t);
  return dataset + trainer;
}

Result<uint64_t> ParseMemTotal(const std::string& meminfo) {
  std::istringstream in(meminfo);
  for (std::string key; in >> key;) {
    if (key == "MemTotal:") {
      uint64_t kib = 0;
      std::string unit;
      if (in >> kib >> unit && unit == "kB") return kib * 1024;
      break;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return Status::NotFound("no MemTotal in /proc/meminfo");
}

Result<uint64_t> MachineMemoryBytes() {
  auto text = storage::ReadFileToString(storage::FileSystem::Default(), "/proc/meminfo");
  if (!text.ok()) return text.status();
  return ParseMemTotal(*text);
}

uint64_t CapacityFor(uint64_t budget_bytes, int feature_size) {
  const uint64_t tuples = budget_bytes / BytesPerTuple(feature_size);
  return std::clamp<uint64_t>(tuples, 1, std::numeric_limits<uint32_t>::max());
}

}  // namespace mimic::learner
