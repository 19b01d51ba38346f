#include "common/storage/record_file.h"

#include <google/protobuf/message_lite.h>

#include <algorithm>
#include <cassert>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "common/storage/atomic_file.h"
#include "common/storage/coding.h"

namespace mimic::storage {

std::string ContentTagName(uint32_t tag) {
  std::string name;
  for (int i = 0; i < 4; ++i) {
    char c = static_cast<char>((tag >> (8 * i)) & 0xff);
    if (c < 0x21 || c > 0x7e) {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%08x", tag);
      return hex;
    }
    name.push_back(c);
  }
  return name;
}

const char* ReadStopName(ReadStop stop) {
  switch (stop) {
    case ReadStop::kNone:
      return "none";
    case ReadStop::kEndOfFile:
      return "end_of_file";
    case ReadStop::kTruncatedFrame:
      return "truncated_frame";
    case ReadStop::kZeroLength:
      return "zero_length";
    case ReadStop::kOversizedFrame:
      return "oversized_frame";
    case ReadStop::kChecksumMismatch:
      return "checksum_mismatch";
    case ReadStop::kNoSyncMarker:
      return "no_sync_marker";
    case ReadStop::kHeaderChecksumMismatch:
      return "header_checksum_mismatch";
    case ReadStop::kDamagedFileHeader:
      return "damaged_file_header";
    case ReadStop::kRejected:
      return "rejected";
  }
  return "unknown";
}

std::string FormatRanges(const std::vector<DamagedRange>& ranges) {
  std::string out;
  for (const DamagedRange& r : ranges) {
    if (!out.empty()) out += ',';
    out += std::to_string(r.offset) + "-" + std::to_string(r.end());
  }
  return out;
}

namespace {

std::string EncodeHeader(uint32_t version, uint32_t content) {
  std::string h(kRecordFileMagic);
  PutFixed32(&h, version);
  PutFixed32(&h, content);
  PutFixed32(&h, Crc32(h));
  return h;
}

// A version 2 frame header for a payload of length bytes with checksum payload_crc.
void EncodeFrameHeader(char* dst, uint32_t length, uint32_t payload_crc) {
  EncodeFixed32(dst, kFrameSyncMarker);
  EncodeFixed32(dst + 4, length);
  EncodeFixed32(dst + 8, payload_crc);
  EncodeFixed32(dst + 12, Crc32(std::string_view(dst, 12)));
}

// Bits in which two equally long byte strings differ.
int BitsDiffering(std::string_view a, std::string_view b) {
  int bits = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    bits += __builtin_popcount(static_cast<unsigned char>(a[i] ^ b[i]));
  }
  return bits;
}

// A damaged file header within this many bits of the expected one is taken for it.
constexpr int kMaxHeaderBitsDamaged = 3;

}  // namespace

std::string EncodeFileHeader(uint32_t content) {
  return EncodeHeader(kRecordFileVersion, content);
}

void AppendFrame(std::string_view payload, std::string* dst) {
  assert(!payload.empty() && payload.size() <= UINT32_MAX);
  const size_t start = dst->size();
  dst->resize(start + kFrameHeaderBytes);
  EncodeFrameHeader(dst->data() + start, static_cast<uint32_t>(payload.size()), Crc32(payload));
  dst->append(payload);
}

// ---- RecordWriter ----

RecordWriter::RecordWriter(std::string path, std::unique_ptr<WritableFile> file,
                           const RecordFileOptions& o)
    : path_(std::move(path)), file_(std::move(file)), options_(o) {
  file_size_ = file_->Size();
  synced_size_ = file_size_;
  buffer_.reserve(options_.buffer_bytes + kFrameHeaderBytes);
}

RecordWriter::~RecordWriter() {
  if (file_) file_->Close();
}

Result<std::unique_ptr<RecordWriter>> RecordWriter::Create(const std::string& path,
                                                           const RecordFileOptions& options,
                                                           FileSystem* fs) {
  AtomicFileOptions atomic;
  atomic.sync = options.fsync;
  MIMIC_RETURN_IF_ERROR(ReplaceFileAtomically(path, EncodeFileHeader(options.content), atomic, fs));
  auto file = fs->ReopenWritableFile(path);
  if (!file.ok()) return file.status();
  return std::unique_ptr<RecordWriter>(new RecordWriter(path, std::move(*file), options));
}

namespace {

// The format version in path's header, or 0 when the header is short or fails its checks.
Result<uint32_t> HeaderVersion(const std::string& path, FileSystem* fs) {
  auto file = fs->NewSequentialFile(path);
  if (!file.ok()) return file.status();
  char h[kRecordFileHeaderBytes];
  size_t have = 0;
  while (have < sizeof h) {
    auto n = (*file)->Read(h + have, sizeof h - have);
    if (!n.ok()) return n.status();
    if (*n == 0) return 0u;
    have += *n;
  }
  if (std::string_view(h, kRecordFileMagic.size()) != kRecordFileMagic ||
      DecodeFixed32(h + 16) != Crc32(std::string_view(h, 16))) {
    return 0u;
  }
  return DecodeFixed32(h + 8);
}

}  // namespace

Result<std::unique_ptr<RecordWriter>> RecordWriter::OpenForAppend(const std::string& path,
                                                                  uint64_t valid_bytes,
                                                                  const RecordFileOptions& options,
                                                                  FileSystem* fs) {
  if (valid_bytes < kRecordFileHeaderBytes) {
    return Status::InvalidArgument("append to " + path + " after " + std::to_string(valid_bytes) +
                                   " bytes: inside the file header");
  }
  // Frames of two versions in one file would make neither reader right. (A damaged header reads
  // as version 0 here: its reader took it for a version 2 one.)
  auto version = HeaderVersion(path, fs);
  if (!version.ok()) return version.status();
  if (*version != 0 && *version != kRecordFileVersion) {
    return Status::FailedPrecondition(
        "append to " + path + ": it is in record file format version " + std::to_string(*version) +
        ", this build writes " + std::to_string(kRecordFileVersion) + " (convert it first)");
  }
  auto file = fs->ReopenWritableFile(path);
  if (!file.ok()) return file.status();
  WritableFile& f = **file;
  if (f.Size() < valid_bytes) {
    return Status::InvalidArgument("append to " + path + " after " + std::to_string(valid_bytes) +
                                   " bytes: the file has only " + std::to_string(f.Size()));
  }
  if (f.Size() > valid_bytes) {
    // The tail is gone for good before anything new is acknowledged after it.
    MIMIC_RETURN_IF_ERROR(f.Truncate(valid_bytes));
    if (options.fsync) MIMIC_RETURN_IF_ERROR(f.Sync());
  }
  return std::unique_ptr<RecordWriter>(new RecordWriter(path, std::move(*file), options));
}

Result<std::string> KeptFileName(const std::string& path, const std::string& suffix,
                                 FileSystem* fs) {
  const std::time_t now = std::time(nullptr);
  std::tm utc = {};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  const std::string base = path + suffix + "-" + stamp;
  for (int n = 1; n <= 1000; ++n) {
    const std::string name = n == 1 ? base : base + "-" + std::to_string(n);
    const Status exists = fs->FileExists(name);
    if (exists.code() == Status::Code::kNotFound) return name;
    if (!exists.ok()) return exists;
  }
  return Status::FailedPrecondition("no free name like " + base + " (1000 taken)");
}

Result<uint64_t> ReplaceRecordFileKeepingOriginal(
    const std::string& path, const std::string& kept_as, const RecordFileOptions& options,
    const std::function<Status(RecordWriter& writer)>& write, std::unique_ptr<FileLock>* lock,
    FileSystem* fs) {
  AtomicFileOptions atomic;
  atomic.sync = options.fsync;
  MIMIC_RETURN_IF_ERROR(KeepFileAs(path, kept_as, atomic, fs));
  // A stale temporary from a crash before is overwritten.
  const std::string tmp = path + ".rewrite";
  uint64_t size = 0;
  {
    auto writer = RecordWriter::Create(tmp, options, fs);
    if (!writer.ok()) return writer.status();
    Status s = write(**writer);
    if (s.ok()) s = (*writer)->Sync();
    if (s.ok()) size = (*writer)->size();
    if (s.ok()) s = (*writer)->Close();
    if (!s.ok()) {
      writer->reset();
      fs->RemoveFile(tmp);  // best effort: path is untouched either way
      return s;
    }
  }
  if (lock != nullptr) {
    // The lock follows the file, so the new one is locked before it takes path's name.
    auto held = fs->LockFile(tmp);
    if (!held.ok()) return held.status();
    *lock = std::move(*held);
  }
  MIMIC_RETURN_IF_ERROR(fs->RenameFile(tmp, path));
  if (options.fsync) MIMIC_RETURN_IF_ERROR(fs->SyncDir(DirName(path)));
  return size;
}

Result<std::unique_ptr<RecordWriter>> ContinueRecordFile(
    const std::string& path, const RecordFileOptions& options, bool create, const KeepPrefix& keep,
    RecordFileRecovery* recovery, std::unique_ptr<FileLock>* lock, FileSystem* fs) {
  *recovery = {};
  const Status exists = fs->FileExists(path);
  if (!exists.ok() && exists.code() != Status::Code::kNotFound) return exists;
  if (!exists.ok()) {
    if (!create) return Status::NotFound(path + " not found");
    auto writer = RecordWriter::Create(path, options, fs);
    if (!writer.ok()) return writer.status();
    if (lock != nullptr) {
      auto held = fs->LockFile(path);
      if (!held.ok()) return held.status();
      *lock = std::move(*held);
    }
    recovery->created = true;
    recovery->kept_bytes = kRecordFileHeaderBytes;
    return writer;
  }
  if (lock != nullptr) {
    auto held = fs->LockFile(path);
    if (!held.ok()) return held.status();
    *lock = std::move(*held);
  }
  uint64_t keep_bytes = 0;
  uint32_t version = kRecordFileVersion;
  {
    auto reader = RecordReader::Open(path, options, fs);
    if (!reader.ok()) return reader.status();
    auto kept = keep(**reader);
    if (!kept.ok()) return kept.status();
    keep_bytes = *kept;
    version = (*reader)->version();
    for (const DamagedRange& r : (*reader)->skipped()) {
      if (r.end() <= keep_bytes) recovery->skipped.push_back(r);
    }
  }
  auto size = fs->FileSize(path);
  if (!size.ok()) return size.status();
  recovery->kept_bytes = keep_bytes;
  recovery->dropped_bytes = *size > keep_bytes ? *size - keep_bytes : 0;
  if (version == kRecordFileVersion) {
    return RecordWriter::OpenForAppend(path, keep_bytes, options, fs);
  }
  // Version 1: its kept frames, copied into a version 2 file, replace it; the original stays.
  auto kept_as = KeptFileName(path, ".v1", fs);
  if (!kept_as.ok()) return kept_as.status();
  auto converted = ReplaceRecordFileKeepingOriginal(
      path, *kept_as, options,
      [&](RecordWriter& writer) -> Status {
        auto reader = RecordReader::Open(path, options, fs);
        if (!reader.ok()) return reader.status();
        std::string_view payload;
        while ((*reader)->valid_bytes() < keep_bytes) {
          auto got = (*reader)->Next(&payload);
          if (!got.ok()) return got.status();
          if (!*got) {
            return Status::Corruption(
                path + " changed while it was converted: " + (*reader)->stop_reason());
          }
          MIMIC_RETURN_IF_ERROR(writer.Add(payload));
        }
        return Status::Ok();
      },
      lock, fs);
  if (!converted.ok()) return converted.status();
  recovery->converted_original = *kept_as;
  recovery->kept_bytes = *converted;
  return RecordWriter::OpenForAppend(path, *converted, options, fs);
}

Status RecordWriter::Usable() const {
  if (broken_) {
    return Status::FailedPrecondition("record file " + path_ +
                                      " is unusable after an earlier error (" + broken_reason_ +
                                      "); reopen it");
  }
  if (!file_) return Status::FailedPrecondition("record file " + path_ + " is closed");
  return Status::Ok();
}

Status RecordWriter::Fail(const Status& failure) {
  buffer_.clear();
  Status rollback = file_->Truncate(synced_size_);
  file_size_ = file_->Size();
  if (!rollback.ok()) {
    broken_ = true;
    broken_reason_ = failure.ToString() + ", then rollback failed: " + rollback.ToString();
    return Status::IoError(broken_reason_);
  }
  return Status::IoError(failure.message() + " (rolled back to " + std::to_string(synced_size_) +
                         " bytes)");
}

Status RecordWriter::Add(std::string_view payload) {
  MIMIC_RETURN_IF_ERROR(Usable());
  if (payload.empty()) return Status::InvalidArgument("empty record");
  if (payload.size() > options_.max_record_bytes) {
    return Status::InvalidArgument("record of " + std::to_string(payload.size()) +
                                   " bytes exceeds the limit of " +
                                   std::to_string(options_.max_record_bytes));
  }
  AppendFrame(payload, &buffer_);
  if (buffer_.size() >= options_.buffer_bytes) return Flush();
  return Status::Ok();
}

Status RecordWriter::AddMessage(const google::protobuf::MessageLite& message) {
  MIMIC_RETURN_IF_ERROR(Usable());
  const size_t n = message.ByteSizeLong();
  if (n == 0) return Status::InvalidArgument("empty record (" + message.GetTypeName() + ")");
  if (n > options_.max_record_bytes) {
    return Status::InvalidArgument(message.GetTypeName() + " record of " + std::to_string(n) +
                                   " bytes exceeds the limit of " +
                                   std::to_string(options_.max_record_bytes));
  }
  const size_t start = buffer_.size();
  buffer_.resize(start + kFrameHeaderBytes + n);
  char* payload = buffer_.data() + start + kFrameHeaderBytes;
  message.SerializeWithCachedSizesToArray(reinterpret_cast<uint8_t*>(payload));
  EncodeFrameHeader(buffer_.data() + start, static_cast<uint32_t>(n),
                    Crc32(std::string_view(payload, n)));
  if (buffer_.size() >= options_.buffer_bytes) return Flush();
  return Status::Ok();
}

Status RecordWriter::Flush() {
  MIMIC_RETURN_IF_ERROR(Usable());
  if (buffer_.empty()) return Status::Ok();
  Status s = file_->Append(buffer_);
  if (!s.ok()) return Fail(s);
  file_size_ = file_->Size();
  buffer_.clear();
  return Status::Ok();
}

Status RecordWriter::Sync() {
  MIMIC_RETURN_IF_ERROR(Flush());
  if (options_.fsync) {
    Status s = file_->Sync();
    if (!s.ok()) return Fail(s);
  }
  synced_size_ = file_size_;
  return Status::Ok();
}

Status RecordWriter::Rollback() {
  MIMIC_RETURN_IF_ERROR(Usable());
  buffer_.clear();
  if (file_size_ == synced_size_) return Status::Ok();
  Status s = file_->Truncate(synced_size_);
  file_size_ = file_->Size();
  if (!s.ok()) {
    broken_ = true;
    broken_reason_ = "rollback failed: " + s.ToString();
    return s;
  }
  return Status::Ok();
}

Status RecordWriter::Close() {
  MIMIC_RETURN_IF_ERROR(Flush());
  Status s = file_->Close();
  file_.reset();
  return s;
}

// ---- RecordReader ----

RecordReader::RecordReader(std::string path, std::unique_ptr<SequentialFile> file,
                           const RecordFileOptions& options)
    : path_(std::move(path)), file_(std::move(file)), options_(options) {
  // Start small and grow while reading, so opening a small file stays cheap.
  buffer_.resize(std::clamp<size_t>(options_.buffer_bytes, kRecordFileHeaderBytes, 64u << 10));
}

RecordReader::~RecordReader() = default;

Result<std::unique_ptr<RecordReader>> RecordReader::Open(const std::string& path,
                                                         const RecordFileOptions& options,
                                                         FileSystem* fs) {
  auto file = fs->NewSequentialFile(path);
  if (!file.ok()) return file.status();
  std::unique_ptr<RecordReader> r(new RecordReader(path, std::move(*file), options));
  auto have = r->Fill(kRecordFileHeaderBytes);
  if (!have.ok()) return have.status();
  if (*have < kRecordFileHeaderBytes) {
    return Status::Corruption(path + ": truncated file header (" + std::to_string(*have) + " of " +
                              std::to_string(kRecordFileHeaderBytes) + " bytes)");
  }
  const std::string_view h(r->buffer_.data(), kRecordFileHeaderBytes);
  const bool magic_ok = h.substr(0, kRecordFileMagic.size()) == kRecordFileMagic;
  const bool crc_ok = DecodeFixed32(h.data() + 16) == Crc32(h.substr(0, 16));
  r->begin_ = kRecordFileHeaderBytes;
  if (magic_ok && crc_ok) {
    const uint32_t version = DecodeFixed32(h.data() + 8);
    if (version != kRecordFileVersion && version != kRecordFileVersion1) {
      return Status::Unimplemented(path + ": record file format version " +
                                   std::to_string(version) + " (this build reads 1 and " +
                                   std::to_string(kRecordFileVersion) + ")");
    }
    r->version_ = version;
    r->frame_header_bytes_ =
        version == kRecordFileVersion1 ? kFrameHeaderBytesV1 : kFrameHeaderBytes;
    r->content_ = DecodeFixed32(h.data() + 12);
    if (options.content != kAnyContent && r->content_ != options.content) {
      return Status::InvalidArgument(path + ": holds " + ContentTagName(r->content_) +
                                     " records, expected " + ContentTagName(options.content));
    }
    return r;
  }
  const std::string what =
      magic_ok ? "file header checksum mismatch" : "not a mimic record file (bad magic)";
  const Status refused = Status::Corruption(path + ": " + what);
  if (options.content == kAnyContent) return refused;
  const int bits = BitsDiffering(h, EncodeFileHeader(options.content));
  if (bits > kMaxHeaderBitsDamaged) return refused;
  // A few flipped bits of the expected header: read on if a good frame follows somewhere.
  r->version_ = kRecordFileVersion;
  r->content_ = options.content;
  r->damaged_ = true;
  r->damage_offset_ = 0;
  r->damage_kind_ = ReadStop::kDamagedFileHeader;
  r->damage_detail_ = what + " at offset 0 (" + std::to_string(bits) +
                      " bits differ from the version 2 " + ContentTagName(options.content) +
                      " header)";
  while (true) {
    uint32_t length = 0;
    std::string detail;
    auto kind = r->CheckFrame(&length, &detail);
    if (!kind.ok()) return kind.status();
    if (*kind == ReadStop::kNone) return r;  // Next returns this frame first
    if (*kind == ReadStop::kEndOfFile) return refused;
    auto found = r->SeekSyncMarker();
    if (!found.ok()) return found.status();
    if (!*found) return refused;
  }
}

Result<size_t> RecordReader::Fill(size_t n) {
  if (end_ - begin_ >= n || eof_) return end_ - begin_;
  if (n > buffer_.size() - begin_) {
    // Not enough room after begin_: move the unread bytes to the front, growing if needed.
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    buffer_offset_ += begin_;
    end_ -= begin_;
    begin_ = 0;
    // Grow geometrically up to buffer_bytes (large reads of a large file), and beyond that only
    // as far as one frame needs.
    size_t want = buffer_.size();
    if (want < options_.buffer_bytes) want = std::min(2 * want, options_.buffer_bytes);
    buffer_.resize(std::max(want, n));
  }
  while (end_ - begin_ < n) {
    auto got = file_->Read(buffer_.data() + end_, buffer_.size() - end_);
    if (!got.ok()) return got.status();
    if (*got == 0) {
      eof_ = true;
      break;
    }
    end_ += *got;
  }
  return end_ - begin_;
}

Result<ReadStop> RecordReader::CheckFrame(uint32_t* length, std::string* detail) {
  // Only a bad frame pays for the message.
  const uint64_t offset_here = offset();
  auto at = [offset_here] { return " at offset " + std::to_string(offset_here); };
  const size_t header = frame_header_bytes_;
  auto have = Fill(header);
  if (!have.ok()) return have.status();
  if (*have == 0) return ReadStop::kEndOfFile;
  const char* p = buffer_.data() + begin_;
  uint32_t crc = 0;
  if (version_ == kRecordFileVersion) {
    char marker[4];
    EncodeFixed32(marker, kFrameSyncMarker);
    if (std::memcmp(p, marker, std::min<size_t>(*have, 4)) != 0) {
      *detail = "no frame marker" + at();
      return ReadStop::kNoSyncMarker;
    }
  }
  if (*have < header) {
    *detail = "file ends " + std::to_string(*have) + " bytes into the frame header" + at();
    return ReadStop::kTruncatedFrame;
  }
  if (version_ == kRecordFileVersion) {
    if (DecodeFixed32(p + 12) != Crc32(std::string_view(p, 12))) {
      *detail = "frame header checksum mismatch" + at();
      return ReadStop::kHeaderChecksumMismatch;
    }
    *length = DecodeFixed32(p + 4);
    crc = DecodeFixed32(p + 8);
  } else {
    *length = DecodeFixed32(p);
    crc = DecodeFixed32(p + 4);
  }
  if (*length == 0) {
    *detail = "frame of length 0" + at();
    return ReadStop::kZeroLength;
  }
  if (*length > options_.max_record_bytes) {
    *detail = "frame" + at() + " claims " + std::to_string(*length) +
              " bytes, above the limit of " + std::to_string(options_.max_record_bytes);
    return ReadStop::kOversizedFrame;
  }
  have = Fill(header + *length);
  if (!have.ok()) return have.status();
  if (*have < header + *length) {
    *detail = "frame" + at() + " needs " + std::to_string(*length) + " payload bytes, file has " +
              std::to_string(*have - header);
    return ReadStop::kTruncatedFrame;
  }
  const uint32_t actual = Crc32(std::string_view(buffer_.data() + begin_ + header, *length));
  if (actual != crc) {
    char hex[96];
    std::snprintf(hex, sizeof hex, " (stored 0x%08x, computed 0x%08x)", crc, actual);
    *detail = "checksum mismatch in frame" + at() + hex;
    return ReadStop::kChecksumMismatch;
  }
  return ReadStop::kNone;
}

Result<bool> RecordReader::SeekSyncMarker() {
  char marker[4];
  EncodeFixed32(marker, kFrameSyncMarker);
  size_t from = 1;  // relative to begin_: the first unread byte starts no frame
  while (true) {
    const size_t avail = end_ - begin_;
    if (from + 4 <= avail) {
      const char* base = buffer_.data() + begin_;
      const size_t last = avail - 4;  // the last place a whole marker fits
      size_t p = from;
      while (p <= last) {
        const void* hit = std::memchr(base + p, marker[0], last - p + 1);
        if (hit == nullptr) {
          p = last + 1;
          break;
        }
        p = static_cast<size_t>(static_cast<const char*>(hit) - base);
        if (std::memcmp(base + p, marker, 4) == 0) {
          begin_ += p;
          return true;
        }
        ++p;
      }
      begin_ += p;  // no frame starts before p
      from = 0;
    }
    if (eof_) {
      begin_ = end_;
      return false;
    }
    auto have = Fill(end_ - begin_ + 4);
    if (!have.ok()) return have.status();
  }
}

void RecordReader::StartDamage(ReadStop why, std::string detail) {
  if (damaged_) return;
  damaged_ = true;
  damage_offset_ = offset();
  damage_kind_ = why;
  damage_detail_ = std::move(detail);
}

bool RecordReader::Stop(ReadStop why, std::string detail) {
  stop_ = why;
  stop_detail_ = std::move(detail);
  return false;
}

Result<bool> RecordReader::Next(std::string_view* payload) {
  if (stop_ != ReadStop::kNone) return false;
  have_frame_ = false;
  if (search_pending_) {
    // After Reject: the rejected frame's first byte is no frame start.
    search_pending_ = false;
    auto found = SeekSyncMarker();
    if (!found.ok()) return found.status();
    if (!*found) return Stop(damage_kind_, damage_detail_);
  }
  while (true) {
    uint32_t length = 0;
    std::string detail;
    auto kind = CheckFrame(&length, &detail);
    if (!kind.ok()) return kind.status();
    if (*kind == ReadStop::kNone) {
      const uint64_t at = offset();
      resynchronised_ = damaged_;
      if (damaged_) {
        skipped_.push_back({damage_offset_, at - damage_offset_, damage_kind_,
                            std::string(ReadStopName(damage_kind_)) + ": " + damage_detail_});
        damaged_ = false;
      }
      frame_offset_ = at;
      frame_begin_ = begin_;
      valid_before_frame_ = valid_bytes_;
      *payload = std::string_view(buffer_.data() + begin_ + frame_header_bytes_, length);
      begin_ += frame_header_bytes_ + length;
      valid_bytes_ = at + frame_header_bytes_ + length;
      ++frames_;
      have_frame_ = true;
      return true;
    }
    if (*kind == ReadStop::kEndOfFile) {
      if (damaged_) return Stop(damage_kind_, damage_detail_);
      return Stop(ReadStop::kEndOfFile, "");
    }
    if (version_ != kRecordFileVersion) return Stop(*kind, std::move(detail));
    StartDamage(*kind, std::move(detail));
    auto found = SeekSyncMarker();
    if (!found.ok()) return found.status();
    if (!*found) return Stop(damage_kind_, damage_detail_);
  }
}

Status RecordReader::Reject(const std::string& why) {
  if (!have_frame_) return Status::FailedPrecondition(path_ + ": no frame to reject");
  have_frame_ = false;
  --frames_;
  valid_bytes_ = valid_before_frame_;
  const std::string detail = "frame at offset " + std::to_string(frame_offset_) + ": " + why;
  if (version_ != kRecordFileVersion) {
    Stop(ReadStop::kRejected, detail);
    return Status::Ok();
  }
  if (resynchronised_) {
    // The frame came right after a skipped range: that range goes on through it (damage_kind_
    // and damage_detail_ still describe it).
    damage_offset_ = skipped_.back().offset;
    skipped_.pop_back();
  } else {
    damage_offset_ = frame_offset_;
    damage_kind_ = ReadStop::kRejected;
    damage_detail_ = detail;
  }
  damaged_ = true;
  resynchronised_ = false;
  begin_ = frame_begin_;
  search_pending_ = true;
  return Status::Ok();
}

std::string RecordReader::stop_reason() const {
  if (stop_ == ReadStop::kNone || stop_ == ReadStop::kEndOfFile) return "";
  return std::string(ReadStopName(stop_)) + ": " + stop_detail_;
}

Status RecordReader::stop_status() const {
  if (stop_ == ReadStop::kNone || stop_ == ReadStop::kEndOfFile) return Status::Ok();
  return Status::Corruption(path_ + ": " + stop_reason());
}

}  // namespace mimic::storage
