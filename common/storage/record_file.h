// Framed record files: the on-disk format of the dataset log, recorded streams and atomically
// replaced files (checkpoints).
//
// Format version 2, what every writer writes:
//
//   file header (20 bytes)  "MIMICREC" | u32 format version (2) | u32 content tag | u32 crc32 of
//                           the previous 16 bytes
//   frame*                  u32 sync marker 0x9e37c5d1 | u32 payload length | u32 crc32 (zlib) of
//                           the payload | u32 crc32 of the previous 12 bytes | payload
//
// Integers are little-endian. Payload lengths are 1..max_record_bytes: a zero length never comes
// from the writer, so a zero-filled stretch (what some file systems leave after a crash) reads as
// damage instead of as empty records.
//
// Why a sync marker on every frame and not a block structure as LevelDB's log has: a reader that
// meets a bad frame can find the next good one wherever it starts, so a flipped bit costs exactly
// the frame it hit and every frame after it is read again; with 32 KiB blocks the rest of the
// damaged block goes too (about a hundred dataset records). Frames also stay whole: a record is
// never split into fragments, so the writer keeps serializing a message straight into its buffer,
// a checkpoint stays one frame, and the reader hands out each payload without reassembling it.
// The price is 8 more bytes a frame (about 2% of a dataset record) and, only while
// resynchronising, a byte-by-byte search for the marker; the header's own checksum makes every
// false hit cost 16 bytes of CRC rather than a payload's length. A payload that happens to
// contain a well-formed frame could be taken for one while the reader searches through damage (it
// never searches through good frames); callers that can tell (the dataset log checks indices)
// refuse such a frame with RecordReader::Reject and the search goes on.
//
// Version 1, the files mimic wrote before: the same file header with version 1 and frames of u32
// payload length | u32 crc32 of the payload | payload. They are read (never written): a version 1
// reader cannot find a frame again after a bad one, so it stops there, as before. The dataset log
// converts a version 1 log when the learner opens it, and so does ContinueRecordFile for any
// other record file it continues (each keeps the original beside it, see there).
//
// Reading version 2: the reader returns every good frame in file order. A stretch that is not a
// good frame, followed by a good one, is skipped and noted (skipped(): offset, length, why); a
// stretch that runs to the end of the file (a torn last write, or damage with nothing good after
// it) ends the reading, and stop() says why, with valid_bytes() the end of the last good frame.
// So a file whose last write was torn by a crash yields exactly the complete frames before it,
// and one damaged in the middle yields every frame that the damage did not touch.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/status.h"
#include "common/storage/file_system.h"

namespace google::protobuf {
class MessageLite;
}

namespace mimic::storage {

inline constexpr std::string_view kRecordFileMagic = "MIMICREC";
// The version writers write.
inline constexpr uint32_t kRecordFileVersion = 2;
// The version before the sync markers, still read.
inline constexpr uint32_t kRecordFileVersion1 = 1;
inline constexpr size_t kRecordFileHeaderBytes = 20;
// Version 2 frame: marker, length, payload crc, header crc.
inline constexpr size_t kFrameHeaderBytes = 16;
inline constexpr uint32_t kFrameSyncMarker = 0x9e37c5d1;
// Version 1 frame: length, payload crc.
inline constexpr size_t kFrameHeaderBytesV1 = 8;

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
  // kAnyContent refuses a file that holds something else (and can take a damaged header for
  // its own, see RecordReader::Open).
  uint32_t content = kAnyContent;
  // The writer refuses longer payloads; the reader treats a longer frame as damage (so a damaged
  // length field cannot make it allocate gigabytes).
  uint32_t max_record_bytes = 64u << 20;
  // The writer writes its buffer to the file once it holds this many bytes; the reader reads in
  // chunks of this size.
  size_t buffer_bytes = 1u << 20;
  // RecordWriter::Sync calls fdatasync. Only tests and benchmarks turn this off (Sync then only
  // writes, and still moves synced_size()).
  bool fsync = true;
};

// What is wrong with the bytes where a frame should start.
enum class ReadStop {
  kNone,                    // not stopped yet
  kEndOfFile,               // the file ends exactly after a frame: nothing is wrong
  kTruncatedFrame,          // the file ends inside a frame (a torn write)
  kZeroLength,              // a frame header with length 0 (e.g. a zero-filled tail)
  kOversizedFrame,          // a length above max_record_bytes
  kChecksumMismatch,        // the payload does not match its crc32
  kNoSyncMarker,            // version 2: no frame marker where a frame should start
  kHeaderChecksumMismatch,  // version 2: the frame header does not match its crc32
  kDamagedFileHeader,       // the file header fails its checks (taken for the expected one)
  kRejected,                // a frame the caller refused (RecordReader::Reject)
};
const char* ReadStopName(ReadStop stop);

// Bytes of a record file that are not a good frame, with a good frame right after them.
struct DamagedRange {
  uint64_t offset = 0;              // of the first bad byte
  uint64_t bytes = 0;               // the good frame after them starts at offset + bytes
  ReadStop kind = ReadStop::kNone;  // what was wrong at offset
  std::string reason;               // ReadStopName(kind) and details
  uint64_t end() const { return offset + bytes; }
};
// "20-56,300-340": [offset, end) of each range, for key=value log lines.
std::string FormatRanges(const std::vector<DamagedRange>& ranges);

// The 20-byte file header for content (version 2).
std::string EncodeFileHeader(uint32_t content);
// Appends one version 2 frame holding payload to dst. REQUIRES !payload.empty().
void AppendFrame(std::string_view payload, std::string* dst);

// Appends frames to a record file (version 2). Frames are buffered; Flush writes them, Sync makes
// them durable (fdatasync), so a group commit is many Add calls and one Sync. If writing or syncing
// fails, the writer truncates the file back to synced_size(), drops everything added since, and
// returns the error: the file again ends after the last durable frame. If even that truncation
// fails the writer is broken and every later call returns kFailedPrecondition.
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
  // corrupt tail) is truncated to valid_bytes and the truncation synced. kFailedPrecondition,
  // nothing changed, for a file of format version 1 (convert it: ContinueRecordFile does).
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

// Reads a record file front to back (either format version).
//
// Thread safety: one thread at a time.
class RecordReader {
 public:
  // Opens path and checks its header. kCorruption for a file shorter than the header, a wrong
  // magic or header checksum; kUnimplemented for an unknown format version; kInvalidArgument when
  // options.content is set and the file holds other content.
  //
  // A damaged header is taken for the version 2 header of options.content when that is set, the
  // two differ in at most 3 bits (a valid header of other content or version differs in far more:
  // its checksum differs too) and a good version 2 frame follows somewhere: the header then reads
  // as a skipped range starting at offset 0 (kDamagedFileHeader). Otherwise it is refused as above.
  static Result<std::unique_ptr<RecordReader>> Open(const std::string& path,
                                                    const RecordFileOptions& options,
                                                    FileSystem* fs = FileSystem::Default());
  ~RecordReader();
  RecordReader(const RecordReader&) = delete;
  RecordReader& operator=(const RecordReader&) = delete;

  // Reads the next good frame. true: *payload holds it (valid until the next call). false: the
  // reading has ended; stop() and stop_status() say why, and every later call returns false too.
  // Version 2 skips bad stretches followed by a good frame (skipped()); version 1 stops at the
  // first bad frame. An error only when reading the file fails. Memory stays within
  // max_record_bytes plus the buffer whatever the bytes are.
  Result<bool> Next(std::string_view* payload);
  // Declares the frame Next just returned bad after all (its payload failed the caller's checks,
  // why says how): it joins the damaged stretch before it (or starts one, kRejected), and the next
  // Next searches on from the byte after its start. A version 1 reader cannot search: it stops
  // there (stop() kRejected, valid_bytes() back to the frame's start). kFailedPrecondition, nothing
  // changed, when Next has not just returned a frame.
  Status Reject(const std::string& why);

  // Where the frame Next returned last starts, and whether a skipped range ends right there (the
  // frame was found by searching; skipped().back() is that range).
  uint64_t frame_offset() const { return frame_offset_; }
  bool resynchronised() const { return resynchronised_; }
  // Offset just past the last good frame (kRecordFileHeaderBytes before the first).
  uint64_t valid_bytes() const { return valid_bytes_; }
  // Good frames read so far.
  uint64_t frames() const { return frames_; }
  // The damaged ranges skipped so far, in file order (version 2 only).
  const std::vector<DamagedRange>& skipped() const { return skipped_; }
  // Why the reading ended: kNone while reading, kEndOfFile after the last frame, otherwise what was
  // wrong at valid_bytes(), where a bad stretch runs to the end of the file.
  ReadStop stop() const { return stop_; }
  // Ok while reading and after a clean end of file; otherwise kCorruption naming the path, the
  // offset of the bad bytes and what is wrong with them.
  Status stop_status() const;
  // stop_status() without the path: "truncated_frame: file ends 3 bytes into ..."; empty while
  // reading and after a clean end of file.
  std::string stop_reason() const;
  uint32_t content() const { return content_; }
  uint32_t version() const { return version_; }
  const std::string& path() const { return path_; }

 private:
  RecordReader(std::string path, std::unique_ptr<SequentialFile> file,
               const RecordFileOptions& options);
  // Reads until at least n unread bytes are buffered or the file ends; returns the unread count.
  Result<size_t> Fill(size_t n);
  // File offset of the first unread byte.
  uint64_t offset() const { return buffer_offset_ + begin_; }
  // Checks the frame at the first unread byte: kNone for a good one (*length set), kEndOfFile
  // when no byte is left, else what is wrong (*detail says more).
  Result<ReadStop> CheckFrame(uint32_t* length, std::string* detail);
  // Version 2: moves past the first unread byte to the next place the sync marker appears, or to
  // the end of the file (false).
  Result<bool> SeekSyncMarker();
  // Notes that bad bytes start at the first unread byte (unless a bad stretch is open already).
  void StartDamage(ReadStop why, std::string detail);
  bool Stop(ReadStop why, std::string detail);

  std::string path_;
  std::unique_ptr<SequentialFile> file_;
  RecordFileOptions options_;
  std::string buffer_;
  uint64_t buffer_offset_ = 0;  // file offset of buffer_[0]
  size_t begin_ = 0;            // first unread byte in buffer_
  size_t end_ = 0;              // one past the last buffered byte
  bool eof_ = false;
  uint32_t version_ = kRecordFileVersion;
  size_t frame_header_bytes_ = kFrameHeaderBytes;
  uint64_t valid_bytes_ = kRecordFileHeaderBytes;
  uint64_t frames_ = 0;
  uint32_t content_ = kAnyContent;
  // The frame Next returned last: where it starts (file, buffer) and the valid_bytes before it.
  uint64_t frame_offset_ = 0;
  size_t frame_begin_ = 0;
  uint64_t valid_before_frame_ = kRecordFileHeaderBytes;
  bool have_frame_ = false;
  bool resynchronised_ = false;
  bool search_pending_ = false;  // Reject: the next Next searches before it checks
  // An open bad stretch: where it started and what was wrong there (kind and detail stay set
  // after it closes, for Reject).
  bool damaged_ = false;
  uint64_t damage_offset_ = 0;
  ReadStop damage_kind_ = ReadStop::kNone;
  std::string damage_detail_;
  std::vector<DamagedRange> skipped_;
  ReadStop stop_ = ReadStop::kNone;
  std::string stop_detail_;
};

// How ContinueRecordFile found a record file.
struct RecordFileRecovery {
  bool created = false;        // it did not exist and was created empty
  uint64_t kept_bytes = 0;     // the part kept, up to a frame boundary (of the converted file)
  uint64_t dropped_bytes = 0;  // what followed it and was cut before appending
  // Damaged ranges inside the kept part: left where they are (readers skip them), never cut.
  std::vector<DamagedRange> skipped;
  // A version 1 file: rewritten in version 2, the original kept under this name.
  std::string converted_original;
};

// Reads an existing record file's frames (through reader) and returns where to cut it: a frame
// boundary, reader.valid_bytes() after the last frame worth keeping.
using KeepPrefix = std::function<Result<uint64_t>(RecordReader& reader)>;

// Opens path for appending after its recovered part: the one way mimic continues a record file
// after a crash (an actor's recorded stream). A missing file is created empty (kNotFound instead
// when !create). An existing one is locked first when lock is not null (FileSystem::LockFile, held
// in *lock), read through keep, and cut after the part keep returns. Damage inside that part stays
// in the file (every reader skips it again) and is reported in recovery->skipped. A version 1 file
// is converted: the frames keep kept are written to a version 2 file that replaces path, and the
// original stays beside it as "<path>.v1-<UTC time>" (KeepFileAs: a hard link, or a copy). An
// error of keep, or of reading, leaves the file untouched.
Result<std::unique_ptr<RecordWriter>> ContinueRecordFile(const std::string& path,
                                                         const RecordFileOptions& options,
                                                         bool create, const KeepPrefix& keep,
                                                         RecordFileRecovery* recovery,
                                                         std::unique_ptr<FileLock>* lock = nullptr,
                                                         FileSystem* fs = FileSystem::Default());

// Replaces the record file at path by a new version 2 file that write fills (through a writer of
// options), keeping the current file as kept_as (KeepFileAs): after a crash at any point path is
// whole, the old file or the new one, and kept_as is the old file once it exists. When lock is
// not null the new file is locked (into *lock) before it takes path's name. Returns the new file's
// size. kFailedPrecondition, nothing done, when kept_as exists.
Result<uint64_t> ReplaceRecordFileKeepingOriginal(
    const std::string& path, const std::string& kept_as, const RecordFileOptions& options,
    const std::function<Status(RecordWriter& writer)>& write, std::unique_ptr<FileLock>* lock,
    FileSystem* fs = FileSystem::Default());

// A name beside path for a kept original that does not exist yet: "<path><suffix>-<UTC time>",
// e.g. "dataset.log.damaged-20261216T101500Z", with "-2", "-3", ... appended when taken.
Result<std::string> KeptFileName(const std::string& path, const std::string& suffix,
                                 FileSystem* fs = FileSystem::Default());

}  // namespace mimic::storage
