// The learner's weight snapshots as a subscriber sees them: a SUB socket on topic "snapshot"
// (proto/mimic.proto) from which every waiting message is taken at once and only the newest valid
// WeightSnapshot kept. Used by the evaluator daemon and by DAgger actors.
//
// A message that is not [topic, WeightSnapshot] (wrong frame count or topic, bytes that do not
// decode, a frame over the socket's limit) is dropped and counted, and on_garbage hears why; the
// feed carries on. Whether the network inside fits is the caller's to check.
//
// Thread safety: one thread at a time.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/core/status.h"
#include "common/transport/zmq_socket.h"
#include "proto/mimic.pb.h"

namespace mimic::transport {

struct SnapshotFeedCounters {
  uint64_t received = 0;    // valid snapshots taken
  uint64_t superseded = 0;  // of those, dropped by TakeNewest because a newer one came with it
  uint64_t garbage = 0;     // messages that were not a valid snapshot
};

class SnapshotFeed {
 public:
  // Subscribes and connects to `endpoint` (host:port or a ZeroMQ endpoint). Warns
  // (event=insecure_connect) when CURVE is off and the endpoint is not loopback. queue: the
  // socket's receive high-water mark, in snapshots.
  static Result<SnapshotFeed> Connect(Context& context, const std::string& endpoint,
                                      const CurveOptions& curve, int queue = 16);

  // Takes every message waiting, without waiting; the newest valid snapshot, or nullopt.
  // Errors: the socket's (kUnavailable after Context::Shutdown).
  Result<std::optional<proto::WeightSnapshot>> TakeNewest(
      const std::function<void(const std::string& reason)>& on_garbage = {});
  // Takes every message waiting, without waiting; every valid snapshot, oldest first (none is
  // counted superseded: the caller decides which to keep).
  Result<std::vector<proto::WeightSnapshot>> TakeAll(
      const std::function<void(const std::string& reason)>& on_garbage = {});

  Socket& socket() { return socket_; }  // for a Poller
  const std::string& endpoint() const { return endpoint_; }
  const SnapshotFeedCounters& counters() const { return counters_; }

 private:
  SnapshotFeed(Socket socket, std::string endpoint)
      : socket_(std::move(socket)), endpoint_(std::move(endpoint)) {}
  Socket socket_;
  std::string endpoint_;
  SnapshotFeedCounters counters_;
};

}  // namespace mimic::transport
