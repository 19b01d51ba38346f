// What an HFO trainer tells the players, as text they hear: the trainer's (say MSG) reaches every
// player as (hear T coach "MSG"). LARG/HFO's agents learn the game's setup and each trial's end
// this way (src/common.hpp: ParseConfig, ParseGameStatus, ParsePlayerOnBall); mimic's trainer
// (mimic-hfo-trainer) says the same words, plus one line of its own at each trial's start:
//
//   HFO_SETUP offense_name base_left defense_name base_right num_offense 1 num_defense 1
//       offense_nums 1 defense_nums 1                          once every player is on the field
//   MIMIC_TRIAL 7 frames_per_trial 1000 untouched_time 100     trial 7 starts (said with its
//                                                              placement, heard in its first cycle)
//   GOAL-1 | CAPTURED_BY_DEFENSE-1 | OUT_OF_BOUNDS | OUT_OF_TIME   how the trial ended
//   HFO_FINISHED                                               no more trials: players leave
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "common/world/action.h"

namespace mimic::env {

inline constexpr std::string_view kHfoFinished = "HFO_FINISHED";

// HFO's words for a terminal status: "GOAL-<unum>" (the scorer), "CAPTURED_BY_DEFENSE-<unum>"
// (the defender), "OUT_OF_BOUNDS", "OUT_OF_TIME". REQUIRES a terminal status but kServerDown.
std::string TrialEndMessage(world::TrialStatus status, int unum);
// The status a message announces, as HFO's ParseGameStatus reads it; nullopt for other messages.
std::optional<world::TrialStatus> ParseTrialEnd(std::string_view message);

struct HfoSetup {
  std::string offense_name = "base_left";
  std::string defense_name = "base_right";
  int num_offense = 1;
  int num_defense = 0;  // 0 (empty goal) or 1 (the keeper)
};
std::string HfoSetupMessage(const HfoSetup& setup);
std::optional<HfoSetup> ParseHfoSetup(std::string_view message);

struct TrialStart {
  uint64_t trial_id = 0;
  int frames_per_trial = 1000;  // TrialConfig::max_trial_time
  int untouched_time = 100;     // TrialConfig::max_untouched_time
};
std::string TrialStartMessage(const TrialStart& start);
std::optional<TrialStart> ParseTrialStart(std::string_view message);

}  // namespace mimic::env
