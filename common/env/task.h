// The HFO tasks mimic plays (the paper's two): what each is called, which features its agent
// sees, and how every trial of it is seeded. Building a task's environment is
// task_environment.h; the protobuf form of a task is proto_enums.h.
#pragma once

#include <cstdint>
#include <string_view>

#include "common/core/status.h"
#include "common/features/feature_extractor.h"
#include "common/policies/mimic_policy.h"

namespace mimic::env {

enum class Task : uint8_t {
  kEmptyGoal,  // 1v0
  kKeeper,     // 1v1 against the keeper
};

// "empty-goal" or "keeper".
std::string_view TaskName(Task task);
// Also accepts "empty_goal", "1v0" and "1v1"; kInvalidArgument naming the choices otherwise.
Result<Task> ParseTask(std::string_view name);

// The features the offense agent of a task sees: no teammates, and the keeper as the one
// opponent of the keeper task (the paper's T = 0, O = 0 or 1).
features::FeatureSpec FeatureSpecOf(Task task, features::FeatureProfile profile);
// The players beside the agent in a task, whatever the profile: what a snapshot played in it must
// have been trained for (policies::MakeMimicPolicy).
policies::Field FieldOf(Task task);

// The seeding scheme, the same for actors and evaluators. Every random choice of trial k of a
// stream draws from its own seed, derived from (seed, stream, k) alone, so trial k plays the
// same whatever came before it (and a restarted actor plays exactly the trials a never-stopped
// one would have):
//   trial      = DeriveSeed(DeriveSeed(seed, stream), k)
//   placement  = DeriveSeed(trial, 1)   the trial referee's placements
//   simulator  = DeriveSeed(trial, 2)   the simulator's noise (embedded)
//   policy     = DeriveSeed(trial, 3)   the acting policy (the actor's teacher)
//   keeper     = DeriveSeed(trial, 4)   the keeper
// An actor's stream is its actor id; evaluations use kEvaluationStream, so the trials a mimic is
// evaluated on are never the trials it was trained on.
struct TrialSeeds {
  uint64_t placement = 0;
  uint64_t simulator = 0;
  uint64_t policy = 0;
  uint64_t keeper = 0;
};
TrialSeeds SeedsFor(uint64_t seed, uint64_t stream, uint64_t trial_id);

// The stream of evaluations (no actor may take this id).
inline constexpr uint64_t kEvaluationStream = ~uint64_t{0};

}  // namespace mimic::env
