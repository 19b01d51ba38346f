#include "common/transport/snapshot_feed.h"

#include <spdlog/spdlog.h>

#include "common/core/logging.h"
#include "proto/codec.h"

namespace mimic::transport {
namespace {

// At most this many messages per drain, so a flood cannot hold the caller forever.
constexpr int kMaxDrain = 1000;

}  // namespace

Result<SnapshotFeed> SnapshotFeed::Connect(Context& context, const std::string& endpoint,
                                           const CurveOptions& curve, int queue) {
  auto resolved = ResolveEndpoint(endpoint);
  if (!resolved.ok()) return resolved.status();
  if (curve.role == CurveOptions::Role::kNone && !IsLoopbackOnly(*resolved)) {
    spdlog::warn("event=insecure_connect endpoint={} curve=off risk={}", *resolved,
                 LogValue("whoever answers there chooses the snapshots this process plays"));
  }
  SocketOptions sub;
  sub.recv_hwm = queue;
  sub.curve = curve;
  auto socket = Socket::Create(context, SocketType::kSub, sub);
  if (!socket.ok()) return socket.status();
  MIMIC_RETURN_IF_ERROR(socket->Subscribe(kSnapshotTopic));
  MIMIC_RETURN_IF_ERROR(socket->Connect(*resolved));
  return SnapshotFeed(std::move(*socket), *resolved);
}

Result<std::optional<proto::WeightSnapshot>> SnapshotFeed::TakeNewest(
    const std::function<void(const std::string&)>& on_garbage) {
  auto all = TakeAll(on_garbage);
  if (!all.ok()) return all.status();
  if (all->empty()) return std::optional<proto::WeightSnapshot>();
  counters_.superseded += all->size() - 1;
  return std::optional<proto::WeightSnapshot>(std::move(all->back()));
}

Result<std::vector<proto::WeightSnapshot>> SnapshotFeed::TakeAll(
    const std::function<void(const std::string&)>& on_garbage) {
  const auto garbage = [&](const std::string& reason) {
    ++counters_.garbage;
    if (on_garbage) on_garbage(reason);
  };
  std::vector<proto::WeightSnapshot> taken;
  proto::WeightSnapshot candidate;
  for (int i = 0; i < kMaxDrain; ++i) {
    auto received = socket_.Recv(Wait::kDontWait);
    if (!received.ok()) {
      if (received.status().code() != Status::Code::kInvalidArgument) return received.status();
      garbage(received.status().message());  // oversized or too many frames: dropped
      continue;
    }
    if (!received->has_value()) break;
    const Message& m = **received;
    if (m.size() != 2 || m.frame(0) != kSnapshotTopic) {
      garbage("not a [snapshot, WeightSnapshot] message (" + std::to_string(m.size()) + " frames)");
      continue;
    }
    if (Status st = proto::DecodeInto(m.frame(1), &candidate); !st.ok()) {
      garbage(st.message());
      continue;
    }
    ++counters_.received;
    taken.push_back(std::move(candidate));
    candidate = proto::WeightSnapshot();
  }
  return taken;
}

}  // namespace mimic::transport
