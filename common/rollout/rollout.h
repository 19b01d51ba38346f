// Policy improvement by rollouts (Bertsekas' rollout algorithm; one step of approximate policy
// iteration): from the state a trial is in, try a few candidate actions, each followed by the
// base policy (the mimic) to the trial's end in a fork of the embedded simulator
// (TaskEnvironment::Fork), and take the one whose rollouts score best. The candidates are the
// base action (the mimic's own, or a teacher's), seeded perturbations of its parameters and the
// caller's alternatives (ShotsAtTheGoal, OtherActions); a rollout scores
// gamma^t when it ends in a goal t steps from now and 0 otherwise, so a faster goal is worth
// more and the keeper's captures, out of bounds and out of time nothing.
//
// Its actions label states for imitation (the DAgger machinery with this as the teacher), so
// the network learns the improved policy; it is not a policy for a server (a server cannot be
// forked).
//
// Rollout m of every candidate draws the simulator's noise from the same seed (common random
// numbers), so candidates are compared on the same futures, and a candidate replaces the base
// action only when it beats it by a margin of the paired differences' standard error: with no
// clearly better candidate the label is the base action. With only the base action (no
// perturbations, no alternatives) nothing is rolled out.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/core/rng.h"
#include "common/env/task_environment.h"
#include "common/world/action.h"
#include "common/world/policy.h"

namespace mimic::rollout {

struct Options {
  int perturbations = 0;          // candidates drawn around the base action
  int samples = 1;                // rollouts per candidate; the score is their mean
  double power_sigma = 10.0;      // perturbation of a power, in power units
  double direction_sigma = 15.0;  // of a direction, in degrees
  double gamma = 0.99;
  // A candidate replaces the base action only when its mean paired difference to it exceeds
  // this many standard errors (0: any higher mean).
  double confidence = 1.0;
  uint64_t seed = 1;
};

struct Stats {
  int64_t decisions = 0;
  int64_t compared = 0;       // decisions with more than the base action to roll out
  int64_t changed = 0;        // decisions where another candidate beat the base action
  int64_t alternative = 0;    // ... where it was one of the alternatives
  int64_t rollout_steps = 0;  // environment steps the rollouts played
  double base_value_sum = 0;  // the base action's score, summed over the compared decisions
  double best_value_sum = 0;  // the chosen action's score
};

class Improver {
 public:
  // `base` plays the rollouts (not owned; BeginTrial is not called: the base must not keep
  // per-trial memory, as the mimic does not).
  Improver(const Options& options, world::Policy* base);

  // The best candidate from `env`'s current state, `base_action` being the base policy's
  // action there; `alternatives` are tried as well, as they are (e.g. the mimic's other
  // discrete actions with its parameters for them). REQUIRES: env is embedded and in a trial.
  world::Action Improve(const env::TaskEnvironment& env, const world::Action& base_action,
                        const std::vector<world::Action>& alternatives = {});

  // The mean score of `first` then the base policy over `samples` rollouts, their noise seeds
  // drawn from `seed`.
  double Value(const env::TaskEnvironment& env, const world::Action& first, int samples,
               uint64_t seed);

  const Stats& stats() const { return stats_; }
  // The policy the rollouts play from now on (e.g. a newer snapshot); not owned.
  void set_base(world::Policy* base) { base_ = base; }
  // The candidates' and the futures' draws from here on from `seed` (e.g. per trial, so that
  // a trial plays the same whatever came before it).
  void Reseed(uint64_t seed) { rng_.Seed(seed); }

 private:
  // The score of playing `first` then the base policy, in a fork drawing noise from `noise`.
  double Rollout(const env::TaskEnvironment& env, const world::Action& first, uint64_t noise);

  Options options_;
  world::Policy* base_;
  Rng rng_;
  Stats stats_;
  std::vector<world::Action> candidates_;
};

// `a` with every parameter it owns moved by a Gaussian draw (powers clamped, directions wrapped).
world::Action Perturb(const world::Action& a, double power_sigma, double direction_sigma, Rng* rng);

// Kicks at `power` toward the goal line (x = 52.5, the attacked goal in the agent's frame) at each
// of `target_y`, in the body frame; none when the ball is not within `kickable` metres.
std::vector<world::Action> ShotsAtTheGoal(const world::WorldState& state,
                                          const std::vector<double>& target_y, double power = 100.0,
                                          double kickable = 1.0);

// Dash, turn and kick other than decision.action, each with the decision's parameters for it
// (a unified network outputs every action's parameters).
std::vector<world::Action> OtherActions(world::ActionType chosen,
                                        const std::array<float, world::kNumParams>& params);

}  // namespace mimic::rollout
