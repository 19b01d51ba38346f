// Recorded streams (mimic-actor --record, replayed by mimic-replay): TransitionBatches in the
// record file framing (common/storage/record_file.h) with content tag TBAT.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/core/status.h"
#include "common/storage/record_file.h"
#include "proto/mimic.pb.h"

namespace mimic::actor {

// Reads a recorded stream front to back. A frame that is not a valid TransitionBatch is skipped
// (counted); a torn or corrupt tail ends the stream early (stop_reason says where).
//
// Thread safety: one thread at a time.
class StreamReader {
 public:
  // kNotFound, kCorruption (not a record file), kInvalidArgument (a record file of other content).
  static Result<std::unique_ptr<StreamReader>> Open(
      const std::string& path, storage::FileSystem* fs = storage::FileSystem::Default());

  // true: *batch holds the next batch. false: the stream has ended.
  Result<bool> Next(proto::TransitionBatch* batch);

  uint64_t skipped() const { return skipped_; }
  // Empty after a clean end; otherwise why the file ended early.
  std::string stop_reason() const { return reader_->stop_reason(); }
  uint64_t valid_bytes() const { return reader_->valid_bytes(); }

 private:
  explicit StreamReader(std::unique_ptr<storage::RecordReader> reader)
      : reader_(std::move(reader)) {}
  std::unique_ptr<storage::RecordReader> reader_;
  uint64_t skipped_ = 0;
};

// Appends batches to a recorded stream. An existing stream is continued after its last complete
// frame (a restarted actor keeps one file); a missing one is created.
//
// Thread safety: one thread at a time.
class StreamRecorder {
 public:
  // kInvalidArgument when path holds something other than a recorded stream. A torn or corrupt
  // tail (a crash mid-write) is cut (storage::ContinueRecordFile).
  static Result<std::unique_ptr<StreamRecorder>> Open(
      const std::string& path, storage::FileSystem* fs = storage::FileSystem::Default());

  // Buffers the batch and writes it to the file (no fsync: Sync does that).
  Status Write(const proto::TransitionBatch& batch);
  Status Sync() { return writer_->Sync(); }

  // Of everything in the file: the highest batch sequence and one past the highest trial id
  // (0 for an empty stream), so a record-only actor can go on numbering where the file ends.
  uint64_t last_sequence() const { return last_sequence_; }
  uint64_t next_trial_id() const { return next_trial_id_; }

 private:
  explicit StreamRecorder(std::unique_ptr<storage::RecordWriter> writer)
      : writer_(std::move(writer)) {}
  std::unique_ptr<storage::RecordWriter> writer_;
  uint64_t last_sequence_ = 0;
  uint64_t next_trial_id_ = 0;
};

}  // namespace mimic::actor
