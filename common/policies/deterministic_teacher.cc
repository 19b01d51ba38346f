#include "common/policies/deterministic_teacher.h"

#include <cmath>

#include "common/core/geometry.h"
#include "common/policies/motion.h"
#include "common/soccer/field.h"

namespace mimic::policies {

world::Action DeterministicTeacher::Act(const world::WorldState& s) {
  if (std::optional<world::Action> look = LookForBall(s)) return *look;
  const Vec2 to_ball = s.ball.pos - s.self.pos;
  if (to_ball.Length() <= options_.kickable_distance) {
    const Vec2 to_goal = Vec2(soccer::kPitchHalfLength, 0.0) - s.self.pos;
    return world::Action::Kick(options_.kick_power, NormalizeDeg(Rad2Deg(to_goal.Angle()) - s.self.body_deg));
  }
  const double angle = NormalizeDeg(Rad2Deg(to_ball.Angle()) - s.self.body_deg);
  if (std::fabs(angle) > options_.turn_threshold_deg) return world::Action::Turn(angle);
  return world::Action::Dash(options_.dash_power, 0.0);
}

}  // namespace mimic::policies
