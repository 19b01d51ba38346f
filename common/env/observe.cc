#include "common/env/observe.h"

#include <charconv>
#include <cmath>

#include "common/core/geometry.h"
#include "sim/protocol/observation.h"

namespace mimic::env {
namespace {

void FillPlayer(const rcss::FullstatePlayer& p, bool mirror, world::PlayerState* out) {
  out->side = p.side;
  out->unum = p.unum;
  out->goalie = p.goalie;
  out->pos = mirror ? -p.pos : p.pos;
  out->vel = mirror ? -p.vel : p.vel;
  out->vel_valid = true;
  out->body_deg = NormalizeDeg(mirror ? p.body + 180.0 : p.body);
  out->neck_deg = p.neck;
  out->stamina = p.stamina;
  out->effort = p.effort;
  out->recovery = p.recovery;
  out->capacity = p.capacity;
  out->tackling = p.action == rcss::PlayerAction::kTackle;
  out->kicked = p.action == rcss::PlayerAction::kKick;
  out->foul_charged = p.action == rcss::PlayerAction::kFoulCharged;
}

}  // namespace

double RoundLikeFullstate(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  if (ec != std::errc()) return v;
  double out = v;
  std::from_chars(buf, end, out);
  return out;
}

void RoundLikeFullstate(rcss::Fullstate* fs) {
  auto r = [](Vec2& v) { v = {RoundLikeFullstate(v.x), RoundLikeFullstate(v.y)}; };
  r(fs->ball_pos);
  r(fs->ball_vel);
  for (int i = 0; i < fs->num_players; ++i) {
    rcss::FullstatePlayer& p = fs->players[i];
    r(p.pos);
    r(p.vel);
    p.body = RoundLikeFullstate(p.body);
    p.neck = RoundLikeFullstate(p.neck);
    p.stamina = RoundLikeFullstate(p.stamina);
    p.effort = RoundLikeFullstate(p.effort);
    p.recovery = RoundLikeFullstate(p.recovery);
    p.capacity = RoundLikeFullstate(p.capacity);
  }
}

world::GameMode ToGameMode(soccer::PlayMode mode) {
  switch (mode) {
    case soccer::PlayMode::kBeforeKickOff:
      return world::GameMode::kBeforeKickOff;
    case soccer::PlayMode::kPlayOn:
      return world::GameMode::kPlayOn;
    case soccer::PlayMode::kKickOffL:
    case soccer::PlayMode::kKickOffR:
      return world::GameMode::kKickOff;
    case soccer::PlayMode::kGoalL:
    case soccer::PlayMode::kGoalR:
      return world::GameMode::kGoal;
    default: return world::GameMode::kOther;
  }
}

bool ToWorldState(const rcss::Fullstate& fs, const rcss::SenseBody& sb, soccer::Side side, int unum,
                  world::WorldState* out) {
  const bool mirror = side == soccer::Side::kRight;
  out->cycle = fs.time;
  out->mode = ToGameMode(fs.mode);
  out->ball.pos = mirror ? -fs.ball_pos : fs.ball_pos;
  out->ball.vel = mirror ? -fs.ball_vel : fs.ball_vel;
  out->ball.pos_valid = out->ball.vel_valid = out->ball.seen_this_cycle = true;
  out->self_pos_valid = out->self_vel_valid = true;
  out->self_invalidated = false;
  out->collision_ball = sb.collision_ball;
  out->collision_player = sb.collision_player;
  out->collision_post = sb.collision_post;
  out->tackle_expires = sb.tackle_expires;
  out->foul_charged_expires = sb.foul_charged;
  out->num_teammates = out->num_opponents = 0;
  bool found = false;
  for (const rcss::FullstatePlayer& p : fs.active_players()) {
    if (p.side == side && p.unum == unum) {
      FillPlayer(p, mirror, &out->self);
      found = true;
    } else if (p.side == side) {
      if (out->num_teammates < soccer::kMaxPlayersPerSide)
        FillPlayer(p, mirror, &out->teammates[out->num_teammates++]);
    } else if (out->num_opponents < soccer::kMaxPlayersPerSide) {
      FillPlayer(p, mirror, &out->opponents[out->num_opponents++]);
    }
  }
  return found;
}

void ObserveWorld(const sim::World& world, sim::PlayerId id, ObservationPrecision precision,
                  world::WorldState* out) {
  // thread_local scratch: the structs are large and the embedded environment calls this per step.
  thread_local rcss::Fullstate fullstate;
  thread_local rcss::SenseBody sense_body;
  protocol::MakeFullstate(world, id, 15.0, &fullstate);
  protocol::MakeSenseBody(world, id, 15.0, &sense_body);
  if (precision == ObservationPrecision::kFullstate) RoundLikeFullstate(&fullstate);
  const sim::Player& p = world.player(id);
  ToWorldState(fullstate, sense_body, p.side, p.unum, out);
}

}  // namespace mimic::env
