// Who may deliver what, over real sockets (an in-process Learner on TCP loopback): a Hello opens a
// session that another peer cannot take while it is live; batch sequences are admitted only in a
// window after the actor's cursor, and "duplicate" means stored; actors without an id get one
// from the learner.
#include "learner/sessions.h"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/core/clock.h"
#include "common/storage/fault_file_system.h"
#include "learner/capacity.h"
#include "learner/learner.h"
#include "proto/codec.h"
#include "tests/learner/learner_test_util.h"
#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

using test::TempDir;
using testing::FakeActor;
using testing::MakeBatch;
using testing::Peer;
using testing::ReadLog;

using std::chrono::milliseconds;
using std::chrono::seconds;

const Peer kAlpha{"alpha", 100};
const Peer kBeta{"beta", 200};

// ---- The session table, the stored batches and admission on their own ----

TEST(SessionTable, OneLiveSessionPerActorIdTakenOverOnlyAfterItLapses) {
  SessionTable table({seconds(10), 100});
  ManualClock clock;
  const learner::Peer alpha{"alpha", 1, 11, "actor"}, beta{"beta", 2, 22, "actor"};
  auto opened = table.Open("r1", 7, alpha, 3, clock.Now());
  ASSERT_EQ(opened.outcome, SessionTable::Outcome::kOpened);
  const uint64_t id = opened.session->id;
  EXPECT_NE(id, 0u);
  EXPECT_EQ(opened.session->cursor, 3u);
  // The same process on a new connection keeps its session.
  auto resumed = table.Open("r2", 7, alpha, 3, clock.Now());
  ASSERT_EQ(resumed.outcome, SessionTable::Outcome::kResumed);
  EXPECT_EQ(resumed.session->id, id);
  EXPECT_EQ(table.Find("r1"), nullptr);
  EXPECT_EQ(table.Find("r2")->id, id);
  // Another process is refused while the session is live ...
  clock.Advance(seconds(9));
  auto conflict = table.Open("r3", 7, beta, 3, clock.Now());
  EXPECT_EQ(conflict.outcome, SessionTable::Outcome::kConflict);
  EXPECT_EQ(conflict.session, nullptr);
  EXPECT_EQ(conflict.previous.peer.host, "alpha");
  // ... and whatever the session hears keeps it live.
  table.Heard("r2", clock.Now());
  clock.Advance(seconds(9));
  EXPECT_EQ(table.Open("r3", 7, beta, 3, clock.Now()).outcome, SessionTable::Outcome::kConflict);
  // Silent for the timeout: taken over with a new session id.
  clock.Advance(seconds(1));
  auto taken = table.Open("r3", 7, beta, 5, clock.Now());
  ASSERT_EQ(taken.outcome, SessionTable::Outcome::kTakenOver);
  EXPECT_NE(taken.session->id, id);
  EXPECT_EQ(taken.session->cursor, 5u);
  EXPECT_EQ(table.Find("r2"), nullptr);
  EXPECT_EQ(table.size(), 1u);
  EXPECT_EQ(table.routes(), 1u);
  // Same host and pid but another instance is another process (two containers, say).
  const learner::Peer beta_twin{"beta", 2, 23, "actor"};
  EXPECT_EQ(table.Open("r4", 7, beta_twin, 5, clock.Now()).outcome,
            SessionTable::Outcome::kConflict);
}

TEST(SessionTable, ConnectionsSpeakForOneActorAndTheTableStaysBounded) {
  SessionTable table({seconds(10), 3});
  ManualClock clock;
  const learner::Peer p{"h", 1, 1, "actor"};
  ASSERT_EQ(table.Open("r1", 1, p, 0, clock.Now()).outcome, SessionTable::Outcome::kOpened);
  // A Hello for another id on the same connection ends its first session.
  ASSERT_EQ(table.Open("r1", 2, p, 0, clock.Now()).outcome, SessionTable::Outcome::kOpened);
  EXPECT_EQ(table.FindActor(1), nullptr);
  EXPECT_EQ(table.size(), 1u);
  ASSERT_EQ(table.Open("r2", 3, {"h", 2, 2, ""}, 0, clock.Now()).outcome,
            SessionTable::Outcome::kOpened);
  ASSERT_EQ(table.Open("r3", 4, {"h", 3, 3, ""}, 0, clock.Now()).outcome,
            SessionTable::Outcome::kOpened);
  EXPECT_EQ(table.Open("r4", 5, {"h", 4, 4, ""}, 0, clock.Now()).outcome,
            SessionTable::Outcome::kFull);
  EXPECT_TRUE(table.End("r2"));
  EXPECT_FALSE(table.End("r2"));
  EXPECT_EQ(table.Open("r4", 5, {"h", 4, 4, ""}, 0, clock.Now()).outcome,
            SessionTable::Outcome::kOpened);
  clock.Advance(seconds(10));
  EXPECT_EQ(table.Expire(clock.Now()).size(), 3u);
  EXPECT_EQ(table.size(), 0u);
  EXPECT_EQ(table.routes(), 0u);
}

TEST(StoredBatches, KnowsExactlyWhichSequencesAreStored) {
  StoredBatches stored;
  for (uint64_t s : {1, 2, 3, 5, 6, 9}) stored.Add(4, s);
  for (uint64_t s : {1, 2, 3, 5, 6, 9}) EXPECT_TRUE(stored.Contains(4, s)) << s;
  for (uint64_t s : {0, 4, 7, 8, 10}) EXPECT_FALSE(stored.Contains(4, s)) << s;
  EXPECT_FALSE(stored.Contains(5, 1));
  EXPECT_EQ(stored.Highest(4), 9u);
  EXPECT_EQ(stored.Highest(5), 0u);
  EXPECT_TRUE(stored.Knows(4));
  EXPECT_FALSE(stored.Knows(5));
}

TEST(Admit, SequencesAreAdmittedOnlyInTheWindowAboveTheCursor) {
  constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();
  // Stored up to 10, the session answered up to 12, window 4.
  EXPECT_EQ(Admit(10, 10, true, 12, 4), Admission::kDuplicate);
  EXPECT_EQ(Admit(9, 10, false, 12, 4), Admission::kBehind);
  EXPECT_EQ(Admit(11, 10, false, 12, 4), Admission::kAdmit);  // answered (refused) before
  EXPECT_EQ(Admit(16, 10, false, 12, 4), Admission::kAdmit);
  EXPECT_EQ(Admit(17, 10, false, 12, 4), Admission::kOutOfWindow);
  EXPECT_EQ(Admit(kMax, 10, false, 12, 4), Admission::kOutOfWindow);
  EXPECT_EQ(Admit(kMax, kMax - 1, false, kMax - 1, 4), Admission::kAdmit);
  EXPECT_EQ(Admit(1, 0, false, 0, 1), Admission::kAdmit);
  EXPECT_EQ(Admit(2, 0, false, 0, 1), Admission::kOutOfWindow);
}

TEST(Capacity, ADefaultCapacityFitsHalfTheMachinesMemory) {
  EXPECT_EQ(BytesPerTuple(58), 4u * (58 + 6) + 1 + 8);
  EXPECT_EQ(CapacityFor(1 << 30, 58), (uint64_t{1} << 30) / BytesPerTuple(58));
  EXPECT_EQ(CapacityFor(0, 58), 1u);
  EXPECT_EQ(CapacityFor(uint64_t{1} << 50, 66), std::numeric_limits<uint32_t>::max());
  auto parsed = ParseMemTotal("MemTotal:       24576000 kB\nMemFree:  1 kB\n");
  ASSERT_OK(parsed);
  EXPECT_EQ(*parsed, 24576000ull * 1024);
  EXPECT_EQ(ParseMemTotal("MemFree: 1 kB\n").status().code(), Status::Code::kNotFound);

  // A cgroup limit (a container's, systemd's MemoryMax=) counts when it is below MemTotal.
  EXPECT_EQ(ParseCgroupLimit("max\n"), std::nullopt);
  EXPECT_EQ(ParseCgroupLimit("4294967296\n"), std::optional<uint64_t>(4294967296ull));
  EXPECT_EQ(ParseCgroupLimit("9223372036854771712\n"), std::nullopt);  // v1's "unlimited"
  EXPECT_EQ(ParseCgroupLimit("12x\n"), std::nullopt);
  EXPECT_EQ(ParseCgroupLimit(""), std::nullopt);
  std::string which;
  auto memory = UsableMemoryBytes(&which);
  ASSERT_OK(memory);
  auto total = MachineMemoryBytes();
  ASSERT_OK(total);
  EXPECT_LE(*memory, *total);
  EXPECT_EQ(which == "MemTotal", *memory == *total) << which;
  LearnerOptions o;
  o.dir = "unused";
  std::string source;
  auto capacity = o.DatasetCapacity(&source);
  ASSERT_OK(capacity);
  EXPECT_EQ(source, which + "/2");
  EXPECT_EQ(*capacity, CapacityFor(*memory / 2, 58));
  // What that takes is within the share, not the 38 GB the old default of 10^8 tuples meant.
  EXPECT_LE(*capacity * BytesPerTuple(58), *memory / 2);
  o.memory_budget = 1 << 20;
  EXPECT_EQ(*o.DatasetCapacity(&source), (1u << 20) / BytesPerTuple(58));
  EXPECT_EQ(source, "--memory-budget");
  o.capacity = 77;
  EXPECT_EQ(*o.DatasetCapacity(&source), 77u);
  EXPECT_EQ(source, "--capacity");
}

class SessionsTest : public ::testing::Test {
 protected:
  void Open(LearnerOptions options) {
    auto l = Learner::Open(options);
    ASSERT_OK(l);
    learner_ = std::move(*l);
    learner_->Start();
  }
  void Open() { Open(testing::FastOptions(dir_.path())); }
  void Close() {
    actors_.clear();
    ASSERT_OK(learner_->Stop());
    learner_.reset();
  }
  FakeActor& NewActor() {
    actors_.push_back(std::make_unique<FakeActor>(context_, learner_->ingest_endpoint()));
    return *actors_.back();
  }
  std::string LogPath() const { return dir_.path() + "/dataset.log"; }
  uint64_t Refused(const std::string& reason) const {
    auto r = learner_->refusals();
    return r.contains(reason) ? r.at(reason) : 0;
  }

  TempDir dir_;
  // What a test may put under the learner (LearnerOptions::clock, file_system): they outlive it.
  ManualClock clock_;
  storage::FaultInjectionFileSystem faults_;
  transport::Context context_;
  std::unique_ptr<Learner> learner_;
  std::vector<std::unique_ptr<FakeActor>> actors_;  // closed before context_
};

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

// ---- Sessions ----

TEST_F(SessionsTest, AHelloForALiveActorFromAnotherPeerIsRefusedAndTheActorGoesOn) {
  Open();
  FakeActor& actor = NewActor();
  ASSERT_TRUE(actor.SayHello(4, 58, kAlpha).accepted());
  ASSERT_TRUE(actor.Deliver(MakeBatch(4, 1, 5)).accepted());

  FakeActor& intruder = NewActor();
  const proto::Ack refused = intruder.SayHello(4, 58, kBeta);
  EXPECT_FALSE(refused.accepted());
  EXPECT_TRUE(StartsWith(refused.error(), "session_conflict:")) << refused.error();
  // The error names both peers, so whoever reads it knows which two processes clash.
  for (const char* part : {"alpha", "100", "beta", "200"}) {
    EXPECT_NE(refused.error().find(part), std::string::npos) << part << ": " << refused.error();
  }
  // The intruder holds no session: its batch is refused; the live actor's are stored.
  EXPECT_FALSE(intruder.Deliver(MakeBatch(4, 2, 5)).accepted());
  const proto::Ack ack = actor.Deliver(MakeBatch(4, 2, 5));
  EXPECT_TRUE(ack.accepted()) << ack.error();
  EXPECT_FALSE(ack.duplicate());
  EXPECT_EQ(Refused("session_conflict"), 1u);
  Close();
  auto records = ReadLog(LogPath());
  ASSERT_EQ(records.size(), 10u);
  EXPECT_EQ(records.back().batch_sequence(), 2u);
}

TEST_F(SessionsTest, TheHelloAckNamesTheSessionAndItsRules) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.session_timeout_s = 7;
  o.sequence_window = 40;
  Open(o);
  FakeActor& actor = NewActor();
  const proto::Ack hello = actor.SayHello(3, 58, kAlpha);
  ASSERT_TRUE(hello.accepted());
  EXPECT_NE(hello.session_id(), 0u);
  EXPECT_EQ(hello.session_timeout_ms(), 7000u);
  EXPECT_EQ(hello.sequence_window(), 40u);
  const proto::Ack batch = actor.Deliver(MakeBatch(3, 1, 5));
  EXPECT_EQ(batch.session_id(), hello.session_id());
  // The same process on a fresh socket keeps its session.
  FakeActor& renewed = NewActor();
  EXPECT_EQ(renewed.SayHello(3, 58, kAlpha).session_id(), hello.session_id());
  // A conflict says how long sessions live, so the refused process knows when to try again.
  const proto::Ack refused = NewActor().SayHello(3, 58, kBeta);
  EXPECT_FALSE(refused.accepted());
  EXPECT_EQ(refused.session_timeout_ms(), 7000u);
  EXPECT_EQ(refused.session_id(), 0u);
  Close();
}

TEST_F(SessionsTest, ASilentSessionIsTakenOverAfterTheTimeout) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.clock = &clock_;
  Open(o);
  FakeActor& gone = NewActor();
  const proto::Ack first = gone.SayHello(4, 58, kAlpha);
  ASSERT_TRUE(gone.Deliver(MakeBatch(4, 1, 5)).accepted());
  clock_.Advance(seconds(9));
  EXPECT_FALSE(NewActor().SayHello(4, 58, kBeta).accepted());
  clock_.Advance(seconds(1));  // ten seconds without a word from alpha's connection
  FakeActor& successor = NewActor();
  const proto::Ack taken = successor.SayHello(4, 58, kBeta);
  ASSERT_TRUE(taken.accepted()) << taken.error();
  EXPECT_NE(taken.session_id(), first.session_id());
  EXPECT_EQ(taken.sequence(), 1u);  // it goes on from the stored cursor
  EXPECT_TRUE(successor.Deliver(MakeBatch(4, 2, 5)).accepted());
  // The old connection has no session any more: told to say Hello again, and nothing stored.
  const proto::Ack stale = gone.Deliver(MakeBatch(4, 3, 5));
  EXPECT_FALSE(stale.accepted());
  EXPECT_TRUE(StartsWith(stale.error(), "unknown_actor:")) << stale.error();
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 10u);
}

TEST_F(SessionsTest, HeartbeatsKeepASessionLive) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.clock = &clock_;
  Open(o);
  FakeActor& actor = NewActor();
  ASSERT_TRUE(actor.SayHello(4, 58, kAlpha).accepted());
  proto::ActorToLearner beat;
  beat.mutable_heartbeat()->set_schema_version(proto::kSchemaVersion);
  beat.mutable_heartbeat()->set_actor_id(4);
  for (int i = 0; i < 10; ++i) {
    clock_.Advance(seconds(5));
    actor.Send(beat);
    // The heartbeat is not answered; a refused Hello from elsewhere shows it was heard.
    EXPECT_FALSE(NewActor().SayHello(4, 58, kBeta).accepted()) << "after " << 5 * (i + 1) << " s";
  }
  EXPECT_TRUE(actor.Deliver(MakeBatch(4, 1, 5)).accepted());
  EXPECT_EQ(learner_->counters().sessions_lapsed, 0u);
  Close();
}

TEST_F(SessionsTest, AByeEndsTheSessionAtOnce) {
  Open();
  FakeActor& actor = NewActor();
  const proto::Ack hello = actor.SayHello(6, 58, kAlpha);
  ASSERT_TRUE(actor.Deliver(MakeBatch(6, 1, 5)).accepted());
  auto bye = actor.SayBye(6);
  ASSERT_TRUE(bye.has_value());
  EXPECT_TRUE(bye->session_ended());
  EXPECT_EQ(bye->session_id(), hello.session_id());
  EXPECT_EQ(learner_->counters().sessions, 0u);
  // The next process on the id need not wait for a timeout (a restarted actor, another replay).
  FakeActor& next = NewActor();
  const proto::Ack again = next.SayHello(6, 58, kBeta);
  ASSERT_TRUE(again.accepted()) << again.error();
  EXPECT_EQ(again.sequence(), 1u);
  // A Bye without a session ends nothing and gets no answer.
  EXPECT_FALSE(actor.SayBye(6, milliseconds(200)).has_value());
  Close();
}

// ---- Bounded memory ----

TEST_F(SessionsTest, ChurnedConnectionsAndActorIdsLeaveNoSessionsBehind) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.clock = &clock_;
  Open(o);
  constexpr int kChurn = 1500;
  for (int i = 0; i < kChurn; ++i) {
    FakeActor actor(context_, learner_->ingest_endpoint());
    const uint64_t id = 1000 + static_cast<uint64_t>(i);
    const Peer peer{"churn", static_cast<uint32_t>(i + 1), static_cast<uint64_t>(i + 1)};
    ASSERT_TRUE(actor.SayHello(i % 3 == 0 ? 0 : id, 58, peer).accepted());
    if (i % 2 == 0) {
      ASSERT_TRUE(actor.SayBye(id).has_value());  // the clean ones say goodbye
    }
  }
  // Those that just went away stay until the timeout ...
  IngestCounters c = learner_->counters();
  EXPECT_EQ(c.sessions, kChurn / 2u);
  EXPECT_EQ(c.session_routes, kChurn / 2u);
  clock_.Advance(seconds(10));
  for (int i = 0; i < 200 && learner_->counters().sessions > 0; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  // ... and then no session, routing id or actor id of theirs is held.
  c = learner_->counters();
  EXPECT_EQ(c.sessions, 0u);
  EXPECT_EQ(c.session_routes, 0u);
  EXPECT_EQ(c.sessions_lapsed, kChurn / 2u);
  Close();
}

TEST_F(SessionsTest, TheNumberOfLiveSessionsIsCapped) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.clock = &clock_;
  o.max_sessions = 4;
  Open(o);
  for (uint64_t id = 1; id <= 4; ++id) {
    ASSERT_TRUE(NewActor().SayHello(id, 58, {"h", static_cast<uint32_t>(id)}).accepted());
  }
  const proto::Ack full = NewActor().SayHello(5, 58, {"h", 5});
  EXPECT_FALSE(full.accepted());
  EXPECT_TRUE(StartsWith(full.error(), "sessions_full:")) << full.error();
  clock_.Advance(seconds(10));  // the four lapse; their slots are free again
  EXPECT_TRUE(NewActor().SayHello(5, 58, {"h", 5}).accepted());
  EXPECT_LE(learner_->counters().sessions, 4u);
  Close();
}

// ---- Sequence windows ----

TEST_F(SessionsTest, AFarOutSequenceIsRefusedAndShadowsNothing) {
  Open();
  FakeActor& actor = NewActor();
  ASSERT_TRUE(actor.SayHello(1).accepted());
  ASSERT_TRUE(actor.Deliver(MakeBatch(1, 1, 5)).accepted());
  const proto::Ack far = actor.Deliver(MakeBatch(1, std::numeric_limits<uint64_t>::max(), 5));
  EXPECT_FALSE(far.accepted());
  EXPECT_TRUE(StartsWith(far.error(), "sequence_out_of_window:")) << far.error();
  // The next real batch is stored, not taken for a duplicate of the far one.
  const proto::Ack next = actor.Deliver(MakeBatch(1, 2, 5));
  EXPECT_TRUE(next.accepted());
  EXPECT_FALSE(next.duplicate());
  Close();
  auto records = ReadLog(LogPath());
  ASSERT_EQ(records.size(), 10u);
  for (const auto& r : records) EXPECT_LE(r.batch_sequence(), 2u);
  // Nor after a restart: the cursor is the real one.
  Open();
  FakeActor& again = NewActor();
  EXPECT_EQ(again.SayHello(1).sequence(), 2u);
  const proto::Ack third = again.Deliver(MakeBatch(1, 3, 5));
  EXPECT_TRUE(third.accepted());
  EXPECT_FALSE(third.duplicate());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 15u);
}

TEST_F(SessionsTest, ABatchThatWasNeverStoredIsNotAcknowledgedAsADuplicate) {
  Open();
  FakeActor& actor = NewActor();
  ASSERT_TRUE(actor.SayHello(1).accepted());
  ASSERT_TRUE(actor.Deliver(MakeBatch(1, 1, 5)).accepted());
  auto bad = MakeBatch(1, 2, 5);
  bad.mutable_transitions(1)->set_features(3, std::numeric_limits<float>::quiet_NaN());
  ASSERT_FALSE(actor.Deliver(bad).accepted());
  ASSERT_TRUE(actor.Deliver(MakeBatch(1, 3, 5)).accepted());
  // Sequence 2 again, valid this time: below the cursor, never stored, so it cannot be stored now
  // (the log keeps each actor's sequences ascending) and it is no duplicate either.
  const proto::Ack late = actor.Deliver(MakeBatch(1, 2, 5));
  EXPECT_FALSE(late.accepted() && late.duplicate()) << "acknowledged as stored";
  EXPECT_FALSE(late.accepted());
  EXPECT_TRUE(StartsWith(late.error(), "sequence_behind:")) << late.error();
  // A real duplicate still is one.
  const proto::Ack again = actor.Deliver(MakeBatch(1, 3, 5));
  EXPECT_TRUE(again.accepted());
  EXPECT_TRUE(again.duplicate());
  Close();
  auto records = ReadLog(LogPath());
  ASSERT_EQ(records.size(), 10u);
  for (const auto& r : records) EXPECT_NE(r.batch_sequence(), 2u);
}

TEST_F(SessionsTest, TheWindowFollowsTheSessionsCursorThroughRefusals) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.sequence_window = 8;
  Open(o);
  FakeActor& actor = NewActor();
  ASSERT_TRUE(actor.SayHello(2).accepted());
  ASSERT_TRUE(actor.Deliver(MakeBatch(2, 8, 5)).accepted());  // 0 + 8: the window's edge
  EXPECT_TRUE(StartsWith(actor.Deliver(MakeBatch(2, 17, 5)).error(), "sequence_out_of_window:"));
  // Twenty batches in a row refused for their content (the actor drops them and goes on) ...
  for (uint64_t s = 9; s < 29; ++s) {
    auto bad = MakeBatch(2, s, 5);
    bad.mutable_transitions(0)->set_features(0, 7.0f);
    const proto::Ack ack = actor.Deliver(bad);
    ASSERT_TRUE(StartsWith(ack.error(), "feature_range:")) << s << ": " << ack.error();
  }
  // ... and the next good one is still in the window: answered sequences move it.
  const proto::Ack next = actor.Deliver(MakeBatch(2, 29, 5));
  EXPECT_TRUE(next.accepted()) << next.error();
  EXPECT_FALSE(next.duplicate());
  Close();
  EXPECT_EQ(ReadLog(LogPath()).size(), 10u);
}

TEST_F(SessionsTest, AHelloWhoseQueueCouldOutrunTheWindowIsRefused) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.sequence_window = 64;
  Open(o);
  proto::ActorToLearner hello = testing::HelloMessage(1);
  hello.mutable_hello()->set_max_queue(65);
  FakeActor& actor = NewActor();
  actor.Send(hello);
  auto ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->accepted());
  EXPECT_TRUE(StartsWith(ack->error(), "sequence_window:")) << ack->error();
  hello.mutable_hello()->set_max_queue(64);
  actor.Send(hello);
  ack = actor.NextAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_TRUE(ack->accepted()) << ack->error();
  Close();
}

// ---- Assigned actor ids ----

TEST_F(SessionsTest, HellosWithoutAnActorIdGetDistinctIdsThatSurviveARestart) {
  Open();
  FakeActor& a = NewActor();
  FakeActor& b = NewActor();
  const proto::Ack first = a.SayHello(0, 58, kAlpha);
  const proto::Ack second = b.SayHello(0, 58, kBeta);
  ASSERT_TRUE(first.accepted()) << first.error();
  ASSERT_TRUE(second.accepted()) << second.error();
  EXPECT_NE(first.actor_id(), 0u);
  EXPECT_NE(second.actor_id(), 0u);
  EXPECT_NE(first.actor_id(), second.actor_id());
  // Each delivers under its id.
  EXPECT_TRUE(a.Deliver(MakeBatch(first.actor_id(), 1, 5)).accepted());
  EXPECT_TRUE(b.Deliver(MakeBatch(second.actor_id(), 1, 5)).accepted());
  Close();
  // After a restart neither id is handed out again, stored or not.
  Open();
  FakeActor& c = NewActor();
  const proto::Ack third = c.SayHello(0, 58, kAlpha);
  ASSERT_TRUE(third.accepted()) << third.error();
  EXPECT_NE(third.actor_id(), 0u);
  EXPECT_NE(third.actor_id(), first.actor_id());
  EXPECT_NE(third.actor_id(), second.actor_id());
  Close();
  std::set<uint64_t> ids;
  for (const auto& r : ReadLog(LogPath())) ids.insert(r.transition().actor_id());
  EXPECT_EQ(ids, (std::set<uint64_t>{first.actor_id(), second.actor_id()}));
}

TEST_F(SessionsTest, AssignedIdsSkipIdsInUseAndAProcessThatAsksAgainKeepsItsId) {
  Open();
  // Ids 1 and 2 are taken explicitly, one stored, one live.
  FakeActor& one = NewActor();
  ASSERT_TRUE(one.SayHello(1, 58, {"x", 1}).accepted());
  ASSERT_TRUE(one.Deliver(MakeBatch(1, 1, 5)).accepted());
  ASSERT_TRUE(one.SayBye(1).has_value());
  ASSERT_TRUE(NewActor().SayHello(2, 58, {"x", 2}).accepted());
  const Peer asker{"y", 3, 0xfeed};
  FakeActor& a = NewActor();
  const proto::Ack first = a.SayHello(0, 58, asker);
  ASSERT_TRUE(first.accepted());
  EXPECT_EQ(first.actor_id(), 3u);
  // Its reply was lost, say: a fresh socket of the same process asks again.
  FakeActor& again = NewActor();
  const proto::Ack second = again.SayHello(0, 58, asker);
  EXPECT_EQ(second.actor_id(), 3u);
  EXPECT_EQ(second.session_id(), first.session_id());
  EXPECT_EQ(learner_->counters().actor_ids_assigned, 1u);
  Close();
}

TEST_F(SessionsTest, AnAssignedIdIsAcknowledgedOnlyOnceItIsOnDisk) {
  LearnerOptions o = testing::FastOptions(dir_.path());
  o.file_system = &faults_;
  Open(o);
  faults_.set_fail_rename(true);  // actor_ids.pb cannot be replaced
  FakeActor& actor = NewActor();
  actor.Send(testing::HelloMessage(0, 58, kAlpha));
  EXPECT_FALSE(actor.NextAck(milliseconds(500)).has_value());
  actors_.clear();
  EXPECT_EQ(learner_->Stop().code(), Status::Code::kIoError);
  learner_.reset();
  faults_.Reset();
  Open(o);
  const proto::Ack hello = NewActor().SayHello(0, 58, kAlpha);
  ASSERT_TRUE(hello.accepted()) << hello.error();
  EXPECT_NE(hello.actor_id(), 0u);
  Close();
}

TEST_F(SessionsTest, ALogLargerThanTheCapacityIsRefusedClearlyAndKept) {
  Open();
  FakeActor& actor = NewActor();
  ASSERT_TRUE(actor.SayHello(1).accepted());
  ASSERT_TRUE(actor.Deliver(MakeBatch(1, 1, 30)).accepted());
  Close();
  LearnerOptions small = testing::FastOptions(dir_.path());
  small.capacity = 20;
  auto l = Learner::Open(small);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(l.status().message().find("--capacity"), std::string::npos) << l.status().ToString();
  EXPECT_EQ(ReadLog(LogPath()).size(), 30u);
}

}  // namespace
}  // namespace mimic::learner
