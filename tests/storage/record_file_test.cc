#include "common/storage/record_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/storage/atomic_file.h"
#include "common/storage/coding.h"
#include "common/storage/fault_file_system.h"
#include "tests/storage/record_file_frames.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::storage::record_test {
namespace {

using test::ReadAll;
using test::Resize;
using test::SizeOf;
using test::TempDir;
using test::WriteAll;

TEST(RecordFile, RoundTripsFramesOfManySizes) {
  TempDir dir;
  const std::string path = dir.File("frames.rec");
  std::vector<std::string> payloads;
  for (size_t n : {1, 2, 7, 100, 4095, 4096, 4097, 70000, 3}) {
    payloads.push_back(Payload(n, static_cast<char>(n)));
  }
  RecordFileOptions options;
  options.buffer_bytes = 4096;  // frames larger than the buffers on both sides
  WriteFrames(path, payloads, options);
  ReadResult r = ReadFrames(path, options);
  EXPECT_EQ(r.frames, payloads);
  EXPECT_EQ(r.stop, ReadStop::kEndOfFile);
  EXPECT_OK(r.stop_status);
  EXPECT_EQ(r.valid_bytes, SizeOf(path));
}

TEST(RecordFile, LayoutIsMarkerLengthCrcHeaderCrcPayloadLittleEndian) {
  TempDir dir;
  const std::string path = dir.File("layout.rec");
  WriteFrames(path, {"abc"}, RecordFileOptions{.content = ContentTag("TEST")});
  const std::string bytes = ReadAll(path);
  ASSERT_EQ(bytes.size(), kRecordFileHeaderBytes + kFrameHeaderBytes + 3);
  EXPECT_EQ(bytes.substr(0, 8), "MIMICREC");
  EXPECT_EQ(DecodeFixed32(bytes.data() + 8), 2u);
  EXPECT_EQ(bytes.substr(12, 4), "TEST");
  EXPECT_EQ(DecodeFixed32(bytes.data() + 16), Crc32(bytes.substr(0, 16)));
  EXPECT_EQ(bytes.substr(20, 4), "\xd1\xc5\x37\x9e");  // the sync marker
  EXPECT_EQ(DecodeFixed32(bytes.data() + 24), 3u);
  EXPECT_EQ(DecodeFixed32(bytes.data() + 28), 0x352441c2u);  // zlib.crc32(b"abc")
  EXPECT_EQ(DecodeFixed32(bytes.data() + 32), Crc32(bytes.substr(20, 12)));
  EXPECT_EQ(bytes.substr(36), "abc");
}

TEST(RecordFile, EmptyFileEndsCleanly) {
  TempDir dir;
  const std::string path = dir.File("empty.rec");
  WriteFrames(path, {});
  ReadResult r = ReadFrames(path);
  EXPECT_TRUE(r.frames.empty());
  EXPECT_EQ(r.stop, ReadStop::kEndOfFile);
  EXPECT_EQ(r.valid_bytes, kRecordFileHeaderBytes);
}

TEST(RecordFile, TornTailAtEveryOffsetYieldsExactlyTheEarlierFrames) {
  TempDir dir;
  const std::string path = dir.File("torn.rec");
  const std::vector<std::string> payloads = {Payload(40, 'a'), Payload(300, 'b'), Payload(57, 'c')};
  WriteFrames(path, payloads);
  const uint64_t full = SizeOf(path);
  const uint64_t last_start = full - kFrameHeaderBytes - payloads[2].size();
  for (uint64_t cut = full - 1; cut >= last_start; --cut) {
    Resize(path, cut);  // shrinking only: each cut keeps the earlier bytes intact
    ReadResult r = ReadFrames(path);
    ASSERT_EQ(r.frames.size(), 2u) << "cut at " << cut;
    EXPECT_EQ(r.frames[0], payloads[0]);
    EXPECT_EQ(r.frames[1], payloads[1]);
    EXPECT_EQ(r.valid_bytes, last_start);
    if (cut == last_start) {
      EXPECT_EQ(r.stop, ReadStop::kEndOfFile);
    } else {
      EXPECT_EQ(r.stop, ReadStop::kTruncatedFrame) << "cut at " << cut;
      EXPECT_EQ(r.stop_status.code(), Status::Code::kCorruption);
      EXPECT_NE(r.stop_status.message().find("offset " + std::to_string(last_start)),
                std::string::npos)
          << r.stop_status.ToString();
    }
  }
}

TEST(RecordFile, FlippedBitAnywhereInAMiddleFrameCostsExactlyThatFrame) {
  TempDir dir;
  const std::string path = dir.File("flip.rec");
  const std::vector<std::string> payloads = {Payload(30, 'x'), Payload(20, 'y'), Payload(25, 'z'),
                                             Payload(30, 'w')};
  WriteFrames(path, payloads);
  const std::string good = ReadAll(path);
  const size_t start = kRecordFileHeaderBytes + 2 * kFrameHeaderBytes + 30 + 20;  // frame 2
  const size_t end = start + kFrameHeaderBytes + 25;
  for (size_t byte = start; byte < end; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[byte] = static_cast<char>(bad[byte] ^ (1 << bit));
      WriteAll(path, bad);
      ReadResult r = ReadFrames(path);
      EXPECT_EQ(r.frames, (std::vector<std::string>{payloads[0], payloads[1], payloads[3]}))
          << "byte " << byte << " bit " << bit;
      ASSERT_EQ(r.skipped.size(), 1u) << "byte " << byte << " bit " << bit;
      EXPECT_EQ(r.skipped[0].offset, start);
      EXPECT_EQ(r.skipped[0].end(), end);
      EXPECT_EQ(r.stop, ReadStop::kEndOfFile);
    }
  }
  // What was wrong is named: a payload flip is a checksum mismatch, a length flip breaks the
  // frame header's checksum, a marker flip leaves no marker.
  auto kind_after_flip = [&](size_t byte) {
    std::string bad = good;
    bad[byte] ^= 0x10;
    WriteAll(path, bad);
    ReadResult r = ReadFrames(path);
    return r.skipped.empty() ? ReadStop::kNone : r.skipped[0].kind;
  };
  EXPECT_EQ(kind_after_flip(start + kFrameHeaderBytes + 10), ReadStop::kChecksumMismatch);
  EXPECT_EQ(kind_after_flip(start + 5), ReadStop::kHeaderChecksumMismatch);
  EXPECT_EQ(kind_after_flip(start + 1), ReadStop::kNoSyncMarker);
}

TEST(RecordFile, ZeroFilledTailIsNotReadAsEmptyRecords) {
  TempDir dir;
  const std::string path = dir.File("zeros.rec");
  WriteFrames(path, {"one", "two"});
  const uint64_t valid = SizeOf(path);
  Resize(path, valid + 4096);  // what a crash can leave after a size update without data
  ReadResult r = ReadFrames(path);
  EXPECT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.stop, ReadStop::kNoSyncMarker);
  EXPECT_EQ(r.valid_bytes, valid);
  EXPECT_TRUE(r.skipped.empty()) << "nothing good after the zeros: a tail, not a skipped range";

  // Version 1 has no marker: there the zero length is what gives the tail away.
  WriteAll(path,
           test::EncodeVersion1RecordFile(kAnyContent, {"one", "two"}) + std::string(64, '\0'));
  r = ReadFrames(path);
  EXPECT_EQ(r.frames, (std::vector<std::string>{"one", "two"}));
  EXPECT_EQ(r.stop, ReadStop::kZeroLength);
}

TEST(RecordFile, DamagedLengthAboveTheLimitStopsWithoutAllocating) {
  TempDir dir;
  const std::string path = dir.File("huge.rec");
  WriteFrames(path, {"ok"});
  std::string bytes = ReadAll(path);
  // A frame header that checks out but claims nearly 4 GiB.
  std::string frame(kFrameHeaderBytes, '\0');
  EncodeFixed32(frame.data(), kFrameSyncMarker);
  EncodeFixed32(frame.data() + 4, 0xfffffff0u);
  EncodeFixed32(frame.data() + 12, Crc32(frame.substr(0, 12)));
  WriteAll(path, bytes + frame + "junk");
  ReadResult r = ReadFrames(path);
  EXPECT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(r.stop, ReadStop::kOversizedFrame);
  EXPECT_NE(r.stop_status.message().find("limit"), std::string::npos);

  // The same in the middle of a file: skipped, and the frame after it read.
  std::string after;
  AppendFrame("after", &after);
  WriteAll(path, bytes + frame + "junk" + after);
  r = ReadFrames(path);
  EXPECT_EQ(r.frames, (std::vector<std::string>{"ok", "after"}));
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].kind, ReadStop::kOversizedFrame);
  EXPECT_EQ(r.skipped[0].bytes, frame.size() + 4);
}

TEST(RecordFile, HeaderIsChecked) {
  TempDir dir;
  const std::string path = dir.File("header.rec");
  WriteFrames(path, {"x"}, RecordFileOptions{.content = kDatasetLogContent});
  const std::string good = ReadAll(path);

  RecordFileOptions want_stream{.content = kTransitionStreamContent};
  auto wrong_content = RecordReader::Open(path, want_stream);
  EXPECT_EQ(wrong_content.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(wrong_content.status().message().find("holds DLOG records, expected TBAT"),
            std::string::npos)
      << wrong_content.status().ToString();

  WriteAll(path, good.substr(0, 11));
  EXPECT_EQ(RecordReader::Open(path, {}).status().code(), Status::Code::kCorruption);

  std::string bad_magic = good;
  bad_magic[0] = 'X';
  WriteAll(path, bad_magic);
  EXPECT_NE(RecordReader::Open(path, {}).status().message().find("bad magic"), std::string::npos);

  std::string bad_crc = good;
  bad_crc[13] ^= 1;
  WriteAll(path, bad_crc);
  EXPECT_EQ(RecordReader::Open(path, {}).status().code(), Status::Code::kCorruption);

  std::string v3 = good;
  EncodeFixed32(v3.data() + 8, 3);
  EncodeFixed32(v3.data() + 16, Crc32(std::string_view(v3.data(), 16)));
  WriteAll(path, v3);
  EXPECT_EQ(RecordReader::Open(path, {}).status().code(), Status::Code::kUnimplemented);

  WriteAll(path, test::EncodeVersion1RecordFile(kDatasetLogContent, {"x"}));
  auto v1 = RecordReader::Open(path, RecordFileOptions{.content = kDatasetLogContent});
  ASSERT_OK(v1);
  EXPECT_EQ((*v1)->version(), 1u);

  EXPECT_EQ(RecordReader::Open(dir.File("missing.rec"), {}).status().code(),
            Status::Code::kNotFound);
}

TEST(RecordFile, WriterRefusesEmptyAndOversizedRecords) {
  TempDir dir;
  RecordFileOptions options;
  options.max_record_bytes = 10;
  auto w = RecordWriter::Create(dir.File("limits.rec"), options);
  ASSERT_OK(w);
  EXPECT_EQ((*w)->Add("").code(), Status::Code::kInvalidArgument);
  EXPECT_EQ((*w)->Add(std::string(11, 'x')).code(), Status::Code::kInvalidArgument);
  EXPECT_OK((*w)->Add(std::string(10, 'x')));
  EXPECT_OK((*w)->Sync());
  EXPECT_EQ((*w)->size(), kRecordFileHeaderBytes + kFrameHeaderBytes + 10);
}

TEST(RecordFile, OpenForAppendDropsTheTornTailAndContinues) {
  TempDir dir;
  const std::string path = dir.File("append.rec");
  WriteFrames(path, {"first", "second"});
  const uint64_t full = SizeOf(path);
  Resize(path, full - 3);
  ReadResult torn = ReadFrames(path);
  ASSERT_EQ(torn.frames.size(), 1u);
  auto w = RecordWriter::OpenForAppend(path, torn.valid_bytes, {});
  ASSERT_OK(w);
  ASSERT_OK((*w)->Add("third"));
  ASSERT_OK((*w)->Sync());
  ReadResult r = ReadFrames(path);
  EXPECT_EQ(r.frames, (std::vector<std::string>{"first", "third"}));
  EXPECT_EQ(r.stop, ReadStop::kEndOfFile);
  EXPECT_EQ(RecordWriter::OpenForAppend(path, 5, {}).status().code(),
            Status::Code::kInvalidArgument);
}

// Keeps every frame but the last: a recovery rule that decides something of its own.
Result<uint64_t> KeepAllButTheLastFrame(RecordReader& reader) {
  uint64_t before_last = reader.valid_bytes();
  std::string_view payload;
  while (true) {
    const uint64_t at = reader.valid_bytes();
    auto got = reader.Next(&payload);
    if (!got.ok()) return got.status();
    if (!*got) return before_last;
    before_last = at;
  }
}

TEST(RecordFile, ContinueCreatesAMissingFileOrRefusesWithoutCreate) {
  TempDir dir;
  const std::string path = dir.File("new.rec");
  RecordFileRecovery recovery;
  auto refused = ContinueRecordFile(path, {}, /*create=*/false, KeepAllButTheLastFrame, &recovery);
  EXPECT_EQ(refused.status().code(), Status::Code::kNotFound);
  EXPECT_FALSE(FileSystem::Default()->FileExists(path).ok());

  auto w = ContinueRecordFile(path, {}, /*create=*/true, KeepAllButTheLastFrame, &recovery);
  ASSERT_OK(w);
  EXPECT_TRUE(recovery.created);
  EXPECT_EQ(recovery.kept_bytes, kRecordFileHeaderBytes);
  ASSERT_OK((*w)->Add("first"));
  ASSERT_OK((*w)->Sync());
  EXPECT_EQ(ReadFrames(path).frames, std::vector<std::string>{"first"});
}

TEST(RecordFile, ContinueCutsAfterThePrefixTheRuleKeepsAndAppendsThere) {
  TempDir dir;
  const std::string path = dir.File("s.rec");
  WriteFrames(path, {"a", "bb", "ccc"});
  const uint64_t whole = SizeOf(path);
  std::string torn = ReadAll(path) + std::string("\x05\x00\x00", 3);  // a torn frame header
  WriteAll(path, torn);
  RecordFileRecovery recovery;
  auto w = ContinueRecordFile(path, {}, true, KeepAllButTheLastFrame, &recovery);
  ASSERT_OK(w);
  EXPECT_FALSE(recovery.created);
  EXPECT_EQ(recovery.kept_bytes, whole - (kFrameHeaderBytes + 3));  // "ccc" and its header went
  EXPECT_EQ(recovery.dropped_bytes, kFrameHeaderBytes + 3u + 3u);
  ASSERT_OK((*w)->Add("dd"));
  ASSERT_OK((*w)->Sync());
  EXPECT_EQ(ReadFrames(path).frames, (std::vector<std::string>{"a", "bb", "dd"}));
}

TEST(RecordFile, ContinueLeavesTheFileUntouchedWhenTheRuleRefuses) {
  TempDir dir;
  const std::string path = dir.File("s.rec");
  WriteFrames(path, {"a", "bb"});
  WriteAll(path, ReadAll(path) + "garbage");
  const std::string before = ReadAll(path);
  RecordFileRecovery recovery;
  auto w = ContinueRecordFile(
      path, {}, true,
      [](RecordReader&) -> Result<uint64_t> { return Status::Corruption("not this one"); },
      &recovery);
  EXPECT_EQ(w.status().code(), Status::Code::kCorruption);
  EXPECT_EQ(ReadAll(path), before);
}

TEST(RecordFile, ContinueHoldsTheLockItWasAskedFor) {
  TempDir dir;
  const std::string path = dir.File("s.rec");
  WriteFrames(path, {"a"});
  RecordFileRecovery recovery;
  std::unique_ptr<FileLock> lock;
  auto first = ContinueRecordFile(path, {}, true, KeepAllButTheLastFrame, &recovery, &lock);
  ASSERT_OK(first);
  ASSERT_NE(lock, nullptr);
  std::unique_ptr<FileLock> second_lock;
  auto second = ContinueRecordFile(path, {}, true, KeepAllButTheLastFrame, &recovery, &second_lock);
  EXPECT_EQ(second.status().code(), Status::Code::kFailedPrecondition);
  lock.reset();
  EXPECT_OK(ContinueRecordFile(path, {}, true, KeepAllButTheLastFrame, &recovery, &second_lock));
}

TEST(RecordFile, FailedWriteRollsBackToTheLastSync) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  const std::string path = dir.File("fail.rec");
  auto w = RecordWriter::Create(path, {}, &fs);
  ASSERT_OK(w);
  ASSERT_OK((*w)->Add("durable"));
  ASSERT_OK((*w)->Sync());
  const uint64_t synced = (*w)->synced_size();

  fs.FailNthAppend(1, /*partial_bytes=*/5);  // half a frame reaches the file
  ASSERT_OK((*w)->Add("lost"));
  Status s = (*w)->Sync();
  EXPECT_EQ(s.code(), Status::Code::kIoError);
  EXPECT_NE(s.message().find("rolled back"), std::string::npos) << s.ToString();
  EXPECT_EQ(SizeOf(path), synced);
  EXPECT_EQ((*w)->size(), synced);

  fs.FailNthSync(1);
  ASSERT_OK((*w)->Add("lost too"));
  EXPECT_EQ((*w)->Sync().code(), Status::Code::kIoError);
  EXPECT_EQ(SizeOf(path), synced);

  ASSERT_OK((*w)->Add("after"));
  ASSERT_OK((*w)->Sync());
  EXPECT_EQ(ReadFrames(path).frames, (std::vector<std::string>{"durable", "after"}));
}

TEST(RecordFile, FailedRollbackBreaksTheWriter) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  auto w = RecordWriter::Create(dir.File("broken.rec"), {}, &fs);
  ASSERT_OK(w);
  fs.FailNthSync(1);
  fs.set_fail_truncate(true);
  ASSERT_OK((*w)->Add("x"));
  EXPECT_EQ((*w)->Sync().code(), Status::Code::kIoError);
  fs.Reset();
  EXPECT_EQ((*w)->Add("y").code(), Status::Code::kFailedPrecondition);
  EXPECT_EQ((*w)->Sync().code(), Status::Code::kFailedPrecondition);
}

TEST(RecordFile, RollbackDropsUnsyncedFrames) {
  TempDir dir;
  const std::string path = dir.File("rollback.rec");
  RecordFileOptions options;
  options.buffer_bytes = 16;  // the second frame is flushed to the file before the rollback
  auto w = RecordWriter::Create(path, options);
  ASSERT_OK(w);
  ASSERT_OK((*w)->Add("kept"));
  ASSERT_OK((*w)->Sync());
  ASSERT_OK((*w)->Add("dropped, and longer than the buffer"));
  EXPECT_GT(SizeOf(path), (*w)->synced_size());
  ASSERT_OK((*w)->Rollback());
  EXPECT_EQ(SizeOf(path), (*w)->synced_size());
  ASSERT_OK((*w)->Close());
  EXPECT_EQ(ReadFrames(path).frames, (std::vector<std::string>{"kept"}));
}

TEST(RecordFile, ContentTagNames) {
  EXPECT_EQ(ContentTagName(kDatasetLogContent), "DLOG");
  EXPECT_EQ(ContentTagName(kAnyContent), "0x00000000");
}

}  // namespace
}  // namespace mimic::storage::record_test
