// The learner's dataset log: an append-only record file (record_file.h, content "DLOG") of proto
// DatasetRecord frames in the order the learner acknowledged them. It is what makes the learner
// restartable: everything acknowledged is on disk, and opening it gives it all back.
//
// Commits. Records reach the file in commits. Stage() buffers the records of one TransitionBatch;
// Commit() writes everything staged, then a commit marker (a DatasetRecord without a transition
// whose index is the number of records before it), then fdatasyncs. AppendBatch() is Stage() plus
// Commit(). The learner acknowledges a batch only after the Commit() that holds it returns OK;
// staging several batches (from several actors) before one Commit() is group commit: one
// fdatasync for all of them. Nothing of a commit is written before the one before it is synced.
//
// Recovery: Scan() reads the file without writing a byte and decides; ApplyRecovery() does what it
// decided (Open() is both). The rules:
//   - kept: every intact record before the last intact commit marker. Each was acknowledged: its
//     own marker survived, or a later marker did, which proves its commit was synced.
//   - the torn tail: everything after the last intact marker (a commit a crash interrupted: its
//     records, a torn frame, damage with no marker after it). Cut, as after any crash.
//   - lost: damaged bytes before the last intact marker (damage inside the file). How many
//     records each damaged range held follows exactly from the indices of the frames around it.
//   - a torn tail longer than max_torn_bytes cannot be one interrupted commit, nor can one that
//     holds a frame breaking the invariants below: such a tail is damage too.
//   - acknowledged elsewhere: with options.acknowledged_records = N (what a checkpoint covered),
//     the intact records of original index below N count as committed whatever became of their
//     markers, and a log holding fewer than N is damaged at its end: a checkpoint proves the tail
//     was no unacknowledged commit.
// With damage, for a version 1 log, or when asked, ApplyRecovery writes the kept records into a new
// log that replaces the file and keeps the original, whole, beside it as
// "<path>.damaged-<UTC time>" (an undamaged version 1 log: "<path>.v1-<UTC time>"); a hard link
// where the file system has them, so no byte is ever deleted or copied needlessly.
//
// Record indices: the recovered log numbers its records 0, 1, 2, ... again, so every record after
// a lost one moves down by the number lost before it (on_record sees the new indices, which are
// what the file holds after ApplyRecovery). recovery().renumbered_from says where that starts.
//
// Invariants the log keeps (and Scan checks): record i has index i (after damage: an index at
// least the expected one, and not above what the damaged bytes could have held); per actor, batch
// sequences never decrease along the log, so CommittedSequence() is the learner's dedup cursor. A
// frame that passes its checksums but breaks them, or is no DatasetRecord, counts as damaged
// bytes (RecordReader::Reject), so no content of the file keeps the learner from starting.
//
// Thread safety: one thread at a time. One DatasetLog per file: Scan takes an exclusive flock.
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
  // damage.
  uint32_t max_record_bytes = 1u << 20;
  // Stage refuses to let the staged (uncommitted) records grow past this many bytes, so a crash
  // can tear at most this much.
  uint64_t max_commit_bytes = 32u << 20;
  // A damaged tail longer than this is more than a crash can tear (one commit): it is reported
  // as damage (recovery().tail_is_damage) and kept aside, not just cut.
  // REQUIRES >= max_commit_bytes plus a commit marker.
  uint64_t max_torn_bytes = 64u << 20;
  // Write and read buffer size.
  size_t buffer_bytes = 4u << 20;
  // Commit fdatasyncs. Only tests and benchmarks turn this off.
  bool fsync = true;
  // A missing file is created (otherwise kNotFound).
  bool create_if_missing = true;
  // Records known to have been acknowledged (a checkpoint's dataset_records; 0: none known). The
  // intact records below this original index are kept even when the commit marker after them is
  // lost, and a log that holds fewer is damaged (recovery().acknowledged_missing).
  uint64_t acknowledged_records = 0;
};

// A damaged range inside the log (before its last intact commit marker).
struct DatasetLogLoss {
  uint64_t offset = 0;  // in the file as it was found
  uint64_t bytes = 0;
  uint64_t records = 0;      // records it held (commit markers are not records)
  uint64_t first_index = 0;  // the original index of the first of them
  std::string reason;        // what was wrong at offset (record_file.h's ReadStop names)
};

// What Scan (or ReadDatasetLog) found in the file and what ApplyRecovery does about it.
struct DatasetLogRecovery {
  bool created = false;         // the file did not exist; ApplyRecovery creates it empty
  uint32_t format_version = 0;  // of the file as found (1 or 2)
  uint64_t records = 0;         // records kept
  uint64_t valid_bytes = 0;     // end of the last intact commit marker in the file as found
  // The torn tail: bytes after valid_bytes, cut.
  uint64_t dropped_bytes = 0;
  uint64_t dropped_records = 0;  // complete records among them (an uncommitted commit)
  std::string stop_reason;       // why the tail is not records, when bytes were dropped
  // The tail is more than a crash can leave: longer than max_torn_bytes, or holding a frame that
  // passes its checksums but breaks the log's rules; tail_damage says which.
  bool tail_is_damage = false;
  std::string tail_damage;
  // Damage inside the log, in file order, and its totals.
  std::vector<DatasetLogLoss> lost;
  uint64_t lost_bytes = 0;
  uint64_t lost_records = 0;
  // The first position whose record moved down (the original index of the first lost record);
  // records when none did.
  uint64_t renumbered_from = 0;
  // With options.acknowledged_records: records kept only because that count covers them (their
  // commit marker was lost), and acknowledged records the log no longer holds at all (torn off
  // or damaged after the last commit it keeps). Either makes the tail damage.
  uint64_t kept_as_acknowledged = 0;
  uint64_t acknowledged_missing = 0;
  // Set by ApplyRecovery: the log was rewritten, and the original kept under this name.
  bool rewritten = false;
  std::string kept_original;

  // Damage the learner must not start on with --paranoid: inside the file, or a tail too long to
  // be torn.
  bool damaged() const { return !lost.empty() || tail_is_damage; }
  // "[offset, end) byte ranges" of the damage, "20-56,300-340" (empty when none).
  std::string LostRanges() const;
  // A sentence for errors: the damaged ranges, what was wrong and the records they held.
  std::string DescribeDamage() const;
};

// Called once per kept record, in log order. A non-OK Status aborts the scan with it.
using DatasetRecordCallback = std::function<Status(const proto::DatasetRecord& record)>;

class DatasetLog {
 public:
  // Scan, then ApplyRecovery(): for tools, tests and benchmarks, which do not decide anything in
  // between. Errors as for both.
  static Result<std::unique_ptr<DatasetLog>> Open(const std::string& path,
                                                  const DatasetLogOptions& options,
                                                  const DatasetRecordCallback& on_record,
                                                  FileSystem* fs = FileSystem::Default());
  // Step 1: locks path, reads it without writing a byte, calls on_record (may be empty) for every
  // record the recovered log will hold (with its index there) and says in recovery() what
  // ApplyRecovery will do. The log takes no appends before ApplyRecovery. Errors (nothing
  // written): kInvalidArgument for a file of other content; kCorruption for a file shorter than a
  // header or a header that is not a dataset log's (not even a damaged one, see
  // RecordReader::Open); kFailedPrecondition when another DatasetLog holds the file; on_record's
  // error.
  static Result<std::unique_ptr<DatasetLog>> Scan(const std::string& path,
                                                  const DatasetLogOptions& options,
                                                  const DatasetRecordCallback& on_record,
                                                  FileSystem* fs = FileSystem::Default());
  // Step 2: creates a missing log, cuts a torn tail in place, or, with damage, for a version 1
  // log or when keep_original, rewrites the log and keeps the original (see the header comment);
  // logs event=dataset_log_truncated or event=dataset_log_recovered; then the log takes appends.
  // keep_original is for a caller who knows the tail held acknowledged records (a checkpoint
  // that covers more). On error the file is the original or the recovered log, whole, and this
  // object is unusable (scan again). kFailedPrecondition when called twice.
  Status ApplyRecovery(bool keep_original = false);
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
  // back to size_bytes()). kFailedPrecondition before ApplyRecovery.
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

  // Committed bytes in the file (header included); after Scan, what the file will hold after
  // ApplyRecovery only when it is not rewritten.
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
  // ApplyRecovery's rewrite: the kept records into a new log, the original kept aside.
  Status Rewrite(const std::string& suffix);

  std::string path_;
  DatasetLogOptions options_;
  FileSystem* fs_;
  std::unique_ptr<FileLock> lock_;  // declared first: released last
  std::unique_ptr<RecordWriter> writer_;
  DatasetLogRecovery recovery_;
  bool applied_ = false;  // ApplyRecovery has run (or failed)
  uint64_t committed_bytes_ = 0;
  uint64_t record_count_ = 0;
  uint64_t next_index_ = 0;  // index of the next staged record
  uint64_t staged_bytes_ = 0;
  std::unordered_map<uint64_t, uint64_t> cursors_;
  std::unordered_map<uint64_t, uint64_t> staged_cursors_;
  proto::DatasetRecord scratch_;  // reused so staging does not allocate per record
  std::string broken_;            // why the log is unusable, when it is
};

// Reads the records of the log at path that recovery would keep, without changing the file (for
// tools, replay and tests); *recovery (may be null) says what recovery would do. Errors as for
// Scan, but no lock is taken.
Status ReadDatasetLog(const std::string& path, const DatasetRecordCallback& on_record,
                      DatasetLogRecovery* recovery, const DatasetLogOptions& options = {},
                      FileSystem* fs = FileSystem::Default());

}  // namespace mimic::storage
