// The real mimic-learner as a child process for the actor suites that run the daemons together,
// and its dataset log read back.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/storage/dataset_log.h"
#include "proto/mimic.pb.h"
#include "tests/actor/child_process.h"
#include "tests/testing/ports.h"
#include "tests/testing/status.h"

namespace mimic::testing {

// Generous: a run takes about a second, but the sanitizer builds run these binaries too.
inline constexpr std::chrono::seconds kDaemonLimit(120);

inline std::string LoopbackEndpoint(int port) {
  return "tcp://127.0.0.1:" + std::to_string(port);
}

// mimic-learner on folder dir, a small network; it trains a little once 256 tuples are in, so
// ingest runs beside a training thread as it does in service. extra: more flags (--log-level
// warn unless extra gives one).
class LearnerProcess {
 public:
  LearnerProcess(const std::string& binary, const std::string& dir,
                 const std::vector<std::string>& extra = {})
      : ingest_(LoopbackEndpoint(test::FreeTcpPort())) {
    std::vector<std::string> args = {"--dir",
                                     dir,
                                     "--ingest",
                                     ingest_,
                                     "--publish",
                                     LoopbackEndpoint(test::FreeTcpPort()),
                                     "--reports",
                                     "",
                                     "--hidden",
                                     "16",
                                     "--threads",
                                     "1",
                                     "--epochs",
                                     "2",
                                     "--min-samples",
                                     "256",
                                     "--seed",
                                     "3",
                                     "--checkpoint-every",
                                     "0",
                                     "--stats-every",
                                     "60"};
    args.insert(args.end(), extra.begin(), extra.end());
    if (std::find(extra.begin(), extra.end(), "--log-level") == extra.end()) {
      args.insert(args.end(), {"--log-level", "warn"});
    }
    pid_ = Spawn(binary, args);
  }
  ~LearnerProcess() {
    if (pid_ > 0) Stop();
  }
  LearnerProcess(const LearnerProcess&) = delete;
  LearnerProcess& operator=(const LearnerProcess&) = delete;

  const std::string& ingest() const { return ingest_; }
  // Its exit code once it exits by itself (a stop condition), within limit (-1: it did not).
  int Wait(std::chrono::milliseconds limit) {
    const int code = WaitFor(pid_, limit);
    pid_ = -1;
    return code;
  }
  // SIGTERM: commits and acknowledges what it drained, checkpoints, exits 0.
  int Stop() {
    kill(pid_, SIGTERM);
    const int code = WaitFor(pid_, kDaemonLimit);
    pid_ = -1;
    return code;
  }

 private:
  std::string ingest_;
  pid_t pid_ = -1;
};

// The whole of a text file ("" when it does not exist yet).
inline std::string FileText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Waits until the file at path holds `what` (a daemon's --log-file line); false after limit.
inline bool WaitForText(const std::string& path, const std::string& what,
                        std::chrono::milliseconds limit = kDaemonLimit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (FileText(path).find(what) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The committed records of a dataset log, which must have no damaged tail.
inline std::vector<proto::DatasetRecord> ReadDatasetRecords(const std::string& path) {
  std::vector<proto::DatasetRecord> records;
  storage::DatasetLogRecovery recovery;
  const Status st = storage::ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& r) {
        records.push_back(r);
        return Status::Ok();
      },
      &recovery);
  EXPECT_OK(st) << path << ": " << st.ToString();
  EXPECT_EQ(recovery.dropped_bytes, 0u) << path << ": " << recovery.stop_reason;
  return records;
}

}  // namespace mimic::testing
