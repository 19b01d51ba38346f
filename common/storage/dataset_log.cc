#include "common/storage/dataset_log.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "common/core/logging.h"
#include "proto/codec.h"

namespace mimic::storage {
namespace {

RecordFileOptions FileOptions(const DatasetLogOptions& o) {
  RecordFileOptions f;
  f.content = kDatasetLogContent;
  f.max_record_bytes = o.max_record_bytes;
  f.buffer_bytes = o.buffer_bytes;
  f.fsync = o.fsync;
  return f;
}

// What a scan of the committed prefix found.
struct ScanResult {
  uint64_t committed_bytes = kRecordFileHeaderBytes;
  uint64_t committed_records = 0;
  uint64_t pending_records = 0;                  // complete records after the last commit marker
  uint64_t frames_end = kRecordFileHeaderBytes;  // end of the last complete frame
  std::string stop_reason;                       // empty at a clean end of file
  std::unordered_map<uint64_t, uint64_t> cursors;
};

// Scans the committed prefix of the log r reads (path names it in errors), or its first limit
// bytes, calling on_record per committed record. Records wait in a reused pool until their
// commit marker, so a callback never sees an uncommitted record.
Status ScanFrames(RecordReader& r, const std::string& path, const DatasetLogOptions& options,
                  uint64_t limit, const DatasetRecordCallback& on_record, ScanResult* out) {
  std::vector<proto::DatasetRecord> pool;
  size_t pending = 0;
  std::string_view payload;
  while (r.valid_bytes() < limit) {
    const uint64_t offset = r.valid_bytes();
    auto got = r.Next(&payload);
    if (!got.ok()) return got.status();
    if (!*got) {
      out->stop_reason = r.stop_reason();
      break;
    }
    if (pending == pool.size()) pool.emplace_back();
    proto::DatasetRecord& record = pool[pending];
    auto where = [&] { return path + ": record at offset " + std::to_string(offset); };
    Status s = DecodeInto(payload, &record, options.max_record_bytes);
    if (!s.ok()) return Status::Corruption(where() + ": " + s.message());
    const uint64_t expected = out->committed_records + pending;
    if (record.index() != expected) {
      return Status::Corruption(where() + " has index " + std::to_string(record.index()) +
                                ", expected " + std::to_string(expected));
    }
    if (record.has_transition()) {
      ++pending;
      continue;
    }
    // A commit marker: everything pending is committed.
    for (size_t i = 0; i < pending; ++i) {
      const proto::DatasetRecord& rec = pool[i];
      uint64_t& cursor = out->cursors[rec.transition().actor_id()];
      if (rec.batch_sequence() < cursor) {
        return Status::Corruption(path + ": record " + std::to_string(rec.index()) + " of actor " +
                                  std::to_string(rec.transition().actor_id()) + " has batch " +
                                  std::to_string(rec.batch_sequence()) + " after batch " +
                                  std::to_string(cursor));
      }
      cursor = rec.batch_sequence();
      if (on_record) MIMIC_RETURN_IF_ERROR(on_record(rec));
    }
    out->committed_records += pending;
    out->committed_bytes = r.valid_bytes();
    pending = 0;
  }
  out->pending_records = pending;
  out->frames_end = r.valid_bytes();
  return Status::Ok();
}

Status Scan(const std::string& path, const DatasetLogOptions& options, FileSystem* fs,
            uint64_t limit, const DatasetRecordCallback& on_record, ScanResult* out) {
  auto reader = RecordReader::Open(path, FileOptions(options), fs);
  if (!reader.ok()) return reader.status();
  return ScanFrames(**reader, path, options, limit, on_record, out);
}

// Scans the whole log r reads and says what recovery keeps and drops; kCorruption, before
// anything is dropped, when the damaged tail is above max_dropped_bytes.
Status Recover(RecordReader& r, const std::string& path, const DatasetLogOptions& options,
               FileSystem* fs, const DatasetRecordCallback& on_record, ScanResult* scan,
               DatasetLogRecovery* recovery) {
  MIMIC_RETURN_IF_ERROR(ScanFrames(r, path, options, UINT64_MAX, on_record, scan));
  auto size = fs->FileSize(path);
  if (!size.ok()) return size.status();
  recovery->records = scan->committed_records;
  recovery->valid_bytes = scan->committed_bytes;
  recovery->dropped_bytes = *size - scan->committed_bytes;
  recovery->dropped_records = scan->pending_records;
  if (recovery->dropped_bytes > 0) {
    recovery->stop_reason =
        scan->stop_reason.empty() ? "records after the last commit marker" : scan->stop_reason;
  }
  if (recovery->dropped_bytes > options.max_dropped_bytes) {
    return Status::Corruption(
        path + ": the damaged tail after offset " + std::to_string(scan->committed_bytes) + " is " +
        std::to_string(recovery->dropped_bytes) + " bytes, above max_dropped_bytes=" +
        std::to_string(options.max_dropped_bytes) + " (" + recovery->stop_reason + ")");
  }
  return Status::Ok();
}

}  // namespace

DatasetLog::DatasetLog(std::string path, const DatasetLogOptions& options, FileSystem* fs)
    : path_(std::move(path)), options_(options), fs_(fs) {}

DatasetLog::~DatasetLog() = default;

Result<std::unique_ptr<DatasetLog>> DatasetLog::Open(const std::string& path,
                                                     const DatasetLogOptions& options,
                                                     const DatasetRecordCallback& on_record,
                                                     FileSystem* fs) {
  std::unique_ptr<DatasetLog> log(new DatasetLog(path, options, fs));
  ScanResult scan;
  RecordFileRecovery file;
  auto writer = ContinueRecordFile(
      path, FileOptions(options), options.create_if_missing,
      [&](RecordReader& r) -> Result<uint64_t> {
        MIMIC_RETURN_IF_ERROR(Recover(r, path, options, fs, on_record, &scan, &log->recovery_));
        return scan.committed_bytes;
      },
      &file, &log->lock_, fs);
  if (!writer.ok()) {
    if (writer.status().code() == Status::Code::kNotFound && !options.create_if_missing) {
      return Status::NotFound("dataset log " + writer.status().message());
    }
    return writer.status();
  }
  log->writer_ = std::move(*writer);
  if (file.created) {
    log->recovery_.created = true;
    log->recovery_.valid_bytes = kRecordFileHeaderBytes;
    log->committed_bytes_ = kRecordFileHeaderBytes;
    spdlog::info("event=dataset_log_created path={}", LogValue(path));
    return log;
  }
  const DatasetLogRecovery& rec = log->recovery_;
  if (rec.dropped_bytes > 0) {
    spdlog::warn(
        "event=dataset_log_truncated path={} valid_bytes={} dropped_bytes={} "
        "dropped_records={} reason={}",
        LogValue(path), rec.valid_bytes, rec.dropped_bytes, rec.dropped_records,
        LogValue(rec.stop_reason));
  }
  log->committed_bytes_ = scan.committed_bytes;
  log->record_count_ = scan.committed_records;
  log->next_index_ = scan.committed_records;
  log->cursors_ = std::move(scan.cursors);
  spdlog::info("event=dataset_log_opened path={} records={} bytes={} actors={}", LogValue(path),
               log->record_count_, log->committed_bytes_, log->cursors_.size());
  return log;
}

Status DatasetLog::Usable() const {
  if (!broken_.empty()) {
    return Status::FailedPrecondition("dataset log " + path_ + " is unusable: " + broken_);
  }
  return Status::Ok();
}

void DatasetLog::ForgetStaged() {
  next_index_ = record_count_;
  staged_bytes_ = 0;
  staged_cursors_.clear();
}

uint64_t DatasetLog::CommittedSequence(uint64_t actor_id) const {
  auto it = cursors_.find(actor_id);
  return it == cursors_.end() ? 0 : it->second;
}

uint64_t DatasetLog::StagedSequence(uint64_t actor_id) const {
  auto it = staged_cursors_.find(actor_id);
  return it == staged_cursors_.end() ? CommittedSequence(actor_id) : it->second;
}

Status DatasetLog::Stage(const proto::TransitionBatch& batch) {
  MIMIC_RETURN_IF_ERROR(Usable());
  MIMIC_RETURN_IF_ERROR(Validate(batch));
  if (batch.transitions_size() == 0) return Status::Ok();
  const uint64_t actor = batch.actor_id();
  auto where = [&] {
    return "batch " + std::to_string(batch.sequence()) + " of actor " + std::to_string(actor);
  };
  const uint64_t last = StagedSequence(actor);
  if (batch.sequence() <= last) {
    return Status::InvalidArgument(where() + " is not after the last stored batch " +
                                   std::to_string(last));
  }
  // A framed DatasetRecord is the transition plus at most 8 + 2 + 11 + 11 + 11 bytes.
  constexpr size_t kEnvelopeBytes = 48;
  uint64_t batch_bytes = 0;
  for (int i = 0; i < batch.transitions_size(); ++i) {
    const proto::Transition& t = batch.transitions(i);
    if (t.actor_id() != actor) {
      return Status::InvalidArgument(where() + ": transitions[" + std::to_string(i) +
                                     "] has actor_id " + std::to_string(t.actor_id()));
    }
    const size_t bytes = t.ByteSizeLong() + kEnvelopeBytes;
    if (bytes > options_.max_record_bytes) {
      return Status::InvalidArgument(
          where() + ": transitions[" + std::to_string(i) + "] of " +
          std::to_string(t.ByteSizeLong()) +
          " bytes exceeds max_record_bytes=" + std::to_string(options_.max_record_bytes));
    }
    batch_bytes += bytes;
  }
  if (batch_bytes > options_.max_commit_bytes) {
    return Status::InvalidArgument(
        where() + " needs ~" + std::to_string(batch_bytes) +
        " bytes, above max_commit_bytes=" + std::to_string(options_.max_commit_bytes));
  }
  if (staged_bytes_ + batch_bytes > options_.max_commit_bytes) {
    return Status::OutOfRange(where() + " would take the staged bytes past max_commit_bytes=" +
                              std::to_string(options_.max_commit_bytes) + "; commit first");
  }
  scratch_.set_schema_version(proto::kSchemaVersion);
  scratch_.set_batch_sequence(batch.sequence());
  for (const proto::Transition& t : batch.transitions()) {
    *scratch_.mutable_transition() = t;  // reuses the repeated fields' capacity
    scratch_.set_index(next_index_);
    Status s = writer_->AddMessage(scratch_);
    if (!s.ok()) {
      ForgetStaged();  // the writer rolled the file back to the last commit
      return s;
    }
    ++next_index_;
  }
  staged_cursors_[actor] = batch.sequence();
  staged_bytes_ += batch_bytes;
  return Status::Ok();
}

Status DatasetLog::Commit() {
  MIMIC_RETURN_IF_ERROR(Usable());
  if (next_index_ == record_count_) return Status::Ok();
  proto::DatasetRecord marker;
  marker.set_schema_version(proto::kSchemaVersion);
  marker.set_index(next_index_);
  Status s = writer_->AddMessage(marker);
  if (s.ok()) s = writer_->Sync();
  if (!s.ok()) {
    ForgetStaged();
    if (writer_->synced_size() != committed_bytes_ || writer_->size() != committed_bytes_) {
      broken_ = "rollback after a failed commit did not restore the file: " + s.ToString();
    }
    return s;
  }
  for (const auto& [actor, sequence] : staged_cursors_) cursors_[actor] = sequence;
  staged_cursors_.clear();
  staged_bytes_ = 0;
  record_count_ = next_index_;
  committed_bytes_ = writer_->size();
  return Status::Ok();
}

Status DatasetLog::AppendBatch(const proto::TransitionBatch& batch) {
  MIMIC_RETURN_IF_ERROR(Stage(batch));
  return Commit();
}

Status DatasetLog::DiscardStaged() {
  MIMIC_RETURN_IF_ERROR(Usable());
  ForgetStaged();
  Status s = writer_->Rollback();
  if (!s.ok()) broken_ = "rollback of staged records failed: " + s.ToString();
  return s;
}

Status DatasetLog::TruncateTo(uint64_t bytes) {
  MIMIC_RETURN_IF_ERROR(Usable());
  if (next_index_ != record_count_) {
    return Status::FailedPrecondition("TruncateTo with " + std::to_string(staged_records()) +
                                      " records staged; commit or discard them first");
  }
  if (bytes > committed_bytes_) {
    return Status::OutOfRange("TruncateTo " + std::to_string(bytes) + " bytes: " + path_ +
                              " holds only " + std::to_string(committed_bytes_));
  }
  if (bytes == committed_bytes_) return Status::Ok();
  MIMIC_RETURN_IF_ERROR(writer_->Flush());
  ScanResult scan;
  MIMIC_RETURN_IF_ERROR(Scan(path_, options_, fs_, bytes, nullptr, &scan));
  if (scan.committed_bytes != bytes || scan.frames_end != bytes) {
    return Status::InvalidArgument(std::to_string(bytes) + " is not a commit boundary of " + path_ +
                                   " (the nearest one below is " +
                                   std::to_string(scan.committed_bytes) + ")");
  }
  writer_.reset();
  auto writer = RecordWriter::OpenForAppend(path_, bytes, FileOptions(options_), fs_);
  if (!writer.ok()) {
    broken_ = "reopening after TruncateTo failed: " + writer.status().ToString();
    return writer.status();
  }
  writer_ = std::move(*writer);
  spdlog::info("event=dataset_log_truncated_to path={} bytes={} records={} dropped_records={}",
               LogValue(path_), bytes, scan.committed_records,
               record_count_ - scan.committed_records);
  committed_bytes_ = bytes;
  record_count_ = scan.committed_records;
  next_index_ = record_count_;
  cursors_ = std::move(scan.cursors);
  return Status::Ok();
}

Status ReadDatasetLog(const std::string& path, const DatasetRecordCallback& on_record,
                      DatasetLogRecovery* recovery, const DatasetLogOptions& options,
                      FileSystem* fs) {
  ScanResult scan;
  DatasetLogRecovery local;
  DatasetLogOptions unlimited = options;
  unlimited.max_dropped_bytes = UINT64_MAX;  // reading drops nothing, so any tail is reportable
  auto reader = RecordReader::Open(path, FileOptions(unlimited), fs);
  if (!reader.ok()) return reader.status();
  MIMIC_RETURN_IF_ERROR(Recover(**reader, path, unlimited, fs, on_record, &scan, &local));
  if (recovery) *recovery = local;
  return Status::Ok();
}

}  // namespace mimic::storage
