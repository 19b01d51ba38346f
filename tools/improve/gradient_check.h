// Two measurements of whether the critic's policy gradient points the right way, for
// mimic-improve-demo (docs/IMPROVEMENT.md, "Is the critic's gradient right?"):
//
// ProbeGradient, in the actor's weights: the actor's gradient of the Q term alone (-mean Q) and
// of the BC term alone, each averaged over replay batches (Replay::Peek: the samples-per-insert
// count is untouched); then for each direction d the actor moved downhill in the loss and uphill
// by the same step, (a) eta |theta| d / |d| for each --probe-steps eta, (b) delta sign(d) for
// each --probe-sign-steps delta (every weight moved by delta, about delta / lr Adam steps of a
// steady gradient); each moved actor plays the same held-out trials as the unmoved one.
//
// CheckCriticGradient, in the action at single states: for `states` states, each a uniformly
// drawn step t of a trial the actor plays greedily (trials of stream kCheckStream, trial i for
// state i), and each parameter slot the played action uses, the trial is replayed from its
// reset (the embedded simulator is deterministic for a trial's seeds and the actions) with the
// slot's normalised value at step t moved by +delta and by -delta, the actor greedy after it;
// the finite difference of the discounted returns from t, (R+ - R-) / (2 delta), is compared
// with the critic's dQ/dx_slot at (s_t, enc(mu(s_t))). The sign agreement over the pairs whose
// finite difference is not 0 (50% for a gradient uncorrelated with the returns) and the
// correlation of the two are reported, per slot and overall. The control, where the teacher's
// label of s_t (the teacher labelling every state of the trial, as in DAgger) is of the played
// action's type: the agreement of the finite difference's sign with the direction toward the
// teacher's value (above 50% if the finite differences carry signal and the teacher is better).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/env/task_environment.h"
#include "common/features/feature_extractor.h"
#include "common/improve/pa_ddpg.h"
#include "common/improve/replay.h"
#include "common/improve/reward.h"
#include "common/net/network.h"

namespace mimic::improve_demo {

// The goal rate and steps per goal of a network on held-out trials.
struct Rate {
  double goal_rate = 0.0;
  double steps_per_goal = 0.0;
};
using Evaluate = std::function<Rate(const net::Network&)>;

struct ProbeOptions {
  int batches = 100;
  int batch = 32;
  int trials = 500;  // reported only; `evaluate` plays them
  uint64_t seed = 1;
  std::vector<double> l2_steps = {0.001, 0.003};
  std::vector<double> sign_steps = {1e-4, 3e-4};
};

// Prints event=probe and event=probe_step lines (see above).
void ProbeGradient(const char* when, improve::PaDdpg& ddpg, const improve::Replay& replay,
                   const ProbeOptions& options, const Evaluate& evaluate);

// The actor's trials for the check (never the evaluations' or another demo stream's).
inline constexpr uint64_t kCheckStream = 2;

struct CheckOptions {
  int states = 0;
  double delta = 0.05;  // in normalised units (action_codec.h): 2.5 power, 9 degrees
  improve::RewardKind reward = improve::RewardKind::kShaped;
  float gamma = 0.99f;
  std::string teacher = "stochastic";
};

// Prints event=critic_check lines (see above). `task` gives the seed and task; its stream is
// replaced by kCheckStream.
void CheckCriticGradient(const char* when, const improve::PaDdpg& ddpg, env::TaskOptions task,
                         const features::FeatureSpec& spec, const CheckOptions& options);

}  // namespace mimic::improve_demo
