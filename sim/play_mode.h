// Play modes of rcssserver 19 with their wire strings (SPEC.md section 7).
// For set plays the suffix is the side that gets the kick; for offences (offside_l, foul_charge_l,
// back_pass_l, *_fault_l) it is the side that committed it.
#pragma once

#include <optional>
#include <string_view>

namespace mimic::sim {

enum class PlayMode : int {
  kNull = 0,
  kBeforeKickOff,
  kTimeOver,
  kPlayOn,
  kKickOffLeft,
  kKickOffRight,
  kKickInLeft,
  kKickInRight,
  kFreeKickLeft,
  kFreeKickRight,
  kCornerKickLeft,
  kCornerKickRight,
  kGoalKickLeft,
  kGoalKickRight,
  kAfterGoalLeft,   // "goal_l": the left team scored
  kAfterGoalRight,  // "goal_r"
  kDropBall,
  kOffsideLeft,
  kOffsideRight,
  kPenaltyKickLeft,
  kPenaltyKickRight,
  kFirstHalfOver,
  kPause,
  kHumanJudge,
  kFoulChargeLeft,
  kFoulChargeRight,
  kFoulPushLeft,
  kFoulPushRight,
  kFoulMultipleAttackerLeft,
  kFoulMultipleAttackerRight,
  kFoulBallOutLeft,
  kFoulBallOutRight,
  kBackPassLeft,
  kBackPassRight,
  kFreeKickFaultLeft,
  kFreeKickFaultRight,
  kCatchFaultLeft,
  kCatchFaultRight,
  kIndirectFreeKickLeft,
  kIndirectFreeKickRight,
  kPenaltySetupLeft,
  kPenaltySetupRight,
  kPenaltyReadyLeft,
  kPenaltyReadyRight,
  kPenaltyTakenLeft,
  kPenaltyTakenRight,
  kPenaltyMissLeft,
  kPenaltyMissRight,
  kPenaltyScoreLeft,
  kPenaltyScoreRight,
  kIllegalDefenseLeft,
  kIllegalDefenseRight,
  kCount,
};

// The wire string, e.g. "kick_off_l"; "" for kNull.
std::string_view PlayModeName(PlayMode mode);
// The mode for a wire string; nullopt for an unknown name (the trainer gets illegal_mode).
std::optional<PlayMode> ParsePlayMode(std::string_view name);

// Modes in which the clock stops and objects still move (SPEC.md section 4, step 3).
bool IsStoppageMode(PlayMode mode);
// Modes in which a kick fails ("kick fault").
bool KickForbidden(PlayMode mode);
bool IsPenaltyShootOut(PlayMode mode);

}  // namespace mimic::sim
