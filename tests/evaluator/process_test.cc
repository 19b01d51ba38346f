// The mimic-evaluator executable as a daemon: it exits 0 after the final snapshot with
// --exit-on-final, leaving its files, and exits 0 at once on SIGTERM; --once still prints its line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/transport/zmq_socket.h"
#include "proto/codec.h"
#include "tests/actor/child_process.h"
#include "tests/testing/snapshots.h"
#include "tests/testing/status.h"

namespace mimic::evaluator {
namespace {

using mimic::testing::Spawn;
using mimic::testing::WaitFor;
using std::chrono::milliseconds;

std::string FinalSnapshot() {
  std::string bytes;
  EXPECT_OK(proto::Encode(test::TinySnapshot(7, 0, /*final=*/true), &bytes));
  return bytes;
}

std::string OutDir(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("mimic_evaluator_process_" + std::to_string(getpid()) + "_" + name))
      .string();
}

TEST(EvaluatorProcess, ExitsZeroAfterTheFinalSnapshot) {
  const std::string out = OutDir("final");
  std::filesystem::remove_all(out);
  transport::Context context;
  auto pub = transport::Socket::Create(context, transport::SocketType::kPub);
  ASSERT_OK(pub);
  ASSERT_OK(pub->Bind("tcp://127.0.0.1:*"));
  const pid_t pid =
      Spawn(MIMIC_EVALUATOR_BIN,
            {"--snapshots", *pub->LastEndpoint(), "--reports", "", "--trials", "4", "--out", out,
             "--exit-on-final", "--log-level", "warn", "--record-games", out + "/games"});
  const std::string snapshot = FinalSnapshot();
  int code = -1;
  for (int i = 0; i < 500; ++i) {  // until the subscription is through and it has played it
    ASSERT_OK(pub->Send({transport::kSnapshotTopic, snapshot}));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      code = WIFEXITED(status) ? WEXITSTATUS(status) : -2;
      break;
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (code == -1) code = WaitFor(pid, milliseconds(100));
  EXPECT_EQ(code, 0);
  for (const char* file : {"evaluations.jsonl", "learning_curve.svg", "trials.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + file)) << file;
  }
  // --record-games: each of the snapshot's trials as a game log, in the snapshot's folder.
  int recorded = 0;
  for (const auto& e : std::filesystem::directory_iterator(out + "/games/snapshot-000007")) {
    EXPECT_EQ(e.path().extension(), ".rcg");
    ++recorded;
  }
  EXPECT_EQ(recorded, 4);
  std::ifstream jsonl(out + "/evaluations.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(jsonl, line));
  EXPECT_NE(line.find("\"final\":true"), std::string::npos) << line;
  std::filesystem::remove_all(out);
}

TEST(EvaluatorProcess, SigtermExitsZero) {
  const std::string out = OutDir("sigterm");
  const pid_t pid = Spawn(MIMIC_EVALUATOR_BIN, {"--snapshots", "tcp://127.0.0.1:1", "--out", out,
                                                "--log-level", "warn"});
  std::this_thread::sleep_for(milliseconds(300));
  kill(pid, SIGTERM);
  EXPECT_EQ(WaitFor(pid, milliseconds(3000)), 0);
  std::filesystem::remove_all(out);
}

TEST(EvaluatorProcess, BadFlagsExitTwo) {
  EXPECT_EQ(WaitFor(Spawn(MIMIC_EVALUATOR_BIN, {"--snapshots", "nonsense:port", "--log-level", "off"}),
                    milliseconds(3000)),
            2);
  EXPECT_EQ(WaitFor(Spawn(MIMIC_EVALUATOR_BIN, {"--task", "chess"}), milliseconds(3000)), 2);
}

// --once --record-games: one game log per trial, named by its outcome, the same bytes for the
// same seed; with --server the flag is refused (the server keeps its own logs).
TEST(EvaluatorProcess, OnceRecordsEveryTrialAsAGameLog) {
  const std::string out = OutDir("record");
  std::filesystem::remove_all(out);
  for (const char* run : {"a", "b"}) {
    EXPECT_EQ(WaitFor(Spawn(MIMIC_EVALUATOR_BIN,
                            {"--once", "--task", "keeper", "--trials", "5", "--seed", "4",
                             "--policy", "helios", "--record-games", out + "/" + run}),
                      milliseconds(30000)),
              0);
  }
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(out + "/a")) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), 5u);
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& n = names[k];
    EXPECT_EQ(n.rfind("trial-00000" + std::to_string(k) + "-", 0), 0u) << n;
    const bool outcome = n.ends_with("-goal.rcg") || n.ends_with("-captured.rcg") ||
                         n.ends_with("-out_of_bounds.rcg") || n.ends_with("-out_of_time.rcg");
    EXPECT_TRUE(outcome) << n;
    std::ifstream a(out + "/a/" + n), b(out + "/b/" + n);
    const std::string ta((std::istreambuf_iterator<char>(a)), {});
    const std::string tb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(ta.rfind("ULG6\n", 0), 0u);
    EXPECT_NE(ta.find("(team 1 base_left base_right 0 0)"), std::string::npos);
    EXPECT_EQ(ta, tb) << n << " differs between two runs of the same seed";
  }
  EXPECT_EQ(WaitFor(Spawn(MIMIC_EVALUATOR_BIN,
                          {"--once", "--server", "127.0.0.1:6000", "--record-games", out + "/c"}),
                    milliseconds(3000)),
            2);
  EXPECT_FALSE(std::filesystem::exists(out + "/c"));
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace mimic::evaluator
