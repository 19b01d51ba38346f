// Wire strings of the protocol enumerations; see enums.h.
#include "common/rcss/enums.h"

#include <array>

namespace mimic::rcss {
namespace {

template <typename E, size_t N>
std::optional<E> Lookup(const std::array<std::string_view, N>& names, std::string_view s) {
  for (size_t i = 0; i < N; ++i) {
    if (names[i] == s) return static_cast<E>(i);
  }
  return std::nullopt;
}

constexpr std::array<std::string_view, 3> kViewWidthNames = {"narrow", "normal", "wide"};
constexpr std::array<std::string_view, 2> kViewQualityNames = {"high", "low"};
constexpr std::array<std::string_view, 3> kCardNames = {"none", "yellow", "red"};
constexpr std::array<std::string_view, 4> kBallPositionNames = {"in_field", "goal_l", "goal_r",
                                                                "out_of_field"};

}  // namespace

std::string_view ToString(PlayMode m) {
  return soccer::PlayModeName(m);
}
std::optional<PlayMode> ParsePlayMode(std::string_view s) {
  return soccer::ParsePlayMode(s);
}

std::string_view ToString(Side s) {
  return s == Side::kLeft ? "l" : s == Side::kRight ? "r" : "";
}
std::optional<Side> ParseSide(std::string_view s) {
  if (s == "l") return Side::kLeft;
  if (s == "r") return Side::kRight;
  return std::nullopt;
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
