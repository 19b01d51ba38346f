// The trainer's words (common/env/hfo_messages.h): HFO's, read as HFO's agents read them.
#include "common/env/hfo_messages.h"

#include <gtest/gtest.h>

namespace mimic::env {
namespace {

using world::TrialStatus;

TEST(HfoMessages, TrialEndsInHfosWordsAndBack) {
  EXPECT_EQ(TrialEndMessage(TrialStatus::kGoal, 1), "GOAL-1");
  EXPECT_EQ(TrialEndMessage(TrialStatus::kCapturedByDefense, 1), "CAPTURED_BY_DEFENSE-1");
  EXPECT_EQ(TrialEndMessage(TrialStatus::kOutOfBounds, 1), "OUT_OF_BOUNDS");
  EXPECT_EQ(TrialEndMessage(TrialStatus::kOutOfTime, 1), "OUT_OF_TIME");
  for (TrialStatus s : {TrialStatus::kGoal, TrialStatus::kCapturedByDefense,
                        TrialStatus::kOutOfBounds, TrialStatus::kOutOfTime}) {
    EXPECT_EQ(ParseTrialEnd(TrialEndMessage(s, 3)), s);
  }
  // HFO's ParseGameStatus: GOAL and CAPTURED_BY_DEFENSE anywhere, the other two exactly.
  EXPECT_EQ(ParseTrialEnd("GOAL_l"), TrialStatus::kGoal);
  EXPECT_FALSE(ParseTrialEnd("OUT_OF_BOUNDS "));
  EXPECT_FALSE(ParseTrialEnd("HFO_FINISHED"));
  EXPECT_FALSE(ParseTrialEnd(HfoSetupMessage({})));
  EXPECT_FALSE(ParseTrialEnd(TrialStartMessage({})));
}

TEST(HfoMessages, SetupIsHfosAndParsesBack) {
  HfoSetup s;
  s.num_defense = 1;
  EXPECT_EQ(HfoSetupMessage(s),
            "HFO_SETUP offense_name base_left defense_name base_right num_offense 1 num_defense 1 "
            "offense_nums 1 defense_nums 1");
  auto back = ParseHfoSetup(HfoSetupMessage(s));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->num_offense, 1);
  EXPECT_EQ(back->num_defense, 1);
  EXPECT_EQ(back->defense_name, "base_right");
  EXPECT_FALSE(ParseHfoSetup("HFO_SETUP offense_name x"));
  EXPECT_FALSE(ParseHfoSetup("GOAL-1"));
}

TEST(HfoMessages, TrialStartParsesBackAndRefusesGarbage) {
  const TrialStart t{12345678901234ull, -1, 100};
  EXPECT_EQ(TrialStartMessage(t),
            "MIMIC_TRIAL 12345678901234 frames_per_trial -1 untouched_time 100");
  auto back = ParseTrialStart(TrialStartMessage(t));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->trial_id, t.trial_id);
  EXPECT_EQ(back->frames_per_trial, -1);
  EXPECT_EQ(back->untouched_time, 100);
  EXPECT_FALSE(ParseTrialStart("MIMIC_TRIAL 1 frames_per_trial 10"));
  EXPECT_FALSE(ParseTrialStart("MIMIC_TRIAL x frames_per_trial 10 untouched_time 1"));
  EXPECT_FALSE(ParseTrialStart("MIMIC_TRIAL -1 frames_per_trial 10 untouched_time 1"));
}

}  // namespace
}  // namespace mimic::env
