// GameLog: rcssserver 19's game log (.rcg, versions 5 and 6), its text log (.rcl) and its monitor
// stream (protocol 3-5, what `(dispinit version N)` gets), as text, from a World. No files: the
// caller writes what Take*() returns (mimic-server's GameLogFiles, the evaluator's trial
// recorder, the monitor sockets), so the format is one piece of code wherever it goes.
//
// What goes where, as rcssserver's Logger does it (docs/SIMULATOR.md, "Game logs"):
//   .rcg  "ULG6" (or 5), server_param (every parameter), player_param, 18 player_type; then after
//         each step except before_kick_off (and one in time_over): a playmode record when the
//         mode changed, a team record when a name or score changed, the show record. With
//         server::record_messages, referee messages and says as (msg T 1 "...") records; at the
//         end (msg T 1 "(result YYYYMMDDhhmm L_1-vs-R_0)") and a last team record.
//         With record_messages, also every datagram received, as (msg T 2 "Recv ...").
//   .rcl  "T,S\t" + every datagram received from a player ("Recv TEAM_UNUM: ..."), from the trainer
//         ("Recv Coach: ...") and every referee message ("(referee play_on)").
//
// Thread safety: none.
#pragma once

#include <cstdint>
#include <ctime>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/soccer/player_types.h"
#include "common/soccer/server_params.h"
#include "sim/world.h"

namespace mimic::protocol {

// rcssserver's message boards of (msg T BOARD "...").
inline constexpr int kMsgBoard = 1;
inline constexpr int kLogBoard = 2;

struct TeamNames {
  std::string left;  // "" when no team has that side ("null" in the records)
  std::string right;
};

// "A_1-vs-B_0" (rcssserver's team_name_score: a missing team is "null"), for file names and the
// result message.
std::string ResultName(const sim::World& world, const TeamNames& teams);

class GameLog {
 public:
  // `version` 5 or 6 (soccer::ReadLogSettings checks it).
  GameLog(int version, bool record_messages);

  // ---- .rcg ------------------------------------------------------------------------------
  // The header: ULG line, server_param, player_param, the player types. `player_seed` is what
  // player_param announces as random_seed (Match's player_param_seed()); `types` are the types
  // the match plays with (Match's player_types()), taken as they are so that the log cannot
  // disagree with the match.
  void Begin(const soccer::ServerParams& params, uint64_t player_seed,
             const std::vector<soccer::PlayerType>& types);
  // After a step: the records rcssserver's writeGameLog writes for it.
  void AfterStep(const sim::World& world, const TeamNames& teams);
  // A referee message ("play_on", "goal_l_1", ...): always in the text log; in the game log
  // only with record_messages.
  void Referee(const sim::World& world, const sim::RefereeMessage& message);
  // A player's say, in the game log with record_messages.
  void Say(const sim::World& world, const sim::Player& player, const TeamNames& teams,
           std::string_view message);
  // The closing records: the result message (its date from `start`; none without one, so a
  // recorded trial's log depends on its seeds alone) and the final team record.
  void End(const sim::World& world, const TeamNames& teams, std::optional<std::time_t> start);
  // The .rcg text written since the last call.
  std::string TakeGame() { return std::exchange(game_, {}); }

  // ---- .rcl ------------------------------------------------------------------------------
  void PlayerReceived(const sim::World& world, std::string_view team, int unum,
                      std::string_view datagram);
  void TrainerReceived(const sim::World& world, std::string_view datagram);
  void OnlineCoachReceived(const sim::World& world, std::string_view team,
                           std::string_view datagram);
  std::string TakeText() { return std::exchange(text_, {}); }

  // ---- monitors --------------------------------------------------------------------------
  // A monitor's show: the log's show plus the play mode id and the score, (show T (pm N) (tm ...)
  // ((b) ...) ...), in monitor protocol `monitor_version` (3, 4 or 5).
  static std::string MonitorShow(const sim::World& world, const TeamNames& teams,
                                 int monitor_version);
  static std::string PlayModeRecord(const sim::World& world);
  static std::string TeamRecord(const sim::World& world, const TeamNames& teams);
  static std::string MessageRecord(int64_t time, int board, std::string_view text);

 private:
  void TextLine(const sim::World& world, std::string_view message);
  void Received(const sim::World& world, const std::string& line);
  void TextLine(int64_t time, int64_t stoppage_time, std::string_view message);

  int version_;
  bool record_messages_;
  std::string game_;
  std::string text_;
  // What the last records said, so playmode and team records come only on a change.
  bool wrote_any_ = false;
  bool wrote_time_over_ = false;
  soccer::PlayMode last_mode_ = soccer::PlayMode::kBeforeKickOff;
  TeamNames last_teams_;
  int last_score_left_ = 0;
  int last_score_right_ = 0;
};

}  // namespace mimic::protocol
