// Playing a trained mimic network: the action with the largest logit (lowest index on ties), the
// two powers clamped to their legal ranges (world::kParamRanges) and the four directions wrapped
// onto [-180, 180] (an output of 190 degrees is the direction -170, not 180), for one state or a
// batch. No allocation per call.
//
// Usage:
//   Result<InferenceNet> net = InferenceNet::FromSnapshot(snapshot, /*expected_input_size=*/58);
//   if (!net.ok()) ...  // net.status() says what is wrong with the snapshot
//   Decision d = net->Act(features);  // d.action, d.params[world::kKickPower], ...
//
// Thread safety: Act/ActBatch/Outputs use the instance's scratch, so one instance per thread
// (copies are independent); the const accessors are safe anywhere.
#pragma once

#include <array>
#include <cstdint>

#include "common/core/status.h"
#include "common/net/network.h"
#include "common/net/snapshot.h"
#include "common/world/action.h"

namespace mimic::proto {
class WeightSnapshot;
}

namespace mimic::net {

struct Decision {
  world::ActionType action = world::ActionType::kDash;
  std::array<float, kNumParams> params{};  // every slot in range; only the action's slots matter
};

class InferenceNet {
 public:
  // Validates the snapshot (see ReadSnapshot) and, when expected_input_size > 0, that the network
  // takes that many features (InvalidArgument otherwise: the policy's feature profile and the
  // snapshot disagree). max_batch (>= 1) bounds the scratch; larger batches run in pieces.
  static Result<InferenceNet> FromSnapshot(const proto::WeightSnapshot& snapshot,
                                           int expected_input_size = 0, int max_batch = 64);
  // REQUIRES: max_batch >= 1.
  static InferenceNet FromNetwork(Network network, SnapshotInfo info = {}, int max_batch = 64);

  const NetworkSpec& spec() const { return network_.spec(); }
  int input_size() const { return network_.spec().input_size; }
  const SnapshotInfo& info() const { return info_; }
  const Network& network() const { return network_; }

  // features: input_size() floats.
  Decision Act(const float* features);
  // features: n x input_size() floats, one sample after another; out: n decisions. n >= 0.
  void ActBatch(const float* features, int n, Decision* out);
  // The raw outputs (4 logits, 6 unclamped parameters, then any kick-direction bins, per sample):
  // n x spec().outputs().size() floats.
  void Outputs(const float* features, int n, float* out);

  // The decision of one sample's raw outputs (argmax; powers clamped, directions wrapped; a NaN or
  // infinite parameter becomes the range's value nearest 0). With binned kick directions the kick
  // direction is DecodeKickDirection's, not output 9; in the goal frame it is turned back into
  // the body's with the sample's features (KickFrameDirection), the network's input (unread, and
  // may be null, in the body frame).
  static Decision Decide(const float* outputs, const OutputLayout& layout, const float* features);

 private:
  InferenceNet(Network network, SnapshotInfo info, int max_batch)
      : network_(std::move(network)), info_(info), workspace_(network_, max_batch) {}
  // Runs samples [0, n) of `features` (n <= capacity) and leaves the outputs in the workspace.
  const float* Run(const float* features, int n);

  Network network_;
  SnapshotInfo info_;
  Workspace workspace_;
};

}  // namespace mimic::net
