// Shared by the record file tests (record_file_test.cc, record_file_faults_test.cc): frames
// written and read back whole, with where each started and what the reader skipped.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "common/storage/record_file.h"
#include "tests/testing/status.h"

namespace mimic::storage::record_test {

inline std::string Payload(size_t n, char seed) {
  std::string s(n, '\0');
  for (size_t i = 0; i < n; ++i) s[i] = static_cast<char>(seed + static_cast<char>(i * 13));
  return s;
}

inline void WriteFrames(const std::string& path, const std::vector<std::string>& payloads,
                        RecordFileOptions options = {}) {
  auto w = RecordWriter::Create(path, options);
  ASSERT_OK(w);
  for (const auto& p : payloads) ASSERT_OK((*w)->Add(p));
  ASSERT_OK((*w)->Sync());
  ASSERT_OK((*w)->Close());
}

struct ReadResult {
  std::vector<std::string> frames;
  std::vector<uint64_t> offsets;  // where each frame starts
  std::vector<DamagedRange> skipped;
  uint64_t valid_bytes = 0;
  ReadStop stop = ReadStop::kNone;
  Status stop_status;
};

inline ReadResult ReadFrames(const std::string& path, RecordFileOptions options = {}) {
  ReadResult r;
  auto reader = RecordReader::Open(path, options);
  EXPECT_OK(reader);
  if (!reader.ok()) return r;
  std::string_view payload;
  while (true) {
    auto got = (*reader)->Next(&payload);
    EXPECT_OK(got);
    if (!got.ok() || !*got) break;
    r.frames.emplace_back(payload);
    r.offsets.push_back((*reader)->frame_offset());
  }
  r.skipped = (*reader)->skipped();
  r.valid_bytes = (*reader)->valid_bytes();
  r.stop = (*reader)->stop();
  r.stop_status = (*reader)->stop_status();
  return r;
}

}  // namespace mimic::storage::record_test
