// A recorded stream replayed into the real learner: mimic-actor --record plays a few trials in the
// embedded simulator against a live mimic-learner; then mimic-replay delivers the recording to a
// fresh mimic-learner on an empty folder. The two dataset logs must hold the same transitions in
// the same order (features, action, params, actor id, trial id, step, batch sequence). All three
// daemons run as child processes, the binaries of this build.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "actor/recorded_stream.h"
#include "common/transport/zmq_socket.h"
#include "proto/mimic.pb.h"
#include "tests/actor/child_process.h"
#include "tests/actor/learner_process.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::actor {
namespace {

using mimic::testing::Spawn;
using mimic::testing::WaitFor;

constexpr std::chrono::seconds kLimit = mimic::testing::kDaemonLimit;
constexpr int kTrials = 6;
constexpr uint64_t kActorId = 4;

// mimic-learner on folder dir (tests/actor/learner_process.h).
class Learner : public mimic::testing::LearnerProcess {
 public:
  explicit Learner(const std::string& dir) : LearnerProcess(MIMIC_LEARNER_BIN, dir) {}
};

std::vector<proto::DatasetRecord> ReadLog(const std::string& path) {
  return mimic::testing::ReadDatasetRecords(path);
}

// The transitions of a recorded stream, in order, each with its batch's sequence.
std::vector<proto::DatasetRecord> ReadRecording(const std::string& path) {
  std::vector<proto::DatasetRecord> records;
  auto reader = StreamReader::Open(path);
  EXPECT_OK(reader) << path << ": " << reader.status().ToString();
  if (!reader.ok()) return records;
  proto::TransitionBatch batch;
  for (;;) {
    auto more = (*reader)->Next(&batch);
    EXPECT_OK(more);
    if (!more.ok() || !*more) break;
    for (const proto::Transition& t : batch.transitions()) {
      proto::DatasetRecord& r = records.emplace_back();
      *r.mutable_transition() = t;
      r.set_batch_sequence(batch.sequence());
      r.set_index(records.size() - 1);
    }
  }
  EXPECT_EQ((*reader)->skipped(), 0u);
  EXPECT_EQ((*reader)->stop_reason(), "");
  return records;
}

// Record by record: the same transition (every field the learner trains on and the ids that
// place it) from the same batch at the same position.
void ExpectSameRecords(const std::vector<proto::DatasetRecord>& want,
                       const std::vector<proto::DatasetRecord>& got, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < want.size(); ++i) {
    const proto::Transition& w = want[i].transition();
    const proto::Transition& g = got[i].transition();
    SCOPED_TRACE(what + ", record " + std::to_string(i));
    ASSERT_EQ(g.features_size(), w.features_size());
    for (int f = 0; f < w.features_size(); ++f) ASSERT_EQ(g.features(f), w.features(f)) << f;
    EXPECT_EQ(g.action(), w.action());
    ASSERT_EQ(g.params_size(), w.params_size());
    for (int p = 0; p < w.params_size(); ++p) EXPECT_EQ(g.params(p), w.params(p)) << p;
    EXPECT_EQ(g.actor_id(), w.actor_id());
    EXPECT_EQ(g.trial_id(), w.trial_id());
    EXPECT_EQ(g.step(), w.step());
    EXPECT_EQ(g.profile(), w.profile());
    EXPECT_EQ(g.teacher(), w.teacher());
    EXPECT_EQ(g.task(), w.task());
    EXPECT_EQ(got[i].batch_sequence(), want[i].batch_sequence());
    EXPECT_EQ(got[i].index(), i);
    // Nothing else differs either.
    EXPECT_TRUE(g.SerializeAsString() == w.SerializeAsString()) << "other fields differ";
    if (::testing::Test::HasFailure()) return;  // the first record that differs says enough
  }
}

// A whole run of the actor: trials 0 .. kTrials-1 of kActorId, each from step 0 without a gap,
// trial after trial.
void ExpectWholeTrials(const std::vector<proto::DatasetRecord>& records) {
  ASSERT_FALSE(records.empty());
  std::map<uint64_t, uint32_t> steps;  // trial id -> transitions seen
  uint64_t trial = 0;
  for (const proto::DatasetRecord& r : records) {
    const proto::Transition& t = r.transition();
    ASSERT_EQ(t.actor_id(), kActorId);
    ASSERT_GE(t.trial_id(), trial) << "trials out of order";
    trial = t.trial_id();
    ASSERT_EQ(t.step(), steps[trial]++) << "trial " << trial;
    ASSERT_EQ(t.features_size(), 58);
    ASSERT_EQ(t.params_size(), 6);
  }
  EXPECT_EQ(steps.size(), static_cast<size_t>(kTrials));
  EXPECT_EQ(steps.begin()->first, 0u);
  EXPECT_EQ(steps.rbegin()->first, kTrials - 1u);
}

std::vector<std::string> ActorArgs(const std::string& learner, const std::string& record) {
  return {"--learner", learner, "--record", record, "--actor-id", std::to_string(kActorId),
          "--seed", "11", "--trials", std::to_string(kTrials), "--batch-size", "48",
          "--log-level", "warn"};
}

int Replay(const std::string& file, const std::string& learner) {
  return WaitFor(
      Spawn(MIMIC_REPLAY_BIN, {"--file", file, "--learner", learner, "--log-level", "warn"}),
      kLimit);
}

TEST(ReplayIntoLearner, LiveRecordingReplayedIntoAFreshLearnerGivesTheSameDataset) {
  test::TempDir scratch;
  const std::string recording = scratch.File("stream.tbat");
  const std::string live_dir = scratch.File("live"), replay_dir = scratch.File("replayed");
  std::filesystem::create_directories(live_dir);
  std::filesystem::create_directories(replay_dir);

  {
    Learner live(live_dir);
    ASSERT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, ActorArgs(live.ingest(), recording)), kLimit), 0);
    ASSERT_EQ(live.Stop(), 0);
  }
  const std::vector<proto::DatasetRecord> want = ReadLog(live_dir + "/dataset.log");
  ExpectWholeTrials(want);
  // The recording is what the live learner stored.
  ExpectSameRecords(want, ReadRecording(recording), "recording vs live dataset");

  ASSERT_FALSE(std::filesystem::exists(replay_dir + "/dataset.log"));
  {
    Learner fresh(replay_dir);
    ASSERT_EQ(Replay(recording, fresh.ingest()), 0);
    ASSERT_EQ(fresh.Stop(), 0);
  }
  ExpectSameRecords(want, ReadLog(replay_dir + "/dataset.log"), "replayed vs live dataset");
}

// Record-only (no learner), then the recording replayed twice: the learner stores it whole once;
// the second replay is already stored and adds nothing.
TEST(ReplayIntoLearner, RecordOnlyStreamReplayedTwiceIsStoredOnce) {
  test::TempDir scratch;
  const std::string recording = scratch.File("stream.tbat");
  const std::string dir = scratch.File("learner");
  std::filesystem::create_directories(dir);
  ASSERT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, ActorArgs("", recording)), kLimit), 0);
  const std::vector<proto::DatasetRecord> recorded = ReadRecording(recording);
  ExpectWholeTrials(recorded);
  {
    Learner learner(dir);
    ASSERT_EQ(Replay(recording, learner.ingest()), 0);
    ASSERT_EQ(Replay(recording, learner.ingest()), 0);
    ASSERT_EQ(learner.Stop(), 0);
  }
  ExpectSameRecords(recorded, ReadLog(dir + "/dataset.log"), "replayed dataset vs recording");
}

}  // namespace
}  // namespace mimic::actor
