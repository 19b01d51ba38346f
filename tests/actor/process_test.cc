// The mimic-actor and mimic-replay executables against the fake learner: --trials N exits 0 with
// everything acknowledged; SIGTERM stops play, delivers what is queued and exits 0; a kill -9 and
// a restart with the same actor id continue the numbering without a gap or a repeated trial;
// started before its learner, an actor waits for it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/actor/child_process.h"
#include "tests/actor/fake_learner.h"

namespace mimic::actor {
namespace {

using std::chrono::milliseconds;
using mimic::testing::Spawn;
using mimic::testing::WaitFor;
using testing::FakeLearner;

std::vector<std::string> ActorArgs(const FakeLearner& learner, const std::string& trials) {
  return {"--learner", learner.endpoint(), "--actor-id", "5", "--trials", trials,
          "--batch-size", "32", "--queue", "8", "--ack-timeout", "0.3", "--log-level", "warn"};
}

void ExpectContiguous(const FakeLearner& learner) {
  const std::set<uint64_t> answered = learner.Answered();
  ASSERT_FALSE(answered.empty());
  EXPECT_EQ(*answered.begin(), 1u);
  EXPECT_EQ(*answered.rbegin(), answered.size());
  EXPECT_EQ(learner.gaps(), 0);
  EXPECT_EQ(learner.batches_before_hello(), 0);
}

// Trial ids with a TrialEnd stored, each exactly once.
std::set<uint64_t> EndedTrials(const FakeLearner& learner) {
  const std::vector<uint64_t> ended = learner.EndedTrials();
  const std::set<uint64_t> unique(ended.begin(), ended.end());
  EXPECT_EQ(unique.size(), ended.size()) << "a trial ended twice";
  return unique;
}

TEST(ActorProcess, TrialLimitExitsZeroWithEverythingAcknowledged) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  const pid_t pid = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner, "30"));
  EXPECT_EQ(WaitFor(pid, std::chrono::seconds(20)), 0);
  ExpectContiguous(learner);
  const std::set<uint64_t> ended = EndedTrials(learner);
  EXPECT_EQ(ended.size(), 30u);
  EXPECT_EQ(*ended.rbegin(), 29u);
}

TEST(ActorProcess, SigtermDeliversTheQueueAndExitsZero) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  const pid_t pid = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner, "0"));
  while (learner.Stored().size() < 5) std::this_thread::sleep_for(milliseconds(5));
  const auto sent = std::chrono::steady_clock::now();
  kill(pid, SIGTERM);
  EXPECT_EQ(WaitFor(pid, std::chrono::seconds(5)), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - sent, std::chrono::seconds(3));
  ExpectContiguous(learner);
  EXPECT_EQ(learner.Stored().size(), learner.Answered().size());  // nothing left unstored
}

TEST(ActorProcess, KilledAndRestartedActorContinuesItsNumbering) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  const pid_t first = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner, "0"));
  while (learner.Stored().size() < 5) std::this_thread::sleep_for(milliseconds(5));
  kill(first, SIGKILL);
  waitpid(first, nullptr, 0);
  const uint64_t stored_before = learner.Answered().size();
  std::set<uint64_t> ended = EndedTrials(learner);
  const uint64_t limit = (ended.empty() ? 0 : *ended.rbegin()) + 10;
  const pid_t second = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner, std::to_string(limit)));
  EXPECT_EQ(WaitFor(second, std::chrono::seconds(20)), 0);
  EXPECT_GT(learner.Answered().size(), stored_before);
  ExpectContiguous(learner);
  ended = EndedTrials(learner);  // no trial id twice
  EXPECT_EQ(*ended.rbegin(), limit - 1);
}

TEST(ActorProcess, WaitsForALearnerThatIsNotThereYet) {
  transport::Context context;
  FakeLearner learner(context);
  learner.Start();
  learner.Stop();  // keep its port, but nobody listens
  const pid_t pid = Spawn(MIMIC_ACTOR_BIN, ActorArgs(learner, "5"));
  std::this_thread::sleep_for(milliseconds(700));
  learner.Start();
  EXPECT_EQ(WaitFor(pid, std::chrono::seconds(20)), 0);
  ExpectContiguous(learner);
  EXPECT_EQ(EndedTrials(learner).size(), 5u);
}

TEST(ReplayProcess, RecordedStreamReachesAnotherLearnerWhole) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mimic_process_test_" + std::to_string(getpid()) + ".tbat"))
                               .string();
  std::filesystem::remove(path);
  transport::Context context;
  FakeLearner live(context);
  live.Start();
  std::vector<std::string> args = ActorArgs(live, "12");
  args.insert(args.end(), {"--record", path});
  EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, args), std::chrono::seconds(20)), 0);

  FakeLearner other(context);
  other.Start();
  EXPECT_EQ(WaitFor(Spawn(MIMIC_REPLAY_BIN, {"--file", path, "--learner", other.endpoint(),
                                             "--log-level", "warn"}),
                    std::chrono::seconds(20)),
            0);
  const auto want = live.Stored();
  const auto got = other.Stored();
  ASSERT_FALSE(want.empty());  // an empty stream compares equal to anything
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].SerializeAsString(), want[i].SerializeAsString()) << i;
  }
  std::filesystem::remove(path);
}

TEST(ActorProcess, ARecordOnlyActorNeedsAnActorId) {
  // Without a learner nobody can hand out an id, and two such actors on the default one would
  // record the same trials under the same id.
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mimic_process_test_id_" + std::to_string(getpid()) + ".tbat"))
                               .string();
  std::filesystem::remove(path);
  EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, {"--learner", "", "--record", path, "--trials", "1",
                                            "--log-level", "off"}),
                    std::chrono::seconds(10)),
            2);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, {"--learner", "", "--record", path, "--trials", "1",
                                            "--actor-id", "3", "--log-level", "off"}),
                    std::chrono::seconds(20)),
            0);
  std::filesystem::remove(path);
}

TEST(ActorProcess, BadFlagsExitTwo) {
  EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, {"--teacher", "nobody", "--log-level", "off"}),
                    std::chrono::seconds(5)),
            2);
  EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN, {"--learner", "", "--log-level", "off"}),
                    std::chrono::seconds(5)),
            2);
}

}  // namespace
}  // namespace mimic::actor
