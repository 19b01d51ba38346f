// The mimic policy's Act allocates nothing (feature extraction and inference use the instance's
// scratch), with the paper's network, at every precision. Counted by tests/net/malloc_counter.cc,
// linked in.
#include <gtest/gtest.h>

#include <cmath>

#include "common/core/rng.h"
#include "common/net/snapshot.h"
#include "common/policies/mimic_policy.h"
#include "proto/mimic.pb.h"
#include "tests/net/malloc_counter.h"
#include "tests/testing/status.h"

namespace mimic::policies {
namespace {

TEST(MimicPolicyAllocTest, ActAllocatesNothing) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(66, {1000, 512, 200, 64});
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  spec.num_opponents = 1;
  Result<net::Network> net = net::Network::Create(spec);
  ASSERT_OK(net);
  Rng rng(2);
  net->InitGaussian(0.05f, rng);
  proto::WeightSnapshot s;
  net::WriteSnapshot(*net, {}, &s);
  for (MimicPrecision precision :
       {MimicPrecision::kExact, MimicPrecision::kBf16, MimicPrecision::kInt8}) {
    auto policy = MakeMimicPolicy(s, precision);
    ASSERT_OK(policy);
    world::WorldState ws;
    ws.mode = world::GameMode::kPlayOn;
    ws.num_opponents = 1;
    ws.opponents[0].side = soccer::Side::kRight;
    ws.opponents[0].unum = 1;
    ws.opponents[0].goalie = true;
    ws.opponents[0].pos = {50, 0};
    (*policy)->Act(ws);  // warm-up
    mimic::testing::StartCountingAllocations();
    double sum = 0;
    for (int i = 0; i < 50; ++i) {
      ws.self.pos = {rng.Uniform(0, 50), rng.Uniform(-30, 30)};
      ws.ball.pos = {rng.Uniform(0, 50), rng.Uniform(-30, 30)};
      sum += (*policy)->Act(ws).params[world::kDashPower];
    }
    const uint64_t n = mimic::testing::StopCountingAllocations();
    EXPECT_EQ(n, 0u) << MimicPrecisionName(precision);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

}  // namespace
}  // namespace mimic::policies
