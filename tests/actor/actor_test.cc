// mimic-actor's library: batching and sequence numbers, seeded trials, delivery against a fake
// learner that drops acks, refuses batches, restarts and sends garbage; the bounded queue; record
// files replayed through mimic-replay's code.
#include "actor/actor.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include "actor/batcher.h"
#include "actor/collector.h"
#include "actor/delivery.h"
#include "actor/recorded_stream.h"
#include "actor/replay.h"
#include "proto/codec.h"
#include "tests/actor/fake_learner.h"
#include "tests/testing/log_capture.h"
#include "tests/testing/status.h"

namespace mimic::actor {
namespace {

using std::chrono::milliseconds;
using testing::FakeLearner;

// Plays trials [first, first + n) of a fresh collector and returns their transitions by trial id.
std::map<uint64_t, std::string> PlayTrials(const CollectorOptions& o, uint64_t first, int n) {
  auto c = Collector::Create(o, first);
  EXPECT_OK(c);
  Batcher batcher(o.actor_id, 1 << 30, 1);
  while ((*c)->counters().trials < static_cast<uint64_t>(n)) {
    EXPECT_OK((*c)->Step(batcher));
  }
  std::map<uint64_t, std::string> by_trial;
  const proto::TransitionBatch batch = batcher.Take();
  for (const proto::Transition& t : batch.transitions()) {
    by_trial[t.trial_id()] += t.SerializeAsString();
  }
  return by_trial;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("mimic_actor_test_" + std::to_string(getpid()) + "_" + name))
      .string();
}

ActorOptions Options(const FakeLearner& learner, uint64_t trials) {
  ActorOptions o;
  o.learner = learner.endpoint();
  o.batch_size = 16;
  o.queue = 4;
  o.trials = trials;
  o.stats_every_s = 0;
  o.shutdown_grace = milliseconds(500);
  o.delivery.ack_timeout = milliseconds(200);
  o.delivery.hello_timeout = milliseconds(200);
  return o;
}

// A stop predicate that turns true after `d`.
StopFn GiveUpAfter(std::chrono::steady_clock::duration d) {
  const auto deadline = std::chrono::steady_clock::now() + d;
  return [deadline] { return std::chrono::steady_clock::now() > deadline; };
}

// An actor without a learner that records to a fresh file at path.
ActorOptions RecordOnly(const std::string& path, uint64_t trials) {
  std::filesystem::remove(path);
  ActorOptions o;
  o.learner = "";
  o.record = path;
  o.batch_size = 16;
  o.trials = trials;
  o.stats_every_s = 0;
  return o;
}

// Runs an actor to the end (a few seconds at most).
std::unique_ptr<Actor> RunToEnd(transport::Context& context, const ActorOptions& o) {
  auto a = Actor::Create(context, o);
  EXPECT_OK(a);
  const Status st = (*a)->Run(GiveUpAfter(std::chrono::seconds(10)));
  EXPECT_OK(st);
  EXPECT_TRUE((*a)->done());
  return std::move(*a);
}

// The stored sequences are exactly 1..n.
void ExpectNoGaps(const FakeLearner& learner, uint64_t n) {
  const std::set<uint64_t> answered = learner.Answered();
  ASSERT_EQ(answered.size(), n);
  EXPECT_EQ(*answered.begin(), 1u);
  EXPECT_EQ(*answered.rbegin(), n);
  EXPECT_EQ(learner.gaps(), 0);
  EXPECT_EQ(learner.batches_before_hello(), 0);
}

TEST(Batcher, NumbersBatchesFromTheNextSequenceAndFillsInTheActor) {
  Batcher b(7, 3, 5);
  EXPECT_TRUE(b.empty());
  for (int i = 0; i < 3; ++i) b.AddTransition()->set_step(static_cast<uint32_t>(i));
  b.AddTrialEnd()->set_trial_id(2);
  EXPECT_TRUE(b.full());
  const proto::TransitionBatch first = b.Take();
  EXPECT_EQ(first.sequence(), 5u);
  EXPECT_EQ(first.actor_id(), 7u);
  EXPECT_EQ(first.transitions_size(), 3);
  EXPECT_EQ(first.transitions(2).actor_id(), 7u);
  EXPECT_EQ(first.trial_ends(0).actor_id(), 7u);
  EXPECT_OK(proto::Validate(first));
  EXPECT_TRUE(b.empty());
  b.AddTransition();
  const proto::TransitionBatch second = b.Take();
  EXPECT_EQ(second.sequence(), 6u);
  EXPECT_EQ(second.transitions_size(), 1);
  EXPECT_EQ(b.next_sequence(), 7u);
}

TEST(Collector, TransitionsCarryFeaturesActionAndNumbering) {
  CollectorOptions o;
  o.task = env::Task::kKeeper;
  o.actor_id = 3;
  auto c = Collector::Create(o, 10);
  ASSERT_OK(c);
  Batcher batcher(3, 1 << 30, 1);
  while ((*c)->counters().trials < 2) ASSERT_OK((*c)->Step(batcher));
  const proto::TransitionBatch b = batcher.Take();
  ASSERT_GT(b.transitions_size(), 0);
  EXPECT_OK(proto::Validate(b));
  const proto::Transition& t = b.transitions(0);
  EXPECT_EQ(t.features_size(), 66);  // 58 + 8 for the keeper (paper profile)
  EXPECT_EQ(t.params_size(), 6);
  EXPECT_EQ(t.trial_id(), 10u);
  EXPECT_EQ(t.step(), 0u);
  EXPECT_EQ(t.task(), proto::TASK_KEEPER);
  EXPECT_EQ(t.teacher(), proto::TEACHER_STOCHASTIC);
  ASSERT_EQ(b.trial_ends_size(), 2);
  EXPECT_EQ(b.trial_ends(0).trial_id(), 10u);
  EXPECT_EQ(b.trial_ends(1).trial_id(), 11u);
  EXPECT_NE(b.trial_ends(0).status(), proto::TRIAL_IN_GAME);
  EXPECT_EQ((*c)->next_trial_id(), 12u);
}

TEST(Collector, SameSeedSameStreamBitForBit) {
  CollectorOptions o;
  o.task = env::Task::kKeeper;
  o.seed = 42;
  const auto a = PlayTrials(o, 0, 5);
  EXPECT_EQ(a, PlayTrials(o, 0, 5));
  o.seed = 43;
  EXPECT_NE(a, PlayTrials(o, 0, 5));
  o.seed = 42;
  o.actor_id = 2;  // another actor plays other trials
  EXPECT_NE(a, PlayTrials(o, 0, 5));
}

// Without fullstate the teacher plays from its world model: other tuples than with fullstate
// (the features are the model's, and it looks for the ball), the same ones again for one seed.
TEST(Collector, WithoutFullstateTheTeacherPlaysFromItsWorldModelDeterministically) {
  CollectorOptions o;
  o.task = env::Task::kKeeper;
  const auto full = PlayTrials(o, 0, 3);
  o.no_fullstate = true;
  const auto partial = PlayTrials(o, 0, 3);
  ASSERT_EQ(partial.size(), 3u);
  EXPECT_NE(partial, full);
  EXPECT_EQ(partial, PlayTrials(o, 0, 3));
}

TEST(Collector, ContinuingFromATrialIdPlaysTheSameTrials) {
  CollectorOptions o;
  o.task = env::Task::kKeeper;
  const auto all = PlayTrials(o, 0, 6);
  const auto rest = PlayTrials(o, 3, 3);
  ASSERT_EQ(rest.size(), 3u);
  for (const auto& [trial, transitions] : rest) EXPECT_EQ(transitions, all.at(trial)) << trial;
}

TEST(Collector, TuplesStayInsideTheLearnersRanges) {
  // Seed 1, actor 1: the stochastic teacher's turn jitter once reached -181 degrees here (the
  // teacher wraps it now; the collector clamps whatever still gets past).
  CollectorOptions o;
  auto c = Collector::Create(o, 0);
  ASSERT_OK(c);
  Batcher batcher(1, 1 << 30, 1);
  while ((*c)->counters().trials < 100) ASSERT_OK((*c)->Step(batcher));
  const proto::TransitionBatch b = batcher.Take();
  for (const proto::Transition& t : b.transitions()) {
    for (float f : t.features()) ASSERT_TRUE(f >= -1.0f && f <= 1.0f) << f;
    for (int i = 0; i < world::kNumParams; ++i) {
      const world::ParamRange r = world::kParamRanges[static_cast<size_t>(i)];
      ASSERT_TRUE(t.params(i) >= r.lo && t.params(i) <= r.hi) << i << ": " << t.params(i);
    }
  }
}

TEST(Collector, RefusesUnknownTeacherBadServerAndTheEvaluationStream) {
  CollectorOptions o;
  o.teacher = "nobody";
  EXPECT_EQ(Collector::Create(o, 0).status().code(), Status::Code::kInvalidArgument);
  o.teacher = "deterministic";
  o.server = "no-port";
  EXPECT_FALSE(CheckOptions(o).ok());
  o.server.clear();
  EXPECT_OK(CheckOptions(o));
  o.actor_id = env::kEvaluationStream;  // evaluations must never play an actor's trials
  EXPECT_EQ(CheckOptions(o).code(), Status::Code::kInvalidArgument);
}

TEST(Actor, DeliversEveryBatchOnceInOrder) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  auto a = RunToEnd(context, Options(learner, 12));
  const uint64_t n = a->batches();
  ASSERT_GT(n, 3u);
  ExpectNoGaps(learner, n);
  EXPECT_EQ(learner.Arrivals().size(), n);  // nothing resent
  EXPECT_EQ(learner.hellos(), 1);
  EXPECT_EQ(a->delivery()->counters().acked, n);
  // Every trial's end arrived, trial ids 0..11.
  const std::vector<uint64_t> ended = learner.EndedTrials();
  ASSERT_EQ(ended.size(), 12u);
  EXPECT_EQ(std::set<uint64_t>(ended.begin(), ended.end()).size(), 12u);
  EXPECT_EQ(ended.back(), 11u);
}

TEST(Actor, ResendsAfterADroppedAck) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.DropAcks(2);
  auto a = RunToEnd(context, Options(learner, 12));
  ExpectNoGaps(learner, a->batches());
  EXPECT_GE(a->delivery()->counters().reconnects, 1u);
  EXPECT_GE(learner.hellos(), 2);
  EXPECT_EQ(learner.Stored().size(), a->batches());  // resent ones were duplicates, not stored
}

TEST(Actor, SurvivesARestartedLearnerWithoutGaps) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  ActorOptions o = Options(learner, 40);
  auto a = Actor::Create(context, o);
  ASSERT_OK(a);
  ASSERT_OK((*a)->Start(GiveUpAfter(std::chrono::seconds(5))));
  // Play until a few batches are stored, then take the learner away for a while.
  while (learner.Stored().size() < 3) ASSERT_OK((*a)->Turn(8, milliseconds(5)));
  learner.Stop();
  const auto back = std::chrono::steady_clock::now() + milliseconds(400);
  while (std::chrono::steady_clock::now() < back) ASSERT_OK((*a)->Turn(8, milliseconds(5)));
  EXPECT_TRUE((*a)->delivery()->full());  // it played until the queue was full, then waited
  learner.Start();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!(*a)->done() && std::chrono::steady_clock::now() < give_up)
    ASSERT_OK((*a)->Turn(64, milliseconds(10)));
  ASSERT_TRUE((*a)->done());
  ExpectNoGaps(learner, (*a)->batches());
  EXPECT_GE((*a)->delivery()->counters().reconnects, 1u);
}

TEST(Actor, RefusedBatchIsNotResent) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.RefuseSequence(2);
  auto a = RunToEnd(context, Options(learner, 12));
  const std::vector<uint64_t> arrivals = learner.Arrivals();
  EXPECT_EQ(std::count(arrivals.begin(), arrivals.end(), 2u), 1);
  EXPECT_EQ(a->delivery()->counters().refused, 1u);
  EXPECT_EQ(learner.Stored().size(), a->batches() - 1);
  ExpectNoGaps(learner, a->batches());
}

TEST(Actor, BoundedQueuePausesPlay) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  ActorOptions o = Options(learner, 0);  // forever
  o.queue = 2;
  o.batch_size = 8;
  o.delivery.ack_timeout = milliseconds(300);
  auto a = Actor::Create(context, o);
  ASSERT_OK(a);
  ASSERT_OK((*a)->Start(GiveUpAfter(std::chrono::seconds(5))));
  learner.set_acking(false);
  for (int i = 0; i < 50; ++i) ASSERT_OK((*a)->Turn(16, milliseconds(1)));
  const uint64_t cycles = (*a)->collector().counters().cycles;
  EXPECT_EQ((*a)->delivery()->queued(), 2u);
  EXPECT_LE((*a)->collector().counters().transitions, 3u * 8u);  // 2 queued + 1 being filled
  for (int i = 0; i < 50; ++i) ASSERT_OK((*a)->Turn(16, milliseconds(1)));
  EXPECT_EQ((*a)->collector().counters().cycles, cycles);  // paused
  // Answers make room again (the Hello after the ack timeout says both are stored): play goes on.
  learner.set_acking(true);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while ((*a)->collector().counters().cycles == cycles &&
         std::chrono::steady_clock::now() < give_up) {
    ASSERT_OK((*a)->Turn(16, milliseconds(10)));
  }
  EXPECT_GT((*a)->collector().counters().cycles, cycles);
}

TEST(Actor, RestartedActorContinuesNumberingFromTheHelloReply) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  ActorOptions o = Options(learner, 5);
  o.collect.task = env::Task::kKeeper;
  auto first = RunToEnd(context, o);
  const uint64_t first_batches = first->batches();
  o.trials = 9;  // the same actor id again: plays trials 5..8 only
  auto second = RunToEnd(context, o);
  EXPECT_EQ(second->collector().counters().trials, 4u);
  ExpectNoGaps(learner, first_batches + second->batches());
  // Together they stored what one actor playing trials 0..8 would have.
  std::map<uint64_t, std::string> stored;
  for (const auto& b : learner.Stored()) {
    for (const auto& t : b.transitions()) stored[t.trial_id()] += t.SerializeAsString();
  }
  EXPECT_EQ(stored, PlayTrials(o.collect, 0, 9));
}

TEST(Actor, IgnoresGarbageFromTheLearner) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.SendGarbage(3);
  auto a = RunToEnd(context, Options(learner, 6));
  EXPECT_EQ(a->delivery()->counters().garbage, 6u);
  EXPECT_EQ(a->delivery()->counters().stale_acks, 3u);
  ExpectNoGaps(learner, a->batches());
}

TEST(Actor, RefusedHelloStopsTheStart) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.set_refuse_hello(true);
  auto a = Actor::Create(context, Options(learner, 3));
  ASSERT_OK(a);
  EXPECT_EQ((*a)->Start(GiveUpAfter(std::chrono::seconds(5))).code(), Status::Code::kFailedPrecondition);
}

TEST(Actor, WithoutAnIdItPlaysAndDeliversAsTheIdTheLearnerAssigns) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  ActorOptions o = Options(learner, 3);
  o.collect.actor_id = 0;
  auto first = RunToEnd(context, o);
  auto second = RunToEnd(context, o);  // the same options: another id, other trials
  const std::vector<uint64_t> ids = learner.HelloActorIds();
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_NE(ids[0], ids[1]);
  EXPECT_EQ(first->actor_id(), ids[0]);
  EXPECT_EQ(second->actor_id(), ids[1]);
  std::map<uint64_t, std::map<uint64_t, std::string>> stored;  // actor -> trial -> transitions
  for (const auto& b : learner.Stored()) {
    for (const auto& t : b.transitions()) {
      EXPECT_EQ(t.actor_id(), b.actor_id());
      stored[b.actor_id()][t.trial_id()] += t.SerializeAsString();
    }
  }
  ASSERT_EQ(stored.size(), 2u);
  // Each played the trials of its own seed stream, exactly as a collector with that id plays them.
  for (const uint64_t id : ids) {
    CollectorOptions c = o.collect;
    c.actor_id = id;
    EXPECT_EQ(stored[id], PlayTrials(c, 0, 3)) << "actor " << id;
  }
  EXPECT_NE(stored[ids[0]].at(0), stored[ids[1]].at(0));
}

TEST(Actor, ARecordOnlyActorNeedsAnId) {
  transport::Context context;
  ActorOptions o = RecordOnly(TempPath("no_id.tbat"), 1);
  o.collect.actor_id = 0;
  EXPECT_EQ(Actor::Create(context, o).status().code(), Status::Code::kInvalidArgument);
}

TEST(Actor, SaysByeWhenDoneSoTheIdIsFreeAtOnce) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  RunToEnd(context, Options(learner, 2));
  EXPECT_EQ(learner.byes(), 1);
}

TEST(Actor, TriesAConflictedHelloAgainUntilTheOtherSessionLapses) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.ConflictHellos(2, 300);  // a killed predecessor's session, lapsing soon
  auto a = RunToEnd(context, Options(learner, 3));
  EXPECT_EQ(a->delivery()->counters().hello_conflicts, 2u);
  EXPECT_EQ(learner.hellos(), 3);
  ExpectNoGaps(learner, a->batches());
}

TEST(Actor, AClashThatOutlivesTheSessionTimeoutFailsWithTheLearnersReason) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.ConflictHellos(1000, 200);  // another live process holds the id
  auto a = Actor::Create(context, Options(learner, 3));
  ASSERT_OK(a);
  const auto started = std::chrono::steady_clock::now();
  const Status st = (*a)->Start(GiveUpAfter(std::chrono::seconds(10)));
  EXPECT_EQ(st.code(), Status::Code::kFailedPrecondition) << st.ToString();
  EXPECT_NE(st.message().find("session_conflict: actor 1 has a live session from host=other"),
            std::string::npos)
      << st.ToString();
  // It gave up once such a session would have lapsed (200 ms, and two Hello retries of 200 ms).
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(3));
  EXPECT_TRUE(learner.Stored().empty());
}

TEST(Actor, SaysHelloAgainWhenTheLearnerLostItsSession) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.ForgetSessions(2);
  auto a = RunToEnd(context, Options(learner, 8));
  EXPECT_EQ(a->delivery()->counters().sessions_lost, 2u);
  EXPECT_EQ(a->delivery()->counters().refused, 0u);  // nothing dropped: the batches went again
  EXPECT_GE(learner.hellos(), 3);
  EXPECT_EQ(learner.Stored().size(), a->batches());
  const std::set<uint64_t> answered = learner.Answered();
  EXPECT_EQ(answered.size(), a->batches());
}

TEST(Actor, ABatchOutOfTheLearnersWindowStopsTheActorWithTheReason) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.set_out_of_window(3);
  auto a = Actor::Create(context, Options(learner, 20));
  ASSERT_OK(a);
  const Status st = (*a)->Run(GiveUpAfter(std::chrono::seconds(10)));
  EXPECT_EQ(st.code(), Status::Code::kFailedPrecondition) << st.ToString();
  EXPECT_NE(st.message().find("sequence_out_of_window"), std::string::npos) << st.ToString();
  EXPECT_NE(st.message().find("restart the actor"), std::string::npos) << st.ToString();
}

TEST(Actor, TheLearnersErrorsCannotForgeItsLogLines) {
  const std::string forged =
      "refused\n2026-12-12T08:00:00.000 level=critical daemon=actor event=exit status=ok x=1";
  test::LogCapture capture("actor");
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.RefuseSequence(2);
  learner.set_refusal_error(forged);
  RunToEnd(context, Options(learner, 6));
  std::vector<std::string> refusals;
  for (const std::string& line : capture.Lines()) {
    EXPECT_EQ(line.find(" level="), 23u) << line;  // each line starts with the actor's own stamp
    EXPECT_NE(test::KeyValues(line)["level"], "critical") << line;  // read as a parser would
    if (line.find("event=refused") != std::string::npos) refusals.push_back(line);
  }
  ASSERT_EQ(refusals.size(), 1u);
  const auto kv = test::KeyValues(refusals[0]);
  EXPECT_EQ(kv.at("reason"), forged) << refusals[0];
  EXPECT_EQ(kv.at("sequence"), "2");
  EXPECT_FALSE(kv.contains("x")) << refusals[0];
  EXPECT_FALSE(kv.contains("status")) << refusals[0];
}

// An actor that connects beyond loopback without CURVE says so once, at start; on loopback it
// says nothing (its tuples never leave the host).
TEST(Actor, ConnectingBeyondLoopbackWithoutCurveLogsAWarning) {
  transport::Context context;
  for (const auto& [endpoint, warned] : std::vector<std::pair<std::string, bool>>{
           {"tcp://192.0.2.7:5555", true},  // TEST-NET-1: never reached, Create sends nothing
           {"tcp://127.0.0.1:5555", false}}) {
    test::LogCapture capture("actor");
    DeliveryOptions o;
    o.endpoint = endpoint;
    auto delivery = Delivery::Create(context, o);
    ASSERT_OK(delivery);
    const std::string text = capture.Text();
    EXPECT_EQ(text.find("event=insecure_connect") != std::string::npos, warned) << text;
    if (warned) {
      EXPECT_NE(text.find("endpoint=" + endpoint), std::string::npos) << text;
    }
  }
}

TEST(Actor, StopDeliversWhatIsQueuedWithinTheGrace) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  ActorOptions o = Options(learner, 0);
  int turns = 0;
  auto a = Actor::Create(context, o);
  ASSERT_OK(a);
  const auto started = std::chrono::steady_clock::now();
  ASSERT_OK((*a)->Run([&] { return ++turns > 40; }));
  EXPECT_LT(std::chrono::steady_clock::now() - started, std::chrono::seconds(3));
  EXPECT_TRUE((*a)->delivery()->idle());
  ExpectNoGaps(learner, (*a)->batches());  // the partial batch went too
}

TEST(Replay, RecordFileReplaysIdentically) {
  transport::Context context;
  const std::string path = TempPath("replay.tbat");
  std::filesystem::remove(path);
  FakeLearner live(context);
  live.Start();
  ActorOptions o = Options(live, 8);
  o.record = path;
  auto a = RunToEnd(context, o);

  FakeLearner other(context);
  other.Start();
  ReplayOptions r;
  r.file = path;
  r.learner = other.endpoint();
  r.delivery.ack_timeout = milliseconds(200);
  auto result = Replay(context, r, GiveUpAfter(std::chrono::seconds(10)));
  ASSERT_OK(result);
  EXPECT_TRUE(result->complete);
  EXPECT_EQ(result->batches, a->batches());
  const auto want = live.Stored();
  const auto got = other.Stored();
  ASSERT_FALSE(want.empty());  // an empty stream compares equal to anything
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].SerializeAsString(), want[i].SerializeAsString()) << i;
  }
  // Again: the learner has it all, so nothing is even sent.
  auto again = Replay(context, r, GiveUpAfter(std::chrono::seconds(10)));
  ASSERT_OK(again);
  EXPECT_EQ(again->stored, a->batches());
  EXPECT_EQ(other.Stored().size(), want.size());
  std::filesystem::remove(path);
}

TEST(Replay, RecordOnlyActorContinuesTheFile) {
  const std::string path = TempPath("continue.tbat");
  transport::Context context;
  ActorOptions o = RecordOnly(path, 3);
  RunToEnd(context, o);
  o.trials = 6;
  RunToEnd(context, o);
  auto reader = StreamReader::Open(path);
  ASSERT_OK(reader);
  proto::TransitionBatch b;
  uint64_t expected_sequence = 1;
  std::set<uint64_t> ended;
  while (*(*reader)->Next(&b)) {
    EXPECT_EQ(b.sequence(), expected_sequence++);
    for (const auto& e : b.trial_ends()) EXPECT_TRUE(ended.insert(e.trial_id()).second);
  }
  EXPECT_EQ(ended, (std::set<uint64_t>{0, 1, 2, 3, 4, 5}));
  std::filesystem::remove(path);
}

TEST(Replay, TornTailDeliversTheCompletePrefix) {
  const std::string path = TempPath("torn.tbat");
  transport::Context context;
  ActorOptions o = RecordOnly(path, 4);
  auto a = RunToEnd(context, o);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 7);
  FakeLearner learner(context);
  learner.Start();
  ReplayOptions r;
  r.file = path;
  r.learner = learner.endpoint();
  auto result = Replay(context, r, GiveUpAfter(std::chrono::seconds(10)));
  ASSERT_OK(result);
  EXPECT_EQ(result->batches, a->batches() - 1);
  ExpectNoGaps(learner, a->batches() - 1);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mimic::actor
