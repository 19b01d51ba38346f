#include "common/policies/factory.h"

#include <string>

#include "common/policies/deterministic_teacher.h"
#include "common/policies/helios_teacher.h"
#include "common/policies/keeper.h"
#include "common/policies/kick_oracle.h"
#include "common/policies/mimic_policy.h"
#include "common/policies/stochastic_teacher.h"

namespace mimic::policies {

Result<std::unique_ptr<world::Policy>> MakeTeacher(std::string_view name, uint64_t seed) {
  if (name == "deterministic") return std::unique_ptr<world::Policy>(new DeterministicTeacher());
  if (name == "stochastic") return std::unique_ptr<world::Policy>(new StochasticTeacher(seed));
  if (name == "helios") return std::unique_ptr<world::Policy>(new HeliosTeacher(seed));
  if (name == "stochastic-decisive") {
    // Against the keeper the shot is taken when it is open by a fixed margin (the middle of the
    // stochastic teacher's band), so whether to shoot or dribble is a function of the state;
    // the rest of its noise is the same (issue 12: DAgger and multimodal labels).
    StochasticTeacher::Options o;
    o.open_margin_min = o.open_margin_max = 0.5 * (o.open_margin_min + o.open_margin_max);
    return std::unique_ptr<world::Policy>(new StochasticTeacher(seed, o));
  }
  return Status::InvalidArgument("unknown teacher '" + std::string(name) +
                                 "' (deterministic, stochastic, stochastic-decisive or helios)");
}

Result<std::unique_ptr<world::Policy>> MakePolicy(std::string_view name, uint64_t seed) {
  struct MimicPrefix {
    std::string_view prefix;
    MimicPrecision precision;
  };
  for (const MimicPrefix& m : {MimicPrefix{"mimic:", MimicPrecision::kExact},
                               MimicPrefix{"mimic-bf16:", MimicPrecision::kBf16},
                               MimicPrefix{"mimic-int8:", MimicPrecision::kInt8}}) {
    if (!name.starts_with(m.prefix)) continue;
    const std::string_view path = name.substr(m.prefix.size());
    if (path.empty()) {
      return Status::InvalidArgument(std::string(m.prefix) + "PATH needs a snapshot file");
    }
    return LoadMimicPolicy(std::string(path), storage::FileSystem::Default(), m.precision);
  }
  // The diagnostic: the exact mimic with the stochastic teacher's kick parameters.
  if (constexpr std::string_view kOracle = "kick-oracle:"; name.starts_with(kOracle)) {
    const std::string path(name.substr(kOracle.size()));
    if (path.empty()) return Status::InvalidArgument("kick-oracle:PATH needs a snapshot file");
    Result<std::unique_ptr<world::Policy>> mimic = LoadMimicPolicy(path);
    if (!mimic.ok()) return mimic.status();
    return std::unique_ptr<world::Policy>(
        new KickOracle(std::move(*mimic), std::make_unique<StochasticTeacher>(seed)));
  }
  // Otherwise a teacher, by MakeTeacher's names.
  if (auto teacher = MakeTeacher(name, seed); teacher.ok()) return teacher;
  return Status::InvalidArgument(
      "unknown policy '" + std::string(name) +
      "' (deterministic, stochastic, stochastic-decisive, helios, "
      "mimic:PATH, mimic-bf16:PATH, mimic-int8:PATH or kick-oracle:PATH)");
}

std::unique_ptr<world::Policy> MakeKeeper(uint64_t seed) {
  return std::make_unique<Keeper>(seed);
}

}  // namespace mimic::policies
