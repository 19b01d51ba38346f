// The evaluator daemon with CURVE (DaemonOptions::curve): it plays the snapshots of the learner
// whose public key it holds and reports to it; a publisher without CURVE, one with another key,
// or a learner that does not admit this evaluator never gets a snapshot played.
#include "common/transport/curve.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include "evaluator/daemon.h"
#include "proto/codec.h"
#include "tests/testing/files.h"
#include "tests/testing/snapshots.h"
#include "tests/testing/status.h"

namespace mimic::evaluator {
namespace {

using namespace std::chrono_literals;
using transport::CurveKeyPair;
using transport::CurveOptions;
using transport::Socket;
using transport::SocketType;

CurveKeyPair Keys() {
  auto k = transport::GenerateCurveKeyPair();
  EXPECT_OK(k);
  return *k;
}

// What an evaluator connects to: a PUB for snapshots and a PULL for reports, CURVE servers with
// `keys` admitting `admitted` (plain sockets when keys is empty), in a context of their own.
class Publisher {
 public:
  Publisher(const std::optional<CurveKeyPair>& keys, const std::vector<std::string>& admitted) {
    transport::SocketOptions o;
    if (keys) {
      auto auth = transport::CurveAuthenticator::Start(context_, admitted);
      EXPECT_OK(auth);
      auth_ = std::move(*auth);
      o.curve.role = CurveOptions::Role::kServer;
      o.curve.secret_key = keys->secret_key;
    }
    pub_.emplace(Bound(SocketType::kPub, o, &pub_endpoint_));
    pull_.emplace(Bound(SocketType::kPull, o, &pull_endpoint_));
  }
  ~Publisher() {
    StopPublishing();
    pub_.reset();
    pull_.reset();
    auth_.reset();
  }
  const std::string& snapshots() const { return pub_endpoint_; }
  const std::string& reports() const { return pull_endpoint_; }
  Socket& pull() { return *pull_; }

  // Publishes the snapshot every 20 ms from a thread (PUB/SUB drops what is sent before a
  // subscription arrives), until StopPublishing.
  void StartPublishing(const proto::WeightSnapshot& snapshot) {
    std::string bytes;
    ASSERT_OK(proto::Encode(snapshot, &bytes));
    publishing_ = true;
    thread_ = std::thread([this, bytes] {
      while (publishing_) {
        [[maybe_unused]] auto sent = pub_->Send({transport::kSnapshotTopic, bytes});
        std::this_thread::sleep_for(20ms);
      }
    });
  }
  void StopPublishing() {
    publishing_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  Socket Bound(SocketType type, const transport::SocketOptions& o, std::string* endpoint) {
    auto s = Socket::Create(context_, type, o);
    EXPECT_OK(s);
    if (!s.ok()) std::abort();
    EXPECT_OK(s->Bind("tcp://127.0.0.1:*"));
    *endpoint = *s->LastEndpoint();
    return std::move(*s);
  }

  transport::Context context_;
  std::unique_ptr<transport::CurveAuthenticator> auth_;
  std::optional<Socket> pub_, pull_;
  std::string pub_endpoint_, pull_endpoint_;
  std::atomic<bool> publishing_{false};
  std::thread thread_;
};

class CurveEvaluatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!transport::CurveAvailable()) GTEST_SKIP() << "libzmq without CURVE";
    learner_ = Keys();
    evaluator_ = Keys();
  }
  DaemonOptions Options(const Publisher& p) const {
    DaemonOptions o;
    o.snapshots = p.snapshots();
    o.reports = p.reports();
    o.trials = 2;
    o.drawn_trials = 1;
    o.out_dir = dir_.path();
    o.exit_on_final = true;
    o.curve.role = CurveOptions::Role::kClient;
    o.curve.secret_key = evaluator_.secret_key;
    o.curve.server_public_key = learner_.public_key;
    return o;
  }
  // Runs the daemon until it exits (a final snapshot played) or `limit` passes.
  DaemonCounters RunFor(const DaemonOptions& o, std::chrono::milliseconds limit) {
    auto daemon = Daemon::Create(context_, o);
    EXPECT_OK(daemon);
    if (!daemon.ok()) return {};
    const auto deadline = std::chrono::steady_clock::now() + limit;
    EXPECT_OK((*daemon)->Run([&] { return std::chrono::steady_clock::now() > deadline; }));
    return (*daemon)->counters();
  }

  test::TempDir dir_;
  CurveKeyPair learner_, evaluator_;
  transport::Context context_;
};

TEST_F(CurveEvaluatorTest, PlaysTheLearnersSnapshotsAndReportsToIt) {
  Publisher learner(learner_, {evaluator_.public_key});
  learner.StartPublishing(test::TinySnapshot(4, 0, /*final=*/true));
  const DaemonCounters c = RunFor(Options(learner), 20s);
  learner.StopPublishing();
  EXPECT_EQ(c.evaluated, 1u);
  EXPECT_EQ(c.garbage, 0u);
  EXPECT_EQ(c.reports_sent, 1u);
  auto report = learner.pull().Recv(5000ms);
  ASSERT_OK(report);
  ASSERT_TRUE(report->has_value()) << "the report crossed the encrypted PUSH";
  auto decoded = proto::Decode<proto::EvalReport>((**report).frame(0));
  ASSERT_OK(decoded);
  EXPECT_EQ(decoded->snapshot_version(), 4u);
}

TEST_F(CurveEvaluatorTest, NoImpostorsSnapshotIsPlayed) {
  struct Case {
    const char* what;
    std::optional<CurveKeyPair> keys;
    std::vector<std::string> admitted;
  };
  const std::vector<Case> cases = {
      {"a publisher without CURVE", std::nullopt, {}},
      {"a publisher with another key pair", Keys(), {evaluator_.public_key}},
      {"the learner's key, this evaluator not admitted", learner_, {Keys().public_key}},
  };
  for (const Case& c : cases) {
    Publisher impostor(c.keys, c.admitted);
    impostor.StartPublishing(test::TinySnapshot(9, 0, /*final=*/true));
    const DaemonCounters counters = RunFor(Options(impostor), 1500ms);
    impostor.StopPublishing();
    EXPECT_EQ(counters.received, 0u) << c.what;
    EXPECT_EQ(counters.evaluated, 0u) << c.what;
    EXPECT_EQ(counters.garbage, 0u) << c.what;
    EXPECT_FALSE(std::filesystem::exists(dir_.File("evaluations.jsonl"))) << c.what;
  }
}

}  // namespace
}  // namespace mimic::evaluator
