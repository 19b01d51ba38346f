#include "common/net/inference.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "common/net/loss.h"
#include "proto/mimic.pb.h"

namespace mimic::net {

Result<InferenceNet> InferenceNet::FromSnapshot(const proto::WeightSnapshot& snapshot,
                                                int expected_input_size, int max_batch) {
  if (max_batch < 1) return Status::InvalidArgument("inference max batch must be >= 1");
  Result<Network> net = ReadSnapshot(snapshot);
  if (!net.ok()) return net.status();
  if (expected_input_size > 0 && net->spec().input_size != expected_input_size) {
    return Status::InvalidArgument(
        "snapshot network takes " + std::to_string(net->spec().input_size) +
        " features, the policy provides " + std::to_string(expected_input_size));
  }
  return InferenceNet(std::move(*net), InfoOf(snapshot), max_batch);
}

InferenceNet InferenceNet::FromNetwork(Network network, SnapshotInfo info, int max_batch) {
  return InferenceNet(std::move(network), info, max_batch);
}

const float* InferenceNet::Run(const float* features, int n) {
  std::memcpy(workspace_.input(), features,
              static_cast<size_t>(n) * static_cast<size_t>(input_size()) * sizeof(float));
  ForwardOutputs(network_, workspace_, n);
  return workspace_.outputs();
}

Decision InferenceNet::Decide(const float* outputs, const OutputLayout& layout,
                              const float* features) {
  Decision d;
  d.action = static_cast<world::ActionType>(ArgmaxAction(outputs));
  for (int j = 0; j < kNumParams; ++j) {
    const float lo = static_cast<float>(world::kParamRanges[j].lo);
    const float hi = static_cast<float>(world::kParamRanges[j].hi);
    const float v = outputs[kNumActions + j];
    if (IsDirectionSlot(j)) {
      // An infinite direction has no angle: 0, as a NaN.
      d.params[j] = std::isfinite(v) ? static_cast<float>(WrapDegrees(v)) : 0.0f;
    } else {
      d.params[j] = std::isnan(v) ? std::clamp(0.0f, lo, hi) : std::clamp(v, lo, hi);
    }
  }
  if (layout.kick_direction_bins > 0) {
    d.params[world::kKickDirection] = static_cast<float>(DecodeKickDirection(outputs, layout));
  }
  if (layout.kick_power_bins > 0) {
    d.params[world::kKickPower] = static_cast<float>(DecodeKickPower(outputs, layout));
  }
  if (layout.kick_direction_frame != KickDirectionFrame::kBody) {
    float& direction = d.params[world::kKickDirection];
    direction = static_cast<float>(WrapDegrees(direction + KickFrameDirection(features, layout)));
  }
  return d;
}

Decision InferenceNet::Act(const float* features) {
  return Decide(Run(features, 1), spec().outputs(), features);
}

void InferenceNet::ActBatch(const float* features, int n, Decision* out) {
  const int cap = workspace_.capacity();
  for (int start = 0; start < n; start += cap) {
    const int m = std::min(cap, n - start);
    const float* o = Run(features + static_cast<size_t>(start) * input_size(), m);
    const size_t stride = static_cast<size_t>(workspace_.output_size());
    for (int j = 0; j < m; ++j) {
      const float* x = features + static_cast<size_t>(start + j) * input_size();
      out[start + j] = Decide(o + j * stride, spec().outputs(), x);
    }
  }
}

void InferenceNet::Outputs(const float* features, int n, float* out) {
  const int cap = workspace_.capacity();
  for (int start = 0; start < n; start += cap) {
    const int m = std::min(cap, n - start);
    const float* o = Run(features + static_cast<size_t>(start) * input_size(), m);
    const size_t stride = static_cast<size_t>(workspace_.output_size());
    std::memcpy(out + static_cast<size_t>(start) * stride, o,
                static_cast<size_t>(m) * stride * sizeof(float));
  }
}

}  // namespace mimic::net
