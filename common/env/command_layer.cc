#include "common/env/command_layer.h"

#include <algorithm>
#include <cmath>

#include "common/core/geometry.h"
#include "common/rcss/codec.h"
#include "common/soccer/physics.h"

namespace mimic::env {
namespace {

double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

// Reduces `power` so that the velocity after this dash stays within player_speed_max.
double CapPowerForSpeed(const world::WorldState& s, const soccer::ServerParams& p, double power,
                        double dir_deg) {
  const double rate = soccer::DashDirectionRate(p, dir_deg) * s.self.effort * p.dash_power_rate;
  if (rate <= 0.0 || power <= 0.0) return power;
  // v_next = v + u * a with |u| = 1 along body + dir; solve |v + u a| = speed_max for a.
  const Vec2 u = Vec2::Polar(1.0, Deg2Rad(s.self.body_deg + dir_deg));
  // The reported velocity is post-decay; the server adds the dash to it before the next decay.
  const Vec2 v = s.self.vel;
  const double a = power * rate;
  if ((v + u * a).Length() <= p.player_speed_max) return power;
  const double b = v.Dot(u);
  const double c = v.SquaredLength() - p.player_speed_max * p.player_speed_max;
  const double disc = b * b - c;
  if (disc < 0.0) return power;
  const double a_max = -b + std::sqrt(disc);
  if (a_max <= 0.0) return 0.0;
  return std::min(power, a_max / rate);
}

}  // namespace

bool AgentKickable(const world::WorldState& s, const soccer::ServerParams& p) {
  if (!s.ball.pos_valid) return false;
  const double buffer = s.ball.seen_this_cycle ? 0.055 : 0.155;
  return (s.ball.pos - s.self.pos).Length() <= p.kickable_area() - buffer;
}

ServerCommand ToServerCommand(const world::Action& action, const world::WorldState& s,
                              const soccer::ServerParams& p, bool* success) {
  ServerCommand cmd;
  bool ok = !s.Frozen();
  switch (action.type) {
    case world::ActionType::kDash: {
      if (!ok) break;
      double power = std::clamp(action.params[world::kDashPower], p.min_dash_power, p.max_dash_power);
      const double dir =
          soccer::QuantizeDashDirection(p, NormalizeDeg(action.params[world::kDashDirection]));
      // Conserve stamina: a forward dash costs its power, a backward one twice.
      const double available = s.self.stamina + p.extra_stamina;
      const double cost = power < 0.0 ? -2.0 * power : power;
      if (cost > available) power = power < 0.0 ? -available / 2.0 : available;
      power = CapPowerForSpeed(s, p, power, dir);
      cmd = {ServerCommand::Kind::kDash, Round3(power), dir, false};
      break;
    }
    case world::ActionType::kTurn: {
      if (!ok) break;
      // The direction is the wanted rotation; the server divides by 1 + inertia_moment * speed.
      const double k = 1.0 + p.inertia_moment * s.self.vel.Length();
      const double moment = std::clamp(NormalizeDeg(action.params[world::kTurnDirection]) * k, p.minmoment, p.maxmoment);
      cmd = {ServerCommand::Kind::kTurn, 0.0, moment, false};
      break;
    }
    case world::ActionType::kTackle:
      if (!ok) break;
      cmd = {ServerCommand::Kind::kTackle, 0.0, NormalizeDeg(action.params[world::kTackleDirection]), false};
      break;
    case world::ActionType::kKick: {
      ok = ok && AgentKickable(s, p);
      if (!ok) break;
      const double power = std::clamp(action.params[world::kKickPower], 0.0, p.maxpower);
      cmd = {ServerCommand::Kind::kKick, power, NormalizeDeg(action.params[world::kKickDirection]), false};
      break;
    }
    case world::ActionType::kCatch:
      if (!ok) break;
      cmd = {ServerCommand::Kind::kCatch, 0.0, std::clamp(action.catch_direction, p.min_catch_angle, p.max_catch_angle), false};
      break;
    case world::ActionType::kNoop:
      ok = false;
      break;
  }
  if (success) *success = ok;
  return cmd;
}

std::string FormatCommand(const ServerCommand& c) {
  namespace pc = rcss::player;
  switch (c.kind) {
    case ServerCommand::Kind::kNone: return "";
    case ServerCommand::Kind::kDash: return rcss::ToText(pc::Command(pc::Dash{c.power, c.direction}));
    case ServerCommand::Kind::kTurn: return rcss::ToText(pc::Command(pc::Turn{c.direction}));
    case ServerCommand::Kind::kTackle: return rcss::ToText(pc::Command(pc::Tackle{c.direction, c.foul}));
    case ServerCommand::Kind::kKick: return rcss::ToText(pc::Command(pc::Kick{c.power, c.direction}));
    case ServerCommand::Kind::kCatch: return rcss::ToText(pc::Command(pc::Catch{c.direction}));
  }
  return "";
}

}  // namespace mimic::env
