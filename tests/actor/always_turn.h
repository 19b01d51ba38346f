// A mimic network for the actor's tests that always turns by `turn_degrees`, whatever the
// state: a unified network of the paper's features with linear heads and zero weights, the
// turn's logit and parameter in the biases.
#pragma once

#include <gtest/gtest.h>

#include "common/net/network.h"
#include "tests/testing/status.h"

namespace mimic::actor {

inline net::Network AlwaysTurnNetwork(float turn_degrees) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(58, {});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  Result<net::Network> net = net::Network::Create(spec);
  EXPECT_OK(net);
  for (const net::TensorLayout& t : net->layout().tensors()) {
    if (t.name == "action.bias") net->parameters()[net->layout().Offset(t, 1, 0)] = 5.0f;
    if (t.name == "param.bias") {
      net->parameters()[net->layout().Offset(t, world::kTurnDirection, 0)] = turn_degrees;
    }
  }
  return std::move(*net);
}

}  // namespace mimic::actor
