// Pitch geometry the World's source files share (not part of the simulator's interface):
// clamping, rectangles, and where the referees may put the ball and the players.
#pragma once

#include <algorithm>
#include <cmath>

#include "common/core/geometry.h"
#include "common/soccer/field.h"
#include "common/soccer/types.h"
#include "sim/world.h"

namespace mimic::sim {

// min(max(v, lo), hi), as rcssserver clamps (also when lo > hi, unlike std::clamp).
inline double Clamp(double v, double lo, double hi) {
  return std::min(std::max(v, lo), hi);
}

// A coordinate, velocity component or distance a command sets, within +-kMaxCommandMagnitude
// (world.h); values inside the bound pass unchanged, bit for bit.
inline double ClampCommand(double v) {
  return Clamp(v, -kMaxCommandMagnitude, kMaxCommandMagnitude);
}
inline Vec2 ClampCommand(Vec2 v) {
  return {ClampCommand(v.x), ClampCommand(v.y)};
}

inline bool InRect(Vec2 p, double left, double right, double top, double bottom) {
  return p.x >= left && p.x <= right && p.y >= top && p.y <= bottom;
}

inline Vec2 TruncateToPitch(Vec2 p) {
  return {std::clamp(p.x, -soccer::kPitchHalfLength, soccer::kPitchHalfLength),
          std::clamp(p.y, -soccer::kPitchHalfWidth, soccer::kPitchHalfWidth)};
}

// Moves a free-kick spot out of the penalty area of `side` (kNeutral: both).
inline Vec2 MoveOutOfPenalty(soccer::Side side, Vec2 p) {
  const double edge = soccer::kPitchHalfLength - soccer::kPenaltyAreaLength;
  auto out = [&](double sign) {
    if (sign * p.x >= edge && std::fabs(p.y) <= soccer::kPenaltyAreaHalfWidth) {
      p.x = sign * (edge + kEps);
      p.y = p.y > 0 ? soccer::kPenaltyAreaHalfWidth + kEps : -soccer::kPenaltyAreaHalfWidth - kEps;
    }
  };
  if (side != soccer::Side::kRight) out(-1.0);
  if (side != soccer::Side::kLeft) out(1.0);
  return p;
}

// Moves a spot out of the goal area of `side` (kNeutral: both), along x only.
inline Vec2 MoveOutOfGoalArea(soccer::Side side, Vec2 p) {
  const double edge = soccer::kPitchHalfLength - soccer::kGoalAreaLength;
  if (side != soccer::Side::kRight && p.x <= -edge && std::fabs(p.y) <= soccer::kGoalAreaHalfWidth)
    p.x = -edge + kEps;
  if (side != soccer::Side::kLeft && p.x >= edge && std::fabs(p.y) <= soccer::kGoalAreaHalfWidth)
    p.x = edge - kEps;
  return p;
}

// Inside the penalty area of `side` (kNeutral: either), grown by the ball's size.
inline bool InPenaltyArea(soccer::Side side, Vec2 p, double ball_size) {
  const double x0 = soccer::kPitchHalfLength - soccer::kPenaltyAreaLength - ball_size;
  const double x1 = soccer::kPitchHalfLength + ball_size;
  const double hw = soccer::kPenaltyAreaHalfWidth + ball_size;
  if (side != soccer::Side::kRight && p.x >= -x1 && p.x <= -x0 && std::fabs(p.y) <= hw) return true;
  if (side != soccer::Side::kLeft && p.x >= x0 && p.x <= x1 && std::fabs(p.y) <= hw) return true;
  return false;
}

inline Vec2 NearestCircleEdge(Vec2 center, double radius, Vec2 p) {
  const Vec2 d = p - center;
  if (d == Vec2{}) return center + Vec2(radius, 0.0);
  return center + d.WithLength(radius);
}

}  // namespace mimic::sim
