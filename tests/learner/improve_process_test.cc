// mimic-learner --improve and mimic-actor --improve as child processes (this build's binaries)
// on the embedded empty goal with a tiny mimic: in lockstep (one actor) two runs give the same
// snapshots bit for bit, the learner logs its rate limit and lag, and a restart refills the
// replay from the dataset log; a run from scratch (a fresh kick tower, against the keeper) is
// deterministic too.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/net/network.h"
#include "common/net/snapshot.h"
#include "common/storage/file_system.h"
#include "proto/codec.h"
#include "tests/actor/child_process.h"
#include "tests/actor/learner_process.h"
#include "tests/learner/learner_test_util.h"
#include "tests/testing/files.h"
#include "tests/testing/ports.h"
#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

using mimic::testing::FileText;
using mimic::testing::kDaemonLimit;
using mimic::testing::LoopbackEndpoint;
using mimic::testing::ReadDatasetRecords;
using mimic::testing::Spawn;
using mimic::testing::WaitFor;
using mimic::testing::WaitForText;

// A tiny mimic (unified, one hidden layer of 16), Gaussian weights from a fixed seed, with a
// bias toward dashing so it reaches the ball now and then.
void WriteTinyMimic(const std::string& path) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(58, {16});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  Result<net::Network> network = net::Network::Create(spec);
  ASSERT_OK(network);
  Rng rng(7);
  network->InitGaussian(0.1f, rng);
  proto::WeightSnapshot s;
  net::WriteSnapshot(*network, net::SnapshotInfo{1, 0, 0, 0}, &s);
  std::string bytes;
  ASSERT_OK(proto::Encode(s, &bytes));
  std::ofstream(path, std::ios::binary) << bytes;
}

std::vector<std::string> LearnerArgs(const std::string& dir, const std::string& mimic,
                                     const std::string& ingest, const std::string& publish) {
  return {"--dir",
          dir,
          "--ingest",
          ingest,
          "--publish",
          publish,
          "--reports",
          "",
          "--improve",
          "--improve-from",
          mimic,
          "--critic-hidden",
          "16,16",
          "--batch",
          "16",
          "--seed",
          "5",
          "--replay",
          "20000",
          "--capacity",
          "100000",
          "--pretrain-trials",
          "2",
          "--pretrain-updates",
          "20",
          "--improve-lockstep",
          "4",
          "--improve-updates",
          "120",
          "--publish-every",
          "10",
          "--exit-when-done",
          "--final-wait",
          "5",
          "--checkpoint-every",
          "0",
          "--stats-every",
          "1",
          "--log-level",
          "info",
          "--log-file",
          dir + "/learner.log"};
}

struct RunResult {
  proto::WeightSnapshot final_snapshot;
  std::vector<proto::DatasetRecord> records;
  std::string learner_log, actor_log;
};

// One lockstep run into a fresh folder under root.
RunResult RunOnce(const std::string& root, const std::string& mimic,
                  const std::vector<std::string>& extra_learner_args = {},
                  const std::vector<std::string>& extra_actor_args = {}) {
  RunResult run;
  const std::string dir = root + "/state";
  std::filesystem::create_directories(dir);
  const std::string ingest = LoopbackEndpoint(test::FreeTcpPort());
  const std::string publish = LoopbackEndpoint(test::FreeTcpPort());
  std::vector<std::string> learner_args = LearnerArgs(dir, mimic, ingest, publish);
  learner_args.insert(learner_args.end(), extra_learner_args.begin(), extra_learner_args.end());
  const pid_t learner = Spawn(MIMIC_LEARNER_BINARY, learner_args);
  std::vector<std::string> actor_args = {"--learner",        ingest,
                                         "--mimic-from",     publish,
                                         "--improve",        "--improve-lockstep",
                                         "--actor-id",       "1",
                                         "--seed",           "11",
                                         "--teacher-trials", "1",
                                         "--epsilon",        "0.2",
                                         "--sigma",          "0.05",
                                         "--explore-trials", "20",
                                         "--batch-size",     "256",
                                         "--stats-every",    "0",
                                         "--log-level",      "info",
                                         "--log-file",       root + "/actor.log"};
  actor_args.insert(actor_args.end(), extra_actor_args.begin(), extra_actor_args.end());
  const pid_t actor = Spawn(MIMIC_ACTOR_BINARY, actor_args);
  EXPECT_EQ(WaitFor(learner, kDaemonLimit), 0) << FileText(dir + "/learner.log");
  EXPECT_EQ(WaitFor(actor, kDaemonLimit), 0) << FileText(root + "/actor.log");
  auto bytes =
      storage::ReadFileToString(storage::FileSystem::Default(), dir + "/snapshots/final.pb");
  EXPECT_OK(bytes);
  if (bytes.ok()) {
    auto parsed = net::ParseSnapshot(*bytes);
    EXPECT_OK(parsed);
    if (parsed.ok()) run.final_snapshot = *parsed;
  }
  run.records = ReadDatasetRecords(dir + "/dataset.log");
  run.learner_log = FileText(dir + "/learner.log");
  run.actor_log = FileText(root + "/actor.log");
  return run;
}

// The last value of key= in the lines of `log` holding `event`.
std::string LastValue(const std::string& log, const std::string& event, const std::string& key) {
  const std::regex re(event + "(?:.* )?" + key + "=([^ \n]+)");
  std::string value;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator();
       ++it) {
    value = (*it)[1];
  }
  return value;
}

TEST(ImproveDaemons, LockstepRunsAreBitIdenticalAndARestartRefillsTheReplay) {
  test::TempDir root;
  const std::string mimic = root.path() + "/mimic.pb";
  WriteTinyMimic(mimic);
  std::filesystem::create_directories(root.path() + "/a");
  std::filesystem::create_directories(root.path() + "/b");
  const RunResult a = RunOnce(root.path() + "/a", mimic);
  const RunResult b = RunOnce(root.path() + "/b", mimic);

  // The run went through every stage.
  EXPECT_NE(a.learner_log.find("event=critic_pretrained"), std::string::npos) << a.learner_log;
  EXPECT_EQ(LastValue(a.learner_log, "event=snapshot", "final"), "true");
  EXPECT_EQ(LastValue(a.learner_log, "event=improve ", "updates"), "120");
  EXPECT_NE(LastValue(a.learner_log, "event=improve ", "lag_max"), "");
  EXPECT_NE(LastValue(a.learner_log, "event=improve ", "samples_per_insert"), "");
  EXPECT_NE(a.actor_log.find("event=improve_start"), std::string::npos) << a.actor_log;
  ASSERT_GT(a.final_snapshot.version(), 1u);
  ASSERT_FALSE(a.records.empty());
  int played = 0, mimic_played = 0;
  for (const proto::DatasetRecord& r : a.records) {
    played += r.transition().has_played();
    mimic_played += r.transition().executor() == proto::EXECUTOR_MIMIC;
  }
  EXPECT_EQ(played, static_cast<int>(a.records.size())) << "every tuple carries its played step";
  EXPECT_GT(mimic_played, 0);

  // Bit-identical: the same tuples stored, the same final weights.
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) {
    ASSERT_EQ(a.records[i].SerializeAsString(), b.records[i].SerializeAsString()) << i;
  }
  EXPECT_EQ(a.final_snapshot.version(), b.final_snapshot.version());
  EXPECT_EQ(a.final_snapshot.checksum(), b.final_snapshot.checksum());
  proto::WeightSnapshot wa = a.final_snapshot, wb = b.final_snapshot;
  wa.clear_created_unix_ms();
  wb.clear_created_unix_ms();
  EXPECT_EQ(wa.SerializeAsString(), wb.SerializeAsString());
  // And the policy moved from the start.
  auto start = storage::ReadFileToString(storage::FileSystem::Default(), mimic);
  ASSERT_OK(start);
  EXPECT_NE(a.final_snapshot.checksum(), net::ParseSnapshot(*start)->checksum());

  // A restart on run a's folder (no actor) refills the replay from the dataset log to what the
  // run held, goes on from its last policy and numbers its snapshots above every version.
  const std::string replay = LastValue(a.learner_log, "event=improve ", "replay");
  ASSERT_NE(replay, "");
  const std::string dir = root.path() + "/a/state";
  std::filesystem::remove(dir + "/learner.log");
  std::vector<std::string> args = LearnerArgs(dir, mimic, LoopbackEndpoint(test::FreeTcpPort()),
                                              LoopbackEndpoint(test::FreeTcpPort()));
  const pid_t learner = Spawn(MIMIC_LEARNER_BINARY, args);
  ASSERT_TRUE(WaitForText(dir + "/learner.log", "event=improve_start"))
      << FileText(dir + "/learner.log");
  kill(learner, SIGTERM);
  EXPECT_EQ(WaitFor(learner, kDaemonLimit), 0);
  const std::string log = FileText(dir + "/learner.log");
  EXPECT_EQ(LastValue(log, "event=improve_refill", "replay"), replay) << log;
  // The learning state goes on from improve_checkpoint.pb (written at the final snapshot): the
  // update count continues and the critic is not pretrained again.
  EXPECT_EQ(LastValue(log, "event=improve_resume_checkpoint", "updates"), "120") << log;
  EXPECT_EQ(LastValue(log, "event=improve_resume_checkpoint", "pretrained"), "true") << log;
  EXPECT_EQ(log.find("event=critic_pretrained"), std::string::npos) << log;
  const uint64_t max_version =
      std::stoull(LastValue(log, "event=improve_refill", "max_acting_version"));
  EXPECT_GT(max_version, 0u);
  // The policy goes on from the last one published (the final snapshot, latest.pb), numbered
  // above it.
  EXPECT_EQ(LastValue(log, "event=improve_resume", "version"),
            std::to_string(a.final_snapshot.version()));
  const uint64_t first = std::max(max_version, a.final_snapshot.version()) + 1;
  EXPECT_EQ(LastValue(log, "event=snapshot", "version"), std::to_string(first));
  EXPECT_EQ(LastValue(log, "event=snapshot", "checksum"),
            std::to_string(a.final_snapshot.checksum()))
      << "the same weights as the run's last snapshot";

  // A damaged checkpoint (a flipped byte, then a truncated file) refuses the start, naming the
  // file, instead of crashing or silently starting a fresh critic.
  const std::string checkpoint = dir + "/improve_checkpoint.pb";
  const std::string good = test::ReadAll(checkpoint);
  ASSERT_GT(good.size(), 64u);
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x01;
  for (const std::string& damaged : {flipped, good.substr(0, good.size() / 2)}) {
    test::WriteAll(checkpoint, damaged);
    std::filesystem::remove(dir + "/learner.log");
    const pid_t refused = Spawn(MIMIC_LEARNER_BINARY, args);
    EXPECT_NE(WaitFor(refused, kDaemonLimit), 0);
    const std::string text = FileText(dir + "/learner.log");
    EXPECT_NE(text.find("improve_checkpoint.pb"), std::string::npos) << text;
    EXPECT_NE(text.find("move the file aside"), std::string::npos) << text;
    EXPECT_EQ(text.find("event=improve_start"), std::string::npos) << text;
  }
}

// The demo's stability options are the learner's flags too: they reach the update (the improve
// start line names them, and the same seed ends at other weights), and a run with them on is
// still bit-identical under a seed.
TEST(ImproveDaemons, TheStabilityFlagsReachTheUpdateAndStayDeterministic) {
  test::TempDir root;
  const std::string mimic = root.path() + "/mimic.pb";
  WriteTinyMimic(mimic);
  const std::vector<std::string> stable = {"--twin-critics",
                                           "--target-noise",
                                           "0.1",
                                           "--actor-every",
                                           "2",
                                           "--actor-start",
                                           "40",
                                           "--clip-norm",
                                           "10",
                                           "--beta1",
                                           "0.95",
                                           "--normalize-q"};
  for (const char* sub : {"/plain", "/a", "/b"}) {
    std::filesystem::create_directories(root.path() + sub);
  }
  const RunResult plain = RunOnce(root.path() + "/plain", mimic);
  const RunResult a = RunOnce(root.path() + "/a", mimic, stable);
  const RunResult b = RunOnce(root.path() + "/b", mimic, stable);
  EXPECT_EQ(LastValue(a.learner_log, "event=improve_start", "twin_critics"), "true");
  EXPECT_EQ(LastValue(a.learner_log, "event=improve_start", "actor_start"), "40");
  EXPECT_EQ(LastValue(a.learner_log, "event=improve_start", "beta1"), "0.95");
  EXPECT_EQ(LastValue(a.learner_log, "event=improve ", "updates"), "120") << a.learner_log;
  EXPECT_NE(a.final_snapshot.checksum(), plain.final_snapshot.checksum());
  EXPECT_EQ(a.final_snapshot.checksum(), b.final_snapshot.checksum());
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) {
    ASSERT_EQ(a.records[i].SerializeAsString(), b.records[i].SerializeAsString()) << i;
  }
}

// deploy/improve.sh --from-scratch's learner: a fresh network of the learner's own --network,
// --hidden and kick options (here a kick tower with binned kicks in the goal's frame, against the
// keeper), seeded: two runs give the same bits, and its first
// snapshot is that architecture.
TEST(ImproveDaemons, AFreshKickTowerAgainstTheKeeperIsDeterministic) {
  test::TempDir root;
  // --improve-from "" beside it: the learner takes the empty path as no path.
  const std::vector<std::string> scratch = {"--improve-from-scratch",
                                            "--task",
                                            "keeper",
                                            "--network",
                                            "kick-tower",
                                            "--hidden",
                                            "16",
                                            "--kick-direction-bins",
                                            "8",
                                            "--kick-power-bins",
                                            "4",
                                            "--kick-direction-frame",
                                            "goal",
                                            "--bc-weight",
                                            "0"};
  const std::vector<std::string> keeper = {"--task", "keeper"};
  for (const char* sub : {"/a", "/b"}) std::filesystem::create_directories(root.path() + sub);
  const RunResult a = RunOnce(root.path() + "/a", "", scratch, keeper);
  const RunResult b = RunOnce(root.path() + "/b", "", scratch, keeper);
  EXPECT_EQ(LastValue(a.learner_log, "event=improve_start", "from"), "scratch") << a.learner_log;
  EXPECT_EQ(LastValue(a.learner_log, "event=improve ", "updates"), "120") << a.learner_log;
  EXPECT_NE(a.actor_log.find("event=acting version="), std::string::npos) << a.actor_log;
  const proto::Architecture& arch = a.final_snapshot.architecture();
  EXPECT_EQ(arch.kind(), proto::NETWORK_KICK_TOWER);
  EXPECT_EQ(arch.kick_direction_bins(), 8u);
  EXPECT_EQ(arch.kick_power_bins(), 4u);
  EXPECT_EQ(arch.kick_direction_frame(), proto::KICK_FRAME_GOAL);
  EXPECT_EQ(a.final_snapshot.checksum(), b.final_snapshot.checksum());
  ASSERT_FALSE(a.records.empty());
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) {
    ASSERT_EQ(a.records[i].SerializeAsString(), b.records[i].SerializeAsString()) << i;
  }
}

}  // namespace
}  // namespace mimic::learner
