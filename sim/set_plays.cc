// Play modes and set plays (SPEC.md section 7): changing the mode with its announcement and
// side effects, awarding free kicks, goal kicks, kick-ins, corners and drop balls, and clearing
// the players the rules send away from the ball.
#include <algorithm>
#include <cmath>
#include <string>

#include "sim/pitch.h"
#include "sim/world.h"

namespace mimic::sim {

void World::Announce(std::string text) {
  messages_.push_back({time_, std::move(text), stoppage_time_});
}

void World::SetPlayMode(PlayMode mode) {
  play_mode_ = mode;
  OnPlayModeChange(mode);
  const Side s = soccer::SetPlaySide(mode);
  if (s != Side::kNeutral) kick_off_side_ = s;
  if (mode == PlayMode::kDropBall) kick_off_side_ = Side::kNeutral;
  if (mode != PlayMode::kGoalL && mode != PlayMode::kGoalR) {
    Announce(std::string(soccer::PlayModeName(mode)));
  }
}

void World::PlaceBallForSetPlay(PlayMode mode, Side kick_off_side, Vec2 pos) {
  ball_.pos = pos;
  ball_.vel = {};
  ball_.accel = {};
  kick_off_side_ = kick_off_side;
  SetPlayMode(mode);
}

void World::OnPlayModeChange(PlayMode mode) {
  if (!params_.referees_on()) return;
  // FreeKickRef
  if (mode != PlayMode::kPlayOn) kick_taken_ = false;
  const Side s = soccer::SetPlaySide(mode);
  if (soccer::IsFreeKickLike(mode) || soccer::IsGoalKick(mode)) ClearPlayersFromBall(Opposite(s));
  if (mode == PlayMode::kDropBall) ClearPlayersFromBall(Side::kNeutral);
  if (soccer::IsGoalKick(mode)) {
    goal_kick_count_ = soccer::IsGoalKick(play_mode_) ? goal_kick_count_ + 1 : 0;
  } else {
    goal_kick_count_ = 0;
  }
  free_kick_timer_ =
      (soccer::IsFreeKickLike(mode) || soccer::IsGoalKick(mode)) ? params_.drop_ball_time : -1;
  if (mode == PlayMode::kFreeKickFaultL || mode == PlayMode::kFreeKickFaultR) {
    catcher_ = -1;
    after_free_kick_fault_time_ = 0;
  }
  // TouchRef
  if (mode != PlayMode::kPlayOn) last_toucher_ = -1;
  // CatchRef
  if (mode != PlayMode::kPlayOn) last_back_passer_ = before_last_back_passer_ = -1;
  if (mode == PlayMode::kCatchFaultL || mode == PlayMode::kCatchFaultR) {
    catcher_ = -1;
    after_catch_fault_time_ = 0;
  }
}

void World::AwardFreeKick(Side side, Vec2 pos) {
  pos = MoveOutOfPenalty(Opposite(side), TruncateToPitch(pos));
  PlaceBallForSetPlay(side == Side::kLeft ? PlayMode::kFreeKickL : PlayMode::kFreeKickR, side, pos);
}

void World::AwardGoalKick(Side side, Vec2 pos) {
  pos.y = pos.y > 0 ? soccer::kGoalAreaHalfWidth : -soccer::kGoalAreaHalfWidth;
  catcher_ = -1;
  if (side == Side::kLeft) {
    pos.x = -soccer::kPitchHalfLength + soccer::kGoalAreaLength;
    PlaceBallForSetPlay(PlayMode::kGoalKickL, Side::kLeft, pos);
  } else {
    pos.x = soccer::kPitchHalfLength - soccer::kGoalAreaLength;
    PlaceBallForSetPlay(PlayMode::kGoalKickR, Side::kRight, pos);
  }
}

void World::AwardDropBall(Vec2 pos) {
  catcher_ = -1;
  pos = MoveOutOfPenalty(Side::kNeutral, TruncateToPitch(pos));
  PlaceBallForSetPlay(PlayMode::kDropBall, Side::kNeutral, pos);
  PlacePlayersInField();
  if (!soccer::IsPenaltyShootOut(play_mode_)) SetPlayMode(PlayMode::kPlayOn);
}

void World::AwardKickIn(Side side, Vec2 pos) {
  catcher_ = -1;
  pos = TruncateToPitch(pos);
  PlaceBallForSetPlay(side == Side::kLeft ? PlayMode::kKickInL : PlayMode::kKickInR, side, pos);
}

void World::AwardCornerKick(Side side, Vec2 pos) {
  catcher_ = -1;
  pos.y = pos.y > 0 ? soccer::kPitchHalfWidth - params_.ckick_margin
                    : -soccer::kPitchHalfWidth + params_.ckick_margin;
  if (side == Side::kLeft) {
    pos.x = soccer::kPitchHalfLength - params_.ckick_margin;
    PlaceBallForSetPlay(PlayMode::kCornerKickL, Side::kLeft, pos);
  } else {
    pos.x = -soccer::kPitchHalfLength + params_.ckick_margin;
    PlaceBallForSetPlay(PlayMode::kCornerKickR, Side::kRight, pos);
  }
}

void World::ClearPlayersFromBall(Side side) {
  const PlayMode pm = play_mode_;
  const bool near_goal_rule = pm == PlayMode::kIllegalDefenseL ||
                              pm == PlayMode::kIllegalDefenseR || pm == PlayMode::kBackPassL ||
                              pm == PlayMode::kBackPassR;
  const double clear = near_goal_rule ? soccer::kGoalAreaLength : soccer::kKickOffClearDistance;
  const bool indirect = pm == PlayMode::kBackPassL || pm == PlayMode::kBackPassR ||
                        pm == PlayMode::kFoulChargeL || pm == PlayMode::kFoulChargeR ||
                        pm == PlayMode::kFoulPushL || pm == PlayMode::kFoulPushR ||
                        pm == PlayMode::kIndirectFreeKickL || pm == PlayMode::kIndirectFreeKickR;
  const double max_x = soccer::kPitchHalfLength + soccer::kPitchMargin;
  const double max_y = soccer::kPitchHalfWidth + soccer::kPitchMargin;
  const Vec2 b = ball_.pos;
  const bool ball_at_corner = std::fabs(b.x) > max_x - clear && std::fabs(b.y) > max_y - clear;
  auto mirror_through_ball = [&](Vec2 q) { return b - (q - b); };
  for (int loop = 0; loop < 10; ++loop) {
    bool moved = false;
    for (Player& p : players_) {
      if (!p.enabled || (side != Side::kNeutral && p.side != side)) continue;
      // A defender may stand on its goal line against an indirect kick.
      if (indirect && std::fabs(p.pos.x) >= soccer::kPitchHalfLength) continue;
      const double r = clear + ParamsOf(p).player_size;
      if (p.pos.DistanceTo(b) > r) continue;
      Vec2 np = NearestCircleEdge(b, r + 1.0e-5, p.pos);
      if (ball_at_corner && std::fabs(np.x) > soccer::kPitchHalfLength &&
          std::fabs(np.y) > soccer::kPitchHalfWidth) {
        np = mirror_through_ball(np);
      }
      if (indirect && std::fabs(np.x) > soccer::kPitchHalfLength) {
        // Onto the goal line, along the line from the ball.
        const double tangent = (np.y - b.y) / (np.x - b.x);
        np.x = np.x > 0.0 ? soccer::kPitchHalfLength : -soccer::kPitchHalfLength;
        np.y = b.y + tangent * (np.x - b.x);
      }
      if (std::fabs(np.x) > max_x) {
        const double theta = std::acos((max_x - std::fabs(b.x)) / r);
        const double dy = std::fabs(r * std::sin(theta));
        np.x = np.x < 0.0 ? -max_x : max_x;
        np.y = b.y + (np.y < b.y ? -dy - 1.0e-5 : dy + 1.0e-5);
      }
      if (std::fabs(np.y) > max_y) {
        const double theta = std::acos((max_y - std::fabs(b.y)) / r);
        const double dx = std::fabs(r * std::sin(theta));
        np.x = b.x + (np.x < b.x ? -dx - 1.0e-5 : dx + 1.0e-5);
        np.y = np.y < 0.0 ? -max_y : max_y;
      }
      if (std::fabs(np.x) > max_x || std::fabs(np.y) > max_y) np = mirror_through_ball(np);
      p.pos = np;
      p.vel = {};
      p.accel = {};
      moved = true;
    }
    if (!moved) break;
    Collisions();
  }
}

void World::PlacePlayersInTheirField() {
  const bool kick_off_offside =
      params_.forbid_kick_off_offside &&
      (play_mode_ == PlayMode::kKickOffL || play_mode_ == PlayMode::kKickOffR);
  for (Player& p : players_) {
    if (!p.enabled) continue;
    const double s = static_cast<double>(p.side);
    if (s * p.pos.x > 0) {
      if (kick_off_offside) {
        p.pos = {-s * ParamsOf(p).player_size, p.pos.y};
      } else {
        p.pos = {-s * rng_.Uniform(0.0, soccer::kPitchHalfLength),
                 rng_.Uniform(-soccer::kPitchHalfWidth, soccer::kPitchHalfWidth)};
      }
      p.vel = {};
      p.accel = {};
    }
    if (p.side != kick_off_side_) {
      const double r = soccer::kKickOffClearDistance + ParamsOf(p).player_size;
      if (p.pos.Length() <= r) {
        p.pos = NearestCircleEdge({}, r, p.pos);
        p.vel = {};
        p.accel = {};
      }
    }
  }
}

void World::PlacePlayersInField() {
  const double max_x = soccer::kPitchHalfLength + soccer::kPitchMargin;
  const double max_y = soccer::kPitchHalfWidth + soccer::kPitchMargin;
  for (Player& p : players_) {
    if (!p.enabled) continue;
    if (std::fabs(p.pos.x) <= max_x && std::fabs(p.pos.y) <= max_y) continue;
    // Move to the nearest edge of the field-plus-margin rectangle.
    const double dx = std::min(std::fabs(p.pos.x - max_x), std::fabs(p.pos.x + max_x));
    const double dy = std::min(std::fabs(p.pos.y - max_y), std::fabs(p.pos.y + max_y));
    if (dx < dy) {
      p.pos = {std::fabs(p.pos.x - max_x) < std::fabs(p.pos.x + max_x) ? max_x : -max_x,
               std::clamp(p.pos.y, -max_y, max_y)};
    } else {
      p.pos = {std::clamp(p.pos.x, -max_x, max_x),
               std::fabs(p.pos.y + max_y) < std::fabs(p.pos.y - max_y) ? -max_y : max_y};
    }
    p.vel = {};
    p.accel = {};
  }
}

void World::PlacePlayersForGoalKick() {
  const bool left_kick = play_mode_ == PlayMode::kGoalKickL;
  const Side opp = left_kick ? Side::kRight : Side::kLeft;
  const double sign = left_kick ? -1.0 : 1.0;  // which penalty area
  for (Player& p : players_) {
    if (!p.enabled || p.side != opp) continue;
    const double size = ParamsOf(p).player_size;
    const double x_in = sign * (soccer::kPitchHalfLength - soccer::kPenaltyAreaLength);
    const double x_out = sign * soccer::kPitchHalfLength;
    const double left = std::min(x_in, x_out) - size, right = std::max(x_in, x_out) + size;
    const double top = -soccer::kPenaltyAreaHalfWidth - size,
                 bottom = soccer::kPenaltyAreaHalfWidth + size;
    if (!(p.pos.x >= left && p.pos.x <= right && p.pos.y >= top && p.pos.y <= bottom)) continue;
    const double dl = std::fabs(p.pos.x - left), dr = std::fabs(p.pos.x - right);
    const double dt = std::fabs(p.pos.y - top), db = std::fabs(p.pos.y - bottom);
    Vec2 np;
    if (std::min(dl, dr) < std::min(dt, db)) {
      np = {dl < dr ? left : right, p.pos.y};
    } else {
      np = {p.pos.x, dt < db ? top : bottom};
    }
    const double os = static_cast<double>(opp);
    if (np.x * os >= soccer::kPitchHalfLength)
      np.x = (soccer::kPitchHalfLength - soccer::kPenaltyAreaLength - size) * os;
    p.pos = np;
    p.vel = {};
    p.accel = {};
  }
}

}  // namespace mimic::sim
