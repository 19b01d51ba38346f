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
#include "sim/protocol/game_log.h"
#include "sim/protocol/visual.h"
#include "sim/world.h"

namespace mimic::protocol {

inline constexpr int kTrainer = -1;    // Outgoing::to for the trainer
inline constexpr int kNewClient = -2;  // Outgoing::to for the sender of a first datagram

// One datagram to send (without the NUL terminator; the transport adds it).
struct Outgoing {
  int to;  // a sim::PlayerId, or kTrainer
  std::string text;
};

// The parameter messages of the init burst (and of a game log's header: version 999 sends every
// parameter). `seed` is player_param's random_seed.
rcss::ParamMessage ServerParamMessage(const soccer::ServerParams& params, double version);
rcss::ParamMessage PlayerParamMessage(uint64_t seed);
rcss::ParamMessage PlayerTypeMessage(const soccer::ServerParams& params, int id, double version);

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
  rcss::ParamMessage BuildPlayerParam() const { return PlayerParamMessage(player_param_seed_); }
  rcss::ParamMessage BuildPlayerType(int id, double version) const {
    return PlayerTypeMessage(params(), id, version);
  }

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
  GameLog* log_ = nullptr;
  VisualSensor visual_;
  std::vector<sim::PlayerId> due_;
  rcss::See see_;
};

// Splits a player datagram into its top-level expressions (and a trailing rest that is not one),
// so commands can run one by one up to the first bad one.
std::vector<std::string_view> SplitTopLevel(std::string_view datagram);

}  // namespace mimic::protocol
