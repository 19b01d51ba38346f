// The learner's dataset log: an append-only record file (record_file.h, content "DLOG") of proto
// DatasetRecord frames in the order the learner acknowledged them. It is what makes the learner
// restartable: everything acknowledged is on disk, and Open gives it all back.
//
// Commits. Records reach the file in commits. Stage() buffers the records of one TransitionBatch;
// Commit() writes everything staged, then a commit marker (a DatasetRecord without a transition
// whose index is the number of records before it), then fdatasyncs. AppendBatch() is Stage() plus
// Commit(). A crash can only tear the last commit, and Open() drops everything after the last
// marker, so a reopened log holds every committed batch whole and nothing of any other. The learner
// acknowledges a batch only after the Commit() that holds it returns OK; staging several batches
// (from several actors) before one Commit() is group commit: one fdatasync for all of them.
//
// Invariants the log keeps (and Open checks): record i has index i; per actor, batch sequences
// increase along the log, so CommittedSequence() is the learner's dedup cursor.
//
// Thread safety: one thread at a time. One DatasetLog per file: Open takes an exclusive flock.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/core/status.h"
#include "common/storage/file_system.h"
#include "common/storage/record_file.h"
#include "proto/mimic.pb.h"

namespace mimic::storage {

struct DatasetLogOptions {
  // Largest encoded DatasetRecord (one is ~330 bytes with 66 features); longer frames are
  // corruption.
  uint32_t max_record_bytes = 1u << 20;
  // Stage refuses to let the staged (uncommitted) records grow past this many bytes, so a crash
  // can tear at most this much.
  uint64_t max_commit_bytes = 32u << 20;
  // Open refuses (kCorruption, file untouched) to drop a damaged tail longer than this: a crash
  // tears at most the last commit, so a longer damaged tail means damage inside the file, for a
  // person to look at. Raise it to salvage the valid prefix. REQUIRES >= max_commit_bytes.
  uint64_t max_dropped_bytes = 64u << 20;
  // Write and read buffer size.
  size_t buffer_bytes = 4u << 20;
  // Commit fdatasyncs. Only tests and benchmarks turn this off.
  bool fsync = true;
  // Open creates a missing file (otherwise kNotFound).
  bool create_if_missing = true;
};

// What Open (or ReadDatasetLog) found in the file.
struct DatasetLogRecovery {
  bool created = false;          // the file did not exist and was created empty
  uint64_t records = 0;          // committed records kept
  uint64_t valid_bytes = 0;      // length of the committed prefix (what the file is cut to)
  uint64_t dropped_bytes = 0;    // bytes after it: uncommitted records and a torn frame
  uint64_t dropped_records = 0;  // complete records among them (an uncommitted batch)
  std::string stop_reason;       // why the scan ended, when bytes were dropped
};

// Called once per committed record, in log order. A non-OK Status aborts the scan with it.
using DatasetRecordCallback = std::function<Status(const proto::DatasetRecord& record)>;

class DatasetLog {
 public:
  // Opens (or creates) the log at path, calls on_record (may be empty) for every committed record,
  // truncates an uncommitted or torn tail (logged as event=dataset_log_truncated) and positions for
  // appending. Errors, with the file left untouched: kInvalidArgument for a file of other content;
  // kCorruption for a bad header, a checksummed record that is not a valid DatasetRecord or breaks
  // the invariants, or a damaged tail above max_dropped_bytes; kFailedPrecondition when another
  // DatasetLog holds the file.
  static Result<std::unique_ptr<DatasetLog>> Open(const std::string& path,
                                                  const DatasetLogOptions& options,
                                                  const DatasetRecordCallback& on_record,
                                                  FileSystem* fs = FileSystem::Default());
  ~DatasetLog();  // drops whatever is staged and not committed
  DatasetLog(const DatasetLog&) = delete;
  DatasetLog& operator=(const DatasetLog&) = delete;

  // Buffers batch's transitions as records (indices from record_count() + staged_records()), with
  // batch.sequence() as their batch_sequence. A batch without transitions stores nothing.
  // kInvalidArgument, nothing staged: the batch fails codec Validate, a transition's actor_id is
  // not batch.actor_id(), the sequence is not above StagedSequence(actor) (a duplicate), a record
  // would exceed max_record_bytes or the batch alone max_commit_bytes. kOutOfRange, nothing
  // staged: the batch would take the staged bytes past max_commit_bytes (Commit first). kIoError:
  // writing a full buffer failed; then everything staged so far is dropped (the file is rolled
  // back to size_bytes()).
  Status Stage(const proto::TransitionBatch& batch);
  // Makes everything staged durable (write, commit marker, fdatasync). On error nothing staged
  // remains, in the file or in memory, and the log is still usable (unless even the rollback
  // failed: then every call returns kFailedPrecondition). No I/O when nothing is staged.
  Status Commit();
  // Stage(batch), then Commit(). Commits anything staged before too.
  Status AppendBatch(const proto::TransitionBatch& batch);
  // Drops what is staged.
  Status DiscardStaged();
  // Cuts the log back to its first bytes bytes, e.g. a Checkpoint's dataset_bytes, and syncs.
  // REQUIRES nothing staged (else kFailedPrecondition). kOutOfRange when bytes > size_bytes();
  // kInvalidArgument when bytes is not a commit boundary (size_bytes() after some Commit, or the
  // empty log's size): nothing changes then. Rescans the kept part to rebuild the cursors.
  Status TruncateTo(uint64_t bytes);

  // Committed bytes in the file (header included).
  uint64_t size_bytes() const { return committed_bytes_; }
  // Committed records.
  uint64_t record_count() const { return record_count_; }
  uint64_t staged_records() const { return next_index_ - record_count_; }
  uint64_t staged_bytes() const { return staged_bytes_; }
  // Highest committed batch sequence of actor_id, 0 when none (the Hello ack's sequence).
  uint64_t CommittedSequence(uint64_t actor_id) const;
  // Highest staged or committed batch sequence of actor_id (dedup while a commit is pending).
  uint64_t StagedSequence(uint64_t actor_id) const;
  // actor_id -> highest committed batch sequence.
  const std::unordered_map<uint64_t, uint64_t>& cursors() const { return cursors_; }
  const DatasetLogRecovery& recovery() const { return recovery_; }
  const std::string& path() const { return path_; }

 private:
  DatasetLog(std::string path, const DatasetLogOptions& options, FileSystem* fs);
  Status Usable() const;
  void ForgetStaged();

  std::string path_;
  DatasetLogOptions options_;
  FileSystem* fs_;
  std::unique_ptr<FileLock> lock_;  // declared first: released last
  std::unique_ptr<RecordWriter> writer_;
  DatasetLogRecovery recovery_;
  uint64_t committed_bytes_ = 0;
  uint64_t record_count_ = 0;
  uint64_t next_index_ = 0;  // index of the next staged record
  uint64_t staged_bytes_ = 0;
  std::unordered_map<uint64_t, uint64_t> cursors_;
  std::unordered_map<uint64_t, uint64_t> staged_cursors_;
  proto::DatasetRecord scratch_;  // reused so staging does not allocate per record
  std::string broken_;            // why the log is unusable, when it is
};

// Reads the committed records of the log at path without changing the file (for tools, replay
// and tests); *recovery (may be null) says what Open would drop. Errors as for Open.
Status ReadDatasetLog(const std::string& path, const DatasetRecordCallback& on_record,
                      DatasetLogRecovery* recovery, const DatasetLogOptions& options = {},
                      FileSystem* fs = FileSystem::Default());

}  // namespace mimic::storage
