// The learner with CURVE on (LearnerOptions::curve_*): only the actors on its allow-list reach
// ingest and only the evaluators on its list read snapshots or write reports; a client without
// CURVE, with an unknown key, with a key listed for another socket or with the wrong server key
// never gets a message through, so nothing it sent is stored or written. Without CURVE, a bind
// that other hosts can reach is announced at start (event=insecure_bind).
#include "common/transport/curve.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <thread>

#include "learner/learner.h"
#include "proto/codec.h"
#include "tests/learner/learner_test_util.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace mimic::learner {
namespace {

using namespace std::chrono_literals;
using test::TempDir;
using transport::CurveKeyPair;
using transport::CurveOptions;
using transport::Socket;
using transport::SocketType;

CurveKeyPair Keys() {
  auto k = transport::GenerateCurveKeyPair();
  EXPECT_OK(k);
  return *k;
}

CurveOptions ClientOf(const CurveKeyPair& own, const std::string& server_public_key) {
  CurveOptions c;
  c.role = CurveOptions::Role::kClient;
  c.secret_key = own.secret_key;
  c.server_public_key = server_public_key;
  return c;
}

Socket Connected(transport::Context& context, SocketType type, const CurveOptions& curve,
                 const std::string& endpoint) {
  transport::SocketOptions o;
  o.curve = curve;
  auto s = Socket::Create(context, type, o);
  EXPECT_OK(s);
  if (!s.ok()) std::abort();
  EXPECT_OK(s->Connect(endpoint));
  if (type == SocketType::kSub) {
    EXPECT_OK(s->Subscribe(transport::kSnapshotTopic));
  }
  return std::move(*s);
}

void Send(Socket& socket, const std::string& bytes) {
  auto sent = socket.Send({bytes}, transport::Wait::kBlock);
  ASSERT_TRUE(sent.ok() && *sent) << sent.status().ToString();
}

// An actor that says Hello and sends one batch straight away, as an intruder would (it does not
// wait for the Hello's Ack it may never get).
struct Intruder {
  Socket socket;
  uint64_t actor_id;
  void Push() {
    Send(socket, testing::HelloMessage(actor_id).SerializeAsString());
    Send(socket, testing::BatchMessage(testing::MakeBatch(actor_id, 1, 20)).SerializeAsString());
  }
  bool Answered(std::chrono::milliseconds wait) {
    auto in = socket.Recv(wait);
    return in.ok() && in->has_value();
  }
};

size_t Lines(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

std::string EncodedReport(const std::string& evaluator_id) {
  proto::EvalReport r;
  r.set_schema_version(proto::kSchemaVersion);
  r.set_snapshot_version(1);
  r.set_trials(10);
  r.set_goals(3);
  r.set_evaluator_id(evaluator_id);
  std::string bytes;
  EXPECT_OK(proto::Encode(r, &bytes));
  return bytes;
}

class CurveLearnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!transport::CurveAvailable()) GTEST_SKIP() << "libzmq without CURVE";
    learner_keys_ = Keys();
    actor_keys_ = Keys();
    evaluator_keys_ = Keys();
  }

  LearnerOptions CurveOptionsFor(uint64_t min_samples = 1'000'000'000) {
    LearnerOptions o = testing::FastOptions(dir_.path(), min_samples);
    o.reports_endpoint = "tcp://127.0.0.1:*";
    o.curve_secret_key = learner_keys_.secret_key;
    o.curve_actor_keys = {actor_keys_.public_key};
    o.curve_evaluator_keys = {evaluator_keys_.public_key};
    return o;
  }

  TempDir dir_;
  CurveKeyPair learner_keys_, actor_keys_, evaluator_keys_;
  transport::Context context_;
};

TEST_F(CurveLearnerTest, OnlyListedActorsWithTheLearnersKeyAreStored) {
  auto learner = Learner::Open(CurveOptionsFor());
  ASSERT_OK(learner);
  (*learner)->Start();
  const std::string ingest = (*learner)->ingest_endpoint();
  const std::string learner_public = learner_keys_.public_key;

  std::vector<Intruder> intruders;
  intruders.push_back({Connected(context_, SocketType::kDealer, {}, ingest), 61});  // no CURVE
  intruders.push_back(
      {Connected(context_, SocketType::kDealer, ClientOf(Keys(), learner_public), ingest), 62});
  // An evaluator's key is listed, but not for ingest.
  intruders.push_back(
      {Connected(context_, SocketType::kDealer, ClientOf(evaluator_keys_, learner_public), ingest),
       63});
  // The right actor key, but it trusts another server key: it would talk to an impostor.
  intruders.push_back(
      {Connected(context_, SocketType::kDealer, ClientOf(actor_keys_, Keys().public_key), ingest),
       64});
  for (Intruder& i : intruders) i.Push();
  std::this_thread::sleep_for(500ms);
  for (Intruder& i : intruders) EXPECT_FALSE(i.Answered(0ms)) << "actor " << i.actor_id;
  EXPECT_GE((*learner)->curve_refused(), 2u) << "the unknown key and the evaluator's";

  Socket actor =
      Connected(context_, SocketType::kDealer, ClientOf(actor_keys_, learner_public), ingest);
  Send(actor, testing::HelloMessage(7).SerializeAsString());
  auto hello = actor.Recv(5000ms);
  ASSERT_OK(hello);
  ASSERT_TRUE(hello->has_value()) << "the listed actor gets its Hello answered";
  Send(actor, testing::BatchMessage(testing::MakeBatch(7, 1, 30)).SerializeAsString());
  auto ack_message = actor.Recv(5000ms);
  ASSERT_OK(ack_message);
  ASSERT_TRUE(ack_message->has_value());
  auto ack = proto::Decode<proto::LearnerToActor>((**ack_message).frame(0));
  ASSERT_OK(ack);
  EXPECT_TRUE(ack->ack().accepted()) << ack->ack().error();
  EXPECT_GE((*learner)->curve_accepted(), 1u);
  for (Intruder& i : intruders) EXPECT_FALSE(i.Answered(0ms));

  const IngestCounters c = (*learner)->counters();
  ASSERT_OK((*learner)->Stop());
  EXPECT_EQ(c.tuples, 30u);
  EXPECT_EQ(c.batches, 1u);
  const auto records = testing::ReadLog(dir_.path() + "/dataset.log");
  ASSERT_EQ(records.size(), 30u);
  for (const auto& r : records) EXPECT_EQ(r.transition().actor_id(), 7u);
}

TEST_F(CurveLearnerTest, OnlyListedEvaluatorsWriteReports) {
  auto learner = Learner::Open(CurveOptionsFor());
  ASSERT_OK(learner);
  (*learner)->Start();
  const std::string reports = (*learner)->reports_endpoint();
  const std::string learner_public = learner_keys_.public_key;
  const std::string path = dir_.path() + "/reports.jsonl";

  std::vector<Socket> intruders;
  intruders.push_back(Connected(context_, SocketType::kPush, {}, reports));
  intruders.push_back(
      Connected(context_, SocketType::kPush, ClientOf(Keys(), learner_public), reports));
  intruders.push_back(
      Connected(context_, SocketType::kPush, ClientOf(actor_keys_, learner_public), reports));
  intruders.push_back(Connected(context_, SocketType::kPush,
                                ClientOf(evaluator_keys_, Keys().public_key), reports));
  for (Socket& s : intruders) Send(s, EncodedReport("intruder"));

  Socket evaluator =
      Connected(context_, SocketType::kPush, ClientOf(evaluator_keys_, learner_public), reports);
  Send(evaluator, EncodedReport("listed"));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (Lines(path) < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(300ms);  // room for anything else to arrive
  ASSERT_OK((*learner)->Stop());
  EXPECT_EQ((*learner)->counters().reports, 1u);
  ASSERT_EQ(Lines(path), 1u);
  const std::string written = test::ReadAll(path);
  EXPECT_NE(written.find("\"listed\""), std::string::npos) << written;
  EXPECT_EQ(written.find("intruder"), std::string::npos) << written;
}

TEST_F(CurveLearnerTest, OnlyListedEvaluatorsReceiveSnapshots) {
  LearnerOptions o = CurveOptionsFor(/*min_samples=*/200);
  o.epochs = 1;
  o.snapshot_every = 5;
  o.checkpoint_every_s = 0;
  auto learner = Learner::Open(o);
  ASSERT_OK(learner);
  (*learner)->Start();
  const std::string publish = (*learner)->publish_endpoint();
  const std::string learner_public = learner_keys_.public_key;

  std::vector<Socket> intruders;
  intruders.push_back(Connected(context_, SocketType::kSub, {}, publish));
  intruders.push_back(
      Connected(context_, SocketType::kSub, ClientOf(Keys(), learner_public), publish));
  intruders.push_back(
      Connected(context_, SocketType::kSub, ClientOf(actor_keys_, learner_public), publish));
  intruders.push_back(
      Connected(context_, SocketType::kSub, ClientOf(evaluator_keys_, Keys().public_key), publish));
  Socket evaluator =
      Connected(context_, SocketType::kSub, ClientOf(evaluator_keys_, learner_public), publish);
  std::this_thread::sleep_for(300ms);  // the subscriptions arrive before the first snapshot

  Socket actor = Connected(context_, SocketType::kDealer, ClientOf(actor_keys_, learner_public),
                           (*learner)->ingest_endpoint());
  Send(actor, testing::HelloMessage(7).SerializeAsString());
  ASSERT_TRUE(actor.Recv(5000ms)->has_value());
  Send(actor, testing::BatchMessage(testing::MakeBatch(7, 1, 400)).SerializeAsString());
  ASSERT_TRUE(actor.Recv(5000ms)->has_value());

  auto got = evaluator.Recv(20000ms);
  ASSERT_OK(got);
  ASSERT_TRUE(got->has_value()) << "the listed evaluator gets the snapshots";
  auto snapshot = proto::Decode<proto::WeightSnapshot>((**got).frame(1));
  ASSERT_OK(snapshot);
  EXPECT_GE(snapshot->version(), 1u);
  std::this_thread::sleep_for(200ms);
  for (size_t i = 0; i < intruders.size(); ++i) {
    auto leaked = intruders[i].Recv(0ms);
    ASSERT_OK(leaked);
    EXPECT_FALSE(leaked->has_value()) << "subscriber " << i << " read a snapshot";
  }
  ASSERT_OK((*learner)->Stop());
}

TEST_F(CurveLearnerTest, AllowListsNeedTheLearnersKey) {
  LearnerOptions o = CurveOptionsFor();
  o.curve_secret_key.clear();
  EXPECT_EQ(o.Validate().code(), Status::Code::kInvalidArgument);
  o = CurveOptionsFor();
  o.curve_actor_keys.push_back("not a key");
  EXPECT_EQ(o.Validate().code(), Status::Code::kInvalidArgument);
  o = CurveOptionsFor();
  o.curve_evaluator_keys.clear();  // admits no evaluator: allowed (ingest only)
  EXPECT_OK(o.Validate());
}

// Captures the learner's log lines (it logs through spdlog's default logger).
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(1000)) {
    previous_ = spdlog::default_logger();
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_pattern("%v");
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string Lines() const {
    std::string all;
    for (const std::string& line : sink_->last_formatted()) all += line;
    return all;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST(InsecureBind, AnAddressOtherHostsReachIsAnnouncedWithoutCurve) {
  {
    TempDir dir;
    LogCapture capture;
    LearnerOptions o = testing::FastOptions(dir.path());
    o.ingest_endpoint = "tcp://0.0.0.0:*";
    o.reports_endpoint = "tcp://*:*";
    auto learner = Learner::Open(o);
    ASSERT_OK(learner);
    learner->reset();
    const std::string lines = capture.Lines();
    EXPECT_NE(lines.find("event=insecure_bind socket=ingest endpoint=tcp://0.0.0.0:"),
              std::string::npos)
        << lines;
    EXPECT_NE(lines.find("event=insecure_bind socket=reports endpoint=tcp://0.0.0.0:"),
              std::string::npos)
        << lines;
    EXPECT_EQ(lines.find("socket=publish"), std::string::npos) << "publish is on 127.0.0.1";
    EXPECT_NE(lines.find("curve=off"), std::string::npos);
  }
  for (bool curve : {false, true}) {
    TempDir dir;
    LogCapture capture;
    LearnerOptions o = testing::FastOptions(dir.path());
    if (curve) {
      if (!transport::CurveAvailable()) continue;
      o.ingest_endpoint = "tcp://0.0.0.0:*";
      o.curve_secret_key = Keys().secret_key;
    }
    auto learner = Learner::Open(o);
    ASSERT_OK(learner);
    learner->reset();
    const std::string lines = capture.Lines();
    EXPECT_EQ(lines.find("insecure_bind"), std::string::npos)
        << (curve ? "CURVE on" : "loopback only") << ": " << lines;
    EXPECT_NE(lines.find(curve ? "curve=on" : "curve=off"), std::string::npos) << lines;
  }
}

}  // namespace
}  // namespace mimic::learner
