// A synch cycle's messages (Match::CycleMessages): every client's sense_body, fullstate, hears and
// due sees, and the trainer's see_global; moved out of match.cc as they were.
#include <array>
#include <string>

#include "common/soccer/physics.h"
#include "sim/protocol/match.h"
#include "sim/protocol/observation.h"

namespace mimic::protocol {

void Match::CycleMessages(std::vector<Outgoing>* out) {
  if (trainer_.connected && trainer_.eye)
    out->push_back({kTrainer, rcss::ToText(BuildCoachVisual(false))});
  AppendOnlineCoachMessages(out);
  // The ball and players of a fullstate are the same text for every receiver of a protocol
  // class (18 and up add focus points): written once a cycle, they were most of its cost.
  std::array<std::string, 2> objects;
  rcss::Fullstate fullstate;
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    if (!clients_[i].connected) continue;
    const sim::Player& p = world_.player(i);
    out->push_back({i, rcss::ToText(BuildSenseBody(i))});
    if ((p.side == soccer::Side::kLeft && params().fullstate_l) ||
        (p.side == soccer::Side::kRight && params().fullstate_r)) {
      const double version = clients_[i].version;
      std::string& shared = objects[version >= 18.0 ? 1 : 0];
      if (shared.empty()) {
        MakeFullstateObjects(world_, version, &fullstate);
        rcss::WriteFullstateObjects(fullstate, &shared);
      }
      MakeFullstateOwn(world_, i, version, &fullstate);
      std::string text;
      text.reserve(200 + shared.size());
      rcss::WriteFullstateOwn(fullstate, &text);
      text += shared;
      out->push_back({i, std::move(text)});
    }
    // Says of the previous think phase arrive now, after sense_body and fullstate.
    AppendHeard(i, out);
  }
  says_.clear();
  AppendSees(VisualSensor::Moment::kAfterStep, out);
}

// ---- message builders ------------------------------------------------------------------------

rcss::CoachVisual Match::BuildCoachVisual(bool look) const {
  rcss::CoachVisual m;
  m.look = look;
  m.time = static_cast<int>(world_.time());
  m.ball_pos = world_.ball().pos;
  m.ball_vel = world_.ball().vel;
  for (int i = 0; i < sim::kMaxPlayers; ++i) {
    const sim::Player& p = world_.player(i);
    if (!p.enabled) continue;
    rcss::VisualPlayer& v = m.players[m.num_players++];
    v.team = team_name(p.side);
    v.unum = p.unum;
    v.goalie = p.goalie;
    v.pos = p.pos;
    v.vel = p.vel;
    v.body = rcss::Rad2IDegRound(p.body_committed);
    v.neck = rcss::Rad2IDegRound(p.neck_committed);
    if (!look) {
      if (p.arm_pointing) {
        const Vec2 d = p.arm_target - p.pos;
        v.point_direction = rcss::Rad2IDegRound(soccer::NormalizeAngle(d.Angle()));
      }
      v.action = p.Tackling()      ? rcss::PlayerAction::kTackle
                 : p.Kicked()      ? rcss::PlayerAction::kKick
                 : p.FoulCharged() ? rcss::PlayerAction::kFoulCharged
                                   : rcss::PlayerAction::kNone;
      v.card = p.card;
    }
  }
  return m;
}

}  // namespace mimic::protocol
