#include "common/storage/record_file.h"

#include <google/protobuf/message_lite.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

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
  }
  return "unknown";
}

std::string EncodeFileHeader(uint32_t content) {
  std::string h(kRecordFileMagic);
  PutFixed32(&h, kRecordFileVersion);
  PutFixed32(&h, content);
  PutFixed32(&h, Crc32(h));
  return h;
}

void AppendFrame(std::string_view payload, std::string* dst) {
  assert(!payload.empty() && payload.size() <= UINT32_MAX);
  PutFixed32(dst, static_cast<uint32_t>(payload.size()));
  PutFixed32(dst, Crc32(payload));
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

Result<std::unique_ptr<RecordWriter>> RecordWriter::OpenForAppend(const std::string& path,
                                                                  uint64_t valid_bytes,
                                                                  const RecordFileOptions& options,
                                                                  FileSystem* fs) {
  if (valid_bytes < kRecordFileHeaderBytes) {
    return Status::InvalidArgument("append to " + path + " after " + std::to_string(valid_bytes) +
                                   " bytes: inside the file header");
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
  {
    auto reader = RecordReader::Open(path, options, fs);
    if (!reader.ok()) return reader.status();
    auto kept = keep(**reader);
    if (!kept.ok()) return kept.status();
    keep_bytes = *kept;
  }
  auto size = fs->FileSize(path);
  if (!size.ok()) return size.status();
  recovery->kept_bytes = keep_bytes;
  recovery->dropped_bytes = *size > keep_bytes ? *size - keep_bytes : 0;
  return RecordWriter::OpenForAppend(path, keep_bytes, options, fs);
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
  EncodeFixed32(buffer_.data() + start, static_cast<uint32_t>(n));
  EncodeFixed32(buffer_.data() + start + 4, Crc32(std::string_view(payload, n)));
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
  const char* h = r->buffer_.data();
  if (std::string_view(h, kRecordFileMagic.size()) != kRecordFileMagic) {
    return Status::Corruption(path + ": not a mimic record file (bad magic)");
  }
  if (DecodeFixed32(h + 16) != Crc32(std::string_view(h, 16))) {
    return Status::Corruption(path + ": file header checksum mismatch");
  }
  const uint32_t version = DecodeFixed32(h + 8);
  if (version != kRecordFileVersion) {
    return Status::Unimplemented(path + ": record file format version " + std::to_string(version) +
                                 " (this build reads " + std::to_string(kRecordFileVersion) + ")");
  }
  r->content_ = DecodeFixed32(h + 12);
  if (options.content != kAnyContent && r->content_ != options.content) {
    return Status::InvalidArgument(path + ": holds " + ContentTagName(r->content_) +
                                   " records, expected " + ContentTagName(options.content));
  }
  r->begin_ = kRecordFileHeaderBytes;
  return r;
}

Result<size_t> RecordReader::Fill(size_t n) {
  if (end_ - begin_ >= n || eof_) return end_ - begin_;
  if (n > buffer_.size() - begin_) {
    // Not enough room after begin_: move the unread bytes to the front, growing if needed.
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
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

bool RecordReader::Stop(ReadStop why, std::string detail) {
  stop_ = why;
  stop_detail_ = std::move(detail);
  return false;
}

Result<bool> RecordReader::Next(std::string_view* payload) {
  if (stop_ != ReadStop::kNone) return false;
  // Only a stopping frame pays for the message.
  auto at = [this] { return " at offset " + std::to_string(valid_bytes_); };
  auto have = Fill(kFrameHeaderBytes);
  if (!have.ok()) return have.status();
  if (*have == 0) return Stop(ReadStop::kEndOfFile, "");
  if (*have < kFrameHeaderBytes) {
    return Stop(ReadStop::kTruncatedFrame,
                "file ends " + std::to_string(*have) + " bytes into the frame header" + at());
  }
  const uint32_t length = DecodeFixed32(buffer_.data() + begin_);
  const uint32_t crc = DecodeFixed32(buffer_.data() + begin_ + 4);
  if (length == 0) return Stop(ReadStop::kZeroLength, "frame of length 0" + at());
  if (length > options_.max_record_bytes) {
    return Stop(ReadStop::kOversizedFrame, "frame" + at() + " claims " + std::to_string(length) +
                                               " bytes, above the limit of " +
                                               std::to_string(options_.max_record_bytes));
  }
  have = Fill(kFrameHeaderBytes + length);
  if (!have.ok()) return have.status();
  if (*have < kFrameHeaderBytes + length) {
    return Stop(ReadStop::kTruncatedFrame, "frame" + at() + " needs " + std::to_string(length) +
                                               " payload bytes, file has " +
                                               std::to_string(*have - kFrameHeaderBytes));
  }
  std::string_view p(buffer_.data() + begin_ + kFrameHeaderBytes, length);
  const uint32_t actual = Crc32(p);
  if (actual != crc) {
    char detail[96];
    std::snprintf(detail, sizeof detail, " (stored 0x%08x, computed 0x%08x)", crc, actual);
    return Stop(ReadStop::kChecksumMismatch, "checksum mismatch in frame" + at() + detail);
  }
  *payload = p;
  begin_ += kFrameHeaderBytes + length;
  valid_bytes_ += kFrameHeaderBytes + length;
  ++frames_;
  return true;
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
