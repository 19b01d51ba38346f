// The World's life cycle: connection, the cycle's step in rcssserver's order of phases, and
// the referee announcements it hands to the host. The step's phases live in movement.cc (dash
// effects, motion, collisions, stamina) and referee.cc (the referees); commands in
// player_commands.cc and trainer.cc.
#include "sim/world.h"

namespace mimic::sim {

World::World(const ServerParams& params, uint64_t seed) : params_(params), rng_(seed) {
  prev_ball_pos_ = ball_.pos;
}

Result<PlayerId> World::AddPlayer(Side side, bool goalie) {
  for (int unum = 1; unum <= kMaxPlayersPerSide; ++unum) {
    if (!players_[PlayerIndex(side, unum)].enabled) return AddPlayer(side, unum, goalie);
  }
  return Status::FailedPrecondition("no more player slots on this side");
}

Result<PlayerId> World::AddPlayer(Side side, int unum, bool goalie) {
  if (side == Side::kNeutral || unum < 1 || unum > kMaxPlayersPerSide) {
    return Status::InvalidArgument("no such player slot");
  }
  const PlayerId id = PlayerIndex(side, unum);
  if (players_[id].enabled) return Status::FailedPrecondition("player slot already taken");
  if (goalie) {
    for (int u = 1; u <= kMaxPlayersPerSide; ++u) {
      const Player& q = players_[PlayerIndex(side, u)];
      if (q.enabled && q.goalie) return Status::FailedPrecondition("the team already has a goalie");
    }
  }
  Player& p = players_[id];
  p = Player{};
  p.enabled = true;
  p.side = side;
  p.unum = unum;
  p.goalie = goalie;
  const double s = static_cast<double>(side);
  p.pos = {-3.0 * unum * s, -37.0};
  p.body = p.body_committed = 0.0;  // both sides face +x on connect (verified on 19.0.0)
  // rcssserver's player objects live from the server's start and count their kick and dash
  // cycles down in every step, so a player is not "kicked" ('k') before its first step.
  p.kick_cycles = -1;
  p.dash_cycles = -1;
  RecoverPlayer(p);
  p.recovery = params_.recover_init;
  p.effort = ParamsOf(p).effort_init;
  sense_flags_[id] = {};
  return id;
}

void World::SetPlayerTypes(std::vector<ServerParams> type_params, std::vector<double> stretch) {
  type_params_ = std::move(type_params);
  type_stretch_ = std::move(stretch);
}

bool World::ChangePlayerType(PlayerId id, int type) {
  if (type < 0 || (type > 0 && type >= static_cast<int>(type_params_.size()))) return false;
  Player& p = players_[id];
  p.type = type;
  // rcssserver's substitute: full recovery with the new type's effort, the state cleared.
  RecoverPlayer(p);
  p.card = Card::kNone;
  return true;
}

void World::RemovePlayer(PlayerId id) {
  if (catcher_ == id) catcher_ = -1;
  if (last_toucher_ == id) last_toucher_ = -1;
  if (kick_taker_ == id) kick_taker_ = -1;
  players_[id].enabled = false;
}

void World::RecoverPlayer(Player& p) {
  p.stamina = params_.stamina_max;
  p.recovery = 1.0;
  p.effort = ParamsOf(p).effort_init;  // the type's effort_max
  p.capacity = params_.stamina_capacity;
}

bool World::BallKickable(PlayerId id) const {
  const double r = ParamsOf(players_[id]).kickable_area();
  return (players_[id].pos - ball_.pos).SquaredLength() <= r * r;
}

std::vector<RefereeMessage> World::TakeRefereeMessages() {
  std::vector<RefereeMessage> out;
  out.swap(messages_);
  return out;
}

void World::NoteEvent(Player& p, unsigned event) {
  if (p.events_step != steps_) {
    p.events = p.events & (kEventTackle | kEventTackleFault);  // a tackle's shows while locked
    p.events_step = steps_;
  }
  p.events |= event;
}

void World::Step() {
  ++steps_;
  for (Player& p : players_) {
    if (!p.enabled) continue;
    ApplyDashEffect(p);
    ResetCommandFlags(p);
    if (p.arm_movable_in > 0) --p.arm_movable_in;
    if (p.arm_expires > 0 && --p.arm_expires == 0) p.arm_pointing = false;
  }

  const PlayMode pm = play_mode_;
  if (pm == PlayMode::kBeforeKickOff) {
    TurnMovableObjects();
    ++stoppage_time_;
    RunReferees();
  } else if (soccer::IsStoppageMode(pm)) {
    catcher_ = -1;
    IncMovableObjects();
    ++stoppage_time_;
    RunReferees();
    if (pm != play_mode_) {
      ++time_;
      stoppage_time_ = 0;
    }
  } else if (pm != PlayMode::kTimeOver) {
    IncMovableObjects();
    ++time_;
    stoppage_time_ = 0;
    RunReferees();
  } else {
    ++stoppage_time_;
  }

  for (Player& p : players_) {
    if (!p.enabled) continue;
    UpdateStamina(p);
    if (p.goalie_catch_ban > 0) --p.goalie_catch_ban;
  }

  // Hand this cycle's collision flags to sense_body and reset the transient state.
  for (int i = 0; i < kMaxPlayers; ++i) {
    Player& p = players_[i];
    sense_flags_[i] = {p.collided_ball, p.collided_player, p.collided_post};
    p.collided_ball = p.collided_player = p.collided_post = false;
  }
}

void World::ResetCommandFlags(Player& p) {
  if (p.kick_cycles >= 0) --p.kick_cycles;
  if (p.dash_cycles >= 0) --p.dash_cycles;
  if (p.tackle_cycles > 0) --p.tackle_cycles;
  if (p.foul_cycles > 0) --p.foul_cycles;
  if (p.kick_cycles <= 0 && p.tackle_cycles == 0 && p.foul_cycles == 0) p.command_done = false;
  p.turn_neck_done = false;
  p.left_leg = Leg{};
  p.right_leg = Leg{};
}

}  // namespace mimic::sim
