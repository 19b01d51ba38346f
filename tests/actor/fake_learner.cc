#include "tests/actor/fake_learner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "proto/codec.h"
#include "tests/testing/status.h"

namespace mimic::actor::testing {

FakeLearner::FakeLearner(transport::Context& context) : context_(context) {}

FakeLearner::~FakeLearner() { Stop(); }

void FakeLearner::RefuseSequence(uint64_t sequence) {
  std::lock_guard<std::mutex> lock(mu_);
  refuse_.insert(sequence);
}

void FakeLearner::set_refusal_error(const std::string& error) {
  std::lock_guard<std::mutex> lock(mu_);
  refusal_error_ = error;
}

void FakeLearner::Start() {
  ASSERT_FALSE(running_);
  auto socket = transport::Socket::Create(context_, transport::SocketType::kRouter);
  ASSERT_OK(socket);
  const std::string where = endpoint_.empty() ? "tcp://127.0.0.1:*" : endpoint_;
  // The port of a just-closed socket can take a moment to come free.
  Status bound;
  for (int i = 0; i < 100; ++i) {
    bound = socket->Bind(where);
    if (bound.ok()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_OK(bound);
  endpoint_ = *socket->LastEndpoint();
  {
    std::lock_guard<std::mutex> lock(mu_);
    greeted_.clear();
  }
  running_ = true;
  thread_ = std::thread([this, s = std::move(*socket)]() mutable {
    transport::Poller poller;
    poller.Add(s);
    while (running_) {
      auto ready = poller.Wait(std::chrono::milliseconds(5));
      if (!ready.ok() || *ready == 0) continue;
      while (true) {
        auto m = s.Recv();
        if (!m.ok() || !m->has_value()) break;
        const transport::Message& msg = **m;
        if (msg.size() != 2) continue;
        Handle(std::string(msg.frame(0)), msg.frame(1), s);
      }
    }
  });
}

void FakeLearner::Stop() {
  if (!running_) return;
  running_ = false;
  thread_.join();
}

void FakeLearner::Handle(const std::string& peer, std::string_view payload,
                         transport::Socket& socket) {
  auto in = proto::Decode<proto::ActorToLearner>(payload);
  if (!in.ok()) return;
  // Garbage goes to a peer that has said Hello, so its Hello's reply is not the garbage.
  for (; garbage_to_send_ > 0 && !in->has_hello(); --garbage_to_send_) {
    (void)socket.Send({peer, "\xff\x01garbage"});
    (void)socket.Send({peer, "", "two frames"});
    proto::LearnerToActor stray;  // a well-formed Ack of a batch nobody sent
    stray.mutable_ack()->set_schema_version(proto::kSchemaVersion);
    stray.mutable_ack()->set_actor_id(in->has_batch() ? in->batch().actor_id() : 0);
    stray.mutable_ack()->set_sequence(1u << 30);
    stray.mutable_ack()->set_accepted(true);
    (void)socket.Send({peer, stray.SerializeAsString()});
  }
  proto::LearnerToActor out;
  proto::Ack* ack = out.mutable_ack();
  ack->set_schema_version(proto::kSchemaVersion);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (in->has_hello()) {
      ++hellos_;
      uint64_t actor = in->hello().actor_id();
      if (actor == 0) actor = ++last_assigned_;
      ack->set_actor_id(actor);
      ack->set_session_timeout_ms(1000);
      if (conflicts_to_send_ > 0) {
        --conflicts_to_send_;
        ack->set_accepted(false);
        ack->set_session_timeout_ms(conflict_timeout_ms_);
        ack->set_error("session_conflict: actor " + std::to_string(actor) +
                       " has a live session from host=other pid=1 (refused for the test)");
      } else {
        greeted_.insert(peer);
        hello_actor_ids_.push_back(actor);
        ack->set_accepted(!refuse_hello_);
        if (refuse_hello_) ack->set_error(refusal_error_);
        ack->set_session_id(++last_session_);
        ack->set_sequence_window(1024);
      }
      ack->set_sequence(highest_[actor]);
      uint64_t next_trial = 0;
      for (const auto& b : stored_) {
        if (b.actor_id() != actor) continue;
        for (const auto& t : b.transitions()) next_trial = std::max(next_trial, t.trial_id() + 1);
        for (const auto& e : b.trial_ends()) next_trial = std::max(next_trial, e.trial_id() + 1);
      }
      ack->set_next_trial_id(next_trial);
    } else if (in->has_bye()) {
      ++byes_;
      if (!greeted_.count(peer)) return;  // no session: no answer
      greeted_.erase(peer);
      ack->set_actor_id(in->bye().actor_id());
      ack->set_accepted(true);
      ack->set_session_ended(true);
    } else if (in->has_batch()) {
      const proto::TransitionBatch& b = in->batch();
      if (!greeted_.count(peer)) ++before_hello_;
      arrivals_.push_back(b.sequence());
      uint64_t& highest = highest_[b.actor_id()];
      ack->set_actor_id(b.actor_id());
      ack->set_sequence(b.sequence());
      if (sessions_to_forget_ > 0 && b.sequence() > highest && !forgotten_.count(peer)) {
        --sessions_to_forget_;
        forgotten_.insert(peer);
      }
      if (forgotten_.count(peer)) {
        ack->set_accepted(false);
        ack->set_error("unknown_actor: no session on this connection (for the test)");
      } else if (out_of_window_ != 0 && b.sequence() == out_of_window_) {
        ack->set_accepted(false);
        ack->set_error("sequence_out_of_window: batch " + std::to_string(b.sequence()) +
                       " is out of the window (for the test)");
      } else if (b.sequence() <= highest) {
        ack->set_accepted(true);
        ack->set_duplicate(true);
      } else {
        if (b.sequence() != highest + 1) ++gaps_;
        highest = b.sequence();
        answered_.insert(b.sequence());
        if (refuse_.count(b.sequence())) {
          ack->set_accepted(false);
          ack->set_error(refusal_error_);
        } else {
          ack->set_accepted(true);
          stored_.push_back(b);
        }
      }
    } else {
      return;  // heartbeats get no answer
    }
  }
  if (!acking_) return;
  if (in->has_batch() && drop_acks_ > 0) {
    --drop_acks_;
    return;
  }
  std::string bytes;
  ASSERT_OK(proto::Encode(out, &bytes));
  (void)socket.Send({peer, bytes});
}

std::vector<proto::TransitionBatch> FakeLearner::Stored() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stored_;
}

std::vector<uint64_t> FakeLearner::HelloActorIds() const {
  std::lock_guard<std::mutex> lock(mu_);
  return hello_actor_ids_;
}

std::vector<uint64_t> FakeLearner::Arrivals() const {
  std::lock_guard<std::mutex> lock(mu_);
  return arrivals_;
}

std::vector<uint64_t> FakeLearner::EndedTrials() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<uint64_t> ended;
  for (const auto& b : stored_) {
    for (const auto& e : b.trial_ends()) ended.push_back(e.trial_id());
  }
  return ended;
}

std::set<uint64_t> FakeLearner::Answered() const {
  std::lock_guard<std::mutex> lock(mu_);
  return answered_;
}

}  // namespace mimic::actor::testing
