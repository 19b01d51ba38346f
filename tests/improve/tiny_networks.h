// Tiny networks the improvement tests share (pa_ddpg_test.cc, mp_dqn_test.cc).
#pragma once

#include <cstdint>

#include "common/core/rng.h"
#include "common/improve/critic.h"
#include "common/net/network.h"
#include "common/world/action.h"
#include "tests/testing/status.h"

namespace mimic::improve {

// A unified mimic network of one hidden layer of 8 over state_size features, Gaussian weights of
// 0.3 from `seed`, with the powers' biases at 50 (the middle of their range, so no clamp is hit:
// Decide's clamp is taken straight through, which finite differences would not see).
inline net::Network TinyMimic(int state_size, uint64_t seed, int direction_bins = 0) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(state_size, {8});
  spec.kick_direction_bins = direction_bins;
  Result<net::Network> net = net::Network::Create(spec);
  EXPECT_OK(net);
  Rng rng(seed);
  net->InitGaussian(0.3f, rng);
  for (const net::TensorLayout& t : net->layout().tensors()) {
    if (t.name != "param.bias") continue;
    net->parameters()[net->layout().Offset(t, world::kDashPower, 0)] = 50.0f;
    net->parameters()[net->layout().Offset(t, world::kKickPower, 0)] = 50.0f;
  }
  return std::move(*net);
}

// The critic's output weights times `by`: Q values far from 0, so gradients are not all tiny.
inline void ScaleCriticOutput(Critic& c, float by) {
  const Critic::Layer& last = c.layers().back();
  for (int i = 0; i < last.in; ++i) c.parameters()[last.weight_offset + i] *= by;
}

}  // namespace mimic::improve
