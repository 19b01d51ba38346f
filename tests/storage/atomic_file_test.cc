#include "common/storage/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "common/storage/fault_file_system.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::storage {
namespace {

// A tag of a kind of file no daemon writes, to tell contents apart.
constexpr uint32_t kOtherContent = ContentTag("TEST");

using test::ReadAll;
using test::Resize;
using test::SizeOf;
using test::TempDir;
using test::WriteAll;

TEST(AtomicFile, ReplaceWritesAndReplaces) {
  TempDir dir;
  const std::string path = dir.File("plain.txt");
  ASSERT_OK(ReplaceFileAtomically(path, "old"));
  EXPECT_EQ(ReadAll(path), "old");
  ASSERT_OK(ReplaceFileAtomically(path, "new contents"));
  EXPECT_EQ(ReadAll(path), "new contents");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(AtomicFile, FramedRoundTripAndContentCheck) {
  TempDir dir;
  const std::string path = dir.File("ckpt");
  ASSERT_OK(WriteFramedFile(path, kCheckpointContent, "payload bytes"));
  auto got = ReadFramedFile(path, kCheckpointContent);
  ASSERT_OK(got);
  EXPECT_EQ(*got, "payload bytes");
  EXPECT_OK(ReadFramedFile(path, kAnyContent));
  EXPECT_EQ(ReadFramedFile(path, kOtherContent).status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(ReadFramedFile(dir.File("missing"), kCheckpointContent).status().code(),
            Status::Code::kNotFound);
  EXPECT_EQ(WriteFramedFile(path, kCheckpointContent, "").code(), Status::Code::kInvalidArgument);
}

TEST(AtomicFile, MessageFileRoundTripsThroughTheCodec) {
  TempDir dir;
  const std::string path = dir.File("checkpoint.pb");
  proto::Checkpoint c;
  c.set_schema_version(proto::kSchemaVersion);
  c.set_dataset_records(1234);
  c.set_dataset_bytes(98765);
  c.mutable_weights()->set_schema_version(proto::kSchemaVersion);
  c.mutable_weights()->set_version(7);
  ASSERT_OK(WriteMessageFile(path, kCheckpointContent, c));
  auto bytes = ReadFramedFile(path, kCheckpointContent);
  ASSERT_OK(bytes);
  auto back = proto::Decode<proto::Checkpoint>(*bytes);
  ASSERT_OK(back);
  EXPECT_EQ(back->dataset_bytes(), 98765u);
  EXPECT_EQ(back->weights().version(), 7u);
}

TEST(AtomicFile, TruncatedFramedFileIsRefusedAtEveryLength) {
  TempDir dir;
  const std::string path = dir.File("snap");
  ASSERT_OK(WriteFramedFile(path, kOtherContent, std::string(100, 's')));
  const uint64_t full = SizeOf(path);
  for (uint64_t cut = full - 1; cut > 0; --cut) {
    Resize(path, cut);
    auto got = ReadFramedFile(path, kOtherContent);
    ASSERT_FALSE(got.ok()) << "cut at " << cut;
    EXPECT_EQ(got.status().code(), Status::Code::kCorruption) << got.status().ToString();
  }
}

TEST(AtomicFile, CorruptOrExtendedFramedFileIsRefused) {
  TempDir dir;
  const std::string path = dir.File("snap");
  ASSERT_OK(WriteFramedFile(path, kOtherContent, std::string(100, 's')));
  const std::string good = ReadAll(path);

  std::string flipped = good;
  flipped[good.size() - 50] ^= 0x04;
  WriteAll(path, flipped);
  auto got = ReadFramedFile(path, kOtherContent);
  EXPECT_EQ(got.status().code(), Status::Code::kCorruption);
  EXPECT_NE(got.status().message().find("checksum"), std::string::npos);

  WriteAll(path, good + "x");
  got = ReadFramedFile(path, kOtherContent);
  EXPECT_EQ(got.status().code(), Status::Code::kCorruption);
  EXPECT_NE(got.status().message().find("after the record"), std::string::npos)
      << got.status().ToString();

  WriteAll(path, good.substr(0, kRecordFileHeaderBytes));
  EXPECT_EQ(ReadFramedFile(path, kOtherContent).status().code(), Status::Code::kCorruption);
}

TEST(AtomicFile, CrashBetweenWriteAndRenameKeepsTheOldFile) {
  TempDir dir;
  const std::string path = dir.File("ckpt");
  ASSERT_OK(WriteFramedFile(path, kCheckpointContent, "old checkpoint"));
  // The crash: the new contents were written to the temporary name (here only partly), but the
  // rename never happened.
  WriteAll(path + ".tmp", EncodeFileHeader(kCheckpointContent) + "half of a fra");
  auto got = ReadFramedFile(path, kCheckpointContent);
  ASSERT_OK(got);
  EXPECT_EQ(*got, "old checkpoint");
  // The next write replaces the stale temporary and then the file.
  ASSERT_OK(WriteFramedFile(path, kCheckpointContent, "new checkpoint"));
  EXPECT_EQ(*ReadFramedFile(path, kCheckpointContent), "new checkpoint");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(AtomicFile, FailuresLeaveTheOldFileIntact) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  const std::string path = dir.File("ckpt");
  ASSERT_OK(WriteFramedFile(path, kCheckpointContent, "old", {}, &fs));

  fs.FailNthAppend(1, /*partial_bytes=*/7);
  EXPECT_EQ(WriteFramedFile(path, kCheckpointContent, "new", {}, &fs).code(),
            Status::Code::kIoError);
  EXPECT_EQ(*ReadFramedFile(path, kCheckpointContent), "old");

  fs.FailNthSync(1);
  EXPECT_EQ(WriteFramedFile(path, kCheckpointContent, "new", {}, &fs).code(),
            Status::Code::kIoError);
  EXPECT_EQ(*ReadFramedFile(path, kCheckpointContent), "old");

  fs.set_fail_rename(true);
  EXPECT_EQ(WriteFramedFile(path, kCheckpointContent, "new", {}, &fs).code(),
            Status::Code::kIoError);
  EXPECT_EQ(*ReadFramedFile(path, kCheckpointContent), "old");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(AtomicFile, PermissionsApplyToTheNewFile) {
  TempDir dir;
  const std::string path = dir.File("secret");
  AtomicFileOptions options;
  options.permissions = 0600;
  ASSERT_OK(ReplaceFileAtomically(path, "s3cret", options));
  struct stat st = {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

TEST(AtomicFile, KeepFileAsSurvivesAReplacementWithOrWithoutHardLinks) {
  for (bool links : {true, false}) {
    TempDir dir;
    FaultInjectionFileSystem fs;
    fs.set_no_links(!links);
    const std::string path = dir.File("log");
    const std::string kept = dir.File("log.kept");
    const std::string big(3u << 20, 'x');  // more than one chunk of the copy
    WriteAll(path, big + "original");
    ASSERT_OK(KeepFileAs(path, kept, {}, &fs));
    struct stat st = {};
    ASSERT_EQ(stat(kept.c_str(), &st), 0);
    EXPECT_EQ(st.st_nlink, links ? 2u : 1u) << "a link where there are links, else a copy";
    EXPECT_EQ(ReadAll(path), big + "original") << "the file itself is not touched";
    ASSERT_OK(ReplaceFileAtomically(path, "replaced", {}, &fs));
    EXPECT_EQ(ReadAll(kept), big + "original");
    EXPECT_EQ(KeepFileAs(path, kept, {}, &fs).code(), Status::Code::kFailedPrecondition);
    EXPECT_EQ(ReadAll(kept), big + "original") << "an existing name is never overwritten";
    EXPECT_FALSE(std::filesystem::exists(kept + ".tmp"));
  }
}

}  // namespace
}  // namespace mimic::storage
