// Play mode names and groups, and the shared enumerations, against rcssserver 19's spellings
// (SPEC.md section 7).
#include "common/soccer/play_mode.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "common/soccer/types.h"

namespace mimic::soccer {
namespace {

TEST(PlayMode, EveryNameParsesBackToItsMode) {
  std::set<std::string> names;
  for (int i = 0; i < soccer::kNumPlayModes; ++i) {
    const auto mode = static_cast<PlayMode>(i);
    const std::string_view name = PlayModeName(mode);
    ASSERT_FALSE(name.empty()) << i;
    names.insert(std::string(name));
    EXPECT_EQ(ParsePlayMode(name), mode) << name;
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(soccer::kNumPlayModes));  // no two modes share a name
}

TEST(PlayMode, NamesAreRcssserversSpellings) {
  EXPECT_EQ(PlayModeName(PlayMode::kBeforeKickOff), "before_kick_off");
  EXPECT_EQ(PlayModeName(PlayMode::kPlayOn), "play_on");
  EXPECT_EQ(PlayModeName(PlayMode::kGoalL), "goal_l");
  EXPECT_EQ(PlayModeName(PlayMode::kFoulBallOutR), "foul_ballout_r");
  EXPECT_EQ(PlayModeName(PlayMode::kIllegalDefenseR), "illegal_defense_r");
  EXPECT_FALSE(ParsePlayMode("Play_On").has_value());
  EXPECT_FALSE(ParsePlayMode("play_on ").has_value());
  EXPECT_FALSE(ParsePlayMode("").has_value());
}

TEST(PlayMode, Groups) {
  EXPECT_TRUE(IsStoppageMode(PlayMode::kGoalR));
  EXPECT_TRUE(IsStoppageMode(PlayMode::kCatchFaultL));
  EXPECT_FALSE(IsStoppageMode(PlayMode::kPlayOn));
  EXPECT_FALSE(IsStoppageMode(PlayMode::kKickInL));
  EXPECT_TRUE(KickForbidden(PlayMode::kBeforeKickOff));
  EXPECT_TRUE(KickForbidden(PlayMode::kTimeOver));
  EXPECT_TRUE(KickForbidden(PlayMode::kOffsideL));
  EXPECT_FALSE(KickForbidden(PlayMode::kFreeKickR));
  EXPECT_TRUE(IsPenaltyShootOut(PlayMode::kPenaltySetupL));
  EXPECT_TRUE(IsPenaltyShootOut(PlayMode::kPenaltyScoreR));
  EXPECT_FALSE(
      IsPenaltyShootOut(PlayMode::kPenaltyKickL));  // a penalty kick in play, not a shoot-out
  EXPECT_FALSE(IsPenaltyShootOut(PlayMode::kIllegalDefenseL));
}

TEST(Side, OppositeSwapsTheTeamsAndKeepsNeutral) {
  EXPECT_EQ(Opposite(Side::kLeft), Side::kRight);
  EXPECT_EQ(Opposite(Side::kRight), Side::kLeft);
  EXPECT_EQ(Opposite(Side::kNeutral), Side::kNeutral);
  // The values are signs: the left team attacks +x.
  EXPECT_EQ(static_cast<int>(Side::kLeft), 1);
  EXPECT_EQ(static_cast<int>(Side::kRight), -1);
}

}  // namespace
}  // namespace mimic::soccer
