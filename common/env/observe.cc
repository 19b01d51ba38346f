#include "common/env/observe.h"

#include <charconv>
#include <cmath>

namespace mimic::env {
namespace {

world::Side ToWorldSide(sim::Side s) {
  return s == sim::Side::kLeft ? world::Side::kLeft : world::Side::kRight;
}

struct Frame {
  bool mirror;
  double Round(double v) const { return exact ? v : RoundLikeFullstate(v); }
  Vec2 Pos(Vec2 p) const {
    p = {Round(p.x), Round(p.y)};
    return mirror ? -p : p;
  }
  // Body angles as fullstate reports them: degrees of the global angle, mirrored by +180.
  double Angle(double rad) const {
    double deg = Round(Rad2Deg(rad));
    return mirror ? NormalizeDeg(deg + 180.0) : NormalizeDeg(deg);
  }
  bool exact;
};

void FillPlayer(const sim::Player& p, const Frame& f, world::PlayerState* out) {
  out->side = ToWorldSide(p.side);
  out->unum = p.unum;
  out->goalie = p.goalie;
  out->pos = f.Pos(p.pos);
  out->vel = f.Pos(p.vel);
  out->vel_valid = true;
  out->body_deg = f.Angle(p.body_committed);
  out->neck_deg = f.Round(Rad2Deg(p.neck_committed));
  out->stamina = f.Round(p.stamina);
  out->effort = f.Round(p.effort);
  out->recovery = f.Round(p.recovery);
  out->capacity = f.Round(p.capacity);
  out->tackling = p.Tackling();
  out->kicked = p.Kicked();
  out->foul_charged = p.FoulCharged();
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

world::GameMode ToGameMode(sim::PlayMode mode) {
  switch (mode) {
    case sim::PlayMode::kBeforeKickOff: return world::GameMode::kBeforeKickOff;
    case sim::PlayMode::kPlayOn: return world::GameMode::kPlayOn;
    case sim::PlayMode::kKickOffL:
    case sim::PlayMode::kKickOffR: return world::GameMode::kKickOff;
    case sim::PlayMode::kGoalL:
    case sim::PlayMode::kGoalR: return world::GameMode::kGoal;
    default: return world::GameMode::kOther;
  }
}

void ObserveWorld(const sim::World& w, sim::PlayerId self, ObservationPrecision precision,
                  world::WorldState* out) {
  const sim::Player& me = w.player(self);
  const Frame f{me.side == sim::Side::kRight, precision == ObservationPrecision::kExact};
  out->cycle = w.time();
  out->mode = ToGameMode(w.play_mode());
  out->ball.pos = f.Pos(w.ball().pos);
  out->ball.vel = f.Pos(w.ball().vel);
  out->ball.pos_valid = out->ball.vel_valid = out->ball.seen_this_cycle = true;
  FillPlayer(me, f, &out->self);
  out->self_pos_valid = out->self_vel_valid = true;
  out->self_invalidated = false;
  const sim::World::SenseFlags flags = w.sense_flags(self);
  out->collision_ball = flags.ball;
  out->collision_player = flags.player;
  out->collision_post = flags.post;
  out->tackle_expires = me.tackle_cycles;
  out->foul_charged_expires = me.foul_cycles;
  out->num_teammates = out->num_opponents = 0;
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    const sim::Player& p = w.player(i);
    if (!p.enabled || i == self) continue;
    if (p.side == me.side) {
      FillPlayer(p, f, &out->teammates[out->num_teammates++]);
    } else {
      FillPlayer(p, f, &out->opponents[out->num_opponents++]);
    }
  }
}

}  // namespace mimic::env
