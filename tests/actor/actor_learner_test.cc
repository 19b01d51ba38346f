// mimic-actor processes against the real mimic-learner (all child processes, this build's
// binaries): actors started with the same command line and no --actor-id each get their own id
// from the learner and play their own trials; an actor that reuses a live actor's id from another
// process is refused with both processes named, and the live one is not disturbed; an actor
// restarted after a kill -9 waits for its predecessor's session to lapse and goes on where it
// stopped; a learner with --stop-after-tuples ends every actor, a late one too, and then itself,
// and an actor with no learner gives up after --connect-timeout.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "proto/mimic.pb.h"
#include "tests/actor/child_process.h"
#include "tests/actor/learner_process.h"
#include "tests/testing/files.h"

namespace mimic::actor {
namespace {

using mimic::testing::FileText;
using mimic::testing::kDaemonLimit;
using mimic::testing::LearnerProcess;
using mimic::testing::ReadDatasetRecords;
using mimic::testing::Spawn;
using mimic::testing::WaitFor;
using mimic::testing::WaitForText;
using std::chrono::milliseconds;

constexpr int kTrials = 4;

// Per actor id: per trial id, the trial's transitions in order.
using Trials = std::map<uint64_t, std::map<uint64_t, std::vector<std::string>>>;

Trials ByActorAndTrial(const std::vector<proto::DatasetRecord>& records) {
  Trials out;
  for (const proto::DatasetRecord& r : records) {
    proto::Transition t = r.transition();
    const uint64_t actor = t.actor_id(), trial = t.trial_id();
    t.clear_actor_id();  // compare what was played, not who played it
    out[actor][trial].push_back(t.SerializeAsString());
  }
  return out;
}

TEST(ActorsAndLearner, ActorsWithTheSameCommandLineGetTheirOwnIdsAndTrials) {
  test::TempDir dir;
  std::vector<proto::DatasetRecord> records;
  {
    LearnerProcess learner(MIMIC_LEARNER_BIN, dir.path());
    // What two hosts would both run: no --actor-id.
    const std::vector<std::string> args = {"--learner",    learner.ingest(),
                                           "--seed",       "11",
                                           "--trials",     std::to_string(kTrials),
                                           "--batch-size", "48",
                                           "--log-level",  "warn"};
    const pid_t first = Spawn(MIMIC_ACTOR_BIN, args);
    const pid_t second = Spawn(MIMIC_ACTOR_BIN, args);
    EXPECT_EQ(WaitFor(first, kDaemonLimit), 0);
    EXPECT_EQ(WaitFor(second, kDaemonLimit), 0);
    ASSERT_EQ(learner.Stop(), 0);
    records = ReadDatasetRecords(dir.File("dataset.log"));
  }
  const Trials trials = ByActorAndTrial(records);
  ASSERT_EQ(trials.size(), 2u) << "both actors stored, each under its own id";
  const auto& [id_a, a] = *trials.begin();
  const auto& [id_b, b] = *trials.rbegin();
  EXPECT_NE(id_a, 0u);
  EXPECT_NE(id_b, 0u);
  // Each played trials 0 .. kTrials-1 whole (from step 0, in order) ...
  for (const auto* played : {&a, &b}) {
    ASSERT_EQ(played->size(), static_cast<size_t>(kTrials));
    EXPECT_EQ(played->begin()->first, 0u);
    EXPECT_EQ(played->rbegin()->first, kTrials - 1u);
  }
  // ... and its own trials: the seed stream is the actor id.
  for (uint64_t trial = 0; trial < kTrials; ++trial) {
    EXPECT_NE(a.at(trial), b.at(trial)) << "trial " << trial << " played twice";
  }
}

std::vector<std::string> ActorArgs(const std::string& learner, const std::string& id,
                                   const std::string& trials, const std::string& log_file) {
  return {"--learner",   learner, "--actor-id",   id,      "--seed",  "11",
          "--trials",    trials,  "--batch-size", "48",    "--queue", "8",
          "--log-level", "info",  "--log-file",   log_file};
}

// The records of actor, checked to be one gap-free stream: batch sequences 1, 2, 3, ... in order,
// and no (trial, step) twice.
void ExpectOneStream(const std::vector<proto::DatasetRecord>& records, uint64_t actor) {
  uint64_t sequence = 0;
  std::set<std::pair<uint64_t, uint32_t>> tuples;
  for (const proto::DatasetRecord& r : records) {
    ASSERT_EQ(r.transition().actor_id(), actor);
    if (r.batch_sequence() != sequence) {
      ASSERT_EQ(r.batch_sequence(), sequence + 1) << "a gap in the stream";
      sequence = r.batch_sequence();
    }
    EXPECT_TRUE(tuples.insert({r.transition().trial_id(), r.transition().step()}).second)
        << "trial " << r.transition().trial_id() << " step " << r.transition().step() << " twice";
  }
  EXPECT_GT(sequence, 0u);
}

TEST(ActorsAndLearner, AnActorTakingALiveActorsIdIsRefusedAndTheLiveOneGoesOn) {
  test::TempDir dir;
  const std::string learner_log = dir.File("learner.log");
  std::vector<proto::DatasetRecord> records;
  {
    LearnerProcess learner(
        MIMIC_LEARNER_BIN, dir.path(),
        {"--session-timeout", "1", "--log-level", "info", "--log-file", learner_log});
    const pid_t live =
        Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "7", "0", dir.File("live.log")));
    ASSERT_TRUE(WaitForText(learner_log, "event=hello actor=7"));
    // The same id from another process (another host would be the same): refused, naming both.
    const std::string other_log = dir.File("other.log");
    const pid_t other = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "7", "3", other_log));
    EXPECT_EQ(WaitFor(other, kDaemonLimit), 1);
    const std::string said = FileText(other_log);
    EXPECT_NE(said.find("session_conflict"), std::string::npos) << said;
    EXPECT_NE(said.find("pid=" + std::to_string(live)), std::string::npos) << said;
    EXPECT_NE(said.find("pid=" + std::to_string(other)), std::string::npos) << said;
    // The live actor never noticed: it goes on and stops cleanly.
    std::this_thread::sleep_for(milliseconds(300));
    kill(live, SIGTERM);
    EXPECT_EQ(WaitFor(live, kDaemonLimit), 0);
    const std::string live_said = FileText(dir.File("live.log"));
    EXPECT_EQ(live_said.find("event=refused"), std::string::npos) << live_said;
    EXPECT_EQ(live_said.find("event=session_lost"), std::string::npos) << live_said;
    ASSERT_EQ(learner.Stop(), 0);
    records = ReadDatasetRecords(dir.File("dataset.log"));
  }
  ExpectOneStream(records, 7);
}

TEST(ActorsAndLearner, AnActorRestartedAfterAKillWaitsForItsOldSessionAndGoesOn) {
  test::TempDir dir;
  const std::string learner_log = dir.File("learner.log");
  std::vector<proto::DatasetRecord> records;
  {
    LearnerProcess learner(
        MIMIC_LEARNER_BIN, dir.path(),
        {"--session-timeout", "1", "--log-level", "info", "--log-file", learner_log});
    const pid_t killed =
        Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "5", "0", dir.File("killed.log")));
    ASSERT_TRUE(WaitForText(dir.File("killed.log"), "event=start"));
    std::this_thread::sleep_for(milliseconds(300));
    kill(killed, SIGKILL);  // no Bye: its session lives on until it lapses
    waitpid(killed, nullptr, 0);
    const std::string log = dir.File("restarted.log");
    const pid_t restarted = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "5", "0", log));
    ASSERT_TRUE(WaitForText(log, "event=start"));
    std::this_thread::sleep_for(milliseconds(300));
    kill(restarted, SIGTERM);
    EXPECT_EQ(WaitFor(restarted, kDaemonLimit), 0);
    const std::string said = FileText(log);
    EXPECT_NE(said.find("event=hello_refused"), std::string::npos) << said;  // it had to wait
    EXPECT_EQ(said.find("next_sequence=1 "), std::string::npos) << said;     // and went on
    ASSERT_EQ(learner.Stop(), 0);
    records = ReadDatasetRecords(dir.File("dataset.log"));
  }
  ExpectOneStream(records, 5);
}

// --stop-after-tuples 1500: two actors that would play forever stop by themselves once the
// learner has its tuples (however it was shared between them) (exit 0, status=collection_done), an actor that comes after that is told
// so at its Hello and plays nothing, the learner trains its epochs and exits 0 on its own, and an
// actor started after it gives up after --connect-timeout (exit 3, the endpoint named). The
// dataset holds the limit plus at most the one batch that crossed it, each actor's stream once.
TEST(ActorsAndLearner, ACollectionLimitEndsTheActorsALateOneTooAndThenTheLearner) {
  test::TempDir dir;
  constexpr uint64_t kLimit = 1500, kBatch = 48;
  std::vector<proto::DatasetRecord> records;
  std::string late_said;
  {
    LearnerProcess learner(MIMIC_LEARNER_BIN, dir.path(),
                           {"--stop-after-tuples", std::to_string(kLimit), "--final-wait", "4",
                            "--log-level", "info", "--log-file", dir.File("learner.log")});
    const pid_t a =
        Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "1", "0", dir.File("a.log")));
    const pid_t b =
        Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "2", "0", dir.File("b.log")));
    EXPECT_EQ(WaitFor(a, kDaemonLimit), 0);
    EXPECT_EQ(WaitFor(b, kDaemonLimit), 0);
    for (const char* log : {"a.log", "b.log"}) {
      const std::string said = FileText(dir.File(log));
      EXPECT_NE(said.find("event=exit status=collection_done"), std::string::npos) << said;
    }
    // The learner is still there (it waits --final-wait for a subscriber to its final snapshot).
    const pid_t late =
        Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner.ingest(), "3", "0", dir.File("late.log")));
    EXPECT_EQ(WaitFor(late, kDaemonLimit), 0);
    late_said = FileText(dir.File("late.log"));
    EXPECT_EQ(learner.Wait(kDaemonLimit), 0) << "the learner should stop on its own";
    std::vector<std::string> after = ActorArgs(learner.ingest(), "4", "0", dir.File("after.log"));
    after.insert(after.end(), {"--connect-timeout", "1"});
    EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, after), kDaemonLimit), 3);
    const std::string after_said = FileText(dir.File("after.log"));
    EXPECT_NE(after_said.find("event=exit status=no_learner endpoint=" + learner.ingest()),
              std::string::npos)
        << after_said;
    EXPECT_NE(after_said.find("--connect-timeout"), std::string::npos) << after_said;
    records = ReadDatasetRecords(dir.File("dataset.log"));
  }
  EXPECT_NE(late_said.find("event=exit status=collection_done"), std::string::npos) << late_said;
  EXPECT_NE(late_said.find(" trials=0 "), std::string::npos) << late_said;  // it played nothing
  EXPECT_GE(records.size(), kLimit);
  EXPECT_LT(records.size(), kLimit + kBatch);
  std::map<uint64_t, std::vector<proto::DatasetRecord>> by_actor;
  for (const proto::DatasetRecord& r : records) by_actor[r.transition().actor_id()].push_back(r);
  // One actor may fill the limit before the other's first Hello is answered (the embedded
  // simulator plays fast); the late one never stores anything.
  EXPECT_GE(by_actor.size(), 1u);
  EXPECT_FALSE(by_actor.contains(3)) << "the late actor stored tuples";
  for (const auto& [actor, mine] : by_actor) ExpectOneStream(mine, actor);
  EXPECT_TRUE(std::filesystem::exists(dir.File("snapshots/final.pb")));
  // The epoch lines say how far along the run is (LearnerProcess trains 2 epochs).
  const std::string learner_said = FileText(dir.File("learner.log"));
  EXPECT_NE(learner_said.find("event=epoch epoch=1/2 eta_s="), std::string::npos) << learner_said;
  EXPECT_NE(learner_said.find("event=epoch epoch=2/2 eta_s=0 "), std::string::npos) << learner_said;
  EXPECT_NE(learner_said.find("event=collection_done dataset="), std::string::npos);
}

}  // namespace
}  // namespace mimic::actor
