#include "common/improve/exploration.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "common/core/rng.h"
#include "common/env/embedded_environment.h"
#include "common/net/inference.h"
#include "common/net/loss.h"
#include "common/policies/deterministic_teacher.h"
#include "common/policies/mimic_policy.h"
#include "tests/testing/snapshots.h"
#include "tests/testing/status.h"

namespace mimic::improve {
namespace {

TEST(Exploration, LinearScheduleByHand) {
  const LinearSchedule s{1.0, 0.2, 4};
  EXPECT_DOUBLE_EQ(s.At(0), 1.0);
  EXPECT_DOUBLE_EQ(s.At(1), 0.8);
  EXPECT_DOUBLE_EQ(s.At(2), 0.6);
  EXPECT_DOUBLE_EQ(s.At(4), 0.2);
  EXPECT_DOUBLE_EQ(s.At(100), 0.2);
  EXPECT_DOUBLE_EQ((LinearSchedule{0.5, 0.1, 0}).At(0), 0.1);
}

// States from empty-goal trials played by the deterministic teacher.
std::vector<world::WorldState> TrialStates(int trials) {
  env::EmbeddedOptions options;
  options.trial.seed = 3;
  env::EmbeddedEnvironment env(options, nullptr);
  policies::DeterministicTeacher teacher;
  std::vector<world::WorldState> states;
  for (int k = 0; k < trials; ++k) {
    EXPECT_TRUE(env.Reset().ok());
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      states.push_back(env.State());
      env.Act(teacher.Act(env.State()));
      status = env.Step();
    }
  }
  return states;
}

TEST(Exploration, OffPlaysTheMimicsActionsExactly) {
  const proto::WeightSnapshot snapshot = test::TinySnapshot(3);
  Result<std::unique_ptr<policies::MimicPolicy>> mimic = policies::MakeMimicPolicy(snapshot);
  ASSERT_OK(mimic);
  Result<net::InferenceNet> net = net::InferenceNet::FromSnapshot(snapshot, 58, 1);
  ASSERT_OK(net);
  const net::OutputLayout layout = net->spec().outputs();
  std::vector<float> outputs(layout.size());
  Rng rng(9);
  int kinds[net::kNumActions] = {};
  const std::vector<world::WorldState> states = TrialStates(3);
  ASSERT_GT(states.size(), 50u);
  for (const world::WorldState& s : states) {
    const world::Action expected = (*mimic)->Act(s);
    const std::vector<float>& features = (*mimic)->last_features();
    net->Outputs(features.data(), 1, outputs.data());
    const Explored e =
        Explore(outputs.data(), layout, features.data(), CodecOptions{}, 0.0, 0.0, rng);
    EXPECT_EQ(e.action.type, expected.type);
    for (int p = 0; p < net::kNumParams; ++p) {
      EXPECT_EQ(std::bit_cast<uint64_t>(e.action.params[p]),
                std::bit_cast<uint64_t>(expected.params[p]))
          << "slot " << p;  // bit for bit
    }
    EXPECT_FALSE(e.random_action);
    EXPECT_EQ(net::ArgmaxAction(e.critic_action), static_cast<int>(expected.type));
    ++kinds[static_cast<int>(expected.type)];
  }
  int distinct = 0;
  for (int k : kinds) distinct += k > 0 ? 1 : 0;
  EXPECT_GE(distinct, 2);  // more than one action's parameters compared
}

TEST(Exploration, OffPlaysABinnedGoalFrameMimicExactly) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(58, {8});
  spec.kick_direction_bins = 8;
  spec.kick_power_bins = 4;
  spec.kick_direction_frame = net::KickDirectionFrame::kGoal;
  Result<net::Network> network = net::Network::Create(spec);
  ASSERT_OK(network);
  Rng init(4);
  network->InitGaussian(0.5f, init);
  net::InferenceNet net = net::InferenceNet::FromNetwork(*network, {}, 1);
  const net::OutputLayout layout = spec.outputs();
  std::vector<float> outputs(layout.size()), x(58);
  Rng rng(5), draw(6);
  for (int k = 0; k < 500; ++k) {
    for (float& v : x) v = static_cast<float>(draw.Uniform(-1, 1));
    net.Outputs(x.data(), 1, outputs.data());
    const net::Decision d = net.Act(x.data());
    const Explored e = Explore(outputs.data(), layout, x.data(), CodecOptions{}, 0.0, 0.0, rng);
    ASSERT_EQ(e.action.type, d.action);
    for (int p = 0; p < net::kNumParams; ++p) {
      const double expected =
          world::ParamBelongsTo(d.action, p) ? static_cast<double>(d.params[p]) : 0.0;
      ASSERT_EQ(std::bit_cast<uint64_t>(e.action.params[p]), std::bit_cast<uint64_t>(expected));
    }
  }
}

TEST(Exploration, EpsilonDrawsEveryActionAndTheStoredWeightsSayWhich) {
  std::vector<float> outputs = {0.0f, 0.0f, 0.0f, 3.0f, 50.0f, 0.0f, 10.0f, 0.0f, 80.0f, 5.0f};
  const net::OutputLayout layout;
  Rng rng(1);
  int played[net::kNumActions] = {};
  int random = 0;
  const int n = 8000;
  for (int k = 0; k < n; ++k) {
    const Explored e = Explore(outputs.data(), layout, nullptr, CodecOptions{}, 1.0, 0.0, rng);
    const int a = static_cast<int>(e.action.type);
    ++played[a];
    random += e.random_action;
    EXPECT_EQ(e.random_action, a != 3);
    EXPECT_EQ(net::ArgmaxAction(e.critic_action), a);
    double sum = 0.0;
    for (int i = 0; i < kActionWeights; ++i) sum += e.critic_action[i];
    EXPECT_NEAR(sum, 1.0, 1e-6);
  }
  for (int a = 0; a < net::kNumActions; ++a) EXPECT_NEAR(played[a], n / 4, 200) << a;
  EXPECT_NEAR(random, 3 * n / 4, 250);
  // With epsilon 0.1 about 1 in 10 steps draws, and 3 in 4 of those differ.
  int other = 0;
  for (int k = 0; k < n; ++k) {
    other += Explore(outputs.data(), layout, nullptr, CodecOptions{}, 0.1, 0.0, rng).random_action;
  }
  EXPECT_NEAR(other, n * 0.1 * 0.75, 100);
}

TEST(Exploration, ParameterNoiseIsScaledAndStaysLegal) {
  std::vector<float> outputs = {3.0f, 0.0f, 0.0f, 0.0f, 95.0f, 20.0f, 170.0f, 0.0f, 50.0f, 0.0f};
  const net::OutputLayout layout;
  Rng rng(2);
  const int n = 20000;
  double sum = 0.0, sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const Explored e = Explore(outputs.data(), layout, nullptr, CodecOptions{}, 0.0, 0.1, rng);
    ASSERT_EQ(e.action.type, world::ActionType::kDash);
    const double power = e.action.params[world::kDashPower];
    ASSERT_GE(power, 0.0);
    ASSERT_LE(power, 100.0);
    const double direction = e.action.params[world::kDashDirection];
    sum += direction - 20.0;
    sq += (direction - 20.0) * (direction - 20.0);
    EXPECT_FLOAT_EQ(e.critic_action[kActionWeights + world::kDashPower],
                    NormalizeParam(world::kDashPower, power));
    // The turn direction, 170 plus noise, is wrapped: within the range whatever the draw.
    const float turn = e.critic_action[kActionWeights + world::kTurnDirection];
    ASSERT_GE(turn, -1.0f);
    ASSERT_LE(turn, 1.0f);
  }
  // sigma 0.1 of a direction's half range: 18 degrees.
  EXPECT_NEAR(sum / n, 0.0, 0.5);
  EXPECT_NEAR(std::sqrt(sq / n), 18.0, 0.5);
}

TEST(Exploration, SameSeedSameSteps) {
  std::vector<float> outputs = {0.5f, 0.2f, 0.0f, 0.4f, 60.0f, 10.0f, -20.0f, 0.0f, 90.0f, 5.0f};
  const net::OutputLayout layout;
  Rng a(77), b(77), c(78);
  bool differs = false;
  for (int k = 0; k < 200; ++k) {
    const Explored x = Explore(outputs.data(), layout, nullptr, CodecOptions{}, 0.3, 0.05, a);
    const Explored y = Explore(outputs.data(), layout, nullptr, CodecOptions{}, 0.3, 0.05, b);
    const Explored z = Explore(outputs.data(), layout, nullptr, CodecOptions{}, 0.3, 0.05, c);
    ASSERT_EQ(x.action.type, y.action.type);
    ASSERT_EQ(x.action.params, y.action.params);
    differs |= x.action.params != z.action.params;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace mimic::improve
