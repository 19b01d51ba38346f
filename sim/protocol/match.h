// Match: rcssserver's protocol semantics over the simulator core, without any sockets.
// It turns datagram texts from players and the trainer into World calls and reply texts, and
// builds each cycle's sense_body, fullstate, see_global and think (SPEC.md sections 8-9, and the
// behaviour recorded from rcssserver 19.0.0 in tests/data/rcss19/). mimic-server
// (sim/server/udp_server.h) is only the UDP transport around it, and tests drive it directly.
//
// Thread safety: none.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/rcss/codec.h"
#include "common/soccer/player_types.h"
#include "sim/protocol/game_log.h"
#include "sim/protocol/visual.h"
#include "sim/world.h"

namespace mimic::protocol {

inline constexpr int kTrainer = -1;    // Outgoing::to for the trainer
inline constexpr int kNewClient = -2;  // Outgoing::to for the sender of a first datagram
inline constexpr int kOnlineCoachLeft = -3;  // Outgoing::to for the left team's online coach
inline constexpr int kOnlineCoachRight = -4;

// One datagram to send (without the NUL terminator; the transport adds it).
struct Outgoing {
  int to;  // a sim::PlayerId, or kTrainer
  std::string text;
};

// The parameter messages of the init burst (and of a game log's header: version 999 sends every
// parameter); param_messages.cc. `seed` is player_param's random_seed.
rcss::ParamMessage ServerParamMessage(const soccer::ServerParams& params, double version);
rcss::ParamMessage PlayerParamMessage(const soccer::PlayerParams& params, uint64_t seed);
rcss::ParamMessage PlayerTypeMessage(const soccer::ServerParams& params,
                                     const soccer::PlayerType& type, double version);
// The seed of the heterogeneous types, as rcssserver picks it: player::random_seed, else
// server::random_seed, else (where rcssserver draws one) the match's seed.
uint32_t PlayerTypeSeed(const soccer::ServerParams& params, uint64_t match_seed);

struct MatchCounters {
  uint64_t player_datagrams = 0;
  uint64_t trainer_datagrams = 0;
  uint64_t rejected_datagrams = 0;  // answered with an error
};

class Match {
 public:
  Match(const soccer::ServerParams& params, uint64_t seed);

  sim::World& world() { return world_; }
  const sim::World& world() const { return world_; }
  const soccer::ServerParams& params() const { return world_.params(); }
  const MatchCounters& counters() const { return counters_; }

  // ---- players ---------------------------------------------------------------------------
  // The first datagram of a new client on the player port. On success the player is connected
  // (its init burst is appended to `out`) and its id returned; otherwise `out` gets the error.
  std::optional<sim::PlayerId> ConnectPlayer(std::string_view datagram, std::vector<Outgoing>* out);
  void DisconnectPlayer(sim::PlayerId id);
  // A player that left ((bye), or a client the transport gave up on): off the field, so it is no
  // longer in fullstate (as rcssserver), and its uniform number is free for the next (init) (a
  // mimic extension: rcssserver hands out the next number, so a server can be reused by the next
  // run's clients).
  void RemovePlayer(sim::PlayerId id);
  bool connected(sim::PlayerId id) const { return clients_[id].connected; }
  double version(sim::PlayerId id) const { return clients_[id].version; }
  // A datagram from a connected player: its commands run in order until the first one that does
  // not parse (as rcssserver's parser does); replies and broadcasts go to `out`. Sets
  // `*done` when the datagram carried (done); sets `*bye` on (bye).
  void HandlePlayer(sim::PlayerId id, std::string_view datagram, std::vector<Outgoing>* out,
                    bool* done, bool* bye);

  // ---- trainer ---------------------------------------------------------------------------
  // The first datagram of a trainer on the coach port. rcssserver refuses a trainer unless coach
  // or coach_w_referee is on; a first datagram that is not init runs as a command and kicks off.
  bool ConnectTrainer(std::string_view datagram, std::vector<Outgoing>* out);
  void DisconnectTrainer();
  bool trainer_connected() const { return trainer_.connected; }
  bool trainer_eye() const { return trainer_.eye; }
  // A datagram from the connected trainer: only its first command runs (rcssserver's trainer
  // parser reads one command per datagram). Sets `*done` on (done). The transport handles (bye)
  // itself (a mimic extension; rcssserver's trainer answers it unknown_command).
  void HandleTrainer(std::string_view datagram, std::vector<Outgoing>* out, bool* done);

  // ---- online coaches (online_coach.cc) ---------------------------------------------------
  // The first datagram on the online coach port: (init TEAM [NAME] (version V)) for a team that
  // has players. On success the coach's init burst goes to its address
  // (OnlineCoachAddress(side)); otherwise `out` gets the error for the sender.
  std::optional<soccer::Side> ConnectOnlineCoach(std::string_view datagram,
                                                 std::vector<Outgoing>* out);
  void DisconnectOnlineCoach(soccer::Side side);
  bool online_coach_connected(soccer::Side side) const {
    return coaches_[side == soccer::Side::kLeft ? 0 : 1].connected;
  }
  // A datagram from a connected online coach: check_ball, look, team_names, eye,
  // change_player_type(s), team_graphic, say (the coach language's message, passed to its
  // players as said), compression, done. Sets `*done` on (done).
  void HandleOnlineCoach(soccer::Side side, std::string_view datagram, std::vector<Outgoing>* out,
                         bool* done);
  static int OnlineCoachAddress(soccer::Side side);

  // server::auto_mode: the game ended and game_over_wait cycles passed (the server should exit,
  // as rcssserver's "Game Over. Exiting...").
  bool game_over() const { return game_over_; }

  // A monitor's (dispstart): the kick-off, as the trainer's (start).
  void MonitorKickOff(std::vector<Outgoing>* out);

  // ---- the cycle -------------------------------------------------------------------------
  // One simulation step; referee announcements of the step go to `out`.
  void Step(std::vector<Outgoing>* out);
  // What each client gets after a step: players sense_body, fullstate (if enabled for the side),
  // heard says; the trainer see_global when its eye is on. (think) is separate.
  void CycleMessages(std::vector<Outgoing>* out);
  static constexpr std::string_view kThink = "(think)";

  // Message builders (also used by tests against recorded rcssserver output).
  rcss::SenseBody BuildSenseBody(sim::PlayerId id) const;
  rcss::Fullstate BuildFullstate(sim::PlayerId receiver) const;
  rcss::CoachVisual BuildCoachVisual(bool look) const;
  rcss::ParamMessage BuildServerParam(double version) const {
    return ServerParamMessage(params(), version);
  }
  rcss::ParamMessage BuildPlayerParam() const {
    return PlayerParamMessage(params().player, player_param_seed_);
  }
  rcss::ParamMessage BuildPlayerType(int id, double version) const {
    return PlayerTypeMessage(params(), types_[static_cast<size_t>(id)], version);
  }
  const std::vector<soccer::PlayerType>& player_types() const { return types_; }

  const std::string& team_name(soccer::Side side) const {
    return side == soccer::Side::kLeft ? team_left_ : team_right_;
  }
  TeamNames teams() const { return {team_left_, team_right_}; }
  uint64_t player_param_seed() const { return player_param_seed_; }

  // Game and text logs (and monitors) see every datagram, referee message, say and step from
  // now on. Not owned; nullptr detaches.
  void AttachLog(GameLog* log) { log_ = log; }

  // The players' visual sensor (see messages): CycleMessages appends the sees due after the
  // step, Step those due after the previous think (visual.h).
  VisualSensor& visual() { return visual_; }

 private:
  struct Client {
    bool connected = false;
    double version = 15.0;
    // Hearing (rcssserver's AudioSenderPlayerv8): what (ear ...) set for each side's players,
    // full messages (complete) and "someone spoke" notices (partial); and how many full
    // messages it can still take from each team (hear_max, +hear_inc a step, -hear_decay each).
    bool ear_left_complete = true, ear_left_partial = false;
    bool ear_right_complete = true, ear_right_partial = false;
    int hear_from_team = 1, hear_from_opp = 1;
    bool substituted = false;  // given a type (kick-off assignment or a coach's change)
  };
  struct Trainer {
    bool connected = false;
    bool eye = false;
    bool ear = false;
    double version = 15.0;
  };
  struct PendingSay {
    int from;  // player id or kTrainer
    std::string message;
  };

  // (say MSG): heard by the players in the next cycle's messages, by an ear-on trainer now.
  void PlayerSays(sim::PlayerId id, const std::string& message, std::vector<Outgoing>* out);
  // The says of the last think phase as player `listener` hears them (rcssserver 19's rules:
  // the trainer's, its own, then the others within audio_cut_dist, the attention target's first,
  // the rest in a random order; each in full while its team's hear capacity lasts and the ear is
  // on for complete messages, else as a notice when the ear takes partial ones).
  void AppendHeard(sim::PlayerId listener, std::vector<Outgoing>* out);
  // (ear ...): kInvalidArgument's reply for a team name nobody has.
  void SetEar(sim::PlayerId id, const rcss::player::Ear& c, std::vector<Outgoing>* out);
  // Full hear capacity for every player (kick-off, (recover)), as rcssserver's recoverAll.
  void RecoverHearing();
  // server::auto_mode after a step (rcssserver's checkAutoMode; kick_off.cc): before a kick-off,
  // kick off kick_off_wait cycles after all 22 players are there (or at once in later halves), or
  // connect_wait cycles after the start whoever is there; game over game_over_wait cycles after
  // time_over.
  void CheckAutoMode(std::vector<Outgoing>* out);
  struct OnlineCoach {
    bool connected = false;
    double version = 5.0;
    bool eye = false;
    std::string name;
  };
  // A team's substitutions, as rcssserver's Team keeps them (a coach that leaves and comes back
  // finds them as they were).
  struct TeamSubs {
    int subs = 0;  // substitutions made after the first kick-off (player::subs_max)
    // rcssserver's ptype_used_count: [type + 1] (0 for "never substituted"), set from the field
    // at the first kick-off, then one more for each type a substitution brings on (never less):
    // a type used pt_max times is "no_left_of_that_type". Empty (all 0) before the kick-off.
    std::vector<int> type_used;
  };
  struct CoachSay {
    soccer::Side side;
    std::string message;  // the coach language's message as said, e.g. (freeform "go")
    int64_t time = 0;     // when it was said
  };
  void CoachChangesType(soccer::Side side, int unum, int type, std::vector<Outgoing>* out);
  // (change_player_types (UNUM TYPE) ...), as rcssserver: before the kick-off only, all checked
  // first (an empty list: the form was wrong).
  void CoachChangesTypes(soccer::Side side, const std::vector<std::pair<int, int>>& pairs,
                         std::vector<Outgoing>* out);
  // rcssserver's canSendFreeform: in play_on only in the freeform_send_period cycles that open
  // every freeform_wait_period cycles of play.
  bool FreeformWindowOpen() const;
  // Each cycle: the coaches' queued messages their players now hear (outside play_on at once,
  // in play_on after clang_mess_delay cycles), and see_global to an eye-on coach.
  void DeliverCoachSays(std::vector<Outgoing>* out);
  void AppendOnlineCoachMessages(std::vector<Outgoing>* out);

  // The kick-off's work: the world's, full hearing, and at time 0 without
  // player::allow_mult_default_type the teams' player types (rcssserver's assignPlayerTypes:
  // the goalie first, then by number, each to the lowest type fielded fewer than pt_max times).
  void KickOff(std::vector<Outgoing>* out);
  // A player's new type (rcssserver's Stadium::substitute), told to everyone:
  // (change_player_type UNUM TYPE) to its team and their coach, (change_player_type UNUM) to the
  // others; counted against the team's subs_max and pt_max after the first kick-off.
  void Substitute(sim::PlayerId id, int type, std::vector<Outgoing>* out);
  // The side (attentionto TEAM UNUM) names, if any.
  std::optional<soccer::Side> AttentionSide(const sim::Player& me,
                                            const rcss::player::AttentionTo& c) const;
  void RunPlayerCommand(sim::PlayerId id, const rcss::player::Command& c,
                        std::vector<Outgoing>* out, bool* done, bool* bye);
  void RunTrainerCommand(const rcss::trainer::Command& c, std::vector<Outgoing>* out, bool* done);
  void FlushReferee(std::vector<Outgoing>* out);
  void AppendSees(VisualSensor::Moment moment, std::vector<Outgoing>* out);
  void AppendInitBurst(int to, double version, std::vector<Outgoing>* out) const;
  std::optional<soccer::Side> SideOfTeam(std::string_view team) const;

  sim::World world_;
  std::array<Client, sim::kMaxPlayers> clients_{};
  Trainer trainer_;
  std::string team_left_;
  std::string team_right_;
  std::vector<PendingSay> says_;
  MatchCounters counters_;
  rcss::SexpDocument scratch_;
  std::vector<rcss::player::Command> commands_;
  uint64_t player_param_seed_;
  // Which of several says a player hears first: a stream of its own, so hearing never moves
  // the simulator's noise (seeded from the match's seed).
  Rng hearing_rng_;
  std::vector<soccer::PlayerType> types_;  // the 18 player types, drawn at construction
  std::array<OnlineCoach, 2> coaches_{};   // left, right
  std::array<TeamSubs, 2> team_subs_{};    // left, right
  std::vector<CoachSay> coach_says_;
  int64_t play_on_start_ = 0;  // when play_on last began (freeform windows)
  soccer::PlayMode last_mode_ = soccer::PlayMode::kBeforeKickOff;
  GameLog* log_ = nullptr;
  int kick_off_wait_ = 0;  // auto_mode's countdowns, as rcssserver's
  int connect_wait_ = 0;
  int game_over_wait_ = 0;
  bool game_over_ = false;
  VisualSensor visual_;
  std::vector<sim::PlayerId> due_;
  rcss::See see_;
};

// A datagram without its trailing NULs; `*had_nul` says whether it ended with one.
std::string_view StripNul(std::string_view datagram, bool* had_nul);

// Splits a player datagram into its top-level expressions (and a trailing rest that is not one),
// so commands can run one by one up to the first bad one.
std::vector<std::string_view> SplitTopLevel(std::string_view datagram);

}  // namespace mimic::protocol
