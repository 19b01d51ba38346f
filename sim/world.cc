#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/soccer/physics.h"

namespace mimic::sim {
namespace {

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// rcssserver's PVector::between: p lies in the axis-aligned box spanned by begin and end.
bool Between(Vec2 p, Vec2 begin, Vec2 end) {
  if (begin.x > end.x) std::swap(begin, end);
  if (begin.x <= p.x && p.x <= end.x) {
    return begin.y < end.y ? (begin.y <= p.y && p.y <= end.y) : (begin.y >= p.y && p.y >= end.y);
  }
  return false;
}

struct Circle {
  Vec2 center;
  double radius;
  bool operator==(const Circle& o) const { return center == o.center && radius == o.radius; }
};

// First intersection of the segment begin -> end with a circle (the post test of
// rcssserver's MPObject::_inc), computed in the circle's frame.
bool IntersectSegmentCircle(Vec2 begin, Vec2 end, const Circle& c, Vec2* inter) {
  if (begin == end) return false;
  if ((begin - end).Length() < (begin - c.center).Length() - c.radius) return false;
  const Vec2 b = begin - c.center;
  const Vec2 e = end - c.center;
  const double dx = e.x - b.x, dy = e.y - b.y;
  const double dr2 = dx * dx + dy * dy;
  const double d = b.x * e.y - e.x * b.y;
  double disc = c.radius * c.radius * dr2 - d * d;
  if (disc <= 0.0) return false;
  disc = std::sqrt(disc);
  const double x1 = (d * dy + dx * disc) / dr2;
  const double x2 = (d * dy - dx * disc) / dr2;
  const double y1 = (-d * dx + std::fabs(dy) * disc) / dr2;
  const double y2 = (-d * dx - std::fabs(dy) * disc) / dr2;
  Vec2 first = dy < 0 ? Vec2(x2, y1) : Vec2(x1, y1);
  Vec2 second = dy < 0 ? Vec2(x1, y2) : Vec2(x2, y2);
  const bool first_in = Between(first, b, e);
  const bool second_in = Between(second, b, e);
  if (!first_in && !second_in) return false;
  Vec2 hit;
  if (!first_in) {
    hit = second;
    second = first;
  } else if (!second_in) {
    hit = first;
  } else if ((b - first).Length() < (b - second).Length()) {
    hit = first;
  } else {
    hit = second;
    second = first;
  }
  if (hit == b && !Between(second, b, e)) return false;
  *inter = hit + c.center;
  return true;
}

// The goal post nearest to `pos`, grown by the object's size.
Circle NearestPost(Vec2 pos, double size, double goal_width) {
  const double px = soccer::kPitchHalfLength - soccer::kGoalPostRadius;
  const double py = goal_width * 0.5 + soccer::kGoalPostRadius;
  return {{pos.x > 0 ? px : -px, pos.y > 0 ? py : -py}, soccer::kGoalPostRadius + size};
}

// Reflects v about the normal pointing from the object to the post centre.
Vec2 Reflect(Vec2 v, Vec2 toward_center) {
  const double th = toward_center.Angle();
  Vec2 r = v.Rotated(-th);
  r.x = -r.x;
  return r.Rotated(th);
}

bool InRect(Vec2 p, double left, double right, double top, double bottom) {
  return p.x >= left && p.x <= right && p.y >= top && p.y <= bottom;
}

}  // namespace

World::World(const ServerParams& params, uint64_t seed) : params_(params), rng_(seed) {
  prev_ball_pos_ = ball_.pos;
}

// ---- connection ---------------------------------------------------------------------------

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
  RecoverPlayer(p);
  p.recovery = params_.recover_init;
  p.effort = params_.effort_init;
  sense_flags_[id] = {};
  return id;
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
  p.effort = params_.effort_init;  // type 0: effort_max = effort_init
  p.capacity = params_.stamina_capacity;
}

bool World::BallKickable(PlayerId id) const {
  const double r = params_.kickable_area();
  return (players_[id].pos - ball_.pos).SquaredLength() <= r * r;
}

// ---- player commands -----------------------------------------------------------------------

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

void World::ApplyDashEffect(Player& p) {
  if (p.left_leg.command != Leg::Command::kDash && p.right_leg.command != Leg::Command::kDash) {
    return;
  }
  ++p.counts.dash;
  const double lp = p.left_leg.command == Leg::Command::kDash ? p.left_leg.dash_power : 0.0;
  const double rp = p.right_leg.command == Leg::Command::kDash ? p.right_leg.dash_power : 0.0;
  double lc = lp < 0.0 ? -lp : lp * 0.5;
  double rc = rp < 0.0 ? -rp : rp * 0.5;
  double consumed = lc + rc;
  if (consumed < 1.0e-5) return;
  consumed = std::min(consumed, p.stamina + params_.extra_stamina);
  // As rcssserver: the right share is computed with the left share already rescaled, so a
  // stamina-limited dash has unequal legs and turns the body (verified on 19.0.0).
  const double lc_share = consumed * lc / (lc + rc);
  const double rc_share = consumed * rc / (lc_share + rc);

  auto leg_accel = [&](double leg_power, double leg_dir, double consumed_share) {
    const double power = Clamp(leg_power < 0.0 ? -consumed_share : consumed_share * 2.0,
                               params_.min_dash_power, params_.max_dash_power);
    const double rate = soccer::DashDirectionRate(params_, leg_dir);
    double magnitude = std::fabs(p.effort * power * rate * params_.dash_power_rate);
    if (p.pos.y < 0.0) {
      magnitude /= (p.side == Side::kLeft ? params_.slowness_on_top_for_left_team
                                          : params_.slowness_on_top_for_right_team);
    }
    Vec2 accel =
        Vec2::Polar(magnitude, soccer::NormalizeAngle(p.body_committed + Deg2Rad(leg_dir)));
    return power < 0.0 ? -accel : accel;
  };
  const Vec2 left_accel = leg_accel(lp, p.left_leg.dash_dir, lc_share);
  const Vec2 right_accel = leg_accel(rp, p.right_leg.dash_dir, rc_share);

  const Vec2 body_unit = Vec2::Polar(1.0, p.body_committed);
  const Vec2 vel_l = p.vel + left_accel;
  const Vec2 vel_r = p.vel + right_accel;
  const Vec2 new_vel = (vel_l + vel_r) / 2.0;
  p.accel += new_vel - p.vel;

  // rcssserver tests the left leg twice here, so only a dash with the left leg rotates (Q5).
  if (p.left_leg.command == Leg::Command::kDash) {
    const double omega = (body_unit.Dot(vel_l) - body_unit.Dot(vel_r)) / (params_.player_size * 2.0);
    const double noise = 1.0 + rng_.Uniform(-params_.player_rand, params_.player_rand);
    p.body = soccer::NormalizeAngle(p.body_committed + noise * omega);
  }
  p.stamina = std::max(0.0, p.stamina - consumed);
}

CommandReply World::Turn(PlayerId id, double moment_deg) {
  Player& p = players_[id];
  if (p.command_done) return CommandReply::kIgnored;
  if (p.left_leg.command == Leg::Command::kNone) p.left_leg.command = Leg::Command::kTurn;
  if (p.right_leg.command == Leg::Command::kNone) p.right_leg.command = Leg::Command::kTurn;
  const double moment = Deg2Rad(Clamp(moment_deg, params_.minmoment, params_.maxmoment));
  const double noise = 1.0 + rng_.Uniform(-params_.player_rand, params_.player_rand);
  p.body = soccer::NormalizeAngle(p.body_committed +
                                  noise * moment / (1.0 + params_.inertia_moment * p.vel.Length()));
  ++p.counts.turn;
  p.command_done = true;
  return CommandReply::kOk;
}

CommandReply World::TurnNeck(PlayerId id, double moment_deg) {
  Player& p = players_[id];
  if (p.turn_neck_done) return CommandReply::kIgnored;
  const double moment = Deg2Rad(Clamp(moment_deg, params_.minneckmoment, params_.maxneckmoment));
  p.neck = Clamp(p.neck_committed + moment, Deg2Rad(params_.minneckang), Deg2Rad(params_.maxneckang));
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
  if (soccer::KickForbidden(play_mode_) || !BallKickable(id))
    return CommandReply::kOk;  // kick fault

  const Vec2 rpos = ball_.pos - p.pos;
  const double dir_diff = std::fabs(soccer::NormalizeAngle(rpos.Angle() - p.body_committed));
  const double dist_ball = rpos.Length() - params_.player_size - params_.ball_size;
  Vec2 accel =
      soccer::KickAcceleration(params_, p.pos, p.body_committed, ball_.pos, power, dir_deg);

  const double pos_rate = 0.5 + 0.25 * (dir_diff / kPi + dist_ball / params_.kickable_margin);
  const double speed_rate =
      0.5 + 0.5 * (ball_.vel.Length() / (params_.ball_speed_max * params_.ball_decay));
  const double max_rand = params_.kick_rand * (power / params_.maxpower) * (pos_rate + speed_rate);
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

  if (soccer::KickForbidden(play_mode_) && play_mode_ != PlayMode::kCatchFaultL &&
      play_mode_ != PlayMode::kCatchFaultR) {
    return CommandReply::kOk;
  }
  if (foul) p.tackle_cycles = 0;

  // Protocol >= 12: the argument is a direction relative to the body.
  const double angle = Deg2Rad(Clamp(power_or_dir_deg, params_.minmoment, params_.maxmoment));
  double eff_power = (params_.max_back_tackle_power +
                      (params_.max_tackle_power - params_.max_back_tackle_power) *
                          (1.0 - std::fabs(angle) / kPi)) *
                     params_.tackle_power_rate;
  eff_power *= 1.0 - 0.5 * (std::fabs(to_ball.Angle()) / kPi);
  Vec2 accel = Vec2::Polar(eff_power, angle + p.body_committed);

  const double pos_rate = 0.5 + 0.5 * (1.0 - fail);
  const double speed_rate =
      0.5 + 0.5 * (ball_.vel.Length() / (params_.ball_speed_max * params_.ball_decay));
  const double max_rand = params_.kick_rand * params_.tackle_rand_factor * (pos_rate + speed_rate);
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
  if (!p.goalie || p.goalie_catch_ban > 0 ||
      (play_mode_ != PlayMode::kPlayOn && !soccer::IsPenaltyShootOut(play_mode_))) {
    return CommandReply::kOk;  // catch fault
  }
  p.goalie_catch_ban = params_.catch_ban_cycle;

  const double catch_angle = p.body_committed + Deg2Rad(Clamp(dir, params_.minmoment, params_.maxmoment));
  const Vec2 rotated = (ball_.pos - p.pos).Rotated(-catch_angle);
  const double half_w = params_.catchable_area_w * 0.5;
  // Outside the (type 0: only) rectangle nothing else happens (Q4).
  if (!InRect(rotated, 0.0, params_.catchable_area_l, -half_w, half_w)) return CommandReply::kOk;
  if (rng_.Bernoulli(soccer::CatchProbability(params_, rotated))) {
    Vec2 to_ball = ball_.pos - p.pos;
    const double mag = to_ball.Length() - params_.ball_size - params_.player_size;
    to_ball = to_ball.WithLength(mag);
    p.pos += to_ball;
    p.body = to_ball.Angle();
    p.vel = {};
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
  CommandReply reply = CommandReply::kOk;
  if (play_mode_ == PlayMode::kBeforeKickOff || play_mode_ == PlayMode::kGoalL ||
      play_mode_ == PlayMode::kGoalR) {
    if (play_mode_ == PlayMode::kBeforeKickOff && params_.forbid_kick_off_offside &&
        x >= -params_.player_size) {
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

void World::ChangeView(PlayerId id, int width, bool high_quality) {
  Player& p = players_[id];
  p.view_width = width;
  p.view_quality_high = high_quality;
  ++p.counts.change_view;
}

void World::Say(PlayerId id) { ++players_[id].counts.say; }

void World::PointTo(PlayerId id, double dist, double dir_deg) {
  Player& p = players_[id];
  if (p.arm_movable_in > 0) return;
  p.arm_pointing = true;
  p.arm_target = p.pos + Vec2::Polar(dist, p.body_committed + p.neck_committed + Deg2Rad(dir_deg));
  p.arm_expires = 20;      // rcssserver's point_to_duration
  p.arm_movable_in = 5;    // point_to_ban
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

void World::ChangeFocus(PlayerId id) { ++players_[id].counts.change_focus; }

// ---- trainer commands ----------------------------------------------------------------------

void World::KickOff() {
  const int half = params_.half_time_cycles();
  const int normal_time = half * params_.nr_normal_halfs;
  const int extra = params_.extra_half_time_cycles();
  if (!(half <= 0 || (time_ <= normal_time && time_ % half == 0) ||
        (time_ > normal_time && extra > 0 && (time_ - normal_time) % extra == 0))) {
    return;
  }
  int64_t current = time_;
  int half_len = half;
  if (current > normal_time) {
    current -= normal_time;
    half_len = extra;
  }
  const bool left_kicks = half_len <= 0 || (current / half_len) % 2 == 0;
  if (params_.nr_normal_halfs >= 0 && time_ < static_cast<int64_t>(half) * params_.nr_normal_halfs) {
    for (Player& p : players_) {
      if (p.enabled) RecoverPlayer(p);
    }
  }
  ball_.pos = {};
  ball_.vel = {};
  ball_.accel = {};
  kick_off_side_ = left_kicks ? Side::kLeft : Side::kRight;
  SetPlayMode(left_kicks ? PlayMode::kKickOffL : PlayMode::kKickOffR);
}

void World::ChangePlayMode(PlayMode mode) { SetPlayMode(mode); }

void World::MoveBall(Vec2 pos, Vec2 vel) {
  catcher_ = -1;
  ball_.pos = pos;
  ball_.vel = vel;
  ball_.accel = {};
}

bool World::MovePlayer(Side side, int unum, Vec2 pos, std::optional<double> body_deg,
                       std::optional<Vec2> vel) {
  if (side == Side::kNeutral || unum < 1 || unum > kMaxPlayersPerSide) return false;
  Player& p = players_[PlayerIndex(side, unum)];
  if (!p.enabled) return false;
  p.pos = pos;
  if (body_deg) {
    p.body = p.body_committed = Deg2Rad(Clamp(*body_deg, params_.minmoment, params_.maxmoment));
  } else {
    p.body = p.body_committed;
  }
  if (vel) p.vel = *vel;
  Collisions();
  return true;
}

void World::RecoverAll() {
  for (Player& p : players_) {
    if (p.enabled) RecoverPlayer(p);
  }
}

BallPosition World::CheckBall() const {
  const Vec2 b = ball_.pos;
  const double gx = soccer::kPitchHalfLength + soccer::kGoalDepth * 0.5 + params_.ball_size;
  const double half_goal = (params_.goal_width + soccer::kGoalPostRadius) * 0.5;
  auto in_goal = [&](double cx) {
    return InRect(b, cx - soccer::kGoalDepth * 0.5, cx + soccer::kGoalDepth * 0.5, -half_goal,
                  half_goal);
  };
  if (in_goal(-gx)) return BallPosition::kGoalL;
  if (in_goal(gx)) return BallPosition::kGoalR;
  const double hx = soccer::kPitchHalfLength + params_.ball_size,
               hy = soccer::kPitchHalfWidth + params_.ball_size;
  if (!InRect(b, -hx, hx, -hy, hy)) return BallPosition::kOutOfField;
  return BallPosition::kInField;
}

void World::PlaceBall(Vec2 pos) {
  catcher_ = -1;
  ball_.pos = pos;
  ball_.vel = {};
  ball_.accel = {};
}

void World::PlacePlayer(PlayerId id, Vec2 pos) {
  Player& p = players_[id];
  p.pos = pos;
  p.vel = {};
  p.accel = {};
}

void World::SetBodyAngle(PlayerId id, double body_deg) {
  Player& p = players_[id];
  p.body = p.body_committed = Deg2Rad(NormalizeDeg(body_deg));
}

std::vector<RefereeMessage> World::TakeRefereeMessages() {
  std::vector<RefereeMessage> out;
  out.swap(messages_);
  return out;
}

// ---- the step --------------------------------------------------------------------------------

void World::Step() {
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

void World::TurnMovableObjects() {
  // The ball keeps its velocity; players commit their angles and stand still.
  for (Player& p : players_) {
    if (!p.enabled) continue;
    p.body_committed = p.body;
    p.neck_committed = p.neck;
    p.vel = {};
    p.accel = {};
  }
}

template <typename CollidePost>
void World::IntegrateObject(Vec2& pos, Vec2& vel, Vec2& accel, double size, double decay,
                            double rand, double max_accel, double max_speed, CollidePost on_post) {
  if (accel.x != 0.0 || accel.y != 0.0) {
    const double a = accel.Length();
    if (a > max_accel) accel *= max_accel / a;
    vel += accel;
    const double s = vel.Length();
    if (s > max_speed) vel *= max_speed / s;
  }
  // Noise after the clamp, so the speed may exceed its maximum (Q1).
  if (rand > 0.0 && (vel.x != 0.0 || vel.y != 0.0)) {
    const double r = rng_.Uniform(0.0, rand * vel.Length());
    vel += Vec2::Polar(r, rng_.Uniform(-kPi, kPi));
  }
  // Wind contributes nothing while wind_rand < 1e-10 (Q11); rcssserver still adds a zero vector,
  // which turns a -0 component (from the -0.1 collision factor) into +0 as it prints.
  if (params_.wind_rand < kEps) {
    vel.x += 0.0;
    vel.y += 0.0;
  } else {
    const double speed = vel.Length();
    const Vec2 wind_vec = Vec2::Polar(params_.wind_force, Deg2Rad(params_.wind_dir));
    const double weight = (size == params_.ball_size ? params_.ball_weight : params_.player_weight);
    const double wx = rng_.Uniform(-params_.wind_rand, params_.wind_rand);
    const double wy = rng_.Uniform(-params_.wind_rand, params_.wind_rand);
    vel += Vec2(speed * (wind_vec.x + wx) / weight, speed * (wind_vec.y + wy) / weight);
  }

  // Goal posts: push out of an overlap, then reflect the path at each post it meets.
  Circle post = NearestPost(pos, size, params_.goal_width);
  while ((pos - post.center).Length() < post.radius) {
    Vec2 diff = pos - post.center;
    diff = (diff == Vec2{}) ? Vec2::Polar(post.radius, rng_.Uniform(-kPi, kPi))
                            : diff.WithLength(post.radius);
    pos = post.center + diff;
    while ((pos - post.center).Length() < post.radius) {
      diff = diff.WithLength(diff.Length() * 1.01);
      pos = post.center + diff;
    }
    if (vel.x != 0.0 || vel.y != 0.0) vel = Reflect(vel, post.center - pos);
    post = NearestPost(pos, size, params_.goal_width);
    on_post();
  }
  Vec2 new_pos = pos + vel;
  Circle second_post = NearestPost(new_pos, size, params_.goal_width);
  Vec2 inter;
  for (int guard = 0; guard < 16 && pos != new_pos; ++guard) {
    bool second = false;
    if (!IntersectSegmentCircle(pos, new_pos, post, &inter)) {
      if (post == second_post || !IntersectSegmentCircle(pos, new_pos, second_post, &inter)) break;
      second = true;
    }
    pos = inter;
    Vec2 rem = new_pos - pos;
    const Vec2 to_center = (second ? second_post.center : post.center) - pos;
    // rcssserver adds 180 to an angle in radians here; the offset is 1e-10 m either way.
    pos += Vec2::Polar(kEps, to_center.Angle() + 180.0);
    rem = Reflect(rem, to_center);
    new_pos = pos + rem;
    post = NearestPost(pos, size, params_.goal_width);
    second_post = NearestPost(new_pos, size, params_.goal_width);
    vel = Vec2::Polar(vel.Length(), rem.Angle());
    on_post();
  }
  pos = new_pos;
  vel *= decay;
  accel = {};
}

void World::IncMovableObjects() {
  // rcssserver shuffles the objects first; each object's update is independent of the others,
  // so a fixed order (ball, then players by index) gives the same distribution of outcomes.
  IntegrateObject(ball_.pos, ball_.vel, ball_.accel, params_.ball_size, params_.ball_decay,
                  params_.ball_rand, params_.ball_accel_max, params_.ball_speed_max, [] {});
  for (Player& p : players_) {
    if (!p.enabled) continue;
    p.body_committed = p.body;
    p.neck_committed = p.neck;
    const bool on_top = p.pos.y < 0.0;
    const double slowness = p.side == Side::kLeft ? params_.slowness_on_top_for_left_team
                                                  : params_.slowness_on_top_for_right_team;
    const double max_accel = params_.player_accel_max * (on_top ? slowness : 1.0);
    const double max_speed = params_.player_speed_max * (on_top ? slowness : 1.0);
    IntegrateObject(p.pos, p.vel, p.accel, params_.player_size, params_.player_decay,
                    params_.player_rand, max_accel, max_speed, [&p] { p.collided_post = true; });
  }
  Collisions();
  if (catcher_ >= 0) {
    const Player& g = players_[catcher_];
    // The held ball stays in front of the goalie.
    ball_.pos = g.pos + Vec2::Polar(params_.player_size + params_.ball_size, g.body_committed);
  }
}

void World::UpdateStamina(Player& p) {
  const ServerParams& sp = params_;
  if (p.stamina <= sp.recover_dec_thr * sp.stamina_max) {
    if (p.recovery > sp.recover_min) p.recovery -= sp.recover_dec;
    if (p.recovery < sp.recover_min) p.recovery = sp.recover_min;
  }
  if (p.stamina <= sp.effort_dec_thr * sp.stamina_max) {
    if (p.effort > sp.effort_min) p.effort -= sp.effort_dec;
    if (p.effort < sp.effort_min) p.effort = sp.effort_min;
  }
  if (p.stamina >= sp.effort_inc_thr * sp.stamina_max) {
    if (p.effort < sp.effort_init) {
      p.effort += sp.effort_inc;
      if (p.effort > sp.effort_init) p.effort = sp.effort_init;
    }
  }
  double inc = std::min(p.recovery * sp.stamina_inc_max, sp.stamina_max - p.stamina);
  if (sp.stamina_capacity >= 0.0 && inc > p.capacity) inc = p.capacity;
  p.stamina = std::min(p.stamina + inc, sp.stamina_max);
  if (sp.stamina_capacity >= 0.0) p.capacity = std::max(0.0, p.capacity - inc);
}

// ---- collisions ------------------------------------------------------------------------------

void World::CollidePair(Vec2 a_pos, double a_size, Vec2 b_pos, double b_size, Vec2* a_out,
                        Vec2* b_out) {
  const Vec2 mid = (a_pos + b_pos) / 2.0;
  Vec2 mid2a = a_pos - mid;
  Vec2 mid2b = b_pos - mid;
  const double half = (a_size + b_size) / 2.0 + kEps;
  if (a_pos == b_pos || (mid2a.Length() < kEps && mid2b.Length() < kEps)) {
    const double a_ang = rng_.Uniform(-kPi, kPi);
    mid2a = Vec2::Polar(half, a_ang);
    mid2b = Vec2::Polar(half, soccer::NormalizeAngle(a_ang + kPi));
  } else {
    mid2a = mid2a.WithLength(half);
    mid2b = mid2b.WithLength(half);
  }
  Vec2 apos = mid + mid2a;
  Vec2 bpos = mid + mid2b;
  const double min_dist2 = (a_size + b_size) * (a_size + b_size);
  for (int count = 0; count < 10 && (apos - bpos).SquaredLength() < min_dist2; ++count) {
    mid2a = mid2a.WithLength(mid2a.Length() * 1.0001);
    mid2b = mid2b.WithLength(mid2b.Length() * 1.0001);
    apos = mid + mid2a;
    bpos = mid + mid2b;
  }
  *a_out = apos;
  *b_out = bpos;
}

void World::Collisions() {
  Vec2 ball_sum;
  int ball_count = 0;
  bool ball_collided = false;
  for (int loop = 0; loop < 10; ++loop) {
    bool any = false;
    ball_sum = {};
    ball_count = 0;
    for (Player& p : players_) {
      p.collision_pos_sum = {};
      p.collision_count = 0;
    }
    const double bp = params_.ball_size + params_.player_size;
    for (int i = 0; i < kMaxPlayers; ++i) {
      Player& p = players_[i];
      if (!p.enabled || i == catcher_) continue;
      if ((ball_.pos - p.pos).SquaredLength() >= bp * bp) continue;
      any = true;
      p.collided_ball = true;
      OnBallTouched(p);
      Vec2 ball_new, player_new;
      if (play_mode_ == PlayMode::kPlayOn) {
        CollidePair(ball_.pos, params_.ball_size, p.pos, params_.player_size, &ball_new, &player_new);
      } else {
        // Outside play_on the ball stays and only the player is pushed out (Q3).
        Vec2 b2p = ball_.pos == p.pos ? Vec2::Polar(bp + kEps, rng_.Uniform(-kPi, kPi))
                                      : (p.pos - ball_.pos).WithLength(bp + kEps);
        ball_new = ball_.pos;
        player_new = ball_.pos + b2p;
      }
      ball_sum += ball_new;
      ++ball_count;
      ball_collided = true;
      p.collision_pos_sum += player_new;
      ++p.collision_count;
      p.collided = true;
    }
    const double pp = 2.0 * params_.player_size;
    for (int i = 0; i < kMaxPlayers - 1; ++i) {
      Player& a = players_[i];
      if (!a.enabled) continue;
      for (int j = i + 1; j < kMaxPlayers; ++j) {
        Player& b = players_[j];
        if (!b.enabled || (a.pos - b.pos).SquaredLength() >= pp * pp) continue;
        any = true;
        a.collided_player = b.collided_player = true;
        Vec2 a_new, b_new;
        CollidePair(a.pos, params_.player_size, b.pos, params_.player_size, &a_new, &b_new);
        a.collision_pos_sum += a_new;
        ++a.collision_count;
        a.collided = true;
        b.collision_pos_sum += b_new;
        ++b.collision_count;
        b.collided = true;
      }
    }
    // Several contacts of one object are averaged.
    if (ball_count > 0) ball_.pos = ball_sum / static_cast<double>(ball_count);
    for (Player& p : players_) {
      if (p.collision_count > 0) p.pos = p.collision_pos_sum / static_cast<double>(p.collision_count);
    }
    if (!any) break;
  }
  // The -0.1 factor applies to the already decayed velocity (Q2).
  if (ball_collided) ball_.vel *= -0.1;
  for (Player& p : players_) {
    if (p.collided) {
      p.vel *= -0.1;
      p.collided = false;
    }
  }
}

}  // namespace mimic::sim
