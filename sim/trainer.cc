// What a trainer does to the World (SPEC.md section 9): kick-off, play modes, moving the ball
// and players, recovery, check_ball; and the direct placements the in-process HFO trials use.
#include <cmath>

#include "sim/pitch.h"
#include "sim/world.h"

namespace mimic::sim {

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
  if (params_.nr_normal_halfs >= 0 &&
      time_ < static_cast<int64_t>(half) * params_.nr_normal_halfs) {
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

void World::ChangePlayMode(PlayMode mode) {
  SetPlayMode(mode);
}

void World::MoveBall(Vec2 pos, Vec2 vel) {
  catcher_ = -1;
  // rcssserver takes any position and velocity; a speed near 1e154 or above overflows its square.
  ball_.pos = ClampCommand(pos);
  ball_.vel = ClampCommand(vel);
  ball_.accel = {};
}

bool World::MovePlayer(Side side, int unum, Vec2 pos, std::optional<double> body_deg,
                       std::optional<Vec2> vel) {
  if (side == Side::kNeutral || unum < 1 || unum > kMaxPlayersPerSide) return false;
  Player& p = players_[PlayerIndex(side, unum)];
  if (!p.enabled) return false;
  p.pos = ClampCommand(pos);
  if (body_deg) {
    p.body = p.body_committed = Deg2Rad(Clamp(*body_deg, params_.minmoment, params_.maxmoment));
  } else {
    p.body = p.body_committed;
  }
  if (vel) p.vel = ClampCommand(*vel);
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

}  // namespace mimic::sim
