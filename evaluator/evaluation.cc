#include "evaluator/evaluation.h"

#include <fmt/format.h>

#include <cmath>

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

double EvalSummary::ParamMean(int k) const {
  for (int a = 0; a < world::kNumLearnedActions; ++a) {
    const auto type = static_cast<world::ActionType>(a);
    if (!world::ParamBelongsTo(type, k)) continue;
    const int64_t n = actions[static_cast<size_t>(a)];
    return n > 0 ? param_sums[static_cast<size_t>(k)] / static_cast<double>(n) : 0.0;
  }
  return 0.0;
}

double EvalSummary::KicksPerTrial() const {
  return trials > 0
             ? static_cast<double>(actions[static_cast<size_t>(world::ActionType::kKick)]) / trials
             : 0.0;
}

std::string EvalSummary::PlayLine() const {
  using namespace world;
  return fmt::format(
      "dash_power={:.2f} dash_abs_dir={:.2f} turn_abs_dir={:.2f} tackle_abs_dir={:.2f} "
      "kick_power={:.2f} kick_abs_dir={:.2f} kicks_per_trial={:.2f}",
      ParamMean(kDashPower), ParamMean(kDashDirection), ParamMean(kTurnDirection),
      ParamMean(kTackleDirection), ParamMean(kKickPower), ParamMean(kKickDirection),
      KicksPerTrial());
}

void EvalSummary::Observe(const world::Action& a) {
  ++actions[static_cast<size_t>(a.type)];
  for (int k = 0; k < world::kNumParams; ++k) {
    if (!world::ParamBelongsTo(a.type, k)) continue;
    const bool direction = world::kParamRanges[static_cast<size_t>(k)].lo < 0.0;
    const double v = a.params[static_cast<size_t>(k)];
    param_sums[static_cast<size_t>(k)] += direction ? std::fabs(v) : v;
  }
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
      summary.Observe(action);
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
