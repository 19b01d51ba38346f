// How many tuples the learner's in-memory dataset may hold when --capacity is not given: what
// fits in a memory budget (--memory-budget, or half of the machine's memory) at the bytes one
// tuple costs. The capacity is a hard bound: batches beyond it are refused as dataset_full, so the
// learner never grows past its budget however long actors stream.
//
// Thread safety: pure functions (MachineMemoryBytes reads /proc/meminfo, UsableMemoryBytes also
// the process's cgroup limit).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/core/status.h"

namespace mimic::learner {

// The learner's bytes per stored tuple with feature_size features: the dataset's float features,
// 6 float parameters and one action byte, plus the trainer's per-sample indices (an epoch's
// shuffled order and the held-out list, uint32 each, with vector growth). docs/SERVICE.md has the
// measurement that checks it.
uint64_t BytesPerTuple(int feature_size);

// MemTotal of a /proc/meminfo text, in bytes; kNotFound when it has none.
Result<uint64_t> ParseMemTotal(const std::string& meminfo);
// This machine's MemTotal (/proc/meminfo), in bytes.
Result<uint64_t> MachineMemoryBytes();

// A cgroup memory limit file's value (cgroup v2 memory.max, v1 memory.limit_in_bytes), in bytes;
// nullopt for "max", v1's "no limit" (2^60 and up) or anything unreadable.
std::optional<uint64_t> ParseCgroupLimit(const std::string& text);
// The memory this process may use: MemTotal, or its cgroup's limit when lower (a container's
// memory limit, systemd's MemoryMax=). *source says which ("MemTotal" or "cgroup").
Result<uint64_t> UsableMemoryBytes(std::string* source);

// The share of the machine's memory the dataset may take by default.
inline constexpr double kDefaultMemoryShare = 0.5;

// Tuples that fit in budget_bytes, at least 1, at most 2^32 - 1 (the trainer indexes samples with
// uint32).
uint64_t CapacityFor(uint64_t budget_bytes, int feature_size);

}  // namespace mimic::learner
