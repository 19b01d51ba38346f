// Shared by the single-state inference tests (bf16, int8) and the snapshot test: a network with
// Gaussian weights and biases spread over [-1, 1] (so no layer is all zeros), random states in
// [-1, 1], and the specs beyond the paper's.
#pragma once

#include <vector>

#include "common/core/rng.h"
#include "common/net/network.h"
#include "tests/testing/status.h"

namespace mimic::net::test_nets {

inline Network MakeNetwork(const NetworkSpec& spec, uint64_t seed, float stddev) {
  Result<Network> net = Network::Create(spec);
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(stddev, rng);
  for (const TensorLayout& t : net->layout().tensors()) {
    if (!t.is_bias) continue;
    for (int r = 0; r < t.rows; ++r) {
      net->parameters()[net->layout().Offset(t, r, 0)] = static_cast<float>(rng.Uniform(-1, 1));
    }
  }
  return std::move(*net);
}

// A spec whose kick direction is chosen among `bins` bins (2 x bins outputs after the paper's 10).
inline NetworkSpec Binned(NetworkSpec spec, int bins) {
  spec.kick_direction_bins = bins;
  return spec;
}

// A spec whose kick power is chosen among `bins` bins (2 x bins outputs after any direction bins).
inline NetworkSpec PowerBinned(NetworkSpec spec, int bins) {
  spec.kick_power_bins = bins;
  return spec;
}

// A spec that learns the kick direction from the goal centre's (KickDirectionFrame::kGoal).
inline NetworkSpec GoalFrame(NetworkSpec spec) {
  spec.kick_direction_frame = KickDirectionFrame::kGoal;
  return spec;
}

// The same trunk with the kick direction on a tower of its own.
inline NetworkSpec KickTower(NetworkSpec spec) {
  spec.kind = NetworkKind::kKickTower;
  return spec;
}

inline std::vector<float> RandomState(int n, Rng& rng) {
  std::vector<float> x(static_cast<size_t>(n));
  for (float& v : x) v = static_cast<float>(rng.Uniform(-1, 1));
  return x;
}

}  // namespace mimic::net::test_nets
