#include "evaluator/evaluation.h"

#include <fmt/format.h>

#include "common/policies/factory.h"

namespace mimic::evaluator {

Result<std::unique_ptr<world::Policy>> EvaluationPolicy(std::string_view name,
                                                        const env::TaskOptions& task) {
  return policies::MakePolicy(name, env::SeedsFor(task.seed, task.stream, 0).policy,
                              env::FieldOf(task.task));
}

std::string EvalSummary::ToLine() const {
  return fmt::format(
      "trials={} goal_pct={:.2f} captured={} out_of_bounds={} out_of_time={} mean_steps={:.2f} "
      "mean_goal_steps={:.2f}",
      trials, goal_pct(), captured, out_of_bounds, out_of_time, mean_steps, mean_goal_steps);
}

std::string EvalSummary::ActionMixLine() const {
  int64_t total = 0;
  for (const int64_t n : actions) total += n;
  const auto pct = [&](world::ActionType a) {
    return total > 0 ? 100.0 * actions[static_cast<size_t>(a)] / total : 0.0;
  };
  using world::ActionType;
  return fmt::format("actions={} dash={:.2f}% turn={:.2f}% tackle={:.2f}% kick={:.2f}%", total,
                     pct(ActionType::kDash), pct(ActionType::kTurn), pct(ActionType::kTackle),
                     pct(ActionType::kKick));
}

void EvalSummary::Add(const TrialRecord& r) {
  using world::TrialStatus;
  if (r.status == TrialStatus::kServerDown) {
    ++server_down;
    return;
  }
  mean_steps = (mean_steps * trials + r.steps) / (trials + 1);
  ++trials;
  switch (r.status) {
    case TrialStatus::kGoal:
      mean_goal_steps = (mean_goal_steps * goals + r.steps) / (goals + 1);
      ++goals;
      break;
    case TrialStatus::kCapturedByDefense: ++captured; break;
    case TrialStatus::kOutOfBounds: ++out_of_bounds; break;
    case TrialStatus::kOutOfTime: ++out_of_time; break;
    default: break;
  }
}

Result<EvalSummary> RunTrials(env::Environment& env, world::Policy& policy, int trials,
                              const StepObserver& observer, const TrialObserver& trial_observer) {
  EvalSummary summary;
  for (int t = 0; t < trials; ++t) {
    MIMIC_RETURN_IF_ERROR(env.Reset());
    policy.BeginTrial();
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      const world::Action action = policy.Act(env.State());
      if (observer) observer(env.State(), action);
      ++summary.actions[static_cast<size_t>(action.type)];
      env.Act(action);
      status = env.Step();
    }
    if (status == world::TrialStatus::kServerDown) {
      return env.last_error().ok() ? Status::Unavailable("server down") : env.last_error();
    }
    const TrialRecord record{status, env.trial_steps()};
    if (trial_observer) trial_observer(env.State(), record);
    summary.Add(record);
  }
  return summary;
}

}  // namespace mimic::evaluator
