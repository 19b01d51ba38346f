// CURVE end to end, the executables of this build as child processes: mimic-keygen writes the
// keys; mimic-learner (config file) admits the actors' folder on ingest and the evaluators' on
// snapshots and reports; mimic-actor (flags) delivers its trials and mimic-replay (config file)
// delivers the actor's recording under another id; mimic-evaluator (config file) plays the final
// snapshot and reports it. An actor whose key is not on the list runs beside them the whole
// time: nothing of it is stored, and the learner logs its refusals.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "common/storage/dataset_log.h"
#include "proto/mimic.pb.h"
#include "tests/actor/child_process.h"
#include "tests/testing/files.h"
#include "tests/testing/ports.h"
#include "tests/testing/status.h"

namespace mimic {
namespace {

using mimic::testing::Spawn;
using mimic::testing::WaitFor;
using namespace std::chrono_literals;

// Generous: the run takes seconds, but the sanitizer builds run these binaries too.
constexpr std::chrono::seconds kLimit(120);

std::string Endpoint(int port) {
  return "tcp://127.0.0.1:" + std::to_string(port);
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Waits until path has at least n lines or the limit passes.
bool WaitForLines(const std::string& path, size_t n, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (Lines(path).size() < n) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(50ms);
  }
  return true;
}

// Waits until the file holds text or the limit passes.
bool WaitForText(const std::string& path, const std::string& text, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (test::ReadAll(path).find(text) == std::string::npos) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(50ms);
  }
  return true;
}

// Tuples stored per actor id.
std::map<uint64_t, size_t> StoredPerActor(const std::string& path) {
  std::map<uint64_t, size_t> per_actor;
  storage::DatasetLogRecovery recovery;
  EXPECT_OK(storage::ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& r) {
        ++per_actor[r.transition().actor_id()];
        return Status::Ok();
      },
      &recovery));
  return per_actor;
}

TEST(CurveProcesses, KeysFromKeygenSecureEveryDaemon) {
  if (!std::filesystem::exists(MIMIC_KEYGEN_BIN)) GTEST_SKIP();
  test::TempDir scratch;
  const std::string keys = scratch.File("keys");
  const std::string state = scratch.File("state");
  const std::string out = scratch.File("evaluator");
  ASSERT_EQ(WaitFor(Spawn(MIMIC_KEYGEN_BIN, {"--dir", keys, "learner", "actors/actor-1",
                                             "evaluators/evaluator-1", "stranger"}),
                    kLimit),
            0);
  ASSERT_EQ(WaitFor(Spawn(MIMIC_KEYGEN_BIN, {"--dir", keys, "learner"}), kLimit), 1)
      << "an existing key is never replaced without --force";

  const std::string ingest = Endpoint(test::FreeTcpPort());
  const std::string publish = Endpoint(test::FreeTcpPort());
  const std::string reports = Endpoint(test::FreeTcpPort());
  const std::string learner_config = scratch.File("learner.toml");
  test::WriteAll(learner_config,
                 "dir = \"" + state + "\"\ningest = \"" + ingest + "\"\npublish = \"" + publish +
                     "\"\nreports = \"" + reports +
                     "\"\nhidden = \"16\"\nthreads = 1\nepochs = 1\nmin-samples = 200\n"
                     "checkpoint-every = 0\nlog-file = \"" +
                     scratch.File("learner.log") + "\"\ncurve-key = \"" + keys +
                     "/learner.key\"\ncurve-actors = [\"" + keys +
                     "/actors\"]\ncurve-evaluators = \"" + keys + "/evaluators\"\n");
  const pid_t learner = Spawn(MIMIC_LEARNER_BIN, {"--config", learner_config});
  const std::string learner_log = scratch.File("learner.log");
  ASSERT_TRUE(WaitForText(learner_log, "event=start", kLimit)) << "the learner is up";

  const std::string evaluator_config = scratch.File("evaluator.toml");
  test::WriteAll(evaluator_config, "snapshots = \"" + publish + "\"\nreports = \"" + reports +
                                       "\"\ntrials = 2\nout = \"" + out +
                                       "\"\nevaluator-id = \"evaluator-1\"\n"
                                       "exit-on-final = true\nlog-level = \"warn\"\n"
                                       "curve-key = \"" +
                                       keys + "/evaluators/evaluator-1.key\"\nlearner-key = \"" +
                                       keys + "/learner.pub\"\n");
  const pid_t evaluator = Spawn(MIMIC_EVALUATOR_BIN, {"--config", evaluator_config});
  // On the ingest socket, but its key is not in the actors' folder: it says Hello for ever.
  const pid_t stranger =
      Spawn(MIMIC_ACTOR_BIN,
            {"--learner", ingest, "--actor-id", "99", "--trials", "2", "--log-level", "warn",
             "--curve-key", keys + "/stranger.key", "--learner-key", keys + "/learner.pub"});
  std::this_thread::sleep_for(500ms);  // the evaluator subscribes before training can start

  const std::string recording = scratch.File("actor-1.tbat");
  EXPECT_EQ(WaitFor(Spawn(MIMIC_ACTOR_BIN,
                          {"--learner", ingest, "--actor-id", "1", "--trials", "4", "--seed", "5",
                           "--record", recording, "--log-level", "warn", "--curve-key",
                           keys + "/actors/actor-1.key", "--learner-key", keys + "/learner.pub"}),
                    kLimit),
            0)
      << "the listed actor delivers every batch";
  const std::string replay_config = scratch.File("replay.toml");
  test::WriteAll(replay_config, "file = \"" + recording + "\"\nlearner = \"" + ingest +
                                    "\"\nactor-id = 2\nlog-level = \"warn\"\ncurve-key = \"" +
                                    keys + "/actors/actor-1.key\"\nlearner-key = \"" + keys +
                                    "/learner.pub\"\n");
  EXPECT_EQ(WaitFor(Spawn(MIMIC_REPLAY_BIN, {"--config", replay_config}), kLimit), 0)
      << "mimic-replay delivers with the same keys";

  EXPECT_EQ(WaitFor(evaluator, kLimit), 0) << "the evaluator played the final snapshot";
  EXPECT_TRUE(WaitForLines(state + "/reports.jsonl", 1, 10s)) << "its report reached the learner";
  EXPECT_TRUE(WaitForText(learner_log, "event=curve_client_refused domain=ingest", 10s))
      << "the stranger's handshakes are refused and logged";
  EXPECT_EQ(WaitFor(stranger, 0ms), -1) << "the stranger was still saying Hello";
  kill(learner, SIGTERM);
  EXPECT_EQ(WaitFor(learner, kLimit), 0);

  const std::map<uint64_t, size_t> stored = StoredPerActor(state + "/dataset.log");
  EXPECT_EQ(stored.count(99), 0u) << "nothing of the stranger is stored";
  ASSERT_EQ(stored.count(1), 1u);
  EXPECT_GT(stored.at(1), 0u);
  EXPECT_EQ(stored.count(2) ? stored.at(2) : 0u, stored.at(1)) << "the replay, under id 2";
  EXPECT_EQ(stored.size(), 2u);

  const std::vector<std::string> report_lines = Lines(state + "/reports.jsonl");
  ASSERT_FALSE(report_lines.empty());
  EXPECT_NE(report_lines[0].find("\"evaluator_id\":\"evaluator-1\""), std::string::npos)
      << report_lines[0];
  EXPECT_FALSE(Lines(out + "/evaluations.jsonl").empty());

  const std::string log = test::ReadAll(learner_log);
  EXPECT_NE(log.find("curve=on"), std::string::npos);
  EXPECT_NE(log.find("event=curve allowed_actors=1 allowed_evaluators=1"), std::string::npos);
  EXPECT_NE(log.find("event=curve_client_refused domain=ingest"), std::string::npos) << log;
  EXPECT_EQ(log.find("insecure_bind"), std::string::npos);
}

}  // namespace
}  // namespace mimic
