// Test helpers: play whole HFO trials in the embedded environment with fixed seeds.
#pragma once

#include <vector>

#include "common/env/embedded_environment.h"
#include "common/world/policy.h"

namespace mimic::policies::testing {

struct Step {
  world::WorldState state;
  world::Action action;
};

struct TrialCounts {
  int trials = 0;
  int goals = 0;
  int captured = 0;
  std::vector<Step> steps;  // every step, when recording
};

// A play-on state with only self (at `self`, facing body_deg) and the ball.
inline world::WorldState PlayOnState(Vec2 self, double body_deg, Vec2 ball, Vec2 ball_vel = {}) {
  world::WorldState s;
  s.mode = world::GameMode::kPlayOn;
  s.self.pos = self;
  s.self.body_deg = body_deg;
  s.ball.pos = ball;
  s.ball.vel = ball_vel;
  return s;
}

inline env::EmbeddedOptions Options(env::Task task, uint64_t seed) {
  env::EmbeddedOptions o;
  o.task = task;
  o.trial.seed = seed;
  o.sim_seed = seed * 7919 + 1;
  return o;
}

// Plays `trials` trials of `attacker` (against `keeper` on the keeper task).
inline TrialCounts Play(env::Task task, uint64_t seed, world::Policy& attacker,
                        world::Policy* keeper, int trials, bool record = false) {
  env::EmbeddedEnvironment environment(Options(task, seed), keeper);
  TrialCounts counts;
  for (int t = 0; t < trials; ++t) {
    if (!environment.Reset().ok()) break;
    attacker.BeginTrial();
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      const world::Action action = attacker.Act(environment.State());
      if (record) counts.steps.push_back({environment.State(), action});
      environment.Act(action);
      status = environment.Step();
    }
    ++counts.trials;
    if (status == world::TrialStatus::kGoal) ++counts.goals;
    if (status == world::TrialStatus::kCapturedByDefense) ++counts.captured;
  }
  return counts;
}

}  // namespace mimic::policies::testing
