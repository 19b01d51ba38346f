// The learner's ingest over real sockets (an in-process Learner on TCP loopback): each kind of bad
// input is refused with a reason, counted, and leaves the dataset log valid and without it;
// duplicates are acknowledged and stored once; the Hello ack carries the cursors after a restart;
// strings from the network cannot forge log lines.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <thread>

#include "common/storage/fault_file_system.h"
#include "learner/learner.h"
#include "proto/codec.h"
#include "tests/learner/learner_test_util.h"
#include "tests/testing/log_capture.h"
#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

using test::KeyValues;
using test::LogCapture;
using test::TempDir;
using testing::FakeActor;
using testing::MakeBatch;
using testing::ReadLog;

class IngestTest : public ::testing::Test {
 protected:
  void Open(LearnerOptions options) {
    auto l = Learner::Open(options);
    ASSERT_OK(l);
    learner_ = std::move(*l);
    learner_->Start();
  }
  void Open() { Open(testing::FastOptions(dir_.path())); }
  void Close() {
    ASSERT_OK(learner_->Stop());
    learner_.reset();
  }
  // A connection to the learner that has said Hello as actor_id, accepted.
  FakeActor& Connect(uint64_t actor_id) {
    actors_.push_back(std::make_unique<FakeActor>(context_, learner_->ingest_endpoint()));
    EXPECT_TRUE(actors_.back()->SayHello(actor_id).accepted());
    return *actors_.back();
  }
  std::string LogPath() const { return dir_.path() + "/dataset.log"; }
  uint64_t Refused(const std::string& reason) const {
    auto r = learner_->refusals();
    return r.contains(reason) ? r.at(reason) : 0;
  }
  // Sends one bad batch between two good ones; checks the refusal and that the log holds exactly
  // the two good batches afterwards.
  void ExpectRefusedBetweenGoodBatches(const proto::TransitionBatch& bad,
                                       const std::string& reason) {
    Open();
    FakeActor& actor = Connect(1);
    EXPECT_TRUE(actor.Deliver(MakeBatch(1, 1, 10)).accepted());
    proto::Ack ack = actor.Deliver(bad);
    EXPECT_FALSE(ack.accepted());
    EXPECT_EQ(ack.actor_id(), bad.actor_id());
    EXPECT_EQ(ack.sequence(), bad.sequence());
    EXPECT_EQ(ack.error().rfind(reason + ":", 0), 0u) << ack.error();
    EXPECT_TRUE(actor.Deliver(MakeBatch(1, 3, 10, 100)).accepted());
    EXPECT_EQ(Refused(reason), 1u);
    EXPECT_EQ(learner_->counters().refused, 1u);
    EXPECT_EQ(learner_->committed().records, 20u);
    Close();
    auto records = ReadLog(LogPath());
    ASSERT_EQ(records.size(), 20u);
    for (const auto& r : records) EXPECT_NE(r.batch_sequence(), 2u);
  }

  TempDir dir_;
  transport::Context context_;
  std::unique_ptr<Learner> learner_;
  std::vector<std::unique_ptr<FakeActor>> actors_;  // Connect's, closed before context_
};

TEST_F(IngestTest, StoresAcknowledgedBatchesInOrder) {
  Open();
  FakeActor actor(context_, learner_->ingest_endpoint());
  proto::Ack hello = actor.SayHello(7);
  EXPECT_TRUE(hello.accepted());
  EXPECT_EQ(hello.sequence(), 0u);
  EXPECT_EQ(hello.next_trial_id(), 0u);
  for (uint64_t s = 1; s <= 5; ++s) {
    proto::Ack ack = actor.Deliver(MakeBatch(7, s, 20, s * 10));
    EXPECT_TRUE(ack.accepted());
    EXPECT_FALSE(ack.duplicate());
    EXPECT_EQ(ack.actor_id(), 7u);
    EXPECT_EQ(ack.sequence(), s);
    EXPECT_EQ(ack.dataset_size(), 20 * s);
  }
  Close();
  auto records = ReadLog(LogPath());
  ASSERT_EQ(records.size(), 100u);
  for (size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i].batch_sequence(), i / 20 + 1);
    EXPECT_EQ(records[i].transition().actor_id(), 7u);
  }
}

// --stop-after-tuples: the batch that reaches the limit is stored whole; every later one is
// refused as collection_done, stored nowhere, and every Ack (a late actor's Hello too) tells the
// limit and the dataset size, so actors know to stop.
TEST_F(IngestTest, ACollectionLimitStoresTheCrossingBatchWholeAndRefusesTheRest) {
  LearnerOptions options = testing::FastOptions(dir_.path());
  options.stop_after_tuples = 25;
  Open(options);
  FakeActor& first = Connect(1);
  proto::Ack ack = first.Deliver(MakeBatch(1, 1, 20));
  EXPECT_TRUE(ack.accepted());
  EXPECT_EQ(ack.collect_until(), 25u);
  EXPECT_TRUE(first.Deliver(MakeBatch(1, 2, 20, 100)).accepted());  // 20 -> 40: crosses 25
  ack = first.Deliver(MakeBatch(1, 3, 20, 200));
  EXPECT_FALSE(ack.accepted());
  EXPECT_EQ(ack.error().rfind("collection_done:", 0), 0u) << ack.error();
  EXPECT_EQ(ack.dataset_size(), 40u);
  EXPECT_EQ(ack.collect_until(), 25u);
  FakeActor& late = Connect(2);
  ack = late.Deliver(MakeBatch(2, 1, 5));
  EXPECT_FALSE(ack.accepted());
  EXPECT_EQ(Refused("collection_done"), 2u);
  EXPECT_TRUE(learner_->counters().collection_done);
  Close();
  auto records = ReadLog(LogPath());
  ASSERT_EQ(records.size(), 40u);
  for (const auto& r : records) EXPECT_EQ(r.transition().actor_id(), 1u);
}

// Without a limit the Acks say 0 and nothing is refused for it.
TEST_F(IngestTest, WithoutACollectionLimitAcksSayZero) {
  Open();
  FakeActor& actor = Connect(1);
  const proto::Ack ack = actor.Deliver(MakeBatch(1, 1, 20));
  EXPECT_TRUE(ack.accepted());
  EXPECT_EQ(ack.collect_until(), 0u);
  EXPECT_FALSE(learner_->counters().collection_done);
}

TEST_F(IngestTest, RefusesGarbageFrames) {
  Open();
  FakeActor& actor = Connect(1);
  actor.SendFrames({"\xff\xff\xff garbage, not a protobuf"});
  auto ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->accepted());
  EXPECT_EQ(ack->actor_id(), 1u);  // the connection's actor, from its Hello
  EXPECT_EQ(ack->error().rfind("malformed:", 0), 0u) << ack->error();
  // An envelope without a body is malformed too.
  actor.Send(proto::ActorToLearner());
  ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->accepted());
  EXPECT_EQ(Refused("malformed"), 2u);
  // The connection still works.
  EXPECT_TRUE(actor.Deliver(MakeBatch(1, 1, 5)).accepted());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 5u);
}

TEST_F(IngestTest, RefusesWrongFrameCounts) {
  Open();
  FakeActor& actor = Connect(1);
  const std::string batch = testing::BatchMessage(MakeBatch(1, 1, 5)).SerializeAsString();
  actor.SendFrames({batch, batch});
  auto ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->accepted());
  EXPECT_EQ(ack->error().rfind("frame_count:", 0), 0u) << ack->error();
  // More frames than the socket takes at all: dropped whole, counted, nobody to answer.
  actor.SendFrames(std::vector<std::string>(12, batch));
  EXPECT_FALSE(actor.NextAck(std::chrono::milliseconds(300)).has_value());
  EXPECT_EQ(Refused("frame_count"), 2u);
  EXPECT_TRUE(actor.Deliver(MakeBatch(1, 1, 5)).accepted());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 5u);
}

TEST_F(IngestTest, RefusesOversizedMessages) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.max_message_bytes = 64 << 10;
  Open(o);
  FakeActor& actor = Connect(1);
  const std::string big = testing::BatchMessage(MakeBatch(1, 1, 300)).SerializeAsString();
  ASSERT_GT(big.size(), 64u << 10);
  ASSERT_LT(big.size(), 128u << 10);
  actor.SendFrames({big});
  auto ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->accepted());
  EXPECT_EQ(ack->error().rfind("oversized:", 0), 0u) << ack->error();
  EXPECT_EQ(Refused("oversized"), 1u);
  EXPECT_TRUE(actor.Deliver(MakeBatch(1, 1, 100)).accepted());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 100u);
}

TEST_F(IngestTest, RefusesAWrongSchemaVersionNamingTheBatch) {
  auto bad = MakeBatch(1, 2, 5);
  bad.mutable_transitions(3)->set_schema_version(proto::kSchemaVersion + 1);
  ExpectRefusedBetweenGoodBatches(bad, "schema_version");
}

TEST_F(IngestTest, RefusesNaNFeatures) {
  auto bad = MakeBatch(1, 2, 5);
  bad.mutable_transitions(4)->set_features(10, std::numeric_limits<float>::quiet_NaN());
  ExpectRefusedBetweenGoodBatches(bad, "non_finite_feature");
}

TEST_F(IngestTest, RefusesFeaturesOutOfRange) {
  auto bad = MakeBatch(1, 2, 5);
  bad.mutable_transitions(0)->set_features(0, -3.0f);
  ExpectRefusedBetweenGoodBatches(bad, "feature_range");
}

TEST_F(IngestTest, RefusesAWrongFeatureCount) {
  ExpectRefusedBetweenGoodBatches(MakeBatch(1, 2, 5, 0, 66), "feature_count");
}

TEST_F(IngestTest, RefusesOutOfRangeActions) {
  auto bad = MakeBatch(1, 2, 5);
  bad.mutable_transitions(2)->set_action(static_cast<proto::ActionType>(9));
  ExpectRefusedBetweenGoodBatches(bad, "action_range");
}

TEST_F(IngestTest, RefusesOutOfRangeParams) {
  auto bad = MakeBatch(1, 2, 5);
  bad.mutable_transitions(2)->set_params(4, 250.0f);
  ExpectRefusedBetweenGoodBatches(bad, "param_range");
}

TEST_F(IngestTest, RefusesAForgedPlayedStepAndGoesOn) {
  auto bad = MakeBatch(1, 2, 5);
  proto::PlayedStep& p = *bad.mutable_transitions(1)->mutable_played();
  p.set_action(proto::ACTION_DASH);
  for (int k = 0; k < 6; ++k) p.add_params(0.0f);
  for (float w : {1.0f, 0.0f, 0.0f, 0.0f}) p.add_weights(w);
  p.set_reward(std::numeric_limits<float>::quiet_NaN());
  ExpectRefusedBetweenGoodBatches(bad, "reward");
}

TEST_F(IngestTest, RefusesBatchesOfUnknownActors) {
  Open();
  FakeActor stranger(context_, learner_->ingest_endpoint());
  proto::Ack ack = stranger.Deliver(MakeBatch(5, 1, 5));  // no Hello first
  EXPECT_FALSE(ack.accepted());
  EXPECT_EQ(ack.actor_id(), 5u);
  EXPECT_EQ(ack.sequence(), 1u);
  EXPECT_EQ(ack.error().rfind("unknown_actor:", 0), 0u) << ack.error();
  // Another connection's Hello does not vouch for this one; the refusal says the actor has a
  // session elsewhere (what an actor's replaced connection looks like after a reconnect).
  FakeActor& actor = Connect(5);
  ack = stranger.Deliver(MakeBatch(5, 1, 5));
  EXPECT_FALSE(ack.accepted());
  EXPECT_NE(ack.error().find("has one on another"), std::string::npos) << ack.error();
  // A batch claiming another actor id than the connection's Hello.
  ack = actor.Deliver(MakeBatch(6, 1, 5));
  EXPECT_FALSE(ack.accepted());
  EXPECT_EQ(ack.error().rfind("actor_mismatch:", 0), 0u) << ack.error();
  // A heartbeat before Hello is counted, never answered.
  proto::ActorToLearner heartbeat;
  heartbeat.mutable_heartbeat()->set_schema_version(proto::kSchemaVersion);
  heartbeat.mutable_heartbeat()->set_actor_id(5);
  stranger.Send(heartbeat);
  EXPECT_FALSE(stranger.NextAck(std::chrono::milliseconds(200)).has_value());
  EXPECT_EQ(Refused("unknown_actor"), 3u);
  EXPECT_EQ(Refused("actor_mismatch"), 1u);
  EXPECT_TRUE(actor.Deliver(MakeBatch(5, 1, 5)).accepted());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 5u);
}

TEST_F(IngestTest, RefusesAHelloWithAnotherFeatureSize) {
  Open();
  FakeActor actor(context_, learner_->ingest_endpoint());
  proto::Ack ack = actor.SayHello(1, 66);
  EXPECT_FALSE(ack.accepted());
  EXPECT_EQ(ack.error().rfind("feature_size:", 0), 0u) << ack.error();
  // A refused Hello opens no session.
  EXPECT_FALSE(actor.Deliver(MakeBatch(1, 1, 5)).accepted());
  EXPECT_EQ(Refused("unknown_actor"), 1u);
  Close();
}

TEST_F(IngestTest, DropsDuplicatesAndAcknowledgesThemAgain) {
  Open();
  FakeActor& actor = Connect(3);
  for (uint64_t s = 1; s <= 3; ++s) ASSERT_TRUE(actor.Deliver(MakeBatch(3, s, 10, s)).accepted());
  // Resent (the actor did not see the acks), and an old one again.
  for (uint64_t s : {2, 3, 1}) {
    proto::Ack ack = actor.Deliver(MakeBatch(3, s, 10, s));
    EXPECT_TRUE(ack.accepted());
    EXPECT_TRUE(ack.duplicate()) << s;
    EXPECT_EQ(ack.sequence(), s);
  }
  // Duplicates within one group commit: sent back to back before any ack.
  for (int i = 0; i < 3; ++i) actor.Send(testing::BatchMessage(MakeBatch(3, 4, 10, 4)));
  int duplicates = 0;
  for (int i = 0; i < 3; ++i) {
    auto ack = actor.NextAck();
    ASSERT_TRUE(ack.has_value());
    EXPECT_TRUE(ack->accepted());
    EXPECT_EQ(ack->sequence(), 4u);
    duplicates += ack->duplicate();
  }
  EXPECT_EQ(duplicates, 2);
  EXPECT_EQ(learner_->counters().duplicates, 5u);
  Close();
  auto records = ReadLog(LogPath());
  ASSERT_EQ(records.size(), 40u);
  std::multiset<uint64_t> sequences;
  for (const auto& r : records) sequences.insert(r.batch_sequence());
  for (uint64_t s = 1; s <= 4; ++s) EXPECT_EQ(sequences.count(s), 10u);
}

TEST_F(IngestTest, HelloAckCarriesTheCursorsAfterARestart) {
  Open();
  {
    FakeActor a(context_, learner_->ingest_endpoint());
    FakeActor b(context_, learner_->ingest_endpoint());
    ASSERT_TRUE(a.SayHello(1).accepted());
    ASSERT_TRUE(b.SayHello(2).accepted());
    // Actor 1: sequences 1..3, trials up to 12 (batch 3 holds trials 11 and 12).
    ASSERT_TRUE(a.Deliver(MakeBatch(1, 1, 50, 0)).accepted());
    ASSERT_TRUE(a.Deliver(MakeBatch(1, 2, 50, 5)).accepted());
    ASSERT_TRUE(a.Deliver(MakeBatch(1, 3, 100, 11)).accepted());
    // Actor 2: sequence 4 only (a gap is allowed: refused batches are never stored).
    ASSERT_TRUE(b.Deliver(MakeBatch(2, 4, 10, 40)).accepted());
  }
  Close();
  Open();  // a new learner on the same folder
  EXPECT_EQ(learner_->dataset_size(), 210u);
  FakeActor a(context_, learner_->ingest_endpoint());
  proto::Ack hello = a.SayHello(1);
  EXPECT_TRUE(hello.accepted());
  EXPECT_EQ(hello.sequence(), 3u);
  EXPECT_EQ(hello.next_trial_id(), 13u);
  EXPECT_EQ(hello.dataset_size(), 210u);
  FakeActor b(context_, learner_->ingest_endpoint());
  hello = b.SayHello(2);
  EXPECT_EQ(hello.sequence(), 4u);
  EXPECT_EQ(hello.next_trial_id(), 41u);
  FakeActor c(context_, learner_->ingest_endpoint());
  hello = c.SayHello(3);
  EXPECT_EQ(hello.sequence(), 0u);
  EXPECT_EQ(hello.next_trial_id(), 0u);
  // What was stored before the restart is a duplicate now.
  EXPECT_TRUE(a.Deliver(MakeBatch(1, 3, 100, 11)).duplicate());
  EXPECT_FALSE(a.Deliver(MakeBatch(1, 4, 10, 13)).duplicate());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 220u);
}

TEST_F(IngestTest, GroupCommitsBatchesThatArriveTogether) {
  Open();
  constexpr int kActors = 3, kBatches = 20;
  std::vector<std::unique_ptr<FakeActor>> actors;
  for (int a = 1; a <= kActors; ++a) {
    actors.push_back(std::make_unique<FakeActor>(context_, learner_->ingest_endpoint()));
    ASSERT_TRUE(actors.back()->SayHello(static_cast<uint64_t>(a)).accepted());
  }
  // Everything sent before any ack is read.
  for (int s = 1; s <= kBatches; ++s) {
    for (int a = 1; a <= kActors; ++a) {
      actors[a - 1]->Send(testing::BatchMessage(
          MakeBatch(static_cast<uint64_t>(a), static_cast<uint64_t>(s), 20)));
    }
  }
  for (auto& actor : actors) {
    for (int s = 1; s <= kBatches; ++s) {
      auto ack = actor->NextAck();
      ASSERT_TRUE(ack.has_value());
      EXPECT_TRUE(ack->accepted());
      EXPECT_EQ(ack->sequence(), static_cast<uint64_t>(s));  // acks come in order per actor
    }
  }
  const IngestCounters c = learner_->counters();
  EXPECT_EQ(c.batches, static_cast<uint64_t>(kActors * kBatches));
  EXPECT_LT(c.commits, c.batches);  // at least some batches shared an fdatasync
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), static_cast<size_t>(kActors * kBatches * 20));
}

TEST_F(IngestTest, WritesEvalReportsToReportsJsonl) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.reports_endpoint = "tcp://127.0.0.1:*";
  Open(o);
  auto push = transport::Socket::Create(context_, transport::SocketType::kPush);
  ASSERT_OK(push);
  ASSERT_OK(push->Connect(learner_->reports_endpoint()));
  proto::EvalReport report;
  report.set_schema_version(proto::kSchemaVersion);
  report.set_snapshot_version(4);
  report.set_trials(100);
  report.set_goals(37);
  report.set_evaluator_id("eval-1");
  std::string bytes;
  ASSERT_OK(proto::Encode(report, &bytes));
  ASSERT_OK(push->Send({"garbage"}, transport::Wait::kBlock));
  ASSERT_OK(push->Send({bytes}, transport::Wait::kBlock));
  for (int i = 0; i < 100 && learner_->counters().reports < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(learner_->counters().reports, 1u);
  EXPECT_EQ(Refused("report_malformed"), 1u);
  Close();
  std::ifstream in(dir_.path() + "/reports.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_NE(line.find("\"snapshot_version\":4"), std::string::npos) << line;
  EXPECT_NE(line.find("\"goal_pct\":37"), std::string::npos) << line;
  EXPECT_FALSE(std::getline(in, line));
}

TEST_F(IngestTest, AFailedCommitAcknowledgesNothingAndStopsTheLearner) {
  storage::FaultInjectionFileSystem env;
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.file_system = &env;
  Open(o);
  FakeActor& actor = Connect(1);
  ASSERT_TRUE(actor.Deliver(MakeBatch(1, 1, 10)).accepted());
  env.FailNthSync(1);  // the next commit's fdatasync
  actor.Send(testing::BatchMessage(MakeBatch(1, 2, 10)));
  EXPECT_FALSE(actor.NextAck(std::chrono::milliseconds(500)).has_value());
  Status stopped = learner_->Stop();
  EXPECT_EQ(stopped.code(), Status::Code::kIoError) << stopped.ToString();
  learner_.reset();
  // The log holds batch 1 only, and a restarted learner takes batch 2 when it is resent.
  EXPECT_EQ(ReadLog(LogPath()).size(), 10u);
  Open();
  FakeActor again(context_, learner_->ingest_endpoint());
  EXPECT_EQ(again.SayHello(1).sequence(), 1u);
  proto::Ack ack = again.Deliver(MakeBatch(1, 2, 10));
  EXPECT_TRUE(ack.accepted());
  EXPECT_FALSE(ack.duplicate());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 20u);
}

TEST_F(IngestTest, RefusesToOpenALogOfAnotherFeatureSize) {
  Open();
  FakeActor& actor = Connect(1);
  ASSERT_TRUE(actor.Deliver(MakeBatch(1, 1, 10)).accepted());
  Close();
  LearnerOptions keeper = testing::FastOptions(dir_.path());
  keeper.task = env::Task::kKeeper;  // 66 features; the log holds 58-feature tuples
  auto l = Learner::Open(keeper);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.status().code(), Status::Code::kFailedPrecondition) << l.status().ToString();
  EXPECT_EQ(ReadLog(LogPath()).size(), 10u);  // untouched
}

TEST_F(IngestTest, RefusesACheckpointOfAnotherNetwork) {
  Open();
  Close();  // writes checkpoint.pb for hidden 16
  LearnerOptions wider = testing::FastOptions(dir_.path());
  wider.hidden = {32};
  auto l = Learner::Open(wider);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.status().code(), Status::Code::kFailedPrecondition) << l.status().ToString();
}

TEST_F(IngestTest, AHelloOnANewConnectionRetiresTheActorsOldOne) {
  Open();
  FakeActor& old_socket = Connect(4);
  ASSERT_TRUE(old_socket.Deliver(MakeBatch(4, 1, 5)).accepted());
  FakeActor new_socket(context_, learner_->ingest_endpoint());  // the actor renewed its socket
  EXPECT_EQ(new_socket.SayHello(4).sequence(), 1u);
  proto::Ack stale = old_socket.Deliver(MakeBatch(4, 2, 5));
  EXPECT_FALSE(stale.accepted());
  EXPECT_EQ(stale.error().rfind("unknown_actor:", 0), 0u) << stale.error();
  EXPECT_TRUE(new_socket.Deliver(MakeBatch(4, 2, 5)).accepted());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 10u);
}

TEST_F(IngestTest, ATornTailIsCutAndIngestGoesOn) {
  Open();
  {
    FakeActor& actor = Connect(1);
    ASSERT_TRUE(actor.Deliver(MakeBatch(1, 1, 10)).accepted());
  }
  Close();
  // What a crash in the middle of the next commit leaves: a partial frame after the last marker.
  const uint64_t committed = test::SizeOf(LogPath());
  {
    std::ofstream out(LogPath(), std::ios::binary | std::ios::app);
    out << std::string("\x40\x01\x00\x00torn", 8);
  }
  Open();
  EXPECT_EQ(learner_->dataset_size(), 10u);
  EXPECT_EQ(test::SizeOf(LogPath()), committed);
  FakeActor actor(context_, learner_->ingest_endpoint());
  EXPECT_EQ(actor.SayHello(1).sequence(), 1u);
  EXPECT_TRUE(actor.Deliver(MakeBatch(1, 2, 10)).accepted());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 20u);
}

TEST_F(IngestTest, LogsEveryRefusalAndPeriodicIngestStats) {
  LogCapture capture("learner");
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.stats_every_s = 0.05;
  Open(o);
  FakeActor& actor = Connect(2);
  ASSERT_TRUE(actor.Deliver(MakeBatch(2, 1, 30)).accepted());
  auto bad = MakeBatch(2, 2, 5);
  bad.mutable_transitions(1)->set_features(3, std::numeric_limits<float>::infinity());
  EXPECT_FALSE(actor.Deliver(bad).accepted());
  EXPECT_TRUE(actor.Deliver(MakeBatch(2, 1, 30)).duplicate());
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  Close();
  const std::string lines = capture.Text();
  EXPECT_NE(lines.find("event=refused reason=non_finite_feature actor=2 sequence=2 detail="),
            std::string::npos)
      << lines;
  EXPECT_NE(lines.find("event=hello actor=2 role=actor"), std::string::npos) << lines;
  EXPECT_NE(lines.find("event=ingest tuples=30 tuples_per_s="), std::string::npos) << lines;
  EXPECT_NE(lines.find("actors=1 refused=1 duplicates=1 batches=1"), std::string::npos) << lines;
}

TEST_F(IngestTest, AFloodOfRefusalsIsLoggedAtARateButAllAccountedFor) {
  LogCapture capture("learner");
  Open();
  FakeActor& actor = Connect(1);
  auto bad = MakeBatch(1, 1, 2);
  bad.mutable_transitions(0)->set_action(static_cast<proto::ActionType>(7));
  for (int i = 0; i < 50; ++i) actor.Send(testing::BatchMessage(bad));
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(actor.NextAck().has_value());
  EXPECT_EQ(Refused("action_range"), 50u);
  Close();
  const std::string lines = capture.Text();
  size_t logged = 0;
  for (size_t at = lines.find("event=refused reason="); at != std::string::npos;
       at = lines.find("event=refused reason=", at + 1)) {
    ++logged;
  }
  EXPECT_EQ(logged, 20u);
  EXPECT_NE(lines.find("event=refused_unlogged count=30"), std::string::npos) << lines;
}

TEST_F(IngestTest, StringsFromTheNetworkCannotForgeLogLines) {
  const std::string forged_role =
      "actor\n2026-12-12T08:00:00.000 level=critical daemon=learner event=exit status=forged";
  const std::string forged_host = "h0st role=admin\r\nevent=hello actor=99 x=\"y\"\\";
  const std::string forged_evaluator = "eval\nlevel=critical event=exit status=forged2 \x01\x7f";
  LogCapture capture("learner");
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.reports_endpoint = "tcp://127.0.0.1:*";
  Open(o);
  FakeActor actor(context_, learner_->ingest_endpoint());
  proto::ActorToLearner hello = testing::HelloMessage(3);
  hello.mutable_hello()->set_role(forged_role);
  hello.mutable_hello()->set_host(forged_host);
  actor.Send(hello);
  auto ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());

  auto push = transport::Socket::Create(context_, transport::SocketType::kPush);
  ASSERT_OK(push);
  ASSERT_OK(push->Connect(learner_->reports_endpoint()));
  proto::EvalReport report;
  report.set_schema_version(proto::kSchemaVersion);
  report.set_snapshot_version(4);
  report.set_trials(10);
  report.set_evaluator_id(forged_evaluator);
  std::string bytes;
  ASSERT_OK(proto::Encode(report, &bytes));
  ASSERT_OK(push->Send({bytes}, transport::Wait::kBlock));
  for (int i = 0; i < 250 && learner_->counters().reports < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(learner_->counters().reports, 1u);
  Close();

  std::vector<std::string> hellos, reports;
  for (const std::string& line : capture.Lines()) {
    // Every line is one of the learner's: its own timestamp and level first.
    EXPECT_EQ(line.find(" level="), 23u) << line;
    EXPECT_NE(test::KeyValues(line)["level"], "critical") << line;  // read as a parser would
    if (line.find("event=hello") != std::string::npos) hellos.push_back(line);
    if (line.find("event=report") != std::string::npos) reports.push_back(line);
  }
  ASSERT_EQ(hellos.size(), 1u);
  ASSERT_EQ(reports.size(), 1u);
  // The values read back are the strings sent, and they added no key of their own.
  auto kv = KeyValues(hellos[0]);
  EXPECT_EQ(kv["role"], forged_role) << hellos[0];
  EXPECT_EQ(kv["host"], forged_host) << hellos[0];
  EXPECT_EQ(kv["actor"], "3") << hellos[0];
  EXPECT_FALSE(kv.contains("status")) << hellos[0];
  EXPECT_FALSE(kv.contains("x")) << hellos[0];
  kv = KeyValues(reports[0]);
  EXPECT_EQ(kv["evaluator"], forged_evaluator) << reports[0];
  EXPECT_FALSE(kv.contains("status")) << reports[0];
}

}  // namespace
}  // namespace mimic::learner
