// The mimic-evaluator executable as a daemon: it exits 0 after the final snapshot with
// --exit-on-final, leaving its files, and exits 0 at once on SIGTERM; --once still prints its line.
#include <gtest/gtest.h>
#include <unistd.h>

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
  const pid_t pid = Spawn(MIMIC_EVALUATOR_BIN,
                          {"--snapshots", *pub->LastEndpoint(), "--reports", "", "--trials", "4",
                           "--out", out, "--exit-on-final", "--log-level", "warn"});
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

}  // namespace
}  // namespace mimic::evaluator
