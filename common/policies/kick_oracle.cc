#include "common/policies/kick_oracle.h"

namespace mimic::policies {

void KickOracle::BeginTrial() {
  mimic_->BeginTrial();
  teacher_->BeginTrial();
}

std::string_view KickOracle::name() const {
  switch (scope_) {
    case KickOracleScope::kShots:
      if (params_ == KickOracleParams::kPower) return "kick-oracle-shot-power";
      if (params_ == KickOracleParams::kDirection) return "kick-oracle-shot-direction";
      return "kick-oracle-shots";
    case KickOracleScope::kTouches:
      return "kick-oracle-touches";
    case KickOracleScope::kAll:
      break;
  }
  return "kick-oracle";
}

world::Action KickOracle::Act(const world::WorldState& state) {
  const world::Action teacher = teacher_->Act(state);
  world::Action mimic = mimic_->Act(state);
  if (mimic.type != world::ActionType::kKick) return mimic;
  ++mimic_kicks_;
  if (teacher.type != world::ActionType::kKick) return mimic;
  // The teacher accelerates a shot as far as it can: full power up to float rounding (99.99...),
  // where its dribble touches stay below about 60.
  constexpr double kShotPower = 99.0;
  const bool shot = teacher.params[world::kKickPower] >= kShotPower;
  if ((scope_ == KickOracleScope::kShots && !shot) ||
      (scope_ == KickOracleScope::kTouches && shot)) {
    return mimic;
  }
  ++corrected_kicks_;
  if (params_ != KickOracleParams::kDirection) {
    mimic.params[world::kKickPower] = teacher.params[world::kKickPower];
  }
  if (params_ != KickOracleParams::kPower) {
    mimic.params[world::kKickDirection] = teacher.params[world::kKickDirection];
  }
  return mimic;
}

}  // namespace mimic::policies
