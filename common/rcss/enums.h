// The wire strings of the enumerations the rcss protocol carries: the game's own (play modes,
// sides, cards, check_ball results; defined once in common/soccer) and the protocol's (view
// modes, the fullstate action flag). ToString gives the exact wire spelling; Parse* returns
// nullopt for anything else.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "common/soccer/play_mode.h"
#include "common/soccer/types.h"

namespace mimic::rcss {

// The codec speaks the game's vocabulary.
using soccer::BallPosition;
using soccer::Card;
using soccer::PlayMode;
using soccer::Side;

// "before_kick_off", "kick_off_l", ... (soccer::PlayModeName).
std::string_view ToString(PlayMode m);
std::optional<PlayMode> ParsePlayMode(std::string_view s);

// "l" / "r"; Side::kNeutral has no spelling ("").
std::string_view ToString(Side s);
std::optional<Side> ParseSide(std::string_view s);

enum class ViewWidth : uint8_t { kNarrow, kNormal, kWide };
std::string_view ToString(ViewWidth w);
std::optional<ViewWidth> ParseViewWidth(std::string_view s);

enum class ViewQuality : uint8_t { kHigh, kLow };
std::string_view ToString(ViewQuality q);
std::optional<ViewQuality> ParseViewQuality(std::string_view s);

// "none" / "yellow" / "red" (sense_body); fullstate and see_global write only "y" / "r".
std::string_view ToString(Card c);
std::optional<Card> ParseCard(std::string_view s);

// What a player did, as fullstate / see_global flag it: 't' tackling, else 'k' kicked this cycle,
// else 'f' foul-charged (rcssserver writes at most one of them).
enum class PlayerAction : uint8_t { kNone, kTackle, kKick, kFoulCharged };

// "in_field", "goal_l", "goal_r", "out_of_field".
std::string_view ToString(BallPosition b);
std::optional<BallPosition> ParseBallPosition(std::string_view s);

}  // namespace mimic::rcss
