#include "common/policies/factory.h"

#include <string>

#include "common/policies/deterministic_teacher.h"

namespace mimic::policies {

Result<std::unique_ptr<world::Policy>> MakeTeacher(std::string_view name, uint64_t /*seed*/) {
  if (name == "deterministic") return std::unique_ptr<world::Policy>(new DeterministicTeacher());
  return Status::InvalidArgument("unknown teacher '" + std::string(name) +
                                 "' (deterministic or stochastic)");
}

std::unique_ptr<world::Policy> MakeKeeper(uint64_t /*seed*/) { return nullptr; }

}  // namespace mimic::policies
