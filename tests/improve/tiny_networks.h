// Tiny networks and random replays the improvement tests share (pa_ddpg_test.cc, mp_dqn_test.cc).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/critic.h"
#include "common/improve/replay.h"
#include "common/net/network.h"
#include "common/world/action.h"
#include "tests/testing/status.h"

namespace mimic::improve {

// A unified mimic network of one hidden layer of 8 over state_size features, Gaussian weights of
// 0.3 from `seed`, with the powers' biases at 50 (the middle of their range, so no clamp is hit:
// Decide's clamp is taken straight through, which finite differences would not see).
inline net::Network TinyMimic(int state_size, uint64_t seed, int direction_bins = 0,
                              int power_bins = 0,
                              net::KickDirectionFrame frame = net::KickDirectionFrame::kBody) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(state_size, {8});
  spec.kick_direction_bins = direction_bins;
  spec.kick_power_bins = power_bins;
  spec.kick_direction_frame = frame;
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

// Central differences (step 1e-3) of objective(network) over every other weight of `actor`
// (every bias), each against grads within abs + rel |numeric|. Returns how many were checked and,
// in *nonzero, how many of grads were not 0.
inline int ExpectGradientMatches(const net::Network& actor, const std::vector<float>& grads,
                                 const std::function<double(const net::Network&)>& objective,
                                 double abs, double rel, int* nonzero) {
  net::Network probe = actor;
  const double h = 1e-3;
  int checked = 0;
  *nonzero = 0;
  for (const net::TensorLayout& t : actor.layout().tensors()) {
    for (int r = 0; r < t.rows; ++r) {
      for (int col = 0; col < (t.is_bias ? 1 : t.cols); col += 2) {
        const size_t i = actor.layout().Offset(t, r, col);
        const float keep = probe.parameters()[i];
        probe.parameters()[i] = static_cast<float>(keep + h);
        const double up = objective(probe);
        probe.parameters()[i] = static_cast<float>(keep - h);
        const double down = objective(probe);
        probe.parameters()[i] = keep;
        const double numeric = (up - down) / (2 * h);
        EXPECT_NEAR(grads[i], numeric, abs + rel * std::fabs(numeric))
            << t.name << " row " << r << " col " << col;
        ++checked;
        *nonzero += grads[i] != 0.0f;
      }
    }
  }
  return checked;
}

// The critic's output weights times `by`: Q values far from 0, so gradients are not all tiny.
inline void ScaleCriticOutput(Critic& c, float by) {
  const Critic::Layer& last = c.layers().back();
  for (int i = 0; i < last.in; ++i) c.parameters()[last.weight_offset + i] *= by;
}

// `count` random transitions over a state of state_size features: the state and the next one
// uniform in [-1, 1], then fill(rng, i, &t) for the action (each test stores its algorithm's),
// then a reward in [-1, 1], every fifth terminal, a Monte Carlo return in [-2, 2] and a teacher
// label on two samples of three; drawn in that order from `seed`.
inline Replay RandomTransitions(int state_size, int count, uint64_t seed,
                                const std::function<void(Rng&, int, Transition*)>& fill) {
  Replay replay(state_size, 256);
  Rng rng(seed);
  std::vector<float> s(state_size), s2(state_size);
  for (int i = 0; i < count; ++i) {
    for (float& v : s) v = static_cast<float>(rng.Uniform(-1, 1));
    for (float& v : s2) v = static_cast<float>(rng.Uniform(-1, 1));
    Transition t;
    t.state = s.data();
    t.next_state = s2.data();
    fill(rng, i, &t);
    t.reward = static_cast<float>(rng.Uniform(-1, 1));
    t.terminal = i % 5 == 4;
    t.mc_return = static_cast<float>(rng.Uniform(-2, 2));
    t.teacher_action = static_cast<uint8_t>(i % 3 == 0 ? kNoTeacherLabel : rng.UniformInt(4));
    replay.Insert(t);
  }
  return replay;
}

// n transitions sampled from `replay` with the seed sample_seed.
inline ReplayBatch SampleBatch(Replay replay, uint64_t sample_seed, int n) {
  Rng rng(sample_seed);
  ReplayBatch b;
  replay.Sample(n, rng, &b);
  return b;
}

}  // namespace mimic::improve
