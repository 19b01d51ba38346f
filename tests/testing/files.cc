#include "tests/testing/files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/storage/coding.h"
#include "proto/codec.h"

namespace mimic::test {

TempDir::TempDir() {
  std::string pattern = "/tmp/mimic-test-XXXXXX";
  char* made = mkdtemp(pattern.data());
  if (made == nullptr) ADD_FAILURE() << "mkdtemp failed";
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteAll(const std::string& path, const std::string& bytes) {
  // A new file rather than a truncated one: ext4 flushes a file truncated to zero on close
  // (auto_da_alloc), which would make loops over many rewrites slow.
  std::error_code ec;
  std::filesystem::remove(path, ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

uint64_t SizeOf(const std::string& path) {
  return std::filesystem::file_size(path);
}

void Resize(const std::string& path, uint64_t size) {
  std::filesystem::resize_file(path, size);
}

std::string EncodeVersion1RecordFile(uint32_t content, const std::vector<std::string>& payloads) {
  std::string f = "MIMICREC";
  storage::PutFixed32(&f, 1);
  storage::PutFixed32(&f, content);
  storage::PutFixed32(&f, storage::Crc32(f));
  for (const std::string& p : payloads) {
    storage::PutFixed32(&f, static_cast<uint32_t>(p.size()));
    storage::PutFixed32(&f, storage::Crc32(p));
    f += p;
  }
  return f;
}

proto::Transition MakeTransition(uint64_t actor_id, uint32_t step, int num_features) {
  proto::Transition t;
  t.set_schema_version(proto::kSchemaVersion);
  for (int i = 0; i < num_features; ++i) {
    t.add_features(static_cast<float>((static_cast<int>(step) * 31 + i * 7) % 200) / 100.0f - 1.0f);
  }
  t.set_profile(proto::FEATURE_PROFILE_PAPER);
  t.set_action(static_cast<proto::ActionType>(step % 4));
  for (int i = 0; i < 6; ++i) t.add_params(static_cast<float>(step) * 0.5f + static_cast<float>(i));
  t.set_actor_id(actor_id);
  t.set_trial_id(step / 100);
  t.set_step(step % 100);
  t.set_teacher(proto::TEACHER_DETERMINISTIC);
  t.set_task(proto::TASK_EMPTY_GOAL);
  return t;
}

proto::TransitionBatch MakeBatch(uint64_t actor_id, uint64_t sequence, int n, int num_features) {
  proto::TransitionBatch b;
  b.set_schema_version(proto::kSchemaVersion);
  b.set_actor_id(actor_id);
  b.set_sequence(sequence);
  for (int i = 0; i < n; ++i) {
    *b.add_transitions() = MakeTransition(
        actor_id, static_cast<uint32_t>(sequence * 1000 + static_cast<uint64_t>(i)), num_features);
  }
  return b;
}

}  // namespace mimic::test
