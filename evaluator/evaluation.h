// Plays trials of a policy in an environment and counts how they end (the paper's evaluation).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/env/environment.h"
#include "common/env/task_environment.h"
#include "common/world/policy.h"

namespace mimic::evaluator {

struct TrialRecord {
  world::TrialStatus status = world::TrialStatus::kInGame;
  int steps = 0;
};

struct EvalSummary {
  int trials = 0;
  int goals = 0;
  int captured = 0;
  int out_of_bounds = 0;
  int out_of_time = 0;
  int server_down = 0;
  double mean_steps = 0.0;       // over all completed trials
  double mean_goal_steps = 0.0;  // over the scoring trials
  // Actions the policy chose, by world::ActionType, and per parameter slot (world::Param) the
  // sum over the actions owning it of the parameter as played: powers as they are, directions
  // as absolute values (how far off the body's axis), so a policy that slows down or kicks
  // softer shows in the means (Observe counts them; Add does not).
  std::array<int64_t, 6> actions{};
  std::array<double, world::kNumParams> param_sums{};
  double goal_pct() const { return trials > 0 ? 100.0 * goals / trials : 0.0; }
  // The mean of slot k over the actions that own it (0 when none was played).
  double ParamMean(int k) const;
  double KicksPerTrial() const;
  // "trials=N goal_pct=.. captured=.. out_of_bounds=.. out_of_time=.. mean_steps=.. mean_goal_steps=.."
  std::string ToLine() const;
  // "actions=N dash=..% turn=..% tackle=..% kick=..%" (shares of all actions chosen)
  std::string ActionMixLine() const;
  // "dash_power=.. dash_abs_dir=.. turn_abs_dir=.. tackle_abs_dir=.. kick_power=..
  // kick_abs_dir=.. kicks_per_trial=.." (the parameter means and kicks per completed trial)
  std::string PlayLine() const;
  void Add(const TrialRecord& r);
  void Observe(const world::Action& a);
};

// Called after every step with the state the policy acted on and the action it chose.
using StepObserver = std::function<void(const world::WorldState&, const world::Action&)>;

// Called when a trial ends with its terminal state (the one after the last step) and record.
using TrialObserver = std::function<void(const world::WorldState&, const TrialRecord&)>;

// The policy `name` (a --policy name) as an evaluation plays it on every trial of `task`: one
// object, seeded once from the first trial's policy seed (env/task.h), as --once and the
// daemon's --teacher play it. MakePolicy's error for a name that is no policy.
Result<std::unique_ptr<world::Policy>> EvaluationPolicy(std::string_view name,
                                                        const env::TaskOptions& task);

// Plays `trials` trials (stops early, with an error, when the environment fails).
Result<EvalSummary> RunTrials(env::Environment& env, world::Policy& policy, int trials,
                              const StepObserver& observer = {},
                              const TrialObserver& trial_observer = {});

}  // namespace mimic::evaluator
