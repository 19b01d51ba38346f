#include "tests/learner/learner_test_util.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "common/storage/dataset_log.h"
#include "proto/codec.h"
#include "tests/testing/status.h"

namespace mimic::learner::testing {

LearnerOptions FastOptions(const std::string& dir, uint64_t min_samples) {
  LearnerOptions o;
  o.dir = dir;
  o.ingest_endpoint = "tcp://127.0.0.1:*";
  o.publish_endpoint = "tcp://127.0.0.1:*";
  o.reports_endpoint = "";
  o.hidden = {16};
  o.threads = 1;
  o.min_samples = min_samples;
  o.capacity = 1'000'000;
  o.stats_every_s = 0;
  o.final_wait_s = 0;  // --exit-when-done runs without a subscriber exit at once
  return o;
}

proto::Transition MakeTransition(uint64_t actor_id, uint64_t trial_id, uint32_t step,
                                 int num_features) {
  proto::Transition t;
  t.set_schema_version(proto::kSchemaVersion);
  for (int f = 0; f < num_features; ++f) {
    t.add_features(static_cast<float>(std::sin(0.1 * step + 0.7 * f + 0.3 * trial_id)));
  }
  t.set_profile(proto::FEATURE_PROFILE_PAPER);
  // The action is a function of the first feature: a tiny network can learn it.
  const float x = t.features(0);
  const int action = x < -0.5f ? 0 : x < 0.0f ? 1 : x < 0.5f ? 3 : 0;
  t.set_action(static_cast<proto::ActionType>(action));
  const float params[6] = {50 + 40 * x, 90 * x, -45 * x, 0, 80, 30 * x};
  for (float p : params) t.add_params(p);
  t.set_actor_id(actor_id);
  t.set_trial_id(trial_id);
  t.set_step(step);
  t.set_teacher(proto::TEACHER_STOCHASTIC);
  t.set_task(proto::TASK_EMPTY_GOAL);
  return t;
}

proto::TransitionBatch MakeBatch(uint64_t actor_id, uint64_t sequence, int n,
                                 uint64_t first_trial, int num_features) {
  proto::TransitionBatch b;
  b.set_schema_version(proto::kSchemaVersion);
  b.set_actor_id(actor_id);
  b.set_sequence(sequence);
  for (int i = 0; i < n; ++i) {
    *b.add_transitions() = MakeTransition(actor_id, first_trial + static_cast<uint64_t>(i / 50),
                                          static_cast<uint32_t>(i % 50), num_features);
  }
  return b;
}

proto::ActorToLearner HelloMessage(uint64_t actor_id, uint32_t feature_size, const Peer& peer) {
  proto::ActorToLearner m;
  proto::Hello& h = *m.mutable_hello();
  h.set_schema_version(proto::kSchemaVersion);
  h.set_actor_id(actor_id);
  h.set_role("actor");
  h.set_host(peer.host);
  h.set_pid(peer.pid != 0 ? peer.pid : static_cast<uint32_t>(getpid()));
  h.set_instance(peer.instance);
  h.set_task(proto::TASK_EMPTY_GOAL);
  h.set_profile(proto::FEATURE_PROFILE_PAPER);
  h.set_feature_size(feature_size);
  return m;
}

proto::ActorToLearner BatchMessage(const proto::TransitionBatch& batch) {
  proto::ActorToLearner m;
  *m.mutable_batch() = batch;
  return m;
}

namespace {

transport::Socket ConnectedDealer(transport::Context& context, const std::string& endpoint,
                                  const std::string& routing_id) {
  transport::SocketOptions o;
  o.routing_id = routing_id;
  auto s = transport::Socket::Create(context, transport::SocketType::kDealer, o);
  if (!s.ok()) {
    ADD_FAILURE() << s.status().ToString();
    std::abort();
  }
  Status st = s->Connect(endpoint);
  EXPECT_OK(st);
  return std::move(*s);
}

}  // namespace

FakeActor::FakeActor(transport::Context& context, const std::string& endpoint,
                     const std::string& routing_id)
    : socket_(ConnectedDealer(context, endpoint, routing_id)) {}

void FakeActor::Send(const proto::ActorToLearner& message) {
  SendFrames({message.SerializeAsString()});
}

void FakeActor::SendFrames(const std::vector<std::string>& frames) {
  transport::Message m;
  for (const std::string& f : frames) m.Add(std::string_view(f));
  auto sent = socket_.Send(m, transport::Wait::kBlock);
  ASSERT_TRUE(sent.ok() && *sent) << sent.status().ToString();
}

std::optional<proto::Ack> FakeActor::NextAck(std::chrono::milliseconds timeout) {
  auto in = socket_.Recv(timeout);
  if (!in.ok() || !in->has_value()) return std::nullopt;
  auto decoded = proto::Decode<proto::LearnerToActor>((**in).frame(0));
  EXPECT_OK(decoded);
  if (!decoded.ok()) return std::nullopt;
  return decoded->ack();
}

proto::Ack FakeActor::SayHello(uint64_t actor_id, uint32_t feature_size, const Peer& peer) {
  Send(HelloMessage(actor_id, feature_size, peer));
  auto ack = NextAck();
  EXPECT_TRUE(ack.has_value()) << "no Ack for the Hello";
  return ack.value_or(proto::Ack());
}

proto::Ack FakeActor::Deliver(const proto::TransitionBatch& batch) {
  Send(BatchMessage(batch));
  auto ack = NextAck();
  EXPECT_TRUE(ack.has_value()) << "no Ack for batch " << batch.sequence();
  return ack.value_or(proto::Ack());
}

std::optional<proto::Ack> FakeActor::SayBye(uint64_t actor_id, std::chrono::milliseconds timeout) {
  proto::ActorToLearner m;
  m.mutable_bye()->set_schema_version(proto::kSchemaVersion);
  m.mutable_bye()->set_actor_id(actor_id);
  Send(m);
  return NextAck(timeout);
}

std::vector<proto::DatasetRecord> ReadLog(const std::string& path) {
  std::vector<proto::DatasetRecord> records;
  Status st = storage::ReadDatasetLog(
      path,
      [&](const proto::DatasetRecord& r) {
        records.push_back(r);
        return Status::Ok();
      },
      nullptr);
  EXPECT_OK(st);
  return records;
}

}  // namespace mimic::learner::testing
