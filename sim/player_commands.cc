// Player commands (SPEC.md section 4): each acts at receipt as rcssserver's does (turn, kick,
// tackle, catch and move compute their effect at once; dash only records the legs, see
// movement.cc), and the protocol-only commands keep their counters and arm, view and attention
// state.
#include <algorithm>
#include <cmath>

#include "common/soccer/physics.h"
#include "sim/pitch.h"
#include "sim/world.h"

namespace mimic::sim {

CommandReply World::Dash(PlayerId id, double power, double dir_deg) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  return DashLegs(id, LegDash{power, dir_deg}, LegDash{power, dir_deg});
}

// As rcssserver's dashLeftLeg/dashRightLeg: the legs form checks only whether that leg is busy,
// not the player's main-command lock (a reproduced quirk; the classic form checks both).
CommandReply World::DashLegs(PlayerId id, std::optional<LegDash> left,
                             std::optional<LegDash> right) {
  Player& p = players_[id];
  auto dash_leg = [&](Leg& leg, const LegDash& d) {
    if (leg.command != Leg::Command::kNone) return false;
    leg.command = Leg::Command::kDash;
    leg.dash_power = Clamp(d.power, params_.min_dash_power, params_.max_dash_power);
    leg.dash_dir = soccer::QuantizeDashDirection(params_, d.dir_deg);
    p.dash_cycles = 1;
    p.command_done = true;
    return true;
  };
  bool any = false;
  if (left) any |= dash_leg(p.left_leg, *left);
  if (right) any |= dash_leg(p.right_leg, *right);
  return any ? CommandReply::kOk : CommandReply::kIgnored;
}

CommandReply World::Turn(PlayerId id, double moment_deg) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  if (p.left_leg.command == Leg::Command::kNone) p.left_leg.command = Leg::Command::kTurn;
  if (p.right_leg.command == Leg::Command::kNone) p.right_leg.command = Leg::Command::kTurn;
  const double moment = Deg2Rad(Clamp(moment_deg, params_.minmoment, params_.maxmoment));
  const double noise = 1.0 + rng_.Uniform(-params_.player_rand, params_.player_rand);
  p.body = soccer::NormalizeAngle(
      p.body_committed + noise * moment / (1.0 + ParamsOf(p).inertia_moment * p.vel.Length()));
  ++p.counts.turn;
  p.command_done = true;
  return CommandReply::kOk;
}

CommandReply World::TurnNeck(PlayerId id, double moment_deg) {
  Player& p = players_[id];
  if (p.turn_neck_done) return CommandReply::kIgnored;
  const double moment = Deg2Rad(Clamp(moment_deg, params_.minneckmoment, params_.maxneckmoment));
  p.neck =
      Clamp(p.neck_committed + moment, Deg2Rad(params_.minneckang), Deg2Rad(params_.maxneckang));
  ++p.counts.turn_neck;
  p.turn_neck_done = true;
  return CommandReply::kOk;
}

CommandReply World::Kick(PlayerId id, double power, double dir_deg) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  p.command_done = true;
  p.kick_cycles = 1;
  power = Clamp(power, params_.minpower, params_.maxpower);
  if (soccer::KickForbidden(play_mode_) || !BallKickable(id)) {
    NoteEvent(p, kEventKick | kEventKickFault);
    return CommandReply::kOk;  // kick fault
  }
  NoteEvent(p, kEventKick);

  const Vec2 rpos = ball_.pos - p.pos;
  const double dir_diff = std::fabs(soccer::NormalizeAngle(rpos.Angle() - p.body_committed));
  const ServerParams& tp = ParamsOf(p);  // the kicker's type
  const double dist_ball = rpos.Length() - tp.player_size - params_.ball_size;
  Vec2 accel = soccer::KickAcceleration(tp, p.pos, p.body_committed, ball_.pos, power, dir_deg);

  const double pos_rate = 0.5 + 0.25 * (dir_diff / kPi + dist_ball / tp.kickable_margin);
  const double speed_rate =
      0.5 + 0.5 * (ball_.vel.Length() / (params_.ball_speed_max * params_.ball_decay));
  const double max_rand = tp.kick_rand * (power / params_.maxpower) * (pos_rate + speed_rate);
  if (max_rand != 0.0) {
    const double r = rng_.Uniform(0.0, max_rand);
    accel += Vec2::Polar(r, rng_.Uniform(-kPi, kPi));
  }
  catcher_ = -1;
  ball_.accel += accel;
  OnKickTaken(p, accel.Length());
  ++p.counts.kick;
  return CommandReply::kOk;
}

CommandReply World::Tackle(PlayerId id, double power_or_dir_deg, bool foul) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  if (p.left_leg.command == Leg::Command::kNone) p.left_leg.command = Leg::Command::kTackle;
  if (p.right_leg.command == Leg::Command::kNone) p.right_leg.command = Leg::Command::kTackle;
  p.command_done = true;
  p.tackle_cycles = params_.tackle_cycles;
  ++p.counts.tackle;
  p.events &= ~static_cast<unsigned>(kEventTackle | kEventTackleFault);
  NoteEvent(p, kEventTackleFault);  // until it succeeds, below

  const Vec2 to_ball = (ball_.pos - p.pos).Rotated(-p.body_committed);
  const double reach = to_ball.x > 0.0 ? params_.tackle_dist : params_.tackle_back_dist;
  if (std::fabs(reach) <= 1.0e-5) return CommandReply::kOk;  // no backward tackles by default

  double exponent = params_.tackle_exponent;
  if (foul) {
    foul = false;
    for (int i = 0; i < kMaxPlayers; ++i) {
      if (players_[i].enabled && players_[i].side != p.side && BallKickable(i)) {
        foul = true;
        exponent = params_.foul_exponent;
        break;
      }
    }
  }
  const double fail = soccer::TackleFailureProbability(params_, to_ball, exponent);
  if (fail >= 1.0 || !rng_.Bernoulli(1.0 - fail)) return CommandReply::kOk;  // tackle fault
  p.events = (p.events & ~static_cast<unsigned>(kEventTackleFault)) | kEventTackle;

  if (soccer::KickForbidden(play_mode_) && play_mode_ != PlayMode::kCatchFaultL &&
      play_mode_ != PlayMode::kCatchFaultR) {
    return CommandReply::kOk;
  }
  if (foul) p.tackle_cycles = 0;

  // Protocol >= 12: the argument is a direction relative to the body.
  const double angle = Deg2Rad(Clamp(power_or_dir_deg, params_.minmoment, params_.maxmoment));
  double eff_power =
      (params_.max_back_tackle_power + (params_.max_tackle_power - params_.max_back_tackle_power) *
                                           (1.0 - std::fabs(angle) / kPi)) *
      params_.tackle_power_rate;
  eff_power *= 1.0 - 0.5 * (std::fabs(to_ball.Angle()) / kPi);
  Vec2 accel = Vec2::Polar(eff_power, angle + p.body_committed);

  const double pos_rate = 0.5 + 0.5 * (1.0 - fail);
  const double speed_rate =
      0.5 + 0.5 * (ball_.vel.Length() / (params_.ball_speed_max * params_.ball_decay));
  const double max_rand =
      ParamsOf(p).kick_rand * params_.tackle_rand_factor * (pos_rate + speed_rate);
  if (max_rand != 0.0) {
    const double r = rng_.Uniform(0.0, max_rand);
    accel += Vec2::Polar(r, rng_.Uniform(-kPi, kPi));
  }
  catcher_ = -1;
  ball_.accel += accel;
  OnKickTaken(p, accel.Length());
  return CommandReply::kOk;
}

CommandReply World::Catch(PlayerId id, double dir_deg) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  const double dir = Clamp(dir_deg, params_.min_catch_angle, params_.max_catch_angle);
  p.command_done = true;
  // A catch that does not hold the ball is a fault (in the log's state); see below.
  NoteEvent(p, kEventCatch | kEventCatchFault);
  if (!p.goalie || p.goalie_catch_ban > 0 ||
      (play_mode_ != PlayMode::kPlayOn && !soccer::IsPenaltyShootOut(play_mode_))) {
    return CommandReply::kOk;  // catch fault
  }
  p.goalie_catch_ban = params_.catch_ban_cycle;

  const double catch_angle =
      p.body_committed + Deg2Rad(Clamp(dir, params_.minmoment, params_.maxmoment));
  const Vec2 rotated = (ball_.pos - p.pos).Rotated(-catch_angle);
  const double half_w = params_.catchable_area_w * 0.5;
  // Outside the rectangle (stretched for a heterogeneous goalie) nothing else happens (Q4).
  const double stretch = StretchOf(p);
  if (!InRect(rotated, 0.0, params_.catchable_area_l * stretch, -half_w, half_w)) {
    return CommandReply::kOk;
  }
  if (rng_.Bernoulli(soccer::CatchProbability(params_, rotated, stretch))) {
    Vec2 to_ball = ball_.pos - p.pos;
    const double mag = to_ball.Length() - params_.ball_size - ParamsOf(p).player_size;
    to_ball = to_ball.WithLength(mag);
    p.pos += to_ball;
    p.body = to_ball.Angle();
    p.vel = {};
    p.events &= ~static_cast<unsigned>(kEventCatchFault);
    OnBallCaught(p);
  } else {
    // The ball is punched: its velocity component along the catch direction is reversed.
    Vec2 v = ball_.vel.Rotated(-catch_angle);
    v.x = -v.x;
    v = v.Rotated(catch_angle);
    ball_.accel += v - ball_.vel;
    OnBallPunched(p);
  }
  ++p.counts.catch_ball;
  p.goalie_moves_since_catch = 0;
  return CommandReply::kOk;
}

CommandReply World::Move(PlayerId id, double x, double y) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  const double s = static_cast<double>(p.side);
  x = ClampCommand(x);
  y = ClampCommand(y);
  CommandReply reply = CommandReply::kOk;
  if (play_mode_ == PlayMode::kBeforeKickOff || play_mode_ == PlayMode::kGoalL ||
      play_mode_ == PlayMode::kGoalR) {
    if (play_mode_ == PlayMode::kBeforeKickOff && params_.forbid_kick_off_offside &&
        x >= -ParamsOf(p).player_size) {
      reply = CommandReply::kWarnMovingToOpponentField;
    }
    p.pos = {x * s, y * s};
    Collisions();
  } else if ((play_mode_ == PlayMode::kFreeKickL || play_mode_ == PlayMode::kFreeKickR) &&
             catcher_ == id) {
    if (params_.goalie_max_moves < 0 || p.goalie_moves_since_catch < params_.goalie_max_moves) {
      p.pos = {x * s, y * s};
      ++p.goalie_moves_since_catch;
    } else {
      return CommandReply::kTooManyMoves;
    }
  } else {
    return CommandReply::kIgnored;
  }
  if (p.left_leg.command == Leg::Command::kNone) p.left_leg.command = Leg::Command::kMove;
  if (p.right_leg.command == Leg::Command::kNone) p.right_leg.command = Leg::Command::kMove;
  p.command_done = true;
  ++p.counts.move;
  return reply;
}

void World::ChangeView(PlayerId id, int width, bool high_quality, double visible_angle) {
  Player& p = players_[id];
  p.view_width = width;
  p.view_quality_high = high_quality;
  p.visible_angle = visible_angle;
  p.focus_dir = std::clamp(p.focus_dir, -visible_angle * 0.5, visible_angle * 0.5);
  ++p.counts.change_view;
}

void World::SetViewQuality(PlayerId id, bool high_quality) {
  players_[id].view_quality_high = high_quality;
}

void World::Say(PlayerId id) {
  ++players_[id].counts.say;
}

void World::PointTo(PlayerId id, double dist, double dir_deg) {
  Player& p = players_[id];
  if (p.arm_movable_in > 0) return;
  p.arm_pointing = true;
  // rcssserver takes any distance; its square overflows from about 1e154 on.
  p.arm_target = p.pos + Vec2::Polar(ClampCommand(dist),
                                     p.body_committed + p.neck_committed + Deg2Rad(dir_deg));
  p.arm_expires = 20;    // rcssserver's point_to_duration
  p.arm_movable_in = 5;  // point_to_ban
  ++p.counts.pointto;
}

void World::PointToOff(PlayerId id) {
  Player& p = players_[id];
  if (p.arm_movable_in > 0) return;
  p.arm_pointing = false;
  p.arm_expires = 0;
  ++p.counts.pointto;
}

void World::AttentionTo(PlayerId id, Side side, int unum) {
  Player& p = players_[id];
  p.focus_side = side;
  p.focus_unum = unum;
  ++p.counts.attentionto;
}

void World::AttentionToOff(PlayerId id) {
  Player& p = players_[id];
  p.focus_side = Side::kNeutral;
  p.focus_unum = 0;
  ++p.counts.attentionto;
}

void World::ChangeFocus(PlayerId id, double moment_dist, double moment_dir_deg) {
  Player& p = players_[id];
  // rcssserver bounds the sum; the direction is normalised first, then bounded to the cone.
  p.focus_dist = std::clamp(p.focus_dist + moment_dist, 0.0, 40.0);
  const double half = p.visible_angle * 0.5;
  p.focus_dir =
      std::clamp(soccer::NormalizeAngle(p.focus_dir + moment_dir_deg * kPi / 180.0), -half, half);
  ++p.counts.change_focus;
}

}  // namespace mimic::sim
