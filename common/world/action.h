// The parameterized action space: the paper's four discrete actions with their six continuous
// parameters (SPEC.md section 12), plus the keeper's catch and a no-op, which the mimic network
// never outputs.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace mimic::world {

enum class ActionType : uint8_t {
  kDash = 0,
  kTurn = 1,
  kTackle = 2,
  kKick = 3,
  kCatch = 4,  // goalie only; param: direction
  kNoop = 5,
};
inline constexpr int kNumLearnedActions = 4;  // Dash, Turn, Tackle, Kick
inline constexpr int kNumParams = 6;

// Parameter slots, in the paper's order, raw units (power, degrees).
enum Param : int {
  kDashPower = 0,
  kDashDirection = 1,
  kTurnDirection = 2,
  kTackleDirection = 3,
  kKickPower = 4,
  kKickDirection = 5,
};

struct ParamRange {
  double lo;
  double hi;
};
// Legal ranges (HFO's documented ranges; dash power's lower bound is the server's
// min_dash_power, 0 for rcssserver 19).
inline constexpr std::array<ParamRange, kNumParams> kParamRanges = {{
    {0.0, 100.0}, {-180.0, 180.0}, {-180.0, 180.0}, {-180.0, 180.0}, {0.0, 100.0}, {-180.0, 180.0}}};

// Which slots belong to each learned action (the loss mask).
inline constexpr bool ParamBelongsTo(ActionType a, int slot) {
  switch (a) {
    case ActionType::kDash: return slot == kDashPower || slot == kDashDirection;
    case ActionType::kTurn: return slot == kTurnDirection;
    case ActionType::kTackle: return slot == kTackleDirection;
    case ActionType::kKick: return slot == kKickPower || slot == kKickDirection;
    default: return false;
  }
}

struct Action {
  ActionType type = ActionType::kNoop;
  std::array<double, kNumParams> params{};  // slots not of `type` are 0
  double catch_direction = 0.0;             // kCatch only

  static Action Dash(double power, double direction) {
    Action a{ActionType::kDash, {}, 0.0};
    a.params[kDashPower] = power;
    a.params[kDashDirection] = direction;
    return a;
  }
  static Action Turn(double direction) {
    Action a{ActionType::kTurn, {}, 0.0};
    a.params[kTurnDirection] = direction;
    return a;
  }
  static Action Tackle(double direction) {
    Action a{ActionType::kTackle, {}, 0.0};
    a.params[kTackleDirection] = direction;
    return a;
  }
  static Action Kick(double power, double direction) {
    Action a{ActionType::kKick, {}, 0.0};
    a.params[kKickPower] = power;
    a.params[kKickDirection] = direction;
    return a;
  }
  static Action Catch(double direction) { return Action{ActionType::kCatch, {}, direction}; }
  static Action Noop() { return Action{}; }
};

inline constexpr std::string_view ActionName(ActionType a) {
  switch (a) {
    case ActionType::kDash: return "dash";
    case ActionType::kTurn: return "turn";
    case ActionType::kTackle: return "tackle";
    case ActionType::kKick: return "kick";
    case ActionType::kCatch: return "catch";
    case ActionType::kNoop: return "noop";
  }
  return "unknown";
}

// How a trial ended (HFO's status codes, SPEC.md 10.7).
enum class TrialStatus : uint8_t {
  kInGame = 0,
  kGoal = 1,
  kCapturedByDefense = 2,
  kOutOfBounds = 3,
  kOutOfTime = 4,
  kServerDown = 5,
};

inline constexpr std::string_view TrialStatusName(TrialStatus s) {
  switch (s) {
    case TrialStatus::kInGame: return "IN_GAME";
    case TrialStatus::kGoal: return "GOAL";
    case TrialStatus::kCapturedByDefense: return "CAPTURED_BY_DEFENSE";
    case TrialStatus::kOutOfBounds: return "OUT_OF_BOUNDS";
    case TrialStatus::kOutOfTime: return "OUT_OF_TIME";
    case TrialStatus::kServerDown: return "SERVER_DOWN";
  }
  return "UNKNOWN";
}

}  // namespace mimic::world
