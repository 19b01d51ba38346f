#include "learner/capacity.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <sstream>
#include <vector>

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

std::optional<uint64_t> ParseCgroupLimit(const std::string& text) {
  std::istringstream in(text);
  std::string word;
  if (!(in >> word) || word == "max") return std::nullopt;
  uint64_t bytes = 0;
  for (char c : word) {
    if (c < '0' || c > '9') return std::nullopt;
    if (bytes > (std::numeric_limits<uint64_t>::max() - 9) / 10) return std::nullopt;
    bytes = bytes * 10 + static_cast<uint64_t>(c - '0');
  }
  if (bytes == 0 || bytes >= (uint64_t{1} << 60)) return std::nullopt;  // v1 says "none" so
  return bytes;
}

namespace {

// The limit of this process's cgroup: v2 (the path from /proc/self/cgroup's "0::" line under
// /sys/fs/cgroup), else v1's memory controller at the namespace's root.
std::optional<uint64_t> CgroupLimitBytes() {
  storage::FileSystem* fs = storage::FileSystem::Default();
  std::vector<std::string> candidates;
  if (auto self = storage::ReadFileToString(fs, "/proc/self/cgroup"); self.ok()) {
    std::istringstream lines(*self);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("0::", 0) == 0)
        candidates.push_back("/sys/fs/cgroup" + line.substr(3) + "/memory.max");
    }
  }
  candidates.push_back("/sys/fs/cgroup/memory.max");
  candidates.push_back("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  for (const std::string& path : candidates) {
    auto text = storage::ReadFileToString(fs, path);
    if (!text.ok()) continue;
    return ParseCgroupLimit(*text);
  }
  return std::nullopt;
}

}  // namespace

Result<uint64_t> UsableMemoryBytes(std::string* source) {
  auto total = MachineMemoryBytes();
  if (!total.ok()) return total.status();
  const std::optional<uint64_t> limit = CgroupLimitBytes();
  if (limit && *limit < *total) {
    if (source) *source = "cgroup";
    return *limit;
  }
  if (source) *source = "MemTotal";
  return *total;
}

uint64_t CapacityFor(uint64_t budget_bytes, int feature_size) {
  const uint64_t tuples = budget_bytes / BytesPerTuple(feature_size);
  return std::clamp<uint64_t>(tuples, 1, std::numeric_limits<uint32_t>::max());
}

}  // namespace mimic::learner
