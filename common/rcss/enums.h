// Small enumerations of the rcss protocol with their wire strings: play modes (SPEC.md section 7;
// the simulator reuses rcss::PlayMode as its own), sides, view modes, cards, check_ball results.
// ToString gives the exact wire spelling; Parse* returns nullopt for anything else.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace mimic::rcss {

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
std::string_view ToString(PlayMode m);
std::optional<PlayMode> ParsePlayMode(std::string_view s);

enum class Side : uint8_t { kLeft, kRight };
// "l" / "r".
std::string_view ToString(Side s);
std::optional<Side> ParseSide(std::string_view s);

enum class ViewWidth : uint8_t { kNarrow, kNormal, kWide };
std::string_view ToString(ViewWidth w);
std::optional<ViewWidth> ParseViewWidth(std::string_view s);

enum class ViewQuality : uint8_t { kHigh, kLow };
std::string_view ToString(ViewQuality q);
std::optional<ViewQuality> ParseViewQuality(std::string_view s);

enum class Card : uint8_t { kNone, kYellow, kRed };
// "none" / "yellow" / "red" (sense_body); fullstate and see_global write only "y" / "r".
std::string_view ToString(Card c);
std::optional<Card> ParseCard(std::string_view s);

// What a player did, as fullstate / see_global flag it: 't' tackling, else 'k' kicked this cycle,
// else 'f' foul-charged (rcssserver writes at most one of them).
enum class PlayerAction : uint8_t { kNone, kTackle, kKick, kFoulCharged };

// The trainer's (check_ball) answer.
enum class BallPosition : uint8_t { kInField, kGoalL, kGoalR, kOutOfField };
std::string_view ToString(BallPosition b);
std::optional<BallPosition> ParseBallPosition(std::string_view s);

}  // namespace mimic::rcss
