// The keeper of the keeper task: a clean-room goalie following the agent2d outline of SPEC.md
// section 13, written in the keeper's own mirrored frame (its goal at x = -52.5, the attacker
// coming from +x). Each cycle, in order:
//   1. catch when the ball is catchable inside the penalty area shrunk by 1 m and the catch ban
//      has passed;
//   2. clear the ball when kickable (never reached in HFO, where touching it captures it);
//   3. in a chase situation (the ball close to the goal mouth, a shot coming, or an intercept
//      point inside the penalty area that the attacker does not reach clearly sooner): tackle
//      when it succeeds with probability >= 0.8, else intercept;
//   4. otherwise guard the goal line: stand where the line from the predicted ball to a point
//      7 m behind the goal centre meets x = -49.8 (|y| <= G - 0.5), at the near post for balls
//      wide and deep, in front of a kicker close to goal; body sideways, dash power conserved.
// In HFO the keeper getting within 1.085 m of the ball ends the trial as CAPTURED_BY_DEFENSE,
// so "intercept" means "get near it". agent2d's keeper is nondeterministic; this one draws a
// per-trial guard depth and aim point from its own seeded generator.
#pragma once

#include <cstdint>

#include "common/core/rng.h"
#include "common/policies/motion.h"
#include "common/soccer/server_params.h"
#include "common/world/policy.h"

namespace mimic::policies {

class Keeper final : public world::Policy {
 public:
  struct Options {
    soccer::ServerParams params;          // the values the server announced
    double guard_line_x = -49.8;          // 2.7 m in front of the goal line
    double guard_line_jitter = 0.3;       // per-trial depth drawn in +-this
    double aim_behind_goal = 7.0;         // the guard line aims at a point this far behind
    double aim_behind_jitter = 0.5;       // per-trial, +-
    double post_margin = 0.5;             // guard |y| <= G - post_margin
    double depth_tolerance = 0.5;         // how far off the guard depth the keeper may stand
    double capture_radius = 1.0;          // plan to get this close (HFO captures at 1.085)
    double tackle_min_probability = 0.8;  // agent2d's threshold
    double chase_goal_distance = 8.0;     // ball this close to the goal line near the mouth
    double block_distance = 2.5;          // in front of a kicker close to the goal
  };

  explicit Keeper(uint64_t seed);
  Keeper(uint64_t seed, const Options& options);

  void BeginTrial() override;
  world::Action Act(const world::WorldState& state) override;
  std::string_view name() const override { return "keeper"; }

  // The goal-line guard point for a (predicted) ball position (SPEC.md 13.1), with this
  // trial's guard depth and aim point (the defaults when the jitters are 0).
  Vec2 GuardPoint(Vec2 ball) const;

 private:
  struct View;  // one cycle's derived quantities (keeper.cc)

  bool CatchDirection(const world::WorldState& s, double* dir_deg) const;
  bool TackleDirection(const world::WorldState& s, double* dir_deg) const;
  bool ChaseSituation(const View& v) const;
  world::Action Chase(const View& v);
  world::Action BasicMove(const View& v);
  // Dashes or turns toward `target`, whichever gets farther in `horizon` cycles (0: about the
  // distance in metres); when `stop` is set, the power is cut so that inertia does not carry
  // the keeper past it. Returns Noop when no dash is needed.
  world::Action GoTo(const world::WorldState& s, Vec2 target, double max_power, bool stop,
                     int horizon = 0) const;
  world::Action Stance(const View& v) const;

  Options options_;
  Motion motion_;
  Rng rng_;
  double guard_x_;
  double aim_x_;
  int64_t last_catch_cycle_ = -1000;
};

}  // namespace mimic::policies
