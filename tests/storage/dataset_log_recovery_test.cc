// The dataset log's recovery by fault injection, in the manner of LevelDB's log tests: a small log
// of four commits is damaged at every bit and cut at every offset, and each time the records that
// come back, the loss reported and what the file holds afterwards are checked against what the
// rules (dataset_log.h) say, computed from the log's layout.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <vector>

#include "common/core/rng.h"
#include "common/storage/coding.h"
#include "common/storage/dataset_log.h"
#include "common/storage/fault_file_system.h"
#include "proto/codec.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::storage {
namespace {

using test::ReadAll;
using test::SizeOf;
using test::TempDir;
using test::WriteAll;

constexpr int kFeatures = 8;  // small records, so every bit of the log can be flipped quickly

// A record's identity across renumbering.
using Key = std::tuple<uint64_t, uint64_t, uint32_t>;  // actor, batch sequence, step

Key KeyOf(const proto::DatasetRecord& r) {
  return {r.transition().actor_id(), r.batch_sequence(), r.transition().step()};
}

// One frame of the log as written.
struct Frame {
  uint64_t start = 0, end = 0;
  bool marker = false;
  Key key;  // records only
};

// The log as written: its bytes and frames, in order.
struct Layout {
  std::string bytes;
  std::vector<Frame> frames;
  std::vector<Key> records() const {
    std::vector<Key> keys;
    for (const Frame& f : frames) {
      if (!f.marker) keys.push_back(f.key);
    }
    return keys;
  }
};

DatasetLogOptions Fast() {
  DatasetLogOptions o;
  o.fsync = false;  // thousands of reopens
  return o;
}

// Four commits, the second a group commit of two actors' batches: 10 records, 4 markers.
Layout WriteLog(const std::string& path) {
  {
    auto log = DatasetLog::Open(path, Fast(), nullptr);
    EXPECT_OK(log);
    EXPECT_OK((*log)->AppendBatch(test::MakeBatch(1, 1, 2, kFeatures)));
    EXPECT_OK((*log)->Stage(test::MakeBatch(2, 1, 3, kFeatures)));
    EXPECT_OK((*log)->Stage(test::MakeBatch(1, 2, 1, kFeatures)));
    EXPECT_OK((*log)->Commit());
    EXPECT_OK((*log)->AppendBatch(test::MakeBatch(2, 2, 2, kFeatures)));
    EXPECT_OK((*log)->AppendBatch(test::MakeBatch(1, 3, 2, kFeatures)));
  }
  Layout l;
  l.bytes = ReadAll(path);
  auto reader = RecordReader::Open(path, {});
  EXPECT_OK(reader);
  std::string_view payload;
  while (true) {
    auto got = (*reader)->Next(&payload);
    EXPECT_OK(got);
    if (!got.ok() || !*got) break;
    auto record = proto::Decode<proto::DatasetRecord>(payload);
    EXPECT_OK(record);
    Frame f;
    f.start = (*reader)->frame_offset();
    f.end = (*reader)->valid_bytes();
    f.marker = !record->has_transition();
    if (!f.marker) f.key = KeyOf(*record);
    l.frames.push_back(f);
  }
  EXPECT_EQ(l.frames.size(), 14u);
  EXPECT_EQ(l.frames.back().end, l.bytes.size());
  return l;
}

size_t FrameAt(const Layout& l, uint64_t byte) {
  size_t k = 0;
  while (l.frames[k].end <= byte) ++k;
  return k;
}

// What recovery must report when frames [p, q] are damaged (the rules of dataset_log.h).
struct Expected {
  std::vector<Key> kept;
  std::vector<DatasetLogLoss> lost;  // offset, bytes, records, first_index
  uint64_t valid_bytes = 0;
  uint64_t dropped_bytes = 0;
  uint64_t dropped_records = 0;
  uint64_t renumbered_from = 0;
};

Expected Expect(const Layout& l, size_t p, size_t q, uint64_t file_size) {
  Expected e;
  // The last intact commit marker.
  size_t last_marker = SIZE_MAX;
  for (size_t k = 0; k < l.frames.size(); ++k) {
    if (l.frames[k].marker && (k < p || k > q)) last_marker = k;
  }
  e.valid_bytes = last_marker == SIZE_MAX ? kRecordFileHeaderBytes : l.frames[last_marker].end;
  uint64_t index = 0;  // original index of the next record
  for (size_t k = 0; k < l.frames.size(); ++k) {
    const Frame& f = l.frames[k];
    const bool damaged = k >= p && k <= q;
    const bool committed = last_marker != SIZE_MAX && k < last_marker;
    if (!f.marker) {
      if (!damaged && committed) e.kept.push_back(f.key);
      if (!damaged && !committed) ++e.dropped_records;
    }
    if (k == p && last_marker != SIZE_MAX && p < last_marker) {
      DatasetLogLoss loss;
      loss.offset = l.frames[p].start;
      loss.bytes = l.frames[q + 1].start - loss.offset;
      loss.first_index = index;
      for (size_t j = p; j <= q; ++j) loss.records += l.frames[j].marker ? 0 : 1;
      e.lost.push_back(loss);
    }
    if (!f.marker) ++index;
  }
  e.dropped_bytes = file_size - e.valid_bytes;
  e.renumbered_from = e.kept.size();
  if (!e.lost.empty() && e.lost[0].records > 0) e.renumbered_from = e.lost[0].first_index;
  return e;
}

struct Read {
  std::vector<Key> keys;
  std::vector<uint64_t> indices;
  DatasetLogRecovery recovery;
};

Read ReadBack(const std::string& path) {
  Read r;
  Status st = ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& rec) {
        r.keys.push_back(KeyOf(rec));
        r.indices.push_back(rec.index());
        return Status::Ok();
      },
      &r.recovery, Fast());
  EXPECT_OK(st);
  return r;
}

void ExpectRecovery(const DatasetLogRecovery& got, const Expected& e, const std::string& what) {
  EXPECT_EQ(got.records, e.kept.size()) << what;
  EXPECT_EQ(got.valid_bytes, e.valid_bytes) << what;
  EXPECT_EQ(got.dropped_bytes, e.dropped_bytes) << what;
  EXPECT_EQ(got.dropped_records, e.dropped_records) << what;
  EXPECT_FALSE(got.tail_is_damage) << what;
  ASSERT_EQ(got.lost.size(), e.lost.size()) << what;
  uint64_t lost_bytes = 0, lost_records = 0;
  for (size_t i = 0; i < e.lost.size(); ++i) {
    EXPECT_EQ(got.lost[i].offset, e.lost[i].offset) << what;
    EXPECT_EQ(got.lost[i].bytes, e.lost[i].bytes) << what;
    EXPECT_EQ(got.lost[i].records, e.lost[i].records) << what;
    EXPECT_EQ(got.lost[i].first_index, e.lost[i].first_index) << what;
    lost_bytes += e.lost[i].bytes;
    lost_records += e.lost[i].records;
  }
  EXPECT_EQ(got.lost_bytes, lost_bytes) << what;
  EXPECT_EQ(got.lost_records, lost_records) << what;
  EXPECT_EQ(got.renumbered_from, e.renumbered_from) << what;
  EXPECT_EQ(got.damaged(), !e.lost.empty()) << what;
}

// Reads the damaged file, then opens it (recovery applied) and checks the files it leaves.
void CheckDamage(const std::string& path, const std::string& damaged, const Expected& e, bool open,
                 const std::string& what) {
  WriteAll(path, damaged);
  const Read read = ReadBack(path);
  EXPECT_EQ(read.keys, e.kept) << what;
  for (size_t i = 0; i < read.indices.size(); ++i) ASSERT_EQ(read.indices[i], i) << what;
  ExpectRecovery(read.recovery, e, what);
  EXPECT_EQ(ReadAll(path), damaged) << what << ": reading changed the file";
  if (!open) return;

  std::vector<Key> opened;
  auto log = DatasetLog::Open(path, Fast(), [&](const proto::DatasetRecord& rec) {
    opened.push_back(KeyOf(rec));
    return Status::Ok();
  });
  ASSERT_OK(log) << what;
  EXPECT_EQ(opened, e.kept) << what;
  const DatasetLogRecovery& rec = (*log)->recovery();
  if (!e.lost.empty()) {
    // Moved aside, whole, and the log rewritten.
    EXPECT_TRUE(rec.rewritten) << what;
    EXPECT_EQ(ReadAll(rec.kept_original), damaged) << what;
    std::filesystem::remove(rec.kept_original);
  } else {
    // A torn tail (or nothing) is cut in place, as after a crash.
    EXPECT_FALSE(rec.rewritten) << what;
    EXPECT_EQ(ReadAll(path), damaged.substr(0, e.valid_bytes)) << what;
  }
  log->reset();
  const Read after = ReadBack(path);
  EXPECT_EQ(after.keys, e.kept) << what;
  EXPECT_EQ(after.recovery.dropped_bytes, 0u) << what;
  EXPECT_FALSE(after.recovery.damaged()) << what;
}

TEST(DatasetLogFaults, EveryFlippedBitLosesExactlyTheRecordItHit) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  for (size_t byte = 0; byte < l.bytes.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = l.bytes;
      bad[byte] = static_cast<char>(bad[byte] ^ (1 << bit));
      const std::string what = "byte " + std::to_string(byte) + " bit " + std::to_string(bit);
      Expected e;
      if (byte < kRecordFileHeaderBytes) {
        // The file header: taken for the dataset log's, nothing lost but its bytes.
        e.kept = l.records();
        e.lost.push_back({0, kRecordFileHeaderBytes, 0, 0, ""});
        e.valid_bytes = l.bytes.size();
        e.renumbered_from = e.kept.size();
      } else {
        const size_t k = FrameAt(l, byte);
        e = Expect(l, k, k, l.bytes.size());
      }
      // Recovery applied for one bit of each byte; the other seven are read only.
      CheckDamage(path, bad, e, /*open=*/bit == static_cast<int>(byte % 8), what);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(DatasetLogFaults, TruncationAtEveryOffsetKeepsEveryCommittedRecord) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  for (uint64_t cut = 0; cut <= l.bytes.size(); ++cut) {
    const std::string what = "cut at " + std::to_string(cut);
    const std::string bytes = l.bytes.substr(0, cut);
    WriteAll(path, bytes);
    if (cut < kRecordFileHeaderBytes) {
      EXPECT_EQ(DatasetLog::Open(path, Fast(), nullptr).status().code(), Status::Code::kCorruption)
          << what;
      EXPECT_EQ(ReadAll(path), bytes) << what;
      continue;
    }
    Expected e;
    size_t last_marker = SIZE_MAX;  // the last whole commit marker
    for (size_t k = 0; k < l.frames.size() && l.frames[k].end <= cut; ++k) {
      if (l.frames[k].marker) last_marker = k;
    }
    e.valid_bytes = last_marker == SIZE_MAX ? kRecordFileHeaderBytes : l.frames[last_marker].end;
    for (size_t k = 0; k < l.frames.size() && l.frames[k].end <= cut; ++k) {
      if (l.frames[k].marker) continue;
      if (last_marker != SIZE_MAX && k < last_marker) {
        e.kept.push_back(l.frames[k].key);
      } else {
        ++e.dropped_records;
      }
    }
    e.dropped_bytes = cut - e.valid_bytes;
    e.renumbered_from = e.kept.size();
    CheckDamage(path, bytes, e, /*open=*/true, what);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(DatasetLogFaults, ARunOfBadBytesLosesTheRecordsItTouches) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  Rng rng(1216);
  for (int trial = 0; trial < 300; ++trial) {
    const uint64_t a =
        kRecordFileHeaderBytes + rng.UniformInt(l.bytes.size() - kRecordFileHeaderBytes);
    const uint64_t b = a + 1 + rng.UniformInt(std::min<uint64_t>(300, l.bytes.size() - a));
    std::string bad = l.bytes;
    const bool zeros = trial % 2 == 0;  // a zeroed stretch, or garbage
    for (uint64_t i = a; i < b; ++i) bad[i] = zeros ? '\0' : static_cast<char>(rng.NextU64());
    if (bad == l.bytes) continue;
    uint64_t first = a, last = b - 1;
    while (bad[first] == l.bytes[first]) ++first;
    while (bad[last] == l.bytes[last]) --last;
    const Expected e = Expect(l, FrameAt(l, first), FrameAt(l, last), l.bytes.size());
    CheckDamage(path, bad, e, /*open=*/trial % 4 < 2,
                "bytes " + std::to_string(a) + " to " + std::to_string(b));
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// The frame bytes of a valid version 2 frame holding record.
std::string FrameOf(const proto::DatasetRecord& record) {
  std::string frame;
  AppendFrame(record.SerializeAsString(), &frame);
  return frame;
}

TEST(DatasetLogFaults, AFrameFoundInDamageThatIsNoRecordOfTheLogIsDamageToo) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  const Frame& victim = l.frames[1];  // the second record of the first commit
  ASSERT_FALSE(victim.marker);
  proto::DatasetRecord implausible;  // a marker claiming 999 records lost in a few bytes
  implausible.set_schema_version(proto::kSchemaVersion);
  implausible.set_index(999);
  proto::DatasetRecord earlier;  // a record the log has passed already
  earlier.set_schema_version(proto::kSchemaVersion);
  earlier.set_index(0);
  *earlier.mutable_transition() = test::MakeTransition(1, 5, 1);  // small, to fit
  earlier.set_batch_sequence(1);
  for (const proto::DatasetRecord& forged : {implausible, earlier}) {
    const std::string fake = FrameOf(forged);
    ASSERT_LT(fake.size() + 4, victim.end - victim.start);
    std::string bad = l.bytes;
    bad[victim.start] ^= 0x01;  // its marker, so the reader searches through it
    bad.replace(victim.start + 4, fake.size(), fake);
    const Expected e = Expect(l, 1, 1, bad.size());
    CheckDamage(path, bad, e, /*open=*/true, "forged index " + std::to_string(forged.index()));
  }
}

TEST(DatasetLogFaults, ADamagedTailLongerThanACommitIsDamage) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  // The last two commits zeroed: no frame after them, but far more than one torn commit.
  std::string bad = l.bytes;
  const uint64_t from = l.frames[7].end;  // after the second commit's marker
  ASSERT_TRUE(l.frames[7].marker);
  std::fill(bad.begin() + static_cast<std::ptrdiff_t>(from), bad.end(), '\0');
  WriteAll(path, bad);
  DatasetLogOptions o = Fast();
  o.max_commit_bytes = 200;
  o.max_torn_bytes = 300;
  ASSERT_GT(bad.size() - from, o.max_torn_bytes);
  auto log = DatasetLog::Scan(path, o, nullptr);
  ASSERT_OK(log);
  const DatasetLogRecovery& rec = (*log)->recovery();
  EXPECT_TRUE(rec.tail_is_damage);
  EXPECT_TRUE(rec.damaged());
  EXPECT_EQ(rec.valid_bytes, from);
  EXPECT_EQ(rec.records, 6u);
  EXPECT_NE(rec.DescribeDamage().find("longer than one commit can tear"), std::string::npos)
      << rec.DescribeDamage();
  EXPECT_EQ(ReadAll(path), bad) << "Scan writes nothing";
  ASSERT_OK((*log)->ApplyRecovery());
  EXPECT_EQ(ReadAll((*log)->recovery().kept_original), bad);
  EXPECT_EQ(SizeOf(path), from) << "the new log holds the kept records, framed as before";
}

TEST(DatasetLogFaults, ScanWritesNothingAndTheLogTakesAppendsOnlyAfterApplyRecovery) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  std::string bad = l.bytes + "torn";
  bad[l.frames[4].start + 20] ^= 0x02;
  WriteAll(path, bad);
  auto log = DatasetLog::Scan(path, Fast(), nullptr);
  ASSERT_OK(log);
  EXPECT_EQ(DatasetLog::Scan(path, Fast(), nullptr).status().code(),
            Status::Code::kFailedPrecondition)
      << "a scanned log is locked";
  EXPECT_EQ((*log)->AppendBatch(test::MakeBatch(1, 4, 1, kFeatures)).code(),
            Status::Code::kFailedPrecondition);
  EXPECT_EQ(ReadAll(path), bad);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1)
      << "no file beside it either";
  ASSERT_OK((*log)->ApplyRecovery());
  EXPECT_EQ((*log)->ApplyRecovery().code(), Status::Code::kFailedPrecondition);
  ASSERT_OK((*log)->AppendBatch(test::MakeBatch(1, 4, 1, kFeatures)));
  EXPECT_EQ((*log)->record_count(), 10u);
  EXPECT_EQ(DatasetLog::Scan(path, Fast(), nullptr).status().code(),
            Status::Code::kFailedPrecondition)
      << "the rewritten log is locked too";
}

TEST(DatasetLogFaults, KeepOriginalMovesATornTailAsideInsteadOfCuttingIt) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  const std::string torn = l.bytes.substr(0, l.bytes.size() - 3);
  WriteAll(path, torn);
  auto log = DatasetLog::Scan(path, Fast(), nullptr);
  ASSERT_OK(log);
  EXPECT_FALSE((*log)->recovery().damaged());
  EXPECT_EQ((*log)->recovery().dropped_records, 2u);
  ASSERT_OK((*log)->ApplyRecovery(/*keep_original=*/true));
  EXPECT_EQ(ReadAll((*log)->recovery().kept_original), torn);
  EXPECT_NE((*log)->recovery().kept_original.find(".damaged-"), std::string::npos);
  EXPECT_EQ((*log)->record_count(), 8u);
}

TEST(DatasetLogFaults, AFailedRewriteLeavesTheOriginalInPlace) {
  TempDir dir;
  FaultInjectionFileSystem fs;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  std::string bad = l.bytes;
  ASSERT_FALSE(l.frames[1].marker);
  bad[l.frames[1].start + 30] ^= 0x40;
  WriteAll(path, bad);
  for (int fault = 0; fault < 3; ++fault) {
    fs.Reset();
    if (fault == 0) fs.set_fail_rename(true);
    if (fault == 1) fs.FailNthAppend(2, 10);  // the rewrite's records
    if (fault == 2) fs.FailNthSync(2);        // its sync (the first is the new header's)
    DatasetLogOptions o;
    o.fsync = true;  // so the sync fault has a sync to hit
    auto log = DatasetLog::Scan(path, o, nullptr, &fs);
    ASSERT_OK(log);
    EXPECT_FALSE((*log)->ApplyRecovery().ok()) << "fault " << fault;
    EXPECT_EQ((*log)->AppendBatch(test::MakeBatch(1, 4, 1, kFeatures)).code(),
              Status::Code::kFailedPrecondition);
    log->reset();
    EXPECT_EQ(ReadAll(path), bad) << "fault " << fault;
  }
  fs.Reset();
  fs.set_no_links(true);  // the original is copied where there are no hard links
  auto log = DatasetLog::Open(path, Fast(), nullptr, &fs);
  ASSERT_OK(log);
  EXPECT_EQ((*log)->record_count(), 9u);
  EXPECT_EQ(ReadAll((*log)->recovery().kept_original), bad);
}

// A dataset log as mimic wrote it before format version 2.
std::string Version1Log(const std::vector<proto::TransitionBatch>& commits) {
  std::vector<std::string> frames;
  uint64_t index = 0;
  for (const proto::TransitionBatch& b : commits) {
    for (const proto::Transition& t : b.transitions()) {
      proto::DatasetRecord r;
      r.set_schema_version(proto::kSchemaVersion);
      *r.mutable_transition() = t;
      r.set_batch_sequence(b.sequence());
      r.set_index(index++);
      frames.push_back(r.SerializeAsString());
    }
    proto::DatasetRecord marker;
    marker.set_schema_version(proto::kSchemaVersion);
    marker.set_index(index);
    frames.push_back(marker.SerializeAsString());
  }
  return test::EncodeVersion1RecordFile(kDatasetLogContent, frames);
}

TEST(DatasetLogFaults, AVersion1LogIsConvertedOnceAndTheOriginalKept) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const std::vector<proto::TransitionBatch> commits = {test::MakeBatch(1, 1, 3, kFeatures),
                                                       test::MakeBatch(2, 1, 2, kFeatures)};
  const std::string old = Version1Log(commits) + "torn";
  WriteAll(path, old);
  {
    std::vector<Key> keys;
    auto log = DatasetLog::Open(path, Fast(), [&](const proto::DatasetRecord& r) {
      keys.push_back(KeyOf(r));
      return Status::Ok();
    });
    ASSERT_OK(log);
    const DatasetLogRecovery& rec = (*log)->recovery();
    EXPECT_EQ(rec.format_version, 1u);
    EXPECT_FALSE(rec.damaged());
    EXPECT_EQ(rec.dropped_bytes, 4u);
    EXPECT_EQ(keys.size(), 5u);
    EXPECT_NE(rec.kept_original.find("dataset.log.v1-"), std::string::npos) << rec.kept_original;
    EXPECT_EQ(ReadAll(rec.kept_original), old);
    EXPECT_EQ((*log)->CommittedSequence(2), 1u);
    ASSERT_OK((*log)->AppendBatch(test::MakeBatch(1, 2, 1, kFeatures)));
  }
  auto reader = RecordReader::Open(path, {});
  ASSERT_OK(reader);
  EXPECT_EQ((*reader)->version(), kRecordFileVersion);
  const Read after = ReadBack(path);
  EXPECT_EQ(after.keys.size(), 6u);
  EXPECT_EQ(after.recovery.format_version, kRecordFileVersion);
  EXPECT_FALSE(after.recovery.damaged());
}

TEST(DatasetLogFaults, AVersion1LogStopsAtDamageAndKeepsEverythingAside) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  std::vector<proto::TransitionBatch> commits;
  for (uint64_t s = 1; s <= 6; ++s) commits.push_back(test::MakeBatch(1, s, 2, kFeatures));
  std::string old = Version1Log(commits);
  old[old.size() / 2] ^= 0x08;  // version 1 cannot find its frames again after this
  WriteAll(path, old);
  DatasetLogOptions o = Fast();
  o.max_commit_bytes = 100;
  o.max_torn_bytes = 200;  // the half after the damage is more than a torn commit
  auto log = DatasetLog::Scan(path, o, nullptr);
  ASSERT_OK(log);
  const DatasetLogRecovery& rec = (*log)->recovery();
  EXPECT_TRUE(rec.tail_is_damage);
  EXPECT_LT(rec.records, 12u);
  EXPECT_GT(rec.records, 0u);
  ASSERT_OK((*log)->ApplyRecovery());
  EXPECT_EQ(ReadAll(rec.kept_original), old) << "every byte after the damage is still on disk";
  EXPECT_NE(rec.kept_original.find(".damaged-"), std::string::npos);
}

// A checkpoint says how many records were acknowledged: a tail that holds some of them is no
// torn commit. Cut at every offset with all 10 acknowledged, every whole record comes back
// (marker or not), the missing ones are counted exactly, and the original is kept when the cut
// left bytes or a record without its marker.
TEST(DatasetLogFaults, AcknowledgedRecordsInTheTailAreKeptAndTheMissingOnesCounted) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  DatasetLogOptions o = Fast();
  o.acknowledged_records = l.records().size();
  for (uint64_t cut = kRecordFileHeaderBytes; cut <= l.bytes.size(); ++cut) {
    const std::string what = "cut at " + std::to_string(cut);
    const std::string bytes = l.bytes.substr(0, cut);
    WriteAll(path, bytes);
    std::vector<Key> expected;  // every whole record frame
    uint64_t marker_end = kRecordFileHeaderBytes, record_end = kRecordFileHeaderBytes;
    size_t after_marker = 0;  // whole records after the last whole marker
    for (const Frame& f : l.frames) {
      if (f.end > cut) break;
      if (f.marker) {
        marker_end = f.end;
        after_marker = 0;
      } else {
        expected.push_back(f.key);
        record_end = f.end;
        ++after_marker;
      }
    }
    std::vector<Key> got;
    auto log = DatasetLog::Scan(path, o, [&](const proto::DatasetRecord& r) {
      got.push_back(KeyOf(r));
      return Status::Ok();
    });
    ASSERT_OK(log) << what;
    const DatasetLogRecovery& rec = (*log)->recovery();
    EXPECT_EQ(got, expected) << what;
    EXPECT_EQ(rec.records, expected.size()) << what;
    EXPECT_EQ(rec.kept_as_acknowledged, after_marker) << what;
    EXPECT_EQ(rec.acknowledged_missing, l.records().size() - expected.size()) << what;
    const bool whole = cut == l.bytes.size();
    EXPECT_EQ(rec.tail_is_damage, !whole) << what;
    EXPECT_EQ(rec.valid_bytes, after_marker > 0 ? record_end : marker_end) << what;
    EXPECT_EQ(ReadAll(path), bytes) << what << ": Scan wrote";
    ASSERT_OK((*log)->ApplyRecovery()) << what;
    const bool moved = after_marker > 0 || cut > marker_end;
    EXPECT_EQ(rec.rewritten, moved) << what;
    if (moved) {
      EXPECT_EQ(ReadAll(rec.kept_original), bytes) << what;
      std::filesystem::remove(rec.kept_original);
    } else {
      EXPECT_EQ(ReadAll(path), bytes) << what << ": nothing to move, nothing changed";
    }
    log->reset();
    const Read after = ReadBack(path);  // without the count: the markers are whole again
    EXPECT_EQ(after.keys, expected) << what;
    EXPECT_FALSE(after.recovery.damaged()) << what;
    EXPECT_EQ(after.recovery.dropped_bytes, 0u) << what;
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// A flipped bit in a commit marker the checkpoint covers costs no record: the count stands in
// for the marker.
TEST(DatasetLogFaults, ADamagedMarkerOfAnAcknowledgedCommitCostsNothing) {
  TempDir dir;
  const std::string path = dir.File("dataset.log");
  const Layout l = WriteLog(path);
  const Frame& last = l.frames.back();
  ASSERT_TRUE(last.marker);
  std::string bad = l.bytes;
  bad[last.start + 5] ^= 0x10;
  WriteAll(path, bad);
  DatasetLogOptions o = Fast();
  DatasetLogRecovery without;  // no count: the last commit is a torn one
  ASSERT_OK(ReadDatasetLog(path, nullptr, &without, o));
  EXPECT_EQ(without.records, 8u);
  EXPECT_FALSE(without.damaged());
  o.acknowledged_records = 10;
  auto log = DatasetLog::Open(path, o, nullptr);
  ASSERT_OK(log);
  const DatasetLogRecovery& rec = (*log)->recovery();
  EXPECT_EQ(rec.records, 10u);
  EXPECT_EQ(rec.kept_as_acknowledged, 2u);
  EXPECT_EQ(rec.acknowledged_missing, 0u);
  EXPECT_TRUE(rec.tail_is_damage);
  EXPECT_EQ(ReadAll(rec.kept_original), bad);
  log->reset();
  EXPECT_EQ(ReadBack(path).keys, l.records());
}

}  // namespace
}  // namespace mimic::storage
