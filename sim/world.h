// The simulator core: rcssserver 19.0.0 physics and referees for type-0 players
// (SPEC.md sections 4-7). Pure: no sockets, files, threads or clocks; the random generator is
// owned here and seeded by the caller, so the same seed and the same command sequence give the
// same trajectory bit for bit.
//
// The host (mimic-server, the embedded HFO environment, tests) drives it like rcssserver's main
// loop: player and trainer commands act at receipt (turn, kick, tackle, catch and move compute
// their effect at once; dash only records the legs), then Step() advances one simulator cycle.
//
// One class, its methods in one file per concept: world.cc (connection, the step's order),
// player_commands.cc, trainer.cc (trainer commands and the in-process HFO placements),
// movement.cc (dash effects, motion, collisions, stamina), referee.cc (the referees and the ball
// events they judge) and set_plays.cc (play modes and set-play placements); pitch.h holds the
// geometry they share.
//
// Thread safety: none; one World belongs to one thread.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/core/geometry.h"
#include "common/core/rng.h"
#include "common/core/status.h"
#include "common/soccer/field.h"
#include "common/soccer/play_mode.h"
#include "common/soccer/server_params.h"
#include "common/soccer/types.h"

namespace mimic::sim {

// The game's vocabulary (common/soccer), used unqualified in the simulator.
using soccer::BallPosition;
using soccer::Card;
using soccer::kMaxPlayersPerSide;
using soccer::PlayMode;
using soccer::ServerParams;
using soccer::Side;

inline constexpr int kMaxPlayers = 2 * kMaxPlayersPerSide;

// The largest coordinate, velocity component or arm distance a command may set (a million metres:
// far beyond any place a client can mean, far below where squares and sums overflow). rcssserver
// bounds none of these; mimic clamps each to +-this at receipt, as rcssserver clamps the
// arguments it does bound (dash power, turn moment, ...), so every number it writes stays finite.
inline constexpr double kMaxCommandMagnitude = 1e6;

// Index of a player in the World: 0..10 left unum 1..11, 11..21 right unum 1..11.
using PlayerId = int;
inline constexpr PlayerId PlayerIndex(Side side, int unum) {
  return (side == Side::kLeft ? 0 : kMaxPlayersPerSide) + unum - 1;
}

struct Ball {
  Vec2 pos;
  Vec2 vel;
  Vec2 accel;
};

// The one-cycle command state of one leg (v19 bipedal model).
struct Leg {
  enum class Command : uint8_t { kNone, kDash, kTurn, kKick, kTackle, kMove };
  Command command = Command::kNone;
  double dash_power = 0.0;  // normalized (clamped) at receipt
  double dash_dir = 0.0;    // degrees, clamped and quantized at receipt
};

// Counters reported in sense_body and fullstate.
// What a player's kick, catch or tackle did, for the game log's player state (protocol only).
enum PlayerEvent : unsigned {
  kEventKick = 1u << 0,
  kEventKickFault = 1u << 1,
  kEventCatch = 1u << 2,
  kEventCatchFault = 1u << 3,
  kEventTackle = 1u << 4,
  kEventTackleFault = 1u << 5,
};

struct CommandCounts {
  int kick = 0, dash = 0, turn = 0, say = 0, turn_neck = 0, catch_ball = 0, move = 0,
      change_view = 0, change_focus = 0, tackle = 0, pointto = 0, attentionto = 0;
};

struct Player {
  bool enabled = false;
  int type = 0;  // heterogeneous player type (World::SetPlayerTypes); 0: the default player
  Side side = Side::kLeft;
  int unum = 0;
  bool goalie = false;

  Vec2 pos;
  Vec2 vel;
  Vec2 accel;
  double body = 0.0;            // radians; pending (set by turn, committed in the step)
  double body_committed = 0.0;  // radians; what is reported
  double neck = 0.0;            // radians, relative to the body; pending
  double neck_committed = 0.0;

  double stamina = 8000.0;
  double effort = 1.0;
  double recovery = 1.0;
  double capacity = 130600.0;

  Leg left_leg;
  Leg right_leg;
  bool command_done = false;    // a main command was accepted this cycle (or a lock holds)
  bool turn_neck_done = false;
  int kick_cycles = 0;
  int dash_cycles = 0;
  int tackle_cycles = 0;        // > 0: locked after a tackle (the 't' flag)
  int foul_cycles = 0;          // > 0: foul-charged (the 'f' flag)
  int goalie_catch_ban = 0;
  int goalie_moves_since_catch = 0;
  CommandCounts counts;
  Card card = Card::kNone;

  // Collision flags, accumulated until the next sense_body (see World::sense_flags).
  bool collided_ball = false;
  bool collided_player = false;
  bool collided_post = false;

  // Pointing arm (protocol only; no physics).
  bool arm_pointing = false;
  Vec2 arm_target;
  int arm_expires = 0;
  int arm_movable_in = 0;
  // View mode (protocol only).
  int view_width = 1;      // 0 narrow, 1 normal, 2 wide
  bool view_quality_high = true;
  // synch_see mode's view angles (60, 120, 180 degrees for the visible_angle 90; the protocol's
  // visual sensor keeps the mode, the game log shows the angle).
  bool synch_see_view = false;
  // Kick, catch and tackle events of the commands before step `events_step` (protocol only: the
  // game log shows them after that step; a tackle's while its lock holds).
  unsigned events = 0;
  uint64_t events_step = 0;
  // Attention (protocol only).
  Side focus_side = Side::kNeutral;
  int focus_unum = 0;

  // Collision bookkeeping inside one collision pass.
  Vec2 collision_pos_sum;
  int collision_count = 0;
  bool collided = false;

  // The fullstate flags: 't' while the tackle lock holds, 'k' in the cycle after a kick (or a
  // kick fault), 'f' while foul-charged.
  bool Tackling() const { return tackle_cycles > 0; }
  bool Kicked() const { return kick_cycles >= 0; }
  bool FoulCharged() const { return foul_cycles > 0; }
};

// What a host must tell the client after a command.
enum class CommandReply : uint8_t {
  kOk,
  kIgnored,                  // another main command already ran this cycle, or wrong mode
  kWarnMovingToOpponentField,  // "(warning moving_to_opponent_field)"
  kTooManyMoves,             // "(error too_many_moves)"
};

// A referee announcement: the host forwards it as (hear T referee MSG) to players and
// (hear referee T MSG) to an ear-on trainer.
struct RefereeMessage {
  int64_t time;
  std::string text;
  int64_t stoppage_time = 0;  // when it was announced (the text log's "T,S")
};

class World {
 public:
  // REQUIRES: ValidateServerParams(params).ok().
  World(const ServerParams& params, uint64_t seed);

  const ServerParams& params() const { return params_; }

  // ---- connection -----------------------------------------------------------------------
  // Enables the next free unum of `side` (1, 2, ... in connection order) as rcssserver does on
  // init: body angle 0 on both sides, position (-3 unum s, -37), full stamina.
  // Fails when the side is full or a second goalie is asked for.
  Result<PlayerId> AddPlayer(Side side, bool goalie);
  // Enables a specific unum (used by tests and reconnect logic).
  Result<PlayerId> AddPlayer(Side side, int unum, bool goalie);
  void RemovePlayer(PlayerId id);

  // ---- player commands (act at receipt; SPEC.md section 4; player_commands.cc) ----------
  // `(dash P D)`: both legs get (P, D).
  CommandReply Dash(PlayerId id, double power, double dir_deg);
  // `(dash (l P D) (r P D))`, either leg optional.
  struct LegDash {
    double power;
    double dir_deg;
  };
  CommandReply DashLegs(PlayerId id, std::optional<LegDash> left, std::optional<LegDash> right);
  CommandReply Turn(PlayerId id, double moment_deg);
  CommandReply TurnNeck(PlayerId id, double moment_deg);
  CommandReply Kick(PlayerId id, double power, double dir_deg);
  CommandReply Tackle(PlayerId id, double power_or_dir_deg, bool foul);
  CommandReply Catch(PlayerId id, double dir_deg);
  // x and y are clamped to +-kMaxCommandMagnitude.
  CommandReply Move(PlayerId id, double x, double y);
  // Protocol-only commands: counters and arm/view/attention state.
  void ChangeView(PlayerId id, int width, bool high_quality);
  // The view quality without a change_view count ((synch_see) makes it high).
  void SetViewQuality(PlayerId id, bool high_quality);
  void SetSynchSeeView(PlayerId id, bool on) { players_[id].synch_see_view = on; }
  void Say(PlayerId id);
  // dist is clamped to +-kMaxCommandMagnitude.
  void PointTo(PlayerId id, double dist, double dir_deg);
  void PointToOff(PlayerId id);
  void AttentionTo(PlayerId id, Side side, int unum);
  void AttentionToOff(PlayerId id);
  void ChangeFocus(PlayerId id);

  // ---- heterogeneous players (world.cc) --------------------------------------------------
  // The server parameters as a player of each type sees them (soccer::ParamsOfType; index 0 may
  // be left to params()) and each type's catchable_area_l_stretch. Without types every player
  // is type 0.
  void SetPlayerTypes(std::vector<ServerParams> type_params, std::vector<double> stretch);
  // A player becomes `type` (rcssserver's substitute: full recovery). false for a type there is
  // not.
  bool ChangePlayerType(PlayerId id, int type);
  const ServerParams& ParamsOf(const Player& p) const {
    return p.type == 0 || type_params_.empty() ? params_ : type_params_[p.type];
  }
  double StretchOf(const Player& p) const {
    return p.type == 0 || type_stretch_.empty() ? 1.0 : type_stretch_[p.type];
  }

  // ---- trainer commands (trainer.cc) -----------------------------------------------------
  // `(start)`: kick-off at the current time (kick_off_l at time 0), with full recovery.
  void KickOff();
  // `(change_mode M)`: only sets the mode, with the referees' side effects.
  void ChangePlayMode(PlayMode mode);
  // `(move (ball) ...)`: releases a held ball. Each coordinate of pos and vel, here and in
  // MovePlayer, is clamped to +-kMaxCommandMagnitude.
  void MoveBall(Vec2 pos, Vec2 vel);
  // `(move (player T U) X Y [DIR [VX VY]])`; false when there is no such enabled player.
  bool MovePlayer(Side side, int unum, Vec2 pos, std::optional<double> body_deg,
                  std::optional<Vec2> vel);
  // `(recover)`: full recovery for every player.
  void RecoverAll();
  BallPosition CheckBall() const;

  // ---- the simulation step -------------------------------------------------------------
  void Step();

  // ---- state ---------------------------------------------------------------------------
  int64_t time() const { return time_; }
  int64_t stoppage_time() const { return stoppage_time_; }
  // Steps taken so far (whatever the mode; the clock does not move in every step).
  uint64_t steps() const { return steps_; }
  PlayMode play_mode() const { return play_mode_; }
  const Ball& ball() const { return ball_; }
  const Player& player(PlayerId id) const { return players_[id]; }
  const std::array<Player, kMaxPlayers>& players() const { return players_; }
  // The goalie holding the ball, if any.
  std::optional<PlayerId> ball_catcher() const {
    return catcher_ < 0 ? std::nullopt : std::optional<PlayerId>(catcher_);
  }
  int score(Side side) const { return side == Side::kLeft ? score_left_ : score_right_; }
  bool BallKickable(PlayerId id) const;

  // Collision flags to report in this cycle's sense_body: everything since the previous Step()
  // ended (including collisions caused by trainer moves in between).
  struct SenseFlags {
    bool ball = false, player = false, post = false;
  };
  SenseFlags sense_flags(PlayerId id) const { return sense_flags_[id]; }

  // Referee announcements since the last call (in order).
  std::vector<RefereeMessage> TakeRefereeMessages();

  // Direct state access for tests and for trial resets in-process (HFO), which place objects
  // the way HFO's referee does: position set, velocity and acceleration zeroed.
  void PlaceBall(Vec2 pos);
  void PlacePlayer(PlayerId id, Vec2 pos);
  void SetBodyAngle(PlayerId id, double body_deg);
  Rng& rng() { return rng_; }

 private:
  // Step phases (movement.cc; ResetCommandFlags in world.cc).
  void ApplyDashEffect(Player& p);
  void ResetCommandFlags(Player& p);
  void TurnMovableObjects();
  void IncMovableObjects();
  // rcssserver's MPObject::_inc for one object: clamp, noise, wind, posts, move, decay.
  template <typename CollidePost>
  void IntegrateObject(Vec2& pos, Vec2& vel, Vec2& accel, double size, double decay, double rand,
                       double weight, double max_accel, double max_speed, CollidePost on_post);
  void UpdateStamina(Player& p);
  void Collisions();
  void CollidePair(Vec2 a_pos, double a_size, Vec2 b_pos, double b_size, Vec2* a_out, Vec2* b_out);
  void RecoverPlayer(Player& p);
  // Records a kick, catch or tackle event of the coming step.
  void NoteEvent(Player& p, unsigned event);

  // Referees and the ball events they judge (referee.cc; SPEC.md section 7, only those listed in
  // docs/SIMULATOR.md are implemented).
  void RunReferees();
  void RefereeTouch();
  void RefereeFreeKick();
  void RefereeTime();
  void RefereeCatch();
  void RefereeBallStuck();
  bool CrossedGoalLine(Side side, Vec2 prev) const;
  void OnKickTaken(const Player& kicker, double accel_r);
  void OnBallTouched(const Player& player);
  void OnBallCaught(const Player& catcher);
  void OnBallPunched(const Player& catcher);
  void CallBackPass(Side side);
  void NoteTeamTouch(Side side);

  // Play modes and set plays (set_plays.cc).
  void SetPlayMode(PlayMode mode);
  void OnPlayModeChange(PlayMode mode);
  void Announce(std::string text);
  void PlaceBallForSetPlay(PlayMode mode, Side kick_off_side, Vec2 pos);
  void AwardKickIn(Side side, Vec2 pos);
  void AwardCornerKick(Side side, Vec2 pos);
  void AwardGoalKick(Side side, Vec2 pos);
  void AwardDropBall(Vec2 pos);
  void AwardFreeKick(Side side, Vec2 pos);
  void ClearPlayersFromBall(Side side);
  void PlacePlayersInTheirField();
  void PlacePlayersInField();
  void PlacePlayersForGoalKick();

  ServerParams params_;
  std::vector<ServerParams> type_params_;
  std::vector<double> type_stretch_;
  Rng rng_;
  Ball ball_;
  std::array<Player, kMaxPlayers> players_{};
  std::array<SenseFlags, kMaxPlayers> sense_flags_{};
  int64_t time_ = 0;
  int64_t stoppage_time_ = 0;
  uint64_t steps_ = 0;
  PlayMode play_mode_ = PlayMode::kBeforeKickOff;
  Side kick_off_side_ = Side::kLeft;
  int score_left_ = 0;
  int score_right_ = 0;
  int catcher_ = -1;
  std::vector<RefereeMessage> messages_;

  // Referee state.
  Vec2 prev_ball_pos_;
  int after_goal_time_ = 0;
  int last_toucher_ = -1;
  int64_t last_touched_time_ = -1;
  double last_touched_accel_r_ = 0.0;
  int free_kick_timer_ = -1;
  bool kick_taken_ = false;
  int kick_taker_ = -1;
  int kick_taker_dashes_ = 0;
  int half_time_count_ = 0;
  Vec2 stuck_ball_pos_;
  int stuck_counter_ = 0;
  int after_catch_fault_time_ = 0;
  int after_free_kick_fault_time_ = 0;
  int after_back_pass_time_ = 0;
  // Back-pass bookkeeping (CatchRef): the last two kickers and whether each team touched the ball
  // this cycle.
  int last_back_passer_ = -1;
  int before_last_back_passer_ = -1;
  int64_t last_back_passer_time_ = -1;
  bool team_l_touched_ = false;
  bool team_r_touched_ = false;
  int goal_kick_count_ = 0;
};

}  // namespace mimic::sim
