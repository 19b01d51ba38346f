#include "common/policies/factory.h"

#include <string>

#include "common/policies/deterministic_teacher.h"
#include "common/policies/helios_teacher.h"
#include "common/policies/keeper.h"
#include "common/policies/mimic_policy.h"
#include "common/policies/stochastic_teacher.h"

namespace mimic::policies {

Result<std::unique_ptr<world::Policy>> MakeTeacher(std::string_view name, uint64_t seed) {
  if (name == "deterministic") return std::unique_ptr<world::Policy>(new DeterministicTeacher());
  if (name == "stochastic") return std::unique_ptr<world::Policy>(new StochasticTeacher(seed));
  if (name == "helios") return std::unique_ptr<world::Policy>(new HeliosTeacher(seed));
  return Status::InvalidArgument("unknown teacher '" + std::string(name) +
                                 "' (deterministic, stochastic or helios)");
}

Result<std::unique_ptr<world::Policy>> MakePolicy(std::string_view name, uint64_t seed) {
  constexpr std::string_view kMimic = "mimic:";
  if (name.starts_with(kMimic)) {
    const std::string_view path = name.substr(kMimic.size());
    if (path.empty()) return Status::InvalidArgument("mimic:PATH needs a snapshot file");
    return LoadMimicPolicy(std::string(path));
  }
  if (name == "deterministic" || name == "stochastic" || name == "helios") {
    return MakeTeacher(name, seed);
  }
  return Status::InvalidArgument("unknown policy '" + std::string(name) +
                                 "' (deterministic, stochastic, helios or mimic:PATH)");
}

std::unique_ptr<world::Policy> MakeKeeper(uint64_t seed) {
  return std::make_unique<Keeper>(seed);
}

}  // namespace mimic::policies
