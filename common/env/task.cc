#include "common/env/task.h"

#include <string>

#include "common/core/rng.h"

namespace mimic::env {
namespace {

// Stream ids under one trial's seed, one per consumer of randomness.
enum SeedStream : uint64_t { kPlacement = 1, kSimulator = 2, kPolicy = 3, kKeeper = 4 };

}  // namespace

std::string_view TaskName(Task task) {
  return task == Task::kKeeper ? "keeper" : "empty-goal";
}

Result<Task> ParseTask(std::string_view name) {
  if (name == "empty-goal" || name == "empty_goal" || name == "1v0") return Task::kEmptyGoal;
  if (name == "keeper" || name == "1v1") return Task::kKeeper;
  return Status::InvalidArgument("unknown task '" + std::string(name) + "' (empty-goal or keeper)");
}

features::FeatureSpec FeatureSpecOf(Task task, features::FeatureProfile profile) {
  features::FeatureSpec spec;
  spec.profile = profile;
  spec.num_teammates = 0;
  spec.num_opponents = task == Task::kKeeper ? 1 : 0;
  return spec;
}

policies::Field FieldOf(Task task) {
  return policies::FieldOf(FeatureSpecOf(task, features::FeatureProfile::kPaper));
}

TrialSeeds SeedsFor(uint64_t seed, uint64_t stream, uint64_t trial_id) {
  const uint64_t trial = Rng::DeriveSeed(Rng::DeriveSeed(seed, stream), trial_id);
  return {Rng::DeriveSeed(trial, kPlacement), Rng::DeriveSeed(trial, kSimulator),
          Rng::DeriveSeed(trial, kPolicy), Rng::DeriveSeed(trial, kKeeper)};
}

}  // namespace mimic::env
