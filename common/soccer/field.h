// Compile-time field geometry (SPEC.md section 2), the same for the simulator, the features and
// the agents. Lengths in metres, global frame: the centre spot at (0, 0), the left team's goal at
// x = -kPitchHalfLength. Parameters a server can change (goal_width, ...) live in
// server_params.h; kGoalHalfWidth here is the default goal's, which HFO's features use.
#pragma once

namespace mimic::soccer {

inline constexpr int kMaxPlayersPerSide = 11;

inline constexpr double kPitchHalfLength = 52.5;
inline constexpr double kPitchHalfWidth = 34.0;
inline constexpr double kPitchMargin = 5.0;
inline constexpr double kKickOffClearDistance = 9.15;
inline constexpr double kPenaltyAreaLength = 16.5;
inline constexpr double kPenaltyAreaHalfWidth = 20.16;
inline constexpr double kGoalAreaLength = 5.5;
inline constexpr double kGoalAreaHalfWidth = 9.16;
inline constexpr double kGoalDepth = 2.44;
inline constexpr double kGoalPostRadius = 0.06;
inline constexpr double kGoalHalfWidth = 7.01;  // goal_width 14.02 / 2

}  // namespace mimic::soccer
