// mimic-learner --improve: the options of the improvement mode (learner/improvement.h,
// docs/IMPROVEMENT.md "The daemons' improvement mode"). One field per flag of docs/SERVICE.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/net/spec.h"

namespace mimic::learner {

struct ImproveOptions {
  bool on = false;
  // The policy to start from: a WeightSnapshot file (a behaviour-cloning or DAgger learner's
  // snapshots/final.pb or latest.pb) or a learner's checkpoint.pb (its weights).
  std::string from;
  // Instead of `from`: a freshly initialised network of the learner's --network, --hidden and
  // kick options (LearnerOptions::Network()), weights N(0, the trainer's init stddev) from --seed:
  // the from-scratch arm at the mimic's shape.
  bool from_scratch = false;
  std::vector<int> critic_hidden = {256, 128, 64};
  // Transitions the in-memory replay holds (improve::Replay; 546 bytes each on the empty goal).
  size_t replay_capacity = 200'000;
  // Reverb's SampleToInsertRatio: PA-DDPG samples only while sampled <= limit x inserted.
  double samples_per_insert = 8.0;
  // The actors' side of the rate limit (learner/improvement.h): snapshots tell actors to play
  // at most this many tuples per version; 0: publish_every x batch / samples_per_insert. Off
  // (throttle false): actors play as fast as they can.
  bool throttle = true;
  uint64_t tuples_per_version = 0;
  // Transitions more than this many versions behind the learner's are not sampled (rejection
  // from the uniform draw); 0: no bound.
  uint64_t max_lag = 1000;
  // Critic pretraining on Monte Carlo returns once this many trials are in the replay.
  uint64_t pretrain_trials = 50;
  int64_t pretrain_updates = 2000;
  // The behaviour-cloning weight, linear from bc_weight to 0 over bc_decay_updates actor updates.
  double bc_weight = 1.0;
  uint64_t bc_decay_updates = 20'000;
  float q_weight = 1.0f;
  float actor_lr = 1e-6f;
  float critic_lr = 1e-3f;
  float gamma = 0.99f;  // the reward discount
  float tau = 0.001f;
  float mc_mix = 0.0f;
  int64_t publish_every = 100;  // PA-DDPG updates between snapshots
  // PA-DDPG updates to run, then a final snapshot (with --exit-when-done the learner exits); 0:
  // forever.
  int64_t updates = 0;
  // Determinism with one actor (the actor's --improve-lockstep): after each batch received, run
  // exactly this many updates (no rate limit) and publish one snapshot. 0: off.
  int lockstep_updates = 0;
  // Stability (common/improve/pa_ddpg.h; docs/IMPROVEMENT.md "Stability options"), as the demo's
  // flags; the defaults change nothing.
  float beta1 = 0.9f;         // both Adams' (dqn-hfo: 0.95)
  float clip_norm = 0.0f;     // both gradients' L2 norm clipped to this (0: none; dqn-hfo: 10)
  bool twin_critics = false;  // TD3's clipped double Q
  float target_noise = 0.0f;  // TD3's target policy smoothing sigma (0: none)
  float target_noise_clip = 0.5f;
  int actor_every = 1;       // TD3's delayed policy updates
  uint64_t actor_start = 0;  // updates with the actor frozen first (a TD warm-up of the critic)
  bool normalize_q = false;  // TD3+BC: the Q term over the batch's mean |Q|
  bool q_filter = false;     // Nair et al.: the BC term only where Q prefers the teacher's action
  // The parameter slots the Q term's gradient reaches (ParseQParams; the rest left to the BC
  // term): all six by default, PA-DDPG's.
  std::array<bool, net::kNumParams> q_params = {true, true, true, true, true, true};
  bool invert_gradients = true;  // PA-DDPG's inverting gradients on the bounded parameters
  float sil_weight = 0.0f;  // self-imitation of the replay's better-than-expected steps (0: off)
  float sil_clip = 1.0f;    // its advantage's cap
  // Critic-chosen kick bins (pa_ddpg.h): the CE toward the critic's best bins on the mimic's
  // kicks, where it beats the mimic's bin by more than the margin; 0: off.
  float bin_q_weight = 0.0f;
  float bin_q_margin = 0.0f;
  int bin_q_top_k = 0;  // b_Q among the mimic's k most likely bins only; 0: all bins
};

}  // namespace mimic::learner
