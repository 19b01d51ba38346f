// Helpers for the learner tests: valid transitions and batches, a fake actor
// speaking the actor -> learner stream over a DEALER, and reading the dataset log back.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/transport/zmq_socket.h"
#include "learner/options.h"
#include "proto/mimic.pb.h"
#include "tests/testing/files.h"

namespace mimic::learner::testing {

// Scratch folders: the transport tests' TempDir (removed with its contents on destruction).
using test::TempDir;

// Options for a fast in-process learner: the empty-goal task (58 features), hidden 16, free
// loopback ports, no reports endpoint, no training until min_samples.
LearnerOptions FastOptions(const std::string& dir, uint64_t min_samples = 1'000'000'000);

// A valid transition: features in [-1, 1] derived from (trial, step), a teacher action that
// depends on the features (so there is something to learn), parameters within range.
proto::Transition MakeTransition(uint64_t actor_id, uint64_t trial_id, uint32_t step,
                                 int num_features = 58);
// n transitions of actor, trials of 50 steps numbered from first_trial.
proto::TransitionBatch MakeBatch(uint64_t actor_id, uint64_t sequence, int n,
                                 uint64_t first_trial = 0, int num_features = 58);

// Who says Hello: the learner tells processes apart by host, pid and instance.
struct Peer {
  std::string host = "test";
  uint32_t pid = 0;  // 0: this process's
  uint64_t instance = 0;
};

proto::ActorToLearner HelloMessage(uint64_t actor_id, uint32_t feature_size = 58,
                                   const Peer& peer = {});
proto::ActorToLearner BatchMessage(const proto::TransitionBatch& batch);

// An actor's DEALER connected to a learner's ingest endpoint.
class FakeActor {
 public:
  FakeActor(transport::Context& context, const std::string& endpoint,
            const std::string& routing_id = "");
  // Encodes (without the codec's checks, so tests can send invalid messages) and sends.
  void Send(const proto::ActorToLearner& message);
  void SendFrames(const std::vector<std::string>& frames);
  // The next Ack, or nullopt after timeout.
  std::optional<proto::Ack> NextAck(std::chrono::milliseconds timeout = std::chrono::seconds(5));
  // Hello, then its Ack (which must come).
  proto::Ack SayHello(uint64_t actor_id, uint32_t feature_size = 58, const Peer& peer = {});
  // Sends the batch and returns its Ack.
  proto::Ack Deliver(const proto::TransitionBatch& batch);
  // Sends a Bye and returns its Ack (nullopt when none comes within timeout).
  std::optional<proto::Ack> SayBye(uint64_t actor_id,
                                   std::chrono::milliseconds timeout = std::chrono::seconds(5));

 private:
  transport::Socket socket_;
};

// The committed records of a dataset log.
std::vector<proto::DatasetRecord> ReadLog(const std::string& path);

}  // namespace mimic::learner::testing
