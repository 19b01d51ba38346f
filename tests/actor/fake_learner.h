// A small in-test learner: a ROUTER in its own thread that speaks the learner's side of the
// actor stream (docs/SERVICE.md: session ids, assigned actor ids for a Hello without one, Byes)
// and can misbehave on demand: drop acks, refuse a batch or the Hello, refuse Hellos as a session
// conflict, forget sessions, send garbage, go away and come back on the same port (what it stored
// survives, as a learner's dataset log does).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/transport/zmq_socket.h"
#include "proto/mimic.pb.h"

namespace mimic::actor::testing {

class FakeLearner {
 public:
  explicit FakeLearner(transport::Context& context);
  ~FakeLearner();

  // Binds (first time: a free port on 127.0.0.1; later: the same one) and serves.
  void Start();
  // Stops serving and closes the socket (a crashed learner).
  void Stop();
  const std::string& endpoint() const { return endpoint_; }

  // Misbehaviour.
  void set_acking(bool on) { acking_ = on; }
  void DropAcks(int n) { drop_acks_ = n; }  // store the next n batches but send no ack for them
  void RefuseSequence(uint64_t sequence);
  // The error text of refusing Acks (default "refused for the test").
  void set_refusal_error(const std::string& error);
  void set_refuse_hello(bool on) { refuse_hello_ = on; }
  // Before answering the next n batches: two undecodable messages and an Ack of a sequence
  // nobody sent.
  void SendGarbage(int n) { garbage_to_send_ = n; }
  // Refuses the next n Hellos as session_conflict, saying sessions lapse after timeout_ms.
  void ConflictHellos(int n, uint32_t timeout_ms) {
    conflict_timeout_ms_ = timeout_ms;
    conflicts_to_send_ = n;
  }
  // Loses the session of the next n connections at their next new batch, as a learner that
  // restarted or let the session lapse: that batch and every later one on the connection are
  // answered unknown_actor, not stored.
  void ForgetSessions(int n) { sessions_to_forget_ = n; }
  // Answers this batch sequence_out_of_window (not stored).
  void set_out_of_window(uint64_t sequence) { out_of_window_ = sequence; }

  // What it holds, in the order stored.
  std::vector<proto::TransitionBatch> Stored() const;
  // Every batch sequence that arrived, duplicates and refused ones included.
  std::vector<uint64_t> Arrivals() const;
  // Trial ids of the stored trial ends, in the order stored.
  std::vector<uint64_t> EndedTrials() const;
  // Sequences stored or refused: 1..n without a gap when delivery is right.
  std::set<uint64_t> Answered() const;
  int hellos() const { return hellos_; }
  int byes() const { return byes_; }
  // The actor ids of the Hellos' Acks, in order (assigned ones included).
  std::vector<uint64_t> HelloActorIds() const;
  int gaps() const { return gaps_; }  // batches that arrived above highest + 1
  int batches_before_hello() const { return before_hello_; }

 private:
  void Serve();
  void Handle(const std::string& peer, std::string_view payload, transport::Socket& socket);

  transport::Context& context_;
  std::string endpoint_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> acking_{true};
  std::atomic<int> drop_acks_{0};
  std::atomic<bool> refuse_hello_{false};
  std::atomic<int> garbage_to_send_{0};
  std::atomic<int> hellos_{0};
  std::atomic<int> byes_{0};
  std::atomic<int> conflicts_to_send_{0};
  std::atomic<uint32_t> conflict_timeout_ms_{0};
  std::atomic<int> sessions_to_forget_{0};
  std::atomic<uint64_t> out_of_window_{0};
  std::atomic<int> gaps_{0};
  std::atomic<int> before_hello_{0};

  mutable std::mutex mu_;
  std::set<uint64_t> refuse_;
  std::string refusal_error_ = "refused for the test";
  std::map<uint64_t, uint64_t> highest_;  // per actor id: highest sequence answered
  std::vector<proto::TransitionBatch> stored_;
  std::vector<uint64_t> arrivals_;
  std::set<uint64_t> answered_;
  std::set<std::string> greeted_;  // peers (routing ids) that said Hello on this run
  std::vector<uint64_t> hello_actor_ids_;
  std::set<std::string> forgotten_;  // connections whose session was lost
  uint64_t last_assigned_ = 100;     // assigned ids: 101, 102, ...
  uint64_t last_session_ = 0;
};

}  // namespace mimic::actor::testing
