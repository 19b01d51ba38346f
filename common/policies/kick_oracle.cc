#include "common/policies/kick_oracle.h"

namespace mimic::policies {

void KickOracle::BeginTrial() {
  mimic_->BeginTrial();
  teacher_->BeginTrial();
}

world::Action KickOracle::Act(const world::WorldState& state) {
  const world::Action teacher = teacher_->Act(state);
  world::Action mimic = mimic_->Act(state);
  if (mimic.type != world::ActionType::kKick) return mimic;
  ++mimic_kicks_;
  if (teacher.type != world::ActionType::kKick) return mimic;
  ++corrected_kicks_;
  mimic.params[world::kKickPower] = teacher.params[world::kKickPower];
  mimic.params[world::kKickDirection] = teacher.params[world::kKickDirection];
  return mimic;
}

}  // namespace mimic::policies
