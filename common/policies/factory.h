// Policies by name, for the command lines of the actor and the evaluator.
#pragma once

#include <memory>
#include <optional>
#include <string_view>

#include "common/core/status.h"
#include "common/policies/mimic_policy.h"
#include "common/world/policy.h"

namespace mimic::policies {

// "deterministic" | "stochastic" | "helios". `seed` seeds a stochastic policy's generator.
Result<std::unique_ptr<world::Policy>> MakeTeacher(std::string_view name, uint64_t seed);

// A teacher (as MakeTeacher) or "mimic:PATH", the greedy mimic policy of the WeightSnapshot file
// PATH (LoadMimicPolicy; `seed` unused), or "mimic-bf16:PATH" / "mimic-int8:PATH", the same
// with bfloat16 / 8-bit integer weights (MimicPrecision), or "kick-oracle:PATH", that mimic with
// the stochastic teacher's kick parameters (KickOracle, a diagnostic; `seed` seeds the teacher).
// Errors say which name or file was refused and why. (A snapshot already in memory: MakeMimicPolicy
// in mimic_policy.h.)
// With `field`, a snapshot trained for another field is refused (MakeMimicPolicy).
Result<std::unique_ptr<world::Policy>> MakePolicy(std::string_view name, uint64_t seed,
                                                  std::optional<Field> field = std::nullopt);

// The keeper of the keeper task (SPEC.md section 13), seeded.
std::unique_ptr<world::Policy> MakeKeeper(uint64_t seed);

}  // namespace mimic::policies
