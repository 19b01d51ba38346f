#include "common/storage/dataset_log.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/storage/fault_file_system.h"
#include "proto/codec.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::storage {
namespace {

using test::MakeBatch;
using test::ReadAll;
using test::SizeOf;
using test::TempDir;
using test::WriteAll;

struct Opened {
  std::unique_ptr<DatasetLog> log;
  std::vector<proto::DatasetRecord> records;
};

Opened OpenLog(const std::string& path, DatasetLogOptions options = {},
               FileSystem* fs = FileSystem::Default()) {
  Opened o;
  auto log = DatasetLog::Open(
      path, options,
      [&](const proto::DatasetRecord& r) {
        o.records.push_back(r);
        return Status::Ok();
      },
      fs);
  EXPECT_OK(log);
  if (log.ok()) o.log = std::move(*log);
  return o;
}

// The (actor, sequence, step) of every record, to compare logs by content.
std::vector<std::tuple<uint64_t, uint64_t, uint32_t>> Keys(
    const std::vector<proto::DatasetRecord>& records) {
  std::vector<std::tuple<uint64_t, uint64_t, uint32_t>> keys;
  for (const auto& r : records) {
    keys.emplace_back(r.transition().actor_id(), r.batch_sequence(), r.transition().step());
  }
  return keys;
}

std::vector<std::tuple<uint64_t, uint64_t, uint32_t>> Keys(
    const std::vector<proto::TransitionBatch>& batches) {
  std::vector<std::tuple<uint64_t, uint64_t, uint32_t>> keys;
  for (const auto& b : batches) {
    for (const auto& t : b.transitions()) keys.emplace_back(t.actor_id(), b.sequence(), t.step());
  }
  return keys;
}

TEST(DatasetLog, AppendAndReopenRestoresRecordsAndCursors) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  std::vector<proto::TransitionBatch> batches = {MakeBatch(1, 1, 5), MakeBatch(2, 1, 3),
                                                 MakeBatch(1, 2, 4), MakeBatch(2, 7, 1)};
  {
    Opened o = OpenLog(path);
    ASSERT_TRUE(o.log);
    EXPECT_TRUE(o.log->recovery().created);
    for (const auto& b : batches) ASSERT_OK(o.log->AppendBatch(b));
    EXPECT_EQ(o.log->record_count(), 13u);
    EXPECT_EQ(o.log->size_bytes(), SizeOf(path));
    EXPECT_EQ(o.log->CommittedSequence(1), 2u);
    EXPECT_EQ(o.log->CommittedSequence(2), 7u);
    EXPECT_EQ(o.log->CommittedSequence(3), 0u);
  }
  Opened o = OpenLog(path);
  ASSERT_TRUE(o.log);
  EXPECT_FALSE(o.log->recovery().created);
  EXPECT_EQ(o.log->recovery().dropped_bytes, 0u);
  ASSERT_EQ(o.records.size(), 13u);
  for (size_t i = 0; i < o.records.size(); ++i) EXPECT_EQ(o.records[i].index(), i);
  EXPECT_EQ(Keys(o.records), Keys(batches));
  EXPECT_EQ(o.records[0].transition().SerializeAsString(),
            batches[0].transitions(0).SerializeAsString());
  EXPECT_EQ(o.log->record_count(), 13u);
  EXPECT_EQ(o.log->cursors().size(), 2u);
  EXPECT_EQ(o.log->CommittedSequence(1), 2u);
  EXPECT_EQ(o.log->CommittedSequence(2), 7u);
}

TEST(DatasetLog, CrashAtAnyByteOfACommitKeepsWholeBatchesOnly) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const std::vector<proto::TransitionBatch> kept = {MakeBatch(1, 1, 3), MakeBatch(2, 1, 2)};
  const proto::TransitionBatch last = MakeBatch(1, 2, 4);
  uint64_t committed = 0;
  {
    Opened o = OpenLog(path);
    for (const auto& b : kept) ASSERT_OK(o.log->AppendBatch(b));
    committed = o.log->size_bytes();
    ASSERT_OK(o.log->AppendBatch(last));
  }
  const std::string full = ReadAll(path);
  ASSERT_GT(full.size(), committed);
  DatasetLogOptions no_fsync;  // ~1,400 reopens: syncing each truncation would take seconds
  no_fsync.fsync = false;
  for (uint64_t cut = committed; cut <= full.size(); ++cut) {
    WriteAll(path, full.substr(0, cut));  // what a crash during the last commit can leave
    Opened o = OpenLog(path, no_fsync);
    ASSERT_TRUE(o.log) << "cut at " << cut;
    if (cut == full.size()) {
      EXPECT_EQ(o.records.size(), 9u);
      continue;
    }
    ASSERT_EQ(Keys(o.records), Keys(kept)) << "cut at " << cut;
    EXPECT_EQ(o.log->size_bytes(), committed);
    EXPECT_EQ(SizeOf(path), committed) << "the torn tail is cut off";
    EXPECT_EQ(o.log->recovery().dropped_bytes, cut - committed);
    EXPECT_EQ(o.log->CommittedSequence(1), 1u) << "the torn batch does not advance the cursor";
  }
  // After the recovery the log takes the resent batch and keeps it.
  {
    WriteAll(path, full.substr(0, full.size() - 1));
    Opened o = OpenLog(path);
    EXPECT_EQ(o.log->recovery().dropped_records, 4u) << "complete but uncommitted records";
    ASSERT_OK(o.log->AppendBatch(last));
  }
  Opened o = OpenLog(path);
  std::vector<proto::TransitionBatch> all = kept;
  all.push_back(last);
  EXPECT_EQ(Keys(o.records), Keys(all));
}

TEST(DatasetLog, GroupCommitSyncsOnceForManyBatches) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  Opened o = OpenLog(dir.File("dataset.log"), {}, &fs);
  const int syncs = fs.syncs();
  for (uint64_t actor = 1; actor <= 4; ++actor) ASSERT_OK(o.log->Stage(MakeBatch(actor, 1, 10)));
  EXPECT_EQ(o.log->staged_records(), 40u);
  EXPECT_EQ(o.log->record_count(), 0u);
  EXPECT_EQ(o.log->CommittedSequence(2), 0u);
  EXPECT_EQ(o.log->StagedSequence(2), 1u);
  ASSERT_OK(o.log->Commit());
  EXPECT_EQ(fs.syncs(), syncs + 1);
  EXPECT_EQ(o.log->record_count(), 40u);
  EXPECT_EQ(o.log->CommittedSequence(4), 1u);
  ASSERT_OK(o.log->Commit());  // nothing staged: no I/O
  EXPECT_EQ(fs.syncs(), syncs + 1);
}

TEST(DatasetLog, RefusesDuplicatesAndInconsistentBatches) {
  TempDir dir;
  Opened o = OpenLog(dir.File("dataset.log"));
  ASSERT_OK(o.log->AppendBatch(MakeBatch(1, 5, 2)));
  EXPECT_EQ(o.log->AppendBatch(MakeBatch(1, 5, 2)).code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(o.log->AppendBatch(MakeBatch(1, 4, 2)).code(), Status::Code::kInvalidArgument);
  ASSERT_OK(o.log->Stage(MakeBatch(1, 6, 2)));
  EXPECT_EQ(o.log->Stage(MakeBatch(1, 6, 2)).code(), Status::Code::kInvalidArgument)
      << "a staged batch is a duplicate too";
  ASSERT_OK(o.log->DiscardStaged());
  EXPECT_EQ(o.log->StagedSequence(1), 5u);

  proto::TransitionBatch mixed = MakeBatch(2, 1, 3);
  mixed.mutable_transitions(1)->set_actor_id(9);
  Status s = o.log->AppendBatch(mixed);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("transitions[1] has actor_id 9"), std::string::npos) << s.ToString();

  proto::TransitionBatch old_schema = MakeBatch(2, 1, 3);
  old_schema.set_schema_version(0);
  EXPECT_EQ(o.log->AppendBatch(old_schema).code(), Status::Code::kInvalidArgument);

  const uint64_t bytes = o.log->size_bytes();
  ASSERT_OK(o.log->AppendBatch(MakeBatch(3, 1, 0)));
  EXPECT_EQ(o.log->size_bytes(), bytes) << "an empty batch stores nothing";
  EXPECT_EQ(o.log->record_count(), 2u);
}

TEST(DatasetLog, StagingStopsAtMaxCommitBytes) {
  TempDir dir;
  DatasetLogOptions options;
  options.max_commit_bytes = 5000;  // ~13 records of 66 features
  Opened o = OpenLog(dir.File("dataset.log"), options);
  ASSERT_OK(o.log->Stage(MakeBatch(1, 1, 8)));
  EXPECT_EQ(o.log->Stage(MakeBatch(2, 1, 8)).code(), Status::Code::kOutOfRange);
  ASSERT_OK(o.log->Commit());
  ASSERT_OK(o.log->Stage(MakeBatch(2, 1, 8)));
  EXPECT_EQ(o.log->Stage(MakeBatch(3, 1, 40)).code(), Status::Code::kInvalidArgument);
}

TEST(DatasetLog, FailedWriteOrSyncLeavesTheLogValidAndUsable) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  const std::string path = dir.File("dataset.log");
  std::vector<proto::TransitionBatch> stored;
  {
    Opened o = OpenLog(path, {}, &fs);
    stored.push_back(MakeBatch(1, 1, 3));
    ASSERT_OK(o.log->AppendBatch(stored.back()));
    const uint64_t bytes = o.log->size_bytes();

    fs.FailNthAppend(1, /*partial_bytes=*/200);
    Status s = o.log->AppendBatch(MakeBatch(1, 2, 3));
    EXPECT_EQ(s.code(), Status::Code::kIoError);
    EXPECT_EQ(o.log->record_count(), 3u);
    EXPECT_EQ(o.log->staged_records(), 0u);
    EXPECT_EQ(o.log->CommittedSequence(1), 1u);
    EXPECT_EQ(SizeOf(path), bytes);

    fs.FailNthSync(1);
    EXPECT_EQ(o.log->AppendBatch(MakeBatch(1, 2, 3)).code(), Status::Code::kIoError);
    EXPECT_EQ(o.log->record_count(), 3u);
    EXPECT_EQ(SizeOf(path), bytes);

    // The actor resends the unacknowledged batch; now it is stored.
    stored.push_back(MakeBatch(1, 2, 3));
    ASSERT_OK(o.log->AppendBatch(stored.back()));
    EXPECT_EQ(o.log->record_count(), 6u);
  }
  Opened o = OpenLog(path);
  EXPECT_EQ(Keys(o.records), Keys(stored));
  EXPECT_EQ(o.log->recovery().dropped_bytes, 0u);
}

TEST(DatasetLog, FailedRollbackMakesTheLogRefuseFurtherWrites) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  const std::string path = dir.File("dataset.log");
  {
    Opened o = OpenLog(path, {}, &fs);
    ASSERT_OK(o.log->AppendBatch(MakeBatch(1, 1, 3)));
    fs.FailNthSync(1);
    fs.set_fail_truncate(true);
    EXPECT_EQ(o.log->AppendBatch(MakeBatch(1, 2, 3)).code(), Status::Code::kIoError);
    fs.Reset();
    EXPECT_EQ(o.log->AppendBatch(MakeBatch(1, 3, 3)).code(), Status::Code::kFailedPrecondition);
  }
  // The unsynced batch may or may not have reached the disk; either way the log opens whole.
  Opened o = OpenLog(path);
  ASSERT_TRUE(o.log);
  EXPECT_GE(o.records.size(), 3u);
  EXPECT_EQ(o.records.size() % 3, 0u);
}

TEST(DatasetLog, TruncateToACommitBoundary) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  Opened o = OpenLog(path);
  const uint64_t empty = o.log->size_bytes();
  ASSERT_OK(o.log->AppendBatch(MakeBatch(1, 1, 2)));
  const uint64_t first = o.log->size_bytes();
  ASSERT_OK(o.log->AppendBatch(MakeBatch(2, 1, 2)));
  ASSERT_OK(o.log->AppendBatch(MakeBatch(1, 2, 2)));
  const uint64_t full = o.log->size_bytes();

  EXPECT_EQ(o.log->TruncateTo(full + 1).code(), Status::Code::kOutOfRange);
  Status s = o.log->TruncateTo(first + 10);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument);
  EXPECT_NE(s.message().find("not a commit boundary"), std::string::npos);
  EXPECT_EQ(o.log->size_bytes(), full);

  ASSERT_OK(o.log->Stage(MakeBatch(3, 1, 1)));
  EXPECT_EQ(o.log->TruncateTo(first).code(), Status::Code::kFailedPrecondition);
  ASSERT_OK(o.log->DiscardStaged());

  ASSERT_OK(o.log->TruncateTo(first));
  EXPECT_EQ(o.log->size_bytes(), first);
  EXPECT_EQ(SizeOf(path), first);
  EXPECT_EQ(o.log->record_count(), 2u);
  EXPECT_EQ(o.log->CommittedSequence(1), 1u);
  EXPECT_EQ(o.log->CommittedSequence(2), 0u);
  ASSERT_OK(o.log->AppendBatch(MakeBatch(2, 1, 2))) << "actor 2's batch 1 is gone";
  EXPECT_EQ(o.log->record_count(), 4u);

  ASSERT_OK(o.log->TruncateTo(empty));
  EXPECT_EQ(o.log->record_count(), 0u);
  EXPECT_TRUE(o.log->cursors().empty());
  o.log.reset();
  Opened again = OpenLog(path);
  EXPECT_TRUE(again.records.empty());
}

TEST(DatasetLog, RefusesAFileOfOtherContentWithoutTouchingIt) {
  TempDir dir;
  const std::string path = dir.File("stream.rec");
  {
    RecordFileOptions options;
    options.content = kTransitionStreamContent;
    auto w = RecordWriter::Create(path, options);
    ASSERT_OK(w);
    ASSERT_OK((*w)->AddMessage(MakeBatch(1, 1, 2)));
    ASSERT_OK((*w)->Close());
  }
  const std::string before = ReadAll(path);
  auto log = DatasetLog::Open(path, {}, nullptr);
  EXPECT_EQ(log.status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(ReadAll(path), before);
}

TEST(DatasetLog, DamageInsideTheFileLosesOnlyTheRecordItHitAndKeepsTheOriginal) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  uint64_t first_commit = 0;
  std::vector<proto::TransitionBatch> batches;
  {
    Opened o = OpenLog(path);
    for (uint64_t seq = 1; seq <= 20; ++seq) {
      batches.push_back(MakeBatch(1, seq, 3));
      ASSERT_OK(o.log->AppendBatch(batches.back()));
      if (seq == 1) first_commit = o.log->size_bytes();
    }
  }
  std::string bytes = ReadAll(path);
  bytes[first_commit + 40] ^= 0x01;  // inside the second batch's first record
  WriteAll(path, bytes);

  // Reading changes nothing and says what recovery would do.
  DatasetLogRecovery report;
  std::vector<proto::DatasetRecord> read;
  ASSERT_OK(ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& r) {
        read.push_back(r);
        return Status::Ok();
      },
      &report));
  EXPECT_EQ(ReadAll(path), bytes);
  EXPECT_EQ(report.records, 59u);
  EXPECT_EQ(report.lost_records, 1u);
  ASSERT_EQ(report.lost.size(), 1u);
  EXPECT_EQ(report.lost[0].offset, first_commit);
  EXPECT_EQ(report.lost[0].first_index, 3u);
  EXPECT_NE(report.lost[0].reason.find("checksum_mismatch"), std::string::npos)
      << report.lost[0].reason;
  EXPECT_EQ(report.renumbered_from, 3u);
  EXPECT_TRUE(report.damaged());
  EXPECT_EQ(report.dropped_bytes, 0u);

  Opened o = OpenLog(path);
  ASSERT_TRUE(o.log);
  const DatasetLogRecovery& rec = o.log->recovery();
  EXPECT_TRUE(rec.rewritten);
  EXPECT_EQ(ReadAll(rec.kept_original), bytes) << "the damaged file is kept whole";
  EXPECT_NE(rec.kept_original.find("dataset.log.damaged-"), std::string::npos) << rec.kept_original;
  // Every record but the damaged one, in order, numbered 0, 1, 2, ... again.
  auto expected = Keys(batches);
  expected.erase(expected.begin() + 3);
  EXPECT_EQ(Keys(o.records), expected);
  for (size_t i = 0; i < o.records.size(); ++i) EXPECT_EQ(o.records[i].index(), i);
  EXPECT_EQ(o.log->CommittedSequence(1), 20u);
  ASSERT_OK(o.log->AppendBatch(MakeBatch(1, 21, 3)));
  o.log.reset();
  // The rewritten log is intact.
  Opened again = OpenLog(path);
  EXPECT_FALSE(again.log->recovery().damaged());
  EXPECT_FALSE(again.log->recovery().rewritten);
  EXPECT_EQ(again.records.size(), 62u);
}

TEST(DatasetLog, ASecondWriterIsLockedOut) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  Opened first = OpenLog(path);
  ASSERT_TRUE(first.log);
  auto second = DatasetLog::Open(path, {}, nullptr);
  EXPECT_EQ(second.status().code(), Status::Code::kFailedPrecondition);
  first.log.reset();
  EXPECT_OK(DatasetLog::Open(path, {}, nullptr));
}

TEST(DatasetLog, CallbackErrorAbortsOpenAndMissingFileCanBeRequired) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  {
    Opened o = OpenLog(path);
    ASSERT_OK(o.log->AppendBatch(MakeBatch(1, 1, 2)));
  }
  auto log = DatasetLog::Open(path, {}, [](const proto::DatasetRecord&) {
    return Status::InvalidArgument("the learner refuses this record");
  });
  EXPECT_EQ(log.status().message(), "the learner refuses this record");

  DatasetLogOptions must_exist;
  must_exist.create_if_missing = false;
  EXPECT_EQ(DatasetLog::Open(dir.File("absent.log"), must_exist, nullptr).status().code(),
            Status::Code::kNotFound);
}

// A frame that passes its checksums but breaks the log's rules: never a refusal to start.
TEST(DatasetLog, ARecordThatBreaksTheRulesIsDamageNotARefusal) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  RecordFileOptions options;
  options.content = kDatasetLogContent;
  auto record = [](uint64_t index) {
    proto::DatasetRecord r;
    r.set_schema_version(proto::kSchemaVersion);
    *r.mutable_transition() = test::MakeTransition(1, static_cast<uint32_t>(index));
    r.set_batch_sequence(1);
    r.set_index(index);
    return r;
  };
  auto marker = [](uint64_t index) {
    proto::DatasetRecord r;
    r.set_schema_version(proto::kSchemaVersion);
    r.set_index(index);
    return r;
  };
  {
    auto w = RecordWriter::Create(path, options);
    ASSERT_OK(w);
    ASSERT_OK((*w)->AddMessage(record(5)));  // should be 0
    ASSERT_OK((*w)->Close());
  }
  DatasetLogRecovery report;
  ASSERT_OK(ReadDatasetLog(path, nullptr, &report));
  EXPECT_EQ(report.records, 0u);
  EXPECT_TRUE(report.tail_is_damage) << "no crash writes such a frame: not a torn commit";
  EXPECT_NE(report.stop_reason.find("has index 5, expected 0"), std::string::npos)
      << report.stop_reason;
  const std::string before = ReadAll(path);
  Opened o = OpenLog(path);
  ASSERT_TRUE(o.log);
  EXPECT_EQ(ReadAll(o.log->recovery().kept_original), before);

  // Inside the log: the bad frame is a lost range of no records, the rest is kept.
  {
    auto w = RecordWriter::Create(path, options);
    ASSERT_OK(w);
    ASSERT_OK((*w)->AddMessage(record(0)));
    ASSERT_OK((*w)->AddMessage(marker(1)));
    ASSERT_OK((*w)->AddMessage(record(7)));
    ASSERT_OK((*w)->AddMessage(record(1)));
    ASSERT_OK((*w)->AddMessage(marker(2)));
    ASSERT_OK((*w)->Close());
  }
  o.log.reset();
  ASSERT_OK(ReadDatasetLog(path, nullptr, &report));
  EXPECT_EQ(report.records, 2u);
  ASSERT_EQ(report.lost.size(), 1u);
  EXPECT_EQ(report.lost[0].records, 0u);
  EXPECT_NE(report.lost[0].reason.find("has index 7, expected 1"), std::string::npos)
      << report.lost[0].reason;
}

}  // namespace
}  // namespace mimic::storage
