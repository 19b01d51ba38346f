// mimic-replay: sends a recorded stream (mimic-actor --record) to a learner with the actor's
// delivery (Hello, acks, resends) and waits until every batch is answered. Batches keep their
// recorded sequence numbers, so replaying a stream the learner already stores gives duplicates,
// never a second copy; those at or below the Hello reply's stored sequence are not even sent.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "actor/delivery.h"
#include "common/core/status.h"
#include "common/transport/zmq_socket.h"

namespace mimic::actor {

struct ReplayOptions {
  std::string file;
  std::string learner = "tcp://127.0.0.1:5555";
  // Delivers under this actor id instead of the recorded one (batches, transitions, trial ends).
  std::optional<uint64_t> actor_id;
  size_t queue = 64;
  std::chrono::milliseconds shutdown_grace{2000};
  DeliveryOptions delivery;  // timeouts; endpoint, hello and max_queue are filled in
};

struct ReplayResult {
  uint64_t batches = 0;      // batches read from the file
  uint64_t transitions = 0;  // of those
  uint64_t stored = 0;       // skipped: the learner already had them (Hello reply)
  uint64_t out_of_order = 0; // skipped: a sequence not above the one before (an appended restart)
  uint64_t bad_frames = 0;   // frames that were not valid batches
  bool complete = false;     // every batch read was answered (false after a stop)
  DeliveryCounters delivery;
};

// Reads the file and delivers it; stop() (e.g. mimic::ShutdownRequested) ends it early after
// delivering for up to shutdown_grace.
Result<ReplayResult> Replay(transport::Context& context, const ReplayOptions& options,
                            const StopFn& stop);

}  // namespace mimic::actor
