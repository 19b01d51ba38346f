// Files for tests: a scratch directory per test, whole-file reads and writes, and realistic
// transitions and batches for the storage and transport suites.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proto/mimic.pb.h"

namespace mimic::test {

// A fresh directory under /tmp, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string ReadAll(const std::string& path);
void WriteAll(const std::string& path, const std::string& bytes);
uint64_t SizeOf(const std::string& path);
// Cuts (or extends) path to size bytes.
void Resize(const std::string& path, uint64_t size);

// A whole record file in format version 1 (what mimic wrote before the sync markers): the file
// header and one frame (u32 length, u32 crc32, payload) per payload. For tests of old files.
std::string EncodeVersion1RecordFile(uint32_t content, const std::vector<std::string>& payloads);

// A transition with num_features features and 6 params, values derived from (actor, step).
proto::Transition MakeTransition(uint64_t actor_id, uint32_t step, int num_features = 66);
// A batch of n such transitions.
proto::TransitionBatch MakeBatch(uint64_t actor_id, uint64_t sequence, int n,
                                 int num_features = 66);

}  // namespace mimic::test
