// Play modes (SPEC.md section 7), in rcssserver's order and with its names ("play_on",
// "kick_off_l", ...), which the referees announce and the protocol carries; and the groups of
// modes the simulator's step and referees tell apart.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "common/soccer/types.h"

namespace mimic::soccer {

// In rcssserver's order (its PlayMode enum minus PM_Null), so the values are stable.
enum class PlayMode : uint8_t {
  kBeforeKickOff,
  kTimeOver,
  kPlayOn,
  kKickOffL,
  kKickOffR,
  kKickInL,
  kKickInR,
  kFreeKickL,
  kFreeKickR,
  kCornerKickL,
  kCornerKickR,
  kGoalKickL,
  kGoalKickR,
  kGoalL,  // after a goal by the left team ("goal_l")
  kGoalR,
  kDropBall,
  kOffsideL,
  kOffsideR,
  kPenaltyKickL,
  kPenaltyKickR,
  kFirstHalfOver,
  kPause,
  kHumanJudge,
  kFoulChargeL,
  kFoulChargeR,
  kFoulPushL,
  kFoulPushR,
  kFoulMultipleAttackL,
  kFoulMultipleAttackR,
  kFoulBallOutL,
  kFoulBallOutR,
  kBackPassL,
  kBackPassR,
  kFreeKickFaultL,
  kFreeKickFaultR,
  kCatchFaultL,
  kCatchFaultR,
  kIndirectFreeKickL,
  kIndirectFreeKickR,
  kPenaltySetupL,
  kPenaltySetupR,
  kPenaltyReadyL,
  kPenaltyReadyR,
  kPenaltyTakenL,
  kPenaltyTakenR,
  kPenaltyMissL,
  kPenaltyMissR,
  kPenaltyScoreL,
  kPenaltyScoreR,
  kIllegalDefenseL,
  kIllegalDefenseR,
};
inline constexpr int kNumPlayModes = static_cast<int>(PlayMode::kIllegalDefenseR) + 1;

// "before_kick_off", "kick_off_l", ...
std::string_view PlayModeName(PlayMode mode);
// nullopt for anything but a play mode's exact name.
std::optional<PlayMode> ParsePlayMode(std::string_view name);

// Modes in which the clock stops and objects still move (SPEC.md section 4, step 3).
bool IsStoppageMode(PlayMode mode);
// Modes in which a kick fails ("kick fault").
bool KickForbidden(PlayMode mode);
bool IsPenaltyShootOut(PlayMode mode);
// Kick-offs, kick-ins, free kicks, indirect free kicks and corner kicks (not goal kicks).
bool IsFreeKickLike(PlayMode mode);
bool IsGoalKick(PlayMode mode);
// The side whose set play `mode` is (kick-off, kick-in, free kick, corner, goal kick, and the
// free kick after an illegal defense), or kNeutral.
Side SetPlaySide(PlayMode mode);

}  // namespace mimic::soccer
