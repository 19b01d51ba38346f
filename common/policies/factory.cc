#include "common/policies/factory.h"

#include <optional>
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

Result<std::unique_ptr<world::Policy>> MakePolicy(std::string_view name, uint64_t seed,
                                                  std::optional<Field> field) {
  // Policies that play a snapshot: the mimic at a precision, or the diagnostics, the exact mimic
  // with the stochastic teacher's kick parameters (all, or on its shots or its touches alone).
  struct SnapshotPolicy {
    std::string_view prefix;
    MimicPrecision precision;
    std::optional<KickOracleScope> oracle;
    KickOracleParams params = KickOracleParams::kBoth;
  };
  for (const SnapshotPolicy& m :
       {SnapshotPolicy{"mimic:", MimicPrecision::kExact, std::nullopt},
        SnapshotPolicy{"mimic-bf16:", MimicPrecision::kBf16, std::nullopt},
        SnapshotPolicy{"mimic-int8:", MimicPrecision::kInt8, std::nullopt},
        SnapshotPolicy{"kick-oracle:", MimicPrecision::kExact, KickOracleScope::kAll},
        SnapshotPolicy{"kick-oracle-shots:", MimicPrecision::kExact, KickOracleScope::kShots},
        SnapshotPolicy{"kick-oracle-touches:", MimicPrecision::kExact, KickOracleScope::kTouches},
        SnapshotPolicy{"kick-oracle-shot-power:", MimicPrecision::kExact, KickOracleScope::kShots,
                       KickOracleParams::kPower},
        SnapshotPolicy{"kick-oracle-shot-direction:", MimicPrecision::kExact,
                       KickOracleScope::kShots, KickOracleParams::kDirection}}) {
    if (!name.starts_with(m.prefix)) continue;
    const std::string_view path = name.substr(m.prefix.size());
    if (path.empty()) {
      return Status::InvalidArgument(std::string(m.prefix) + "PATH needs a snapshot file");
    }
    Result<std::unique_ptr<world::Policy>> mimic =
        LoadMimicPolicy(std::string(path), storage::FileSystem::Default(), m.precision, field);
    if (!mimic.ok() || !m.oracle) return mimic;
    return std::unique_ptr<world::Policy>(new KickOracle(
        std::move(*mimic), std::make_unique<StochasticTeacher>(seed), *m.oracle, m.params));
  }
  // Otherwise a teacher, by MakeTeacher's names.
  if (auto teacher = MakeTeacher(name, seed); teacher.ok()) return teacher;
  return Status::InvalidArgument(
      "unknown policy '" + std::string(name) +
      "' (deterministic, stochastic, stochastic-decisive, helios, "
      "mimic:PATH, mimic-bf16:PATH, mimic-int8:PATH, kick-oracle:PATH, kick-oracle-shots:PATH, "
      "kick-oracle-touches:PATH, kick-oracle-shot-power:PATH or kick-oracle-shot-direction:PATH)");
}

std::unique_ptr<world::Policy> MakeKeeper(uint64_t seed) {
  return std::make_unique<Keeper>(seed);
}

}  // namespace mimic::policies
