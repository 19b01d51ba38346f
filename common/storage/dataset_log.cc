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

// A lost record took at least a frame header and a byte of a damaged range, so a range of n bytes
// can have held at most n / kMinRecordFrameBytes: a frame after damage claiming more is no frame
// of this log (a forged one inside a payload, say).
constexpr uint64_t kMinRecordFrameBytes = kFrameHeaderBytes + 1;

// What a walk through the log found.
struct Walk {
  uint64_t kept_records = 0;
  uint64_t committed_bytes = kRecordFileHeaderBytes;  // end of the last intact commit marker
  uint64_t pending_records = 0;                       // complete records after it
  uint64_t frames_end = kRecordFileHeaderBytes;       // end of the last good frame
  std::string stop_reason;                       // empty at a clean end of file
  std::vector<DatasetLogLoss> lost;              // damaged ranges before committed_bytes
  std::unordered_map<uint64_t, uint64_t> cursors;  // of the kept records
  bool broken_tail = false;  // a frame after the last marker broke the log's rules
  uint64_t kept_as_acknowledged = 0;  // committed by options.acknowledged_records, not a marker
};

// The one reading of the log's rules (the header comment's), shared by Scan, the rewrite and
// TruncateTo: walks the frames r reads up to limit bytes, calls emit for every kept record (its
// index set to its position in the recovered log) and emit_commit(records kept so far) after the
// kept records of each intact commit marker. Records wait in a reused pool until a marker comes,
// so nothing uncommitted is ever emitted.
Status WalkLog(RecordReader& r, const DatasetLogOptions& options, uint64_t limit,
               const DatasetRecordCallback& emit,
               const std::function<Status(uint64_t records)>& emit_commit, Walk* out) {
  std::vector<proto::DatasetRecord> pool;
  size_t pending = 0;
  uint64_t expected = 0;                           // the original index the next frame should have
  std::unordered_map<uint64_t, uint64_t> seen;     // per actor, the last sequence of any record
  std::vector<DatasetLogLoss> uncommitted_damage;  // damage since the last marker
  uint64_t broken_frames = 0;  // frames since the last marker that broke the rules
  uint64_t taken_end = kRecordFileHeaderBytes;  // end of the last frame taken
  const uint64_t acknowledged = options.acknowledged_records;
  // Everything pending is committed, and so is every damaged range before it: at a marker, or
  // where the acknowledged count says a lost marker stood (end: where the commit ends).
  auto commit = [&](uint64_t end, bool by_marker) -> Status {
    for (size_t i = 0; i < pending; ++i) {
      proto::DatasetRecord& rec = pool[i];
      out->cursors[rec.transition().actor_id()] = rec.batch_sequence();
      rec.set_index(out->kept_records++);
      if (emit) MIMIC_RETURN_IF_ERROR(emit(rec));
    }
    // A later marker proves the earlier commits too.
    out->kept_as_acknowledged = by_marker ? 0 : out->kept_as_acknowledged + pending;
    if (emit_commit) MIMIC_RETURN_IF_ERROR(emit_commit(out->kept_records));
    out->lost.insert(out->lost.end(), uncommitted_damage.begin(), uncommitted_damage.end());
    uncommitted_damage.clear();
    broken_frames = 0;
    out->committed_bytes = end;
    pending = 0;
    return Status::Ok();
  };
  // Pending records all below the acknowledged count, with no marker after them (yet).
  auto pending_acknowledged = [&] {
    return pending > 0 && pool[pending - 1].index() < acknowledged;
  };
  std::string_view payload;
  while (r.valid_bytes() < limit) {
    auto got = r.Next(&payload);
    if (!got.ok()) return got.status();
    if (!*got) {
      out->stop_reason = r.stop_reason();
      break;
    }
    // A frame that passes its checksums but not the log's rules is damage too: found by searching
    // through damage, it may be a payload's bytes that look like a frame; right after a good
    // frame, it is no torn write either (a crash never writes one), so a tail holding one is
    // damage, not a torn commit.
    const bool searched = r.resynchronised();
    auto reject = [&](const std::string& why) -> Status {
      if (!searched) ++broken_frames;
      return r.Reject(why);
    };
    if (pending == pool.size()) pool.emplace_back();
    proto::DatasetRecord& record = pool[pending];
    if (Status s = DecodeInto(payload, &record, options.max_record_bytes); !s.ok()) {
      MIMIC_RETURN_IF_ERROR(reject("not a DatasetRecord: " + s.message()));
      continue;
    }
    uint64_t lost_here = 0;
    if (searched) {
      const DamagedRange& d = r.skipped().back();
      if (record.index() < expected || record.index() - expected > d.bytes / kMinRecordFrameBytes) {
        MIMIC_RETURN_IF_ERROR(reject("index " + std::to_string(record.index()) +
                                     " does not follow " + std::to_string(expected) + " across " +
                                     std::to_string(d.bytes) + " damaged bytes"));
        continue;
      }
      lost_here = record.index() - expected;
    } else if (record.index() != expected) {
      MIMIC_RETURN_IF_ERROR(reject("has index " + std::to_string(record.index()) + ", expected " +
                                   std::to_string(expected)));
      continue;
    }
    if (record.has_transition()) {
      auto it = seen.find(record.transition().actor_id());
      if (it != seen.end() && record.batch_sequence() < it->second) {
        MIMIC_RETURN_IF_ERROR(reject("record " + std::to_string(record.index()) + " of actor " +
                                     std::to_string(record.transition().actor_id()) +
                                     " has batch " + std::to_string(record.batch_sequence()) +
                                     " after batch " + std::to_string(it->second)));
        continue;
      }
    }
    // The frame is taken. A record at or past the acknowledged count after acknowledged pending
    // ones: their marker was lost (a marker here would have committed them).
    if (record.has_transition() && record.index() >= acknowledged && pending_acknowledged()) {
      MIMIC_RETURN_IF_ERROR(commit(taken_end, /*by_marker=*/false));
    }
    taken_end = r.valid_bytes();
    if (searched) {
      const DamagedRange& d = r.skipped().back();
      uncommitted_damage.push_back({d.offset, d.bytes, lost_here, expected, d.reason});
      expected = record.index();
    }
    if (record.has_transition()) {
      seen[record.transition().actor_id()] = record.batch_sequence();
      ++pending;
      ++expected;
      continue;
    }
    MIMIC_RETURN_IF_ERROR(commit(r.valid_bytes(), /*by_marker=*/true));
  }
  if (pending_acknowledged()) MIMIC_RETURN_IF_ERROR(commit(taken_end, /*by_marker=*/false));
  out->pending_records = pending;
  out->frames_end = r.valid_bytes();
  out->broken_tail = broken_frames > 0 || r.stop() == ReadStop::kRejected;
  return Status::Ok();
}

// Walks the whole log r reads for Scan and ReadDatasetLog and says what recovery keeps and drops.
Status Recover(RecordReader& r, const std::string& path, const DatasetLogOptions& options,
               FileSystem* fs, const DatasetRecordCallback& on_record, Walk* walk,
               DatasetLogRecovery* recovery) {
  MIMIC_RETURN_IF_ERROR(WalkLog(r, options, UINT64_MAX, on_record, nullptr, walk));
  auto size = fs->FileSize(path);
  if (!size.ok()) return size.status();
  recovery->format_version = r.version();
  recovery->records = walk->kept_records;
  recovery->valid_bytes = walk->committed_bytes;
  recovery->dropped_bytes = *size > walk->committed_bytes ? *size - walk->committed_bytes : 0;
  recovery->dropped_records = walk->pending_records;
  if (recovery->dropped_bytes > 0) {
    recovery->stop_reason =
        walk->stop_reason.empty() ? "records after the last commit marker" : walk->stop_reason;
  }
  if (recovery->dropped_bytes > options.max_torn_bytes) {
    recovery->tail_is_damage = true;
    recovery->tail_damage = "longer than one commit can tear (max_torn_bytes=" +
                            std::to_string(options.max_torn_bytes) + ")";
  } else if (walk->broken_tail) {
    recovery->tail_is_damage = true;
    recovery->tail_damage = "holds a frame that breaks the log's rules, which no crash writes";
  }
  recovery->lost = walk->lost;
  // A damaged file header is damage even when no commit follows it (it is no torn write), so the
  // rewrite gives the log a good header again.
  if (!r.skipped().empty() && r.skipped().front().offset == 0 &&
      (recovery->lost.empty() || recovery->lost.front().offset != 0)) {
    const DamagedRange& h = r.skipped().front();
    recovery->lost.insert(recovery->lost.begin(), {h.offset, h.bytes, 0, 0, h.reason});
  }
  recovery->renumbered_from = walk->kept_records;
  for (const DatasetLogLoss& loss : recovery->lost) {
    recovery->lost_bytes += loss.bytes;
    recovery->lost_records += loss.records;
    if (loss.records > 0)
      recovery->renumbered_from = std::min(recovery->renumbered_from, loss.first_index);
  }
  // The acknowledged count against what the walk accounted for: kept records and those lost in
  // damage before the last commit; the rest was in the tail.
  recovery->kept_as_acknowledged = walk->kept_as_acknowledged;
  const uint64_t accounted = walk->kept_records + recovery->lost_records;
  if (options.acknowledged_records > accounted) {
    recovery->acknowledged_missing = options.acknowledged_records - accounted;
  }
  if (recovery->kept_as_acknowledged > 0 || recovery->acknowledged_missing > 0) {
    recovery->tail_is_damage = true;
    recovery->tail_damage =
        "the log's last commit marker covers fewer than the " +
        std::to_string(options.acknowledged_records) +
        " records known to be acknowledged: " + std::to_string(recovery->kept_as_acknowledged) +
        " intact records kept without their marker, " +
        std::to_string(recovery->acknowledged_missing) + " missing";
  }
  return Status::Ok();
}

}  // namespace

std::string DatasetLogRecovery::LostRanges() const {
  std::string out;
  for (const DatasetLogLoss& loss : lost) {
    if (!out.empty()) out += ',';
    out += std::to_string(loss.offset) + "-" + std::to_string(loss.offset + loss.bytes);
  }
  return out;
}

std::string DatasetLogRecovery::DescribeDamage() const {
  std::string out;
  for (const DatasetLogLoss& loss : lost) {
    if (!out.empty()) out += "; ";
    out += "bytes " + std::to_string(loss.offset) + " to " +
           std::to_string(loss.offset + loss.bytes) + " are damaged (" + loss.reason + "), " +
           std::to_string(loss.records) + " records lost";
  }
  if (tail_is_damage && dropped_bytes == 0) {
    if (!out.empty()) out += "; ";
    out += "the log ends at offset " + std::to_string(valid_bytes) + ": " + tail_damage;
  } else if (tail_is_damage) {
    if (!out.empty()) out += "; ";
    out += "the last " + std::to_string(dropped_bytes) + " bytes from offset " +
           std::to_string(valid_bytes) + " are damaged: " + tail_damage + " (" + stop_reason +
           "), " + std::to_string(dropped_records) + " complete records in them";
  }
  return out;
}

DatasetLog::DatasetLog(std::string path, const DatasetLogOptions& options, FileSystem* fs)
    : path_(std::move(path)), options_(options), fs_(fs) {}

DatasetLog::~DatasetLog() = default;

Result<std::unique_ptr<DatasetLog>> DatasetLog::Open(const std::string& path,
                                                     const DatasetLogOptions& options,
                                                     const DatasetRecordCallback& on_record,
                                                     FileSystem* fs) {
  auto log = Scan(path, options, on_record, fs);
  if (!log.ok()) return log.status();
  MIMIC_RETURN_IF_ERROR((*log)->ApplyRecovery());
  return log;
}

Result<std::unique_ptr<DatasetLog>> DatasetLog::Scan(const std::string& path,
                                                     const DatasetLogOptions& options,
                                                     const DatasetRecordCallback& on_record,
                                                     FileSystem* fs) {
  std::unique_ptr<DatasetLog> log(new DatasetLog(path, options, fs));
  const Status exists = fs->FileExists(path);
  if (!exists.ok() && exists.code() != Status::Code::kNotFound) return exists;
  if (!exists.ok()) {
    if (!options.create_if_missing) return Status::NotFound("dataset log " + path + " not found");
    log->recovery_.created = true;
    log->recovery_.format_version = kRecordFileVersion;
    log->recovery_.valid_bytes = kRecordFileHeaderBytes;
    log->committed_bytes_ = kRecordFileHeaderBytes;
    return log;
  }
  auto lock = fs->LockFile(path);
  if (!lock.ok()) return lock.status();
  log->lock_ = std::move(*lock);
  Walk walk;
  {
    auto reader = RecordReader::Open(path, FileOptions(options), fs);
    if (!reader.ok()) return reader.status();
    MIMIC_RETURN_IF_ERROR(Recover(**reader, path, options, fs, on_record, &walk, &log->recovery_));
  }
  log->committed_bytes_ = walk.committed_bytes;
  log->record_count_ = walk.kept_records;
  log->next_index_ = walk.kept_records;
  log->cursors_ = std::move(walk.cursors);
  return log;
}

Status DatasetLog::ApplyRecovery(bool keep_original) {
  if (applied_)
    return Status::FailedPrecondition("dataset log " + path_ + ": recovery applied already");
  applied_ = true;
  const DatasetLogRecovery& rec = recovery_;
  const RecordFileOptions file_options = FileOptions(options_);
  if (rec.created) {
    auto writer = RecordWriter::Create(path_, file_options, fs_);
    if (!writer.ok()) {
      broken_ = "creating it failed: " + writer.status().ToString();
      return writer.status();
    }
    auto lock = fs_->LockFile(path_);
    if (!lock.ok()) {
      broken_ = "locking it failed: " + lock.status().ToString();
      return lock.status();
    }
    lock_ = std::move(*lock);
    writer_ = std::move(*writer);
    spdlog::info("event=dataset_log_created path={}", LogValue(path_));
    return Status::Ok();
  }
  // Damage that leaves bytes to move aside or a marker to restore (a log that merely ends early,
  // at a commit boundary, has neither).
  const bool damage_to_keep = !rec.lost.empty() || rec.kept_as_acknowledged > 0 ||
                              (rec.tail_is_damage && rec.dropped_bytes > 0);
  const bool rewrite = rec.format_version != kRecordFileVersion || damage_to_keep || keep_original;
  if (rewrite) {
    Status s = Rewrite(damage_to_keep || keep_original ? ".damaged" : ".v1");
    if (!s.ok()) {
      broken_ = "its recovery failed: " + s.ToString();
      return s;
    }
  } else {
    // Intact, or a torn last commit: cut in place (OpenForAppend syncs the cut).
    auto writer = RecordWriter::OpenForAppend(path_, rec.valid_bytes, file_options, fs_);
    if (!writer.ok()) {
      broken_ = "reopening it failed: " + writer.status().ToString();
      return writer.status();
    }
    writer_ = std::move(*writer);
    if (rec.dropped_bytes > 0) {
      spdlog::warn(
          "event=dataset_log_truncated path={} valid_bytes={} dropped_bytes={} "
          "dropped_records={} reason={}",
          LogValue(path_), rec.valid_bytes, rec.dropped_bytes, rec.dropped_records,
          LogValue(rec.stop_reason));
    }
    if (rec.damaged()) {
      spdlog::error(
          "event=dataset_log_recovered path={} records={} acknowledged_missing={} "
          "kept_original=none reason={}",
          LogValue(path_), rec.records, rec.acknowledged_missing, LogValue(rec.DescribeDamage()));
    }
  }
  spdlog::info("event=dataset_log_opened path={} records={} bytes={} actors={}", LogValue(path_),
               record_count_, committed_bytes_, cursors_.size());
  return Status::Ok();
}

Status DatasetLog::Rewrite(const std::string& suffix) {
  auto kept_as = KeptFileName(path_, suffix, fs_);
  if (!kept_as.ok()) return kept_as.status();
  const RecordFileOptions file_options = FileOptions(options_);
  Walk again;
  auto size = ReplaceRecordFileKeepingOriginal(
      path_, *kept_as, file_options,
      [&](RecordWriter& writer) -> Status {
        auto reader = RecordReader::Open(path_, file_options, fs_);
        if (!reader.ok()) return reader.status();
        proto::DatasetRecord marker;
        marker.set_schema_version(proto::kSchemaVersion);
        MIMIC_RETURN_IF_ERROR(WalkLog(
            **reader, options_, UINT64_MAX,
            [&](const proto::DatasetRecord& record) { return writer.AddMessage(record); },
            [&](uint64_t records) {
              marker.set_index(records);
              return writer.AddMessage(marker);
            },
            &again));
        // The lock kept writers out, so a different reading means the disk is failing now.
        if (again.kept_records != record_count_ || again.cursors != cursors_) {
          return Status::Corruption(path_ + " read differently while it was rewritten (" +
                                    std::to_string(again.kept_records) + " records, scanned " +
                                    std::to_string(record_count_) + ")");
        }
        return Status::Ok();
      },
      &lock_, fs_);
  if (!size.ok()) return size.status();
  auto writer = RecordWriter::OpenForAppend(path_, *size, file_options, fs_);
  if (!writer.ok()) return writer.status();
  writer_ = std::move(*writer);
  committed_bytes_ = *size;
  recovery_.rewritten = true;
  recovery_.kept_original = *kept_as;
  const DatasetLogRecovery& rec = recovery_;
  if (rec.damaged()) {
    spdlog::error(
        "event=dataset_log_recovered path={} format_version={} records={} lost_bytes={} "
        "lost_ranges={} lost_records={} renumbered_from={} dropped_bytes={} dropped_records={} "
        "tail_is_damage={} kept_as_acknowledged={} acknowledged_missing={} kept_original={} "
        "reason={}",
        LogValue(path_), rec.format_version, rec.records, rec.lost_bytes,
        rec.LostRanges().empty() ? "none" : rec.LostRanges(), rec.lost_records, rec.renumbered_from,
        rec.dropped_bytes, rec.dropped_records, rec.tail_is_damage, rec.kept_as_acknowledged,
        rec.acknowledged_missing, LogValue(rec.kept_original), LogValue(rec.DescribeDamage()));
  } else {
    spdlog::warn(
        "event=dataset_log_rewritten path={} format_version={} records={} dropped_bytes={} "
        "dropped_records={} kept_original={} reason={}",
        LogValue(path_), rec.format_version, rec.records, rec.dropped_bytes, rec.dropped_records,
        LogValue(rec.kept_original),
        rec.format_version != kRecordFileVersion ? "converted to format version 2"
                                                 : "kept the tail the caller asked to keep");
  }
  return Status::Ok();
}

Status DatasetLog::Usable() const {
  if (!broken_.empty()) {
    return Status::FailedPrecondition("dataset log " + path_ + " is unusable: " + broken_);
  }
  if (!writer_) {
    return Status::FailedPrecondition("dataset log " + path_ +
                                      " is scanned, not open for appending (ApplyRecovery)");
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
  // A framed DatasetRecord is the transition plus at most 16 + 2 + 11 + 11 + 11 bytes.
  constexpr size_t kEnvelopeBytes = 56;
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
  Walk walk;
  {
    auto reader = RecordReader::Open(path_, FileOptions(options_), fs_);
    if (!reader.ok()) return reader.status();
    DatasetLogOptions live = options_;
    live.acknowledged_records = 0;  // the live log's markers are whole
    MIMIC_RETURN_IF_ERROR(WalkLog(**reader, live, bytes, nullptr, nullptr, &walk));
  }
  if (walk.committed_bytes != bytes || walk.frames_end != bytes) {
    return Status::InvalidArgument(std::to_string(bytes) + " is not a commit boundary of " + path_ +
                                   " (the nearest one below is " +
                                   std::to_string(walk.committed_bytes) + ")");
  }
  writer_.reset();
  auto writer = RecordWriter::OpenForAppend(path_, bytes, FileOptions(options_), fs_);
  if (!writer.ok()) {
    broken_ = "reopening after TruncateTo failed: " + writer.status().ToString();
    return writer.status();
  }
  writer_ = std::move(*writer);
  spdlog::info("event=dataset_log_truncated_to path={} bytes={} records={} dropped_records={}",
               LogValue(path_), bytes, walk.kept_records, record_count_ - walk.kept_records);
  committed_bytes_ = bytes;
  record_count_ = walk.kept_records;
  next_index_ = record_count_;
  cursors_ = std::move(walk.cursors);
  return Status::Ok();
}

Status ReadDatasetLog(const std::string& path, const DatasetRecordCallback& on_record,
                      DatasetLogRecovery* recovery, const DatasetLogOptions& options,
                      FileSystem* fs) {
  Walk walk;
  DatasetLogRecovery local;
  auto reader = RecordReader::Open(path, FileOptions(options), fs);
  if (!reader.ok()) return reader.status();
  MIMIC_RETURN_IF_ERROR(Recover(**reader, path, options, fs, on_record, &walk, &local));
  if (recovery) *recovery = local;
  return Status::Ok();
}

}  // namespace mimic::storage
