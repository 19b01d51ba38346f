// Framed record files: the on-disk format of the dataset log, recorded streams and atomically
// replaced files (checkpoints, snapshots).
//
//   file header (20 bytes)  "MIMICREC" | u32 format version (1) | u32 content tag | u32 crc32 of
//                           the previous 16 bytes
//   frame*                  u32 payload length | u32 crc32 (zlib) of the payload | payload
//
// Integers are little-endian. Payload lengths are 1..max_record_bytes: a zero length never comes
// from the writer, so a zero-filled tail (what some file systems leave after a crash) reads as
// corruption instead of as empty records. A reader stops at the first frame that is truncated or
// fails its checksum and reports the length of the valid prefix, so a file whose last write was
// torn by a crash yields exactly the complete frames before it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "common/core/status.h"
#include "common/storage/file_system.h"

namespace google::protobuf {
class MessageLite;
}

namespace mimic::storage {

inline constexpr std::string_view kRecordFileMagic = "MIMICREC";
inline constexpr uint32_t kRecordFileVersion = 1;
inline constexpr size_t kRecordFileHeaderBytes = 20;
inline constexpr size_t kFrameHeaderBytes = 8;

// A four-character content tag for the file header, e.g. ContentTag("DLOG").
constexpr uint32_t ContentTag(const char (&tag)[5]) {
  return static_cast<uint32_t>(static_cast<unsigned char>(tag[0])) |
         static_cast<uint32_t>(static_cast<unsigned char>(tag[1])) << 8 |
         static_cast<uint32_t>(static_cast<unsigned char>(tag[2])) << 16 |
         static_cast<uint32_t>(static_cast<unsigned char>(tag[3])) << 24;
}
// Matches any content tag when reading; written as 0.
inline constexpr uint32_t kAnyContent = 0;
// The tags mimic writes, in one place so no two kinds of file share one.
inline constexpr uint32_t kDatasetLogContent = ContentTag("DLOG");        // DatasetRecord*
inline constexpr uint32_t kTransitionStreamContent = ContentTag("TBAT");  // TransitionBatch*
inline constexpr uint32_t kCheckpointContent = ContentTag("CKPT");        // one Checkpoint
// "DLOG" for a tag, "0x00000001" when it is not four printable characters.
std::string ContentTagName(uint32_t tag);

struct RecordFileOptions {
  // What the file holds. The writer stores it in the header; a reader with a tag other than
  // kAnyContent refuses a file that holds something else.
  uint32_t content = kAnyContent;
  // The writer refuses longer payloads; the reader treats a longer frame as corruption (so a
  // damaged length field cannot make it allocate gigabytes).
  uint32_t max_record_bytes = 64u << 20;
  // The writer writes its buffer to the file once it holds this many bytes; the reader reads in
  // chunks of this size.
  size_t buffer_bytes = 1u << 20;
  // RecordWriter::Sync calls fdatasync. Only tests and benchmarks turn this off (Sync then only
  // writes, and still moves synced_size()).
  bool fsync = true;
};

// Why a reader stopped.
enum class ReadStop {
  kNone,              // not stopped yet
  kEndOfFile,         // the file ends exactly after a frame: nothing is wrong
  kTruncatedFrame,    // the file ends inside a frame (a torn write)
  kZeroLength,        // a frame header with length 0 (e.g. a zero-filled tail)
  kOversizedFrame,    // a length above max_record_bytes
  kChecksumMismatch,  // the payload does not match its crc32
};
const char* ReadStopName(ReadStop stop);

// The 20-byte file header for content.
std::string EncodeFileHeader(uint32_t content);
// Appends one frame holding payload to dst. REQUIRES !payload.empty().
void AppendFrame(std::string_view payload, std::string* dst);

// Appends frames to a record file. Frames are buffered; Flush writes them, Sync makes them durable
// (fdatasync), so a group commit is many Add calls and one Sync. If writing or syncing fails, the
// writer truncates the file back to synced_size(), drops everything added since, and returns the
// error: the file again ends after the last durable frame. If even that truncation fails the
// writer is broken and every later call returns kFailedPrecondition.
//
// Thread safety: one thread at a time.
class RecordWriter {
 public:
  // Creates path with a header and no frames, replacing any file there: the header goes to a
  // temporary file that is synced and renamed over path, and the directory is synced, so after a
  // crash path either is what it was before or is a valid empty record file.
  static Result<std::unique_ptr<RecordWriter>> Create(const std::string& path,
                                                      const RecordFileOptions& options,
                                                      FileSystem* fs = FileSystem::Default());
  // Continues the record file at path after its first valid_bytes bytes: a longer file (a torn or
  // corrupt tail) is truncated to valid_bytes and the truncation synced.
  // REQUIRES valid_bytes is RecordReader::valid_bytes() of this file (a frame boundary).
  static Result<std::unique_ptr<RecordWriter>> OpenForAppend(
      const std::string& path, uint64_t valid_bytes, const RecordFileOptions& options,
      FileSystem* fs = FileSystem::Default());
  // Closes without flushing: frames not yet written are lost, as in a crash. Call Sync or Close.
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  // Buffers one frame. kInvalidArgument for an empty payload or one above max_record_bytes (nothing
  // is added); an I/O error when the buffer was full and writing it failed (rolled back).
  Status Add(std::string_view payload);
  // Add of message's serialization, serialized straight into the buffer.
  Status AddMessage(const google::protobuf::MessageLite& message);
  // Writes the buffered frames to the file (no fsync).
  Status Flush();
  // Flush, then fdatasync: every frame added so far is durable when this returns OK.
  Status Sync();
  // Drops every frame added since the last successful Sync (or open), buffered or written.
  Status Rollback();
  // Flush and close (no sync). Further calls return kFailedPrecondition.
  Status Close();

  // Bytes in the file counting buffered frames.
  uint64_t size() const { return file_size_ + buffer_.size(); }
  // Bytes known durable: the size at the last successful Sync or at open.
  uint64_t synced_size() const { return synced_size_; }
  const std::string& path() const { return path_; }

 private:
  RecordWriter(std::string path, std::unique_ptr<WritableFile> file, const RecordFileOptions& o);
  Status Usable() const;
  // Rolls back after the I/O error failure and returns failure (annotated).
  Status Fail(const Status& failure);

  std::string path_;
  std::unique_ptr<WritableFile> file_;
  RecordFileOptions options_;
  std::string buffer_;
  uint64_t file_size_ = 0;
  uint64_t synced_size_ = 0;
  bool broken_ = false;
  std::string broken_reason_;
};

// Reads a record file front to back.
//
// Thread safety: one thread at a time.
class RecordReader {
 public:
  // Opens path and checks its header. kCorruption for a file shorter than the header, a wrong
  // magic or header checksum; kUnimplemented for an unknown format version; kInvalidArgument when
  // options.content is set and the file holds other content.
  static Result<std::unique_ptr<RecordReader>> Open(const std::string& path,
                                                    const RecordFileOptions& options,
                                                    FileSystem* fs = FileSystem::Default());
  ~RecordReader();
  RecordReader(const RecordReader&) = delete;
  RecordReader& operator=(const RecordReader&) = delete;

  // Reads the next frame. true: *payload holds it (valid until the next call). false: the valid
  // prefix has ended; stop() and stop_status() say why, and every later call returns false too.
  // An error only when reading the file fails.
  Result<bool> Next(std::string_view* payload);

  // Offset just past the last good frame (kRecordFileHeaderBytes before the first).
  uint64_t valid_bytes() const { return valid_bytes_; }
  // Good frames read so far.
  uint64_t frames() const { return frames_; }
  ReadStop stop() const { return stop_; }
  // Ok while reading and after a clean end of file; otherwise kCorruption naming the path, the
  // offset of the bad frame and what is wrong with it.
  Status stop_status() const;
  // stop_status() without the path: "truncated_frame: file ends 3 bytes into ..."; empty while
  // reading and after a clean end of file.
  std::string stop_reason() const;
  uint32_t content() const { return content_; }

 private:
  RecordReader(std::string path, std::unique_ptr<SequentialFile> file,
               const RecordFileOptions& options);
  // Reads until at least n unread bytes are buffered or the file ends; returns the unread count.
  Result<size_t> Fill(size_t n);
  bool Stop(ReadStop why, std::string detail);

  std::string path_;
  std::unique_ptr<SequentialFile> file_;
  RecordFileOptions options_;
  std::string buffer_;
  size_t begin_ = 0;  // first unread byte in buffer_
  size_t end_ = 0;    // one past the last buffered byte
  bool eof_ = false;
  uint64_t valid_bytes_ = kRecordFileHeaderBytes;
  uint64_t frames_ = 0;
  uint32_t content_ = kAnyContent;
  ReadStop stop_ = ReadStop::kNone;
  std::string stop_detail_;
};

// How ContinueRecordFile found a record file.
struct RecordFileRecovery {
  bool created = false;        // it did not exist and was created empty
  uint64_t kept_bytes = 0;     // the prefix kept (a frame boundary)
  uint64_t dropped_bytes = 0;  // what followed it and was cut before appending
};

// Reads an existing record file's frames (through reader) and returns the length of the prefix
// to keep: a frame boundary, reader.valid_bytes() after the last frame worth keeping.
using KeepPrefix = std::function<Result<uint64_t>(RecordReader& reader)>;

// Opens path for appending after its recovered prefix: the one way mimic continues a record file
// after a crash (the learner's dataset log, an actor's recorded stream). A missing file is
// created empty (kNotFound instead when !create). An existing one is locked first when lock is
// not null (FileSystem::LockFile, held in *lock), read through keep, and cut after the prefix
// keep returns. An error of keep, or of reading, leaves the file untouched.
Result<std::unique_ptr<RecordWriter>> ContinueRecordFile(const std::string& path,
                                                         const RecordFileOptions& options,
                                                         bool create, const KeepPrefix& keep,
                                                         RecordFileRecovery* recovery,
                                                         std::unique_ptr<FileLock>* lock = nullptr,
                                                         FileSystem* fs = FileSystem::Default());

}  // namespace mimic::storage
