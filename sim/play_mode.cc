#include "sim/play_mode.h"

namespace mimic::sim {

bool IsStoppageMode(PlayMode m) {
  switch (m) {
    case PlayMode::kGoalL:
    case PlayMode::kGoalR:
    case PlayMode::kOffsideL:
    case PlayMode::kOffsideR:
    case PlayMode::kIllegalDefenseL:
    case PlayMode::kIllegalDefenseR:
    case PlayMode::kFoulChargeL:
    case PlayMode::kFoulChargeR:
    case PlayMode::kFoulPushL:
    case PlayMode::kFoulPushR:
    case PlayMode::kBackPassL:
    case PlayMode::kBackPassR:
    case PlayMode::kFreeKickFaultL:
    case PlayMode::kFreeKickFaultR:
    case PlayMode::kCatchFaultL:
    case PlayMode::kCatchFaultR:
      return true;
    default:
      return false;
  }
}

bool KickForbidden(PlayMode m) {
  return m == PlayMode::kBeforeKickOff || m == PlayMode::kTimeOver || IsStoppageMode(m);
}

bool IsPenaltyShootOut(PlayMode m) {
  const int i = static_cast<int>(m);
  return i >= static_cast<int>(PlayMode::kPenaltySetupL) &&
         i <= static_cast<int>(PlayMode::kPenaltyScoreR);
}

}  // namespace mimic::sim
