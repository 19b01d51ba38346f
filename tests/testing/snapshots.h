// A tiny network with random weights (one hidden layer of 8), as a learner would publish it, for
// tests that need a snapshot to play.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>

#include "common/core/rng.h"
#include "common/net/network.h"
#include "common/net/snapshot.h"
#include "proto/mimic.pb.h"
#include "tests/testing/status.h"

namespace mimic::test {

// Version v has samples_seen 1000 v and epoch v; opponents 1 gives the keeper task's 66 inputs.
inline proto::WeightSnapshot TinySnapshot(uint64_t version, int opponents = 0, bool final = false) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(58 + 8 * opponents, {8});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  spec.num_opponents = opponents;
  auto network = net::Network::Create(spec);
  EXPECT_OK(network);
  Rng rng(version);
  network->InitGaussian(0.5f, rng);
  proto::WeightSnapshot s;
  net::WriteSnapshot(*network, {version, 1000 * version, static_cast<uint32_t>(version), 0}, &s);
  s.set_final(final);
  return s;
}

}  // namespace mimic::test
