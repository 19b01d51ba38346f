#include "sim/protocol/observation.h"

#include "common/rcss/numbers.h"
#include "common/soccer/physics.h"

namespace mimic::protocol {

using sim::kMaxPlayers;
using sim::Player;
using sim::World;
using soccer::NormalizeAngle;
using soccer::Side;

void MakeSenseBody(const World& world, sim::PlayerId id, double version, rcss::SenseBody* out) {
  const Player& p = world.player(id);
  rcss::SenseBody& m = *out;
  m = rcss::SenseBody{};
  m.time = static_cast<int>(world.time());
  m.view_quality = p.view_quality_high ? rcss::ViewQuality::kHigh : rcss::ViewQuality::kLow;
  m.view_width = static_cast<rcss::ViewWidth>(p.view_width);
  m.stamina = p.stamina;
  m.effort = p.effort;
  m.capacity = p.capacity;
  m.speed = rcss::Quantize(p.vel.Length(), 0.01);
  m.speed_direction =
      rcss::Rad2IDeg(NormalizeAngle(p.vel.Angle() - p.body_committed - p.neck_committed));
  m.head_angle = rcss::Rad2IDeg(p.neck_committed);
  m.counts = {p.counts.kick, p.counts.dash,        p.counts.turn,
              p.counts.say,  p.counts.turn_neck,   p.counts.catch_ball,
              p.counts.move, p.counts.change_view, std::nullopt};
  if (version >= 18.0) m.counts.change_focus = p.counts.change_focus;
  m.arm.movable = p.arm_movable_in;
  m.arm.expires = p.arm_expires;
  if (p.arm_pointing) {
    const Vec2 d = p.arm_target - p.pos;
    m.arm.target_distance = d.Length();
    m.arm.target_direction =
        rcss::Rad2IDeg(NormalizeAngle(d.Angle() - p.body_committed - p.neck_committed));
  }
  m.arm.count = p.counts.pointto;
  if (p.focus_side != Side::kNeutral) {
    m.focus_side = p.focus_side;
    m.focus_unum = p.focus_unum;
  }
  m.focus_count = p.counts.attentionto;
  m.tackle_expires = p.tackle_cycles;
  m.tackle_count = p.counts.tackle;
  const World::SenseFlags f = world.sense_flags(id);
  m.collision_ball = f.ball;
  m.collision_player = f.player;
  m.collision_post = f.post;
  m.foul_charged = p.foul_cycles;
  m.card = p.card;
  if (version >= 18.0) m.focus_point = rcss::FocusPoint{p.focus_dist, Rad2Deg(p.focus_dir)};
}

void MakeFullstate(const World& world, sim::PlayerId receiver, double version,
                   rcss::Fullstate* out) {
  MakeFullstateOwn(world, receiver, version, out);
  MakeFullstateObjects(world, version, out);
}

void MakeFullstateOwn(const World& world, sim::PlayerId receiver, double version,
                      rcss::Fullstate* out) {
  const Player& me = world.player(receiver);
  rcss::Fullstate& m = *out;
  m.time = static_cast<int>(world.time());
  m.mode = world.play_mode();
  m.goalie_catch_ball = world.ball_catcher().has_value();
  m.view_quality = me.view_quality_high ? rcss::ViewQuality::kHigh : rcss::ViewQuality::kLow;
  m.view_width = static_cast<rcss::ViewWidth>(me.view_width);
  m.counts = {me.counts.kick, me.counts.dash,        me.counts.turn,
              me.counts.say,  me.counts.turn_neck,   me.counts.catch_ball,
              me.counts.move, me.counts.change_view, std::nullopt};
  if (version >= 18.0) m.counts.change_focus = me.counts.change_focus;
  m.arm.movable = me.arm_movable_in;
  m.arm.expires = me.arm_expires;
  m.arm.count = me.counts.pointto;
  if (me.arm_pointing) {
    const Vec2 d = me.arm_target - me.pos;
    m.arm.target_distance = d.Length();
    m.arm.target_direction =
        rcss::Rad2IDeg(NormalizeAngle(d.Angle() - me.body_committed - me.neck_committed));
  }
  const Side opp = soccer::Opposite(me.side);
  m.score_own = world.score(me.side);
  m.score_opp = world.score(opp);
}

void MakeFullstateObjects(const World& world, double version, rcss::Fullstate* out) {
  rcss::Fullstate& m = *out;
  m.num_players = 0;
  m.ball_pos = world.ball().pos;
  m.ball_vel = world.ball().vel;
  for (int i = 0; i < kMaxPlayers; ++i) {
    const Player& p = world.player(i);
    if (!p.enabled) continue;
    rcss::FullstatePlayer& f = m.players[m.num_players++];
    f.side = p.side;
    f.unum = p.unum;
    f.goalie = p.goalie;
    f.type = 0;
    f.pos = p.pos;
    f.vel = p.vel;
    f.body = Rad2Deg(p.body_committed);
    f.neck = Rad2Deg(p.neck_committed);
    if (p.arm_pointing) {
      // rcssserver writes the arm's direction in radians here (degrees in sense_body).
      const Vec2 d = p.arm_target - p.pos;
      f.arm = rcss::PointingArm{d.Length(),
                                NormalizeAngle(d.Angle() - p.body_committed - p.neck_committed)};
    }
    if (version >= 18.0) f.focus_point = rcss::FocusPoint{p.focus_dist, Rad2Deg(p.focus_dir)};
    f.stamina = p.stamina;
    f.effort = p.effort;
    f.recovery = p.recovery;
    f.capacity = p.capacity;
    f.action = p.Tackling()      ? rcss::PlayerAction::kTackle
               : p.Kicked()      ? rcss::PlayerAction::kKick
               : p.FoulCharged() ? rcss::PlayerAction::kFoulCharged
                                 : rcss::PlayerAction::kNone;
    f.card = p.card;
  }
}

}  // namespace mimic::protocol
