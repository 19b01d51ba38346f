// Delivery's timers on a ManualClock: the Hello retry, the ack timeout that renews the connection
// and doubles its next wait, the reset after an Ack, and the idle heartbeat, each checked on the
// exact millisecond. Nothing here sleeps; the only waits are for messages on the socket.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <utility>

#include "actor/delivery.h"
#include "actor/hello.h"
#include "common/core/clock.h"
#include "proto/codec.h"
#include "tests/testing/status.h"

namespace mimic::actor {
namespace {

using std::chrono::milliseconds;

constexpr uint64_t kActor = 7;
constexpr milliseconds kAckTimeout{5000};
constexpr milliseconds kHelloTimeout{1000};
constexpr milliseconds kHeartbeat{2000};
constexpr milliseconds kNoHeartbeat{3'600'000};  // for the tests of the other timers

// The learner's side, driven by hand: a ROUTER on inproc.
class HandLearner {
 public:
  explicit HandLearner(transport::Context& context) {
    auto socket = transport::Socket::Create(context, transport::SocketType::kRouter);
    EXPECT_OK(socket);
    socket_.emplace(std::move(*socket));
    EXPECT_OK(socket_->Bind(kEndpoint));
  }

  // The next message from the actor (waiting for it to arrive), with its peer.
  std::pair<std::string, proto::ActorToLearner> Next() {
    auto m = socket_->Recv(milliseconds(5000));
    EXPECT_OK(m);
    if (!m.ok() || !m->has_value() || (**m).size() != 2) {
      ADD_FAILURE() << "no message from the actor";
      return {};
    }
    auto decoded = proto::Decode<proto::ActorToLearner>((**m).frame(1));
    EXPECT_OK(decoded);
    return {std::string((**m).frame(0)), decoded.ok() ? *decoded : proto::ActorToLearner()};
  }
  // Takes whatever has arrived.
  void Drain() {
    for (;;) {
      auto m = socket_->Recv(milliseconds(50));
      if (!m.ok() || !m->has_value()) return;
    }
  }
  // Nothing more has arrived.
  bool Quiet() {
    auto m = socket_->Recv(milliseconds(50));
    return m.ok() && !m->has_value();
  }
  void Ack(const std::string& peer, uint64_t sequence) {
    proto::Ack ack;
    ack.set_accepted(true);
    Reply(peer, sequence, ack);
  }
  // Sends `ack` (accepted or not, with what the test set) for `sequence`.
  void Reply(const std::string& peer, uint64_t sequence, proto::Ack fields) {
    proto::LearnerToActor reply;
    proto::Ack* ack = reply.mutable_ack();
    *ack = std::move(fields);
    ack->set_schema_version(proto::kSchemaVersion);
    ack->set_actor_id(kActor);
    ack->set_sequence(sequence);
    std::string bytes;
    ASSERT_OK(proto::Encode(reply, &bytes));
    ASSERT_OK(socket_->Send({peer, bytes}));
  }

  static constexpr const char* kEndpoint = "inproc://delivery-timers";

 private:
  std::optional<transport::Socket> socket_;
};

proto::TransitionBatch Batch(uint64_t sequence) {
  proto::TransitionBatch b;
  b.set_schema_version(proto::kSchemaVersion);
  b.set_actor_id(kActor);
  b.set_sequence(sequence);
  return b;
}

class DeliveryTimers : public ::testing::Test {
 protected:
  void SetUp() override { Create(kNoHeartbeat); }

  void Create(milliseconds heartbeat, milliseconds connect_timeout = milliseconds(0)) {
    DeliveryOptions o;
    o.connect_timeout = connect_timeout;
    o.endpoint = HandLearner::kEndpoint;
    o.hello = MakeHello(kActor, "test", {});
    o.ack_timeout = kAckTimeout;
    o.hello_timeout = kHelloTimeout;
    o.heartbeat_interval = heartbeat;
    o.clock = &clock_;
    auto d = Delivery::Create(context_, o);
    ASSERT_OK(d);
    delivery_ = std::move(*d);
  }

  // Pumps (without waiting on the clock) until the Delivery is connected: the learner answers
  // the Hello it receives with `stored`.
  void Handshake(uint64_t stored = 0) {
    ASSERT_OK(delivery_->Pump(milliseconds(0)));
    auto [peer, hello] = learner_.Next();
    ASSERT_TRUE(hello.has_hello());
    peer_ = peer;
    learner_.Ack(peer, stored);
    for (int i = 0; i < 100 && !delivery_->connected(); ++i) {
      ASSERT_OK(delivery_->Pump(milliseconds(20)));
    }
    ASSERT_TRUE(delivery_->connected());
  }

  void Advance(milliseconds d) {
    clock_.Advance(d);
    ASSERT_OK(delivery_->Pump(milliseconds(0)));
  }

  transport::Context context_;
  HandLearner learner_{context_};
  ManualClock clock_;
  std::unique_ptr<Delivery> delivery_;
  std::string peer_;
};

TEST_F(DeliveryTimers, TheHelloCarriesTheQueueBoundAndTheProcessInstance) {
  ASSERT_OK(delivery_->Pump(milliseconds(0)));
  const proto::ActorToLearner hello = learner_.Next().second;
  ASSERT_TRUE(hello.has_hello());
  EXPECT_EQ(hello.hello().max_queue(), 64u);  // DeliveryOptions::max_queue
  EXPECT_NE(hello.hello().instance(), 0u);
  EXPECT_EQ(hello.hello().instance(), MakeHello(1, "other", {}).instance());  // one per process
}

TEST_F(DeliveryTimers, AHelloWithoutReplyIsSentAgainAfterTheHelloTimeout) {
  ASSERT_OK(delivery_->Pump(milliseconds(0)));
  ASSERT_TRUE(learner_.Next().second.has_hello());
  Advance(kHelloTimeout - milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 0u);
  EXPECT_TRUE(learner_.Quiet());
  Advance(milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 1u);
  EXPECT_TRUE(learner_.Next().second.has_hello());  // on the fresh socket
  EXPECT_FALSE(delivery_->connected());
}

// Hellos that nobody answers are warned of (event=no_learner) after 5 s and then every 30 s, not
// at each retry; once the learner answers, no more.
TEST_F(DeliveryTimers, UnansweredHellosAreWarnedOfAfterFiveSecondsThenEveryThirty) {
  ASSERT_OK(delivery_->Pump(milliseconds(0)));
  ASSERT_TRUE(learner_.Next().second.has_hello());
  for (int s = 0; s < 4; ++s) Advance(kHelloTimeout);  // 4 s: retried, not yet warned of
  EXPECT_EQ(delivery_->counters().no_learner_warnings, 0u);
  Advance(kHelloTimeout);  // 5 s
  EXPECT_EQ(delivery_->counters().no_learner_warnings, 1u);
  for (int s = 0; s < 29; ++s) Advance(kHelloTimeout);  // 34 s
  EXPECT_EQ(delivery_->counters().no_learner_warnings, 1u);
  Advance(kHelloTimeout);  // 35 s
  EXPECT_EQ(delivery_->counters().no_learner_warnings, 2u);
  EXPECT_GE(delivery_->counters().reconnects, 30u);  // it kept saying Hello meanwhile

  // The learner answers the next Hello (the earlier ones came from sockets since closed).
  learner_.Drain();
  Advance(kHelloTimeout);  // 36 s: a fresh socket says Hello
  const auto [peer, hello] = learner_.Next();
  ASSERT_TRUE(hello.has_hello());
  learner_.Ack(peer, 0);
  for (int i = 0; i < 100 && !delivery_->connected(); ++i) {
    ASSERT_OK(delivery_->Pump(milliseconds(20)));
  }
  ASSERT_TRUE(delivery_->connected());
  for (int s = 0; s < 40; ++s) Advance(kHelloTimeout);
  EXPECT_EQ(delivery_->counters().no_learner_warnings, 2u);
}

TEST_F(DeliveryTimers, AMissingAckRenewsTheConnectionAndDoublesTheNextWait) {
  Handshake();
  ASSERT_OK(delivery_->Enqueue(Batch(1)));
  ASSERT_EQ(learner_.Next().second.batch().sequence(), 1u);  // sent at once, never acked

  Advance(kAckTimeout - milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 0u);
  Advance(milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 1u);
  // The fresh connection says Hello; the learner stored nothing, so the batch goes again.
  Handshake(/*stored=*/0);
  EXPECT_EQ(learner_.Next().second.batch().sequence(), 1u);
  EXPECT_EQ(delivery_->counters().resent, 1u);

  // Still no Ack: the wait is twice as long now.
  Advance(kAckTimeout);
  EXPECT_EQ(delivery_->counters().reconnects, 1u);
  Advance(kAckTimeout - milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 1u);
  Advance(milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 2u);
}

TEST_F(DeliveryTimers, AnAckBringsTheWaitBackToTheAckTimeout) {
  Handshake();
  ASSERT_OK(delivery_->Enqueue(Batch(1)));
  ASSERT_EQ(learner_.Next().second.batch().sequence(), 1u);
  Advance(kAckTimeout);  // renewed; the next wait is doubled
  ASSERT_EQ(delivery_->counters().reconnects, 1u);
  Handshake(0);
  ASSERT_EQ(learner_.Next().second.batch().sequence(), 1u);
  learner_.Ack(peer_, 1);
  for (int i = 0; i < 100 && !delivery_->idle(); ++i) ASSERT_OK(delivery_->Pump(milliseconds(20)));
  ASSERT_TRUE(delivery_->idle());
  EXPECT_EQ(delivery_->counters().acked, 1u);

  ASSERT_OK(delivery_->Enqueue(Batch(2)));
  ASSERT_EQ(learner_.Next().second.batch().sequence(), 2u);
  Advance(kAckTimeout - milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 1u);
  Advance(milliseconds(1));
  EXPECT_EQ(delivery_->counters().reconnects, 2u);  // after one ack timeout, not two
}

TEST_F(DeliveryTimers, AnIdleConnectionSendsAHeartbeatEveryInterval) {
  Create(kHeartbeat);
  Handshake();
  Advance(kHeartbeat - milliseconds(1));
  EXPECT_EQ(delivery_->counters().heartbeats, 0u);
  EXPECT_TRUE(learner_.Quiet());
  Advance(milliseconds(1));
  EXPECT_EQ(delivery_->counters().heartbeats, 1u);
  const proto::ActorToLearner beat = learner_.Next().second;
  ASSERT_TRUE(beat.has_heartbeat());
  EXPECT_EQ(beat.heartbeat().actor_id(), kActor);
  Advance(kHeartbeat);
  EXPECT_EQ(delivery_->counters().heartbeats, 2u);
  EXPECT_EQ(delivery_->counters().reconnects, 0u);  // heartbeats need no answer
}

// --connect-timeout: Hellos unanswered for that long make Pump fail, naming the endpoint, and
// the Delivery says it gave up; a second less is still waiting.
TEST_F(DeliveryTimers, UnansweredHellosGiveUpAfterTheConnectTimeout) {
  Create(kNoHeartbeat, milliseconds(10'000));
  ASSERT_OK(delivery_->Pump(milliseconds(0)));
  for (int s = 0; s < 9; ++s) Advance(kHelloTimeout);  // 9 s: still trying
  EXPECT_FALSE(delivery_->gave_up());
  clock_.Advance(kHelloTimeout);  // 10 s
  const Status st = delivery_->Pump(milliseconds(0));
  EXPECT_EQ(st.code(), Status::Code::kUnavailable);
  EXPECT_NE(st.message().find(HandLearner::kEndpoint), std::string::npos) << st.ToString();
  EXPECT_NE(st.message().find("--connect-timeout"), std::string::npos) << st.ToString();
  EXPECT_TRUE(delivery_->gave_up());
  // ConnectUntil does not try on after giving up.
  auto reply = delivery_->ConnectUntil([] { return false; });
  EXPECT_FALSE(reply.ok());
}

// The timeout counts from the first unanswered Hello after the learner was lost, not from the
// start: a long connected stretch does not use it up.
TEST_F(DeliveryTimers, TheConnectTimeoutCountsFromTheLostConnection) {
  Create(kNoHeartbeat, milliseconds(10'000));
  Handshake();
  for (int s = 0; s < 30; ++s) Advance(kHelloTimeout);  // 30 s connected and idle
  ASSERT_OK(delivery_->Enqueue(Batch(1)));
  ASSERT_EQ(learner_.Next().second.batch().sequence(), 1u);  // never acked: the learner is gone
  Advance(kAckTimeout);  // renewed: Hellos from now on go unanswered
  ASSERT_EQ(delivery_->counters().reconnects, 1u);
  for (int s = 0; s < 9; ++s) Advance(kHelloTimeout);
  EXPECT_FALSE(delivery_->gave_up());
  clock_.Advance(kHelloTimeout);
  EXPECT_EQ(delivery_->Pump(milliseconds(0)).code(), Status::Code::kUnavailable);
  EXPECT_TRUE(delivery_->gave_up());
}

// A batch refused as collection_done (the learner's --stop-after-tuples is reached) leaves the
// queue without being resent, is not counted as a refusal, and tells the learner's view.
TEST_F(DeliveryTimers, ACollectionDoneRefusalIsDroppedAndNotCountedAsRefused) {
  Handshake();
  ASSERT_OK(delivery_->Enqueue(Batch(1)));
  ASSERT_EQ(learner_.Next().second.batch().sequence(), 1u);
  proto::Ack done;
  done.set_accepted(false);
  done.set_error("collection_done: the learner collected its 3000 tuples");
  done.set_dataset_size(3072);
  done.set_collect_until(3000);
  learner_.Reply(peer_, 1, done);
  for (int i = 0; i < 100 && !delivery_->idle(); ++i) ASSERT_OK(delivery_->Pump(milliseconds(20)));
  EXPECT_TRUE(delivery_->idle());
  EXPECT_EQ(delivery_->counters().refused, 0u);
  EXPECT_EQ(delivery_->counters().collection_done, 1u);
  EXPECT_EQ(delivery_->learner_view().collect_until, 3000u);
  EXPECT_EQ(delivery_->learner_view().dataset_size, 3072u);
  Advance(kAckTimeout);
  EXPECT_EQ(delivery_->counters().resent, 0u);
}

}  // namespace
}  // namespace mimic::actor
