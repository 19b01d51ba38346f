// The game's small enumerations, one definition each for the simulator, the protocol codec and
// the agents: which side a player is on, a player's card, where the ball is for the trainer's
// check_ball. Their wire spellings ("l", "yellow", "goal_l", ...) belong to the codec
// (common/rcss/enums.h).
#pragma once

#include <cstdint>

namespace mimic::soccer {

// The values are signs: +1 attacks +x in the global frame (the left team), -1 attacks -x.
enum class Side : int8_t { kLeft = 1, kNeutral = 0, kRight = -1 };

constexpr Side Opposite(Side s) {
  return s == Side::kLeft ? Side::kRight : s == Side::kRight ? Side::kLeft : Side::kNeutral;
}

enum class Card : uint8_t { kNone, kYellow, kRed };

// The trainer's (check_ball) answer.
enum class BallPosition : uint8_t { kInField, kGoalL, kGoalR, kOutOfField };

}  // namespace mimic::soccer
