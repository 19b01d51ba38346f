// Exploration around the mimic's decisions (the actors' side of the improvement mode):
//   epsilon  the probability of playing a discrete action drawn uniformly from the four instead
//            of the mimic's (PA-DDPG's epsilon-greedy over the discrete action)
//   sigma    Gaussian noise on every parameter, its standard deviation a fraction of the slot's
//            half range (50 for a power, 180 for a direction); powers then clamped, directions
//            wrapped onto [-180, 180)
// Both follow a linear schedule over the acting steps (start, end, steps to get there). Each
// Explore draws the same amount from its generator whatever it decides (one uniform, one integer,
// six normals), so a seeded stream stays aligned across schedules; with epsilon and sigma both 0 it
// plays the mimic's action exactly (net::InferenceNet::Decide, as policies::MimicPolicy plays it).
#pragma once

#include <cstdint>

#include "common/core/rng.h"
#include "common/improve/action_codec.h"
#include "common/net/spec.h"
#include "common/world/action.h"

namespace mimic::improve {

struct LinearSchedule {
  double start = 0.0;
  double end = 0.0;
  uint64_t steps = 1;  // steps from start to end; the value stays at `end` afterwards
  double At(uint64_t step) const {
    if (steps == 0 || step >= steps) return end;
    return start + (end - start) * (static_cast<double>(step) / static_cast<double>(steps));
  }
};

struct ExplorationOptions {
  // dqn-hfo anneals epsilon from 1 to 0.1 over its first 10,000 iterations (--explore); from a
  // mimic a small one, so the imitation is what the actor plays.
  LinearSchedule epsilon{0.1, 0.01, 100'000};
  LinearSchedule sigma{0.05, 0.01, 100'000};
};

// What an explored step plays and stores.
struct Explored {
  world::Action action;                    // what the environment receives
  float critic_action[kCriticActionSize];  // the critic's input for it (replay.h)
  bool random_action = false;              // epsilon replaced the mimic's discrete action
};

// One step's exploration of one sample's network outputs (features: the network input).
// critic_action: the mimic's softmax weights with the executed action's weight swapped with the
// argmax's when epsilon chose another action (so the argmax of the stored weights is always the
// executed action), then the played parameters normalized (action_codec.h).
Explored Explore(const float* outputs, const net::OutputLayout& layout, const float* features,
                 const CodecOptions& codec, double epsilon, double sigma, Rng& rng);

// A standard normal from two uniforms (Box-Muller, both draws taken).
double StandardNormal(Rng& rng);

}  // namespace mimic::improve
