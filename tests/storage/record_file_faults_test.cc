// Fault injection, LevelDB log_test style: damage every byte, cut at every offset, and check that
// exactly the frames the damage touched are lost. The plain layout and API tests are in
// record_file_test.cc.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/storage/atomic_file.h"
#include "common/storage/coding.h"
#include "common/storage/fault_file_system.h"
#include "common/storage/record_file.h"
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

// A small file of frames of assorted sizes (the last one small, so a tail is short), with where
// each frame starts and ends.
struct Layout {
  std::vector<std::string> payloads;
  std::vector<uint64_t> start, end;
  std::string bytes;
};

constexpr uint32_t kTestContent = ContentTag("TEST");

Layout WriteLayout(const std::string& path) {
  Layout l;
  l.payloads = {Payload(1, 'a'), Payload(17, 'b'),  Payload(40, 'c'),
                Payload(3, 'd'), Payload(100, 'e'), Payload(9, 'f')};
  WriteFrames(path, l.payloads, RecordFileOptions{.content = kTestContent});
  uint64_t at = kRecordFileHeaderBytes;
  for (const std::string& p : l.payloads) {
    l.start.push_back(at);
    at += kFrameHeaderBytes + p.size();
    l.end.push_back(at);
  }
  l.bytes = ReadAll(path);
  EXPECT_EQ(l.bytes.size(), at);
  return l;
}

// The payloads of l without those in [first, last].
std::vector<std::string> Without(const Layout& l, size_t first, size_t last) {
  std::vector<std::string> out;
  for (size_t i = 0; i < l.payloads.size(); ++i) {
    if (i < first || i > last) out.push_back(l.payloads[i]);
  }
  return out;
}

// The frame holding byte b (REQUIRES b is past the file header).
size_t FrameAt(const Layout& l, uint64_t b) {
  size_t k = 0;
  while (l.end[k] <= b) ++k;
  return k;
}

// What a reader of content must see when frames [first, last] are damaged: the others, and one
// skipped range from the first damaged frame to the next good one, or a tail when the damage
// reaches the last frame.
void ExpectFramesLost(const std::string& path, const Layout& l, size_t first, size_t last,
                      const std::string& what) {
  ReadResult r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
  EXPECT_EQ(r.frames, Without(l, first, last)) << what;
  if (last + 1 < l.payloads.size()) {
    ASSERT_EQ(r.skipped.size(), 1u) << what;
    EXPECT_EQ(r.skipped[0].offset, l.start[first]) << what;
    EXPECT_EQ(r.skipped[0].end(), l.start[last + 1]) << what;
    EXPECT_EQ(r.stop, ReadStop::kEndOfFile) << what;
    EXPECT_EQ(r.valid_bytes, l.bytes.size()) << what;
  } else {
    EXPECT_TRUE(r.skipped.empty()) << what;
    EXPECT_NE(r.stop, ReadStop::kEndOfFile) << what;
    EXPECT_EQ(r.stop_status.code(), Status::Code::kCorruption) << what;
    EXPECT_EQ(r.valid_bytes, l.start[first]) << what;
  }
}

TEST(RecordFileFaults, EveryFlippedBitCostsExactlyTheFrameItHit) {
  TempDir dir;
  const std::string path = dir.File("flip.rec");
  const Layout l = WriteLayout(path);
  for (size_t byte = 0; byte < l.bytes.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = l.bytes;
      bad[byte] = static_cast<char>(bad[byte] ^ (1 << bit));
      WriteAll(path, bad);
      const std::string what = "byte " + std::to_string(byte) + " bit " + std::to_string(bit);
      if (byte >= kRecordFileHeaderBytes) {
        const size_t k = FrameAt(l, byte);
        ExpectFramesLost(path, l, k, k, what);
        continue;
      }
      // The file header: taken for the expected one, every frame read, the header reported.
      ReadResult r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
      EXPECT_EQ(r.frames, l.payloads) << what;
      ASSERT_EQ(r.skipped.size(), 1u) << what;
      EXPECT_EQ(r.skipped[0].offset, 0u) << what;
      EXPECT_EQ(r.skipped[0].end(), kRecordFileHeaderBytes) << what;
      EXPECT_EQ(r.skipped[0].kind, ReadStop::kDamagedFileHeader) << what;
      // A reader that expects nothing in particular cannot tell what the header should be.
      EXPECT_EQ(RecordReader::Open(path, {}).status().code(), Status::Code::kCorruption) << what;
    }
  }
}

TEST(RecordFileFaults, TruncationAtEveryOffsetKeepsEveryWholeFrame) {
  TempDir dir;
  const std::string path = dir.File("cut.rec");
  const Layout l = WriteLayout(path);
  for (uint64_t cut = 0; cut <= l.bytes.size(); ++cut) {
    WriteAll(path, l.bytes.substr(0, cut));
    const std::string what = "cut at " + std::to_string(cut);
    if (cut < kRecordFileHeaderBytes) {
      EXPECT_EQ(
          RecordReader::Open(path, RecordFileOptions{.content = kTestContent}).status().code(),
          Status::Code::kCorruption)
          << what;
      continue;
    }
    size_t whole = 0;
    while (whole < l.end.size() && l.end[whole] <= cut) ++whole;
    ReadResult r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
    EXPECT_EQ(r.frames, std::vector<std::string>(l.payloads.begin(), l.payloads.begin() + whole))
        << what;
    EXPECT_TRUE(r.skipped.empty()) << what;
    const uint64_t boundary = whole == 0 ? kRecordFileHeaderBytes : l.end[whole - 1];
    EXPECT_EQ(r.valid_bytes, boundary) << what;
    EXPECT_EQ(r.stop == ReadStop::kEndOfFile, cut == boundary) << what;
  }
}

TEST(RecordFileFaults, ARunOfBadBytesCostsTheFramesItTouches) {
  TempDir dir;
  const std::string path = dir.File("run.rec");
  const Layout l = WriteLayout(path);
  Rng rng(20261216);
  for (int trial = 0; trial < 400; ++trial) {
    const uint64_t a =
        kRecordFileHeaderBytes + rng.UniformInt(l.bytes.size() - kRecordFileHeaderBytes);
    const uint64_t b = a + 1 + rng.UniformInt(std::min<uint64_t>(90, l.bytes.size() - a));
    std::string bad = l.bytes;
    const bool zeros = trial % 2 == 0;  // a zeroed page, or garbage
    for (uint64_t i = a; i < b; ++i) bad[i] = zeros ? '\0' : static_cast<char>(rng.NextU64());
    if (bad == l.bytes) continue;  // garbage equal to what was there
    WriteAll(path, bad);
    // The frames the changed bytes fall in (garbage may leave the first or last byte as it was).
    uint64_t first_changed = a, last_changed = b - 1;
    while (bad[first_changed] == l.bytes[first_changed]) ++first_changed;
    while (bad[last_changed] == l.bytes[last_changed]) --last_changed;
    ExpectFramesLost(path, l, FrameAt(l, first_changed), FrameAt(l, last_changed),
                     "bytes " + std::to_string(a) + " to " + std::to_string(b));
  }
}

TEST(RecordFileFaults, InsertedOrDeletedBytesCostOnlyWhatTheyTouch) {
  TempDir dir;
  const std::string path = dir.File("shift.rec");
  const Layout l = WriteLayout(path);
  // Bytes inserted between frames 2 and 3: every frame is still found, at its new place.
  WriteAll(path, l.bytes.substr(0, l.start[3]) + "inserted garbage" + l.bytes.substr(l.start[3]));
  ReadResult r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
  EXPECT_EQ(r.frames, l.payloads);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].offset, l.start[3]);
  EXPECT_EQ(r.skipped[0].bytes, 16u);
  // Bytes missing from inside frame 2: that frame goes, the rest stay.
  WriteAll(path, l.bytes.substr(0, l.start[2] + 20) + l.bytes.substr(l.start[2] + 30));
  r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
  EXPECT_EQ(r.frames, Without(l, 2, 2));
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].offset, l.start[2]);
  EXPECT_EQ(r.skipped[0].end(), l.start[3] - 10);
}

TEST(RecordFileFaults, RandomDamageNeverCrashesAndYieldsOnlyWrittenFramesInOrder) {
  TempDir dir;
  const std::string path = dir.File("random.rec");
  const Layout l = WriteLayout(path);
  Rng rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    std::string bad = l.bytes;
    const int changes = 1 + static_cast<int>(rng.UniformInt(8));
    for (int c = 0; c < changes; ++c) {
      const size_t at =
          kRecordFileHeaderBytes + rng.UniformInt(bad.size() - kRecordFileHeaderBytes);
      switch (rng.UniformInt(3)) {
        case 0:
          bad[at] = static_cast<char>(bad[at] ^ (1 << rng.UniformInt(8)));
          break;
        case 1:
          bad.insert(at, std::string(1 + rng.UniformInt(20), static_cast<char>(rng.NextU64())));
          break;
        default:
          bad.erase(at, std::min<size_t>(1 + rng.UniformInt(20), bad.size() - at));
      }
    }
    WriteAll(path, bad);
    ReadResult r =
        ReadFrames(path, RecordFileOptions{.content = kTestContent, .max_record_bytes = 200});
    // A subsequence of what was written.
    size_t next = 0;
    for (const std::string& f : r.frames) {
      while (next < l.payloads.size() && l.payloads[next] != f) ++next;
      ASSERT_LT(next, l.payloads.size()) << "trial " << trial << ": a frame nobody wrote";
      ++next;
    }
  }
  // Random bytes after a good header: read to the end without a crash, nothing found.
  for (int trial = 0; trial < 50; ++trial) {
    std::string junk = EncodeFileHeader(kTestContent);
    for (uint64_t i = 0, n = rng.UniformInt(5000); i < n; ++i)
      junk.push_back(static_cast<char>(rng.NextU64()));
    WriteAll(path, junk);
    ReadResult r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
    EXPECT_TRUE(r.frames.empty());
    EXPECT_EQ(r.valid_bytes, kRecordFileHeaderBytes);
  }
}

TEST(RecordFileFaults, ARejectedFrameJoinsTheDamageAndTheSearchGoesOn) {
  TempDir dir;
  const std::string path = dir.File("reject.rec");
  // The middle payload carries a well-formed frame of its own.
  std::string embedded;
  AppendFrame("forged", &embedded);
  const std::string carrier = "some bytes " + embedded + " more bytes";
  WriteFrames(path, {"first", carrier, "last"});
  std::string bytes = ReadAll(path);
  const uint64_t carrier_start = kRecordFileHeaderBytes + kFrameHeaderBytes + 5;
  const uint64_t last_start = carrier_start + kFrameHeaderBytes + carrier.size();
  bytes[carrier_start] ^= 0x01;  // the carrier's marker: the reader searches through its payload
  WriteAll(path, bytes);

  // Without a check, the forged frame is read (the price of searching through damage).
  ReadResult plain = ReadFrames(path);
  EXPECT_EQ(plain.frames, (std::vector<std::string>{"first", "forged", "last"}));

  auto reader = RecordReader::Open(path, {});
  ASSERT_OK(reader);
  std::string_view payload;
  std::vector<std::string> kept;
  while (true) {
    auto got = (*reader)->Next(&payload);
    ASSERT_OK(got);
    if (!*got) break;
    if (payload == "forged") {
      EXPECT_TRUE((*reader)->resynchronised());
      ASSERT_OK((*reader)->Reject("not what this file holds"));
      EXPECT_EQ((*reader)->Reject("again").code(), Status::Code::kFailedPrecondition)
          << "only once";
      continue;
    }
    EXPECT_FALSE((*reader)->resynchronised() && payload == "first");
    kept.emplace_back(payload);
  }
  EXPECT_EQ(kept, (std::vector<std::string>{"first", "last"}));
  ASSERT_EQ((*reader)->skipped().size(), 1u);
  EXPECT_EQ((*reader)->skipped()[0].offset, carrier_start);
  EXPECT_EQ((*reader)->skipped()[0].end(), last_start);
  EXPECT_EQ((*reader)->frames(), 2u);
}

TEST(RecordFileFaults, AVersion1FileStopsAtTheFirstBadFrameAsBefore) {
  TempDir dir;
  const std::string path = dir.File("v1.rec");
  std::string bytes = test::EncodeVersion1RecordFile(kTestContent, {"one", "two", "three", "four"});
  const size_t third = kRecordFileHeaderBytes + 2 * kFrameHeaderBytesV1 + 6;
  bytes[third + kFrameHeaderBytesV1 + 1] ^= 0x04;
  WriteAll(path, bytes);
  ReadResult r = ReadFrames(path, RecordFileOptions{.content = kTestContent});
  EXPECT_EQ(r.frames, (std::vector<std::string>{"one", "two"}));
  EXPECT_EQ(r.stop, ReadStop::kChecksumMismatch);
  EXPECT_EQ(r.valid_bytes, third);
  EXPECT_TRUE(r.skipped.empty());
  // A version 1 reader cannot search past a frame its caller refuses: it stops there.
  auto reader = RecordReader::Open(path, {});
  ASSERT_OK(reader);
  std::string_view payload;
  ASSERT_OK((*reader)->Next(&payload));
  ASSERT_OK((*reader)->Reject("refused"));
  EXPECT_EQ((*reader)->stop(), ReadStop::kRejected);
  EXPECT_EQ((*reader)->valid_bytes(), kRecordFileHeaderBytes);
  auto more = (*reader)->Next(&payload);
  ASSERT_OK(more);
  EXPECT_FALSE(*more);
  EXPECT_EQ(RecordWriter::OpenForAppend(path, third, {}).status().code(),
            Status::Code::kFailedPrecondition)
      << "no version 2 frame is appended to a version 1 file";
}

// Keeps everything the reader finds.
Result<uint64_t> KeepAll(RecordReader& reader) {
  std::string_view payload;
  while (true) {
    auto got = reader.Next(&payload);
    if (!got.ok()) return got.status();
    if (!*got) return reader.valid_bytes();
  }
}

TEST(RecordFileFaults, ContinueConvertsAVersion1FileAndKeepsTheOriginal) {
  for (bool links : {true, false}) {
    TempDir dir;
    FaultInjectionFileSystem fs;
    fs.set_no_links(!links);
    const std::string path = dir.File("stream.rec");
    const std::string old =
        test::EncodeVersion1RecordFile(kTestContent, {"a", "bb", "ccc"}) + "torn";
    WriteAll(path, old);
    RecordFileRecovery recovery;
    auto w = ContinueRecordFile(path, RecordFileOptions{.content = kTestContent}, true, KeepAll,
                                &recovery, nullptr, &fs);
    ASSERT_OK(w);
    ASSERT_FALSE(recovery.converted_original.empty());
    EXPECT_EQ(recovery.converted_original.rfind(path + ".v1-", 0), 0u)
        << recovery.converted_original;
    EXPECT_EQ(ReadAll(recovery.converted_original), old) << "links " << links;
    EXPECT_EQ(recovery.dropped_bytes, 4u);
    ASSERT_OK((*w)->Add("dddd"));
    ASSERT_OK((*w)->Sync());
    auto reader = RecordReader::Open(path, {});
    ASSERT_OK(reader);
    EXPECT_EQ((*reader)->version(), kRecordFileVersion);
    ReadResult r = ReadFrames(path);
    EXPECT_EQ(r.frames, (std::vector<std::string>{"a", "bb", "ccc", "dddd"}));
    EXPECT_EQ(r.stop, ReadStop::kEndOfFile);
    EXPECT_FALSE(std::filesystem::exists(path + ".rewrite"));
  }
}

TEST(RecordFileFaults, ContinueLeavesDamageInsideTheFileWhereItIs) {
  TempDir dir;
  const std::string path = dir.File("stream.rec");
  const Layout l = WriteLayout(path);
  std::string bad = l.bytes + "torn tail";
  bad[l.start[2] + kFrameHeaderBytes + 3] ^= 0x20;
  WriteAll(path, bad);
  RecordFileRecovery recovery;
  auto w = ContinueRecordFile(path, RecordFileOptions{.content = kTestContent}, true, KeepAll,
                              &recovery);
  ASSERT_OK(w);
  ASSERT_EQ(recovery.skipped.size(), 1u);
  EXPECT_EQ(recovery.skipped[0].offset, l.start[2]);
  EXPECT_EQ(recovery.skipped[0].end(), l.start[3]);
  EXPECT_EQ(recovery.dropped_bytes, 9u);
  ASSERT_OK((*w)->Add("appended"));
  ASSERT_OK((*w)->Sync());
  EXPECT_EQ(ReadAll(path).substr(0, bad.size() - 9), bad.substr(0, bad.size() - 9))
      << "not a byte before the tail changed";
  std::vector<std::string> expected = Without(l, 2, 2);
  expected.push_back("appended");
  EXPECT_EQ(ReadFrames(path).frames, expected);
}

}  // namespace
}  // namespace mimic::storage::record_test
