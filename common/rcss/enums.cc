// Wire strings of the protocol enumerations; see enums.h.
#include "common/rcss/enums.h"

#include <array>

namespace mimic::rcss {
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

template <typename E, size_t N>
std::optional<E> Lookup(const std::array<std::string_view, N>& names, std::string_view s) {
  for (size_t i = 0; i < N; ++i) {
    if (names[i] == s) return static_cast<E>(i);
  }
  return std::nullopt;
}

constexpr std::array<std::string_view, 2> kSideNames = {"l", "r"};
constexpr std::array<std::string_view, 3> kViewWidthNames = {"narrow", "normal", "wide"};
constexpr std::array<std::string_view, 2> kViewQualityNames = {"high", "low"};
constexpr std::array<std::string_view, 3> kCardNames = {"none", "yellow", "red"};
constexpr std::array<std::string_view, 4> kBallPositionNames = {"in_field", "goal_l", "goal_r",
                                                                "out_of_field"};

}  // namespace

std::string_view ToString(PlayMode m) {
  return kPlayModeNames[static_cast<size_t>(m)];
}
std::optional<PlayMode> ParsePlayMode(std::string_view s) {
  return Lookup<PlayMode>(kPlayModeNames, s);
}

std::string_view ToString(Side s) {
  return kSideNames[static_cast<size_t>(s)];
}
std::optional<Side> ParseSide(std::string_view s) {
  return Lookup<Side>(kSideNames, s);
}

std::string_view ToString(ViewWidth w) {
  return kViewWidthNames[static_cast<size_t>(w)];
}
std::optional<ViewWidth> ParseViewWidth(std::string_view s) {
  return Lookup<ViewWidth>(kViewWidthNames, s);
}

std::string_view ToString(ViewQuality q) {
  return kViewQualityNames[static_cast<size_t>(q)];
}
std::optional<ViewQuality> ParseViewQuality(std::string_view s) {
  return Lookup<ViewQuality>(kViewQualityNames, s);
}

std::string_view ToString(Card c) {
  return kCardNames[static_cast<size_t>(c)];
}
std::optional<Card> ParseCard(std::string_view s) {
  return Lookup<Card>(kCardNames, s);
}

std::string_view ToString(BallPosition b) {
  return kBallPositionNames[static_cast<size_t>(b)];
}
std::optional<BallPosition> ParseBallPosition(std::string_view s) {
  return Lookup<BallPosition>(kBallPositionNames, s);
}

}  // namespace mimic::rcss
