#include "common/soccer/play_mode.h"

#include <array>

namespace mimic::soccer {
namespace {

constexpr std::array<std::string_view, kNumPlayModes> kPlayModeNames = {
    "before_kick_off",
    "time_over",
    "play_on",
    "kick_off_l",
    "kick_off_r",
    "kick_in_l",
    "kick_in_r",
    "free_kick_l",
    "free_kick_r",
    "corner_kick_l",
    "corner_kick_r",
    "goal_kick_l",
    "goal_kick_r",
    "goal_l",
    "goal_r",
    "drop_ball",
    "offside_l",
    "offside_r",
    "penalty_kick_l",
    "penalty_kick_r",
    "first_half_over",
    "pause",
    "human_judge",
    "foul_charge_l",
    "foul_charge_r",
    "foul_push_l",
    "foul_push_r",
    "foul_multiple_attack_l",
    "foul_multiple_attack_r",
    "foul_ballout_l",
    "foul_ballout_r",
    "back_pass_l",
    "back_pass_r",
    "free_kick_fault_l",
    "free_kick_fault_r",
    "catch_fault_l",
    "catch_fault_r",
    "indirect_free_kick_l",
    "indirect_free_kick_r",
    "penalty_setup_l",
    "penalty_setup_r",
    "penalty_ready_l",
    "penalty_ready_r",
    "penalty_taken_l",
    "penalty_taken_r",
    "penalty_miss_l",
    "penalty_miss_r",
    "penalty_score_l",
    "penalty_score_r",
    "illegal_defense_l",
    "illegal_defense_r",
};

}  // namespace

std::string_view PlayModeName(PlayMode m) {
  return kPlayModeNames[static_cast<size_t>(m)];
}

std::optional<PlayMode> ParsePlayMode(std::string_view name) {
  for (size_t i = 0; i < kPlayModeNames.size(); ++i) {
    if (kPlayModeNames[i] == name) return static_cast<PlayMode>(i);
  }
  return std::nullopt;
}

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

bool IsFreeKickLike(PlayMode m) {
  switch (m) {
    case PlayMode::kKickOffL:
    case PlayMode::kKickOffR:
    case PlayMode::kKickInL:
    case PlayMode::kKickInR:
    case PlayMode::kFreeKickL:
    case PlayMode::kFreeKickR:
    case PlayMode::kCornerKickL:
    case PlayMode::kCornerKickR:
    case PlayMode::kIndirectFreeKickL:
    case PlayMode::kIndirectFreeKickR:
      return true;
    default:
      return false;
  }
}

bool IsGoalKick(PlayMode m) {
  return m == PlayMode::kGoalKickL || m == PlayMode::kGoalKickR;
}

Side SetPlaySide(PlayMode m) {
  switch (m) {
    case PlayMode::kKickOffL:
    case PlayMode::kKickInL:
    case PlayMode::kFreeKickL:
    case PlayMode::kIndirectFreeKickL:
    case PlayMode::kCornerKickL:
    case PlayMode::kGoalKickL:
    case PlayMode::kIllegalDefenseR:
      return Side::kLeft;
    case PlayMode::kKickOffR:
    case PlayMode::kKickInR:
    case PlayMode::kFreeKickR:
    case PlayMode::kIndirectFreeKickR:
    case PlayMode::kCornerKickR:
    case PlayMode::kGoalKickR:
    case PlayMode::kIllegalDefenseL:
      return Side::kRight;
    default:
      return Side::kNeutral;
  }
}

}  // namespace mimic::soccer
