// The paper's deterministic teacher (section 5): turn toward the ball when the angle to it
// exceeds 10 degrees, else dash at power 100; when the ball is kickable, kick at power 100
// toward the goal centre. It never looks at the keeper.
#pragma once

#include "common/world/policy.h"

namespace mimic::policies {

class DeterministicTeacher final : public world::Policy {
 public:
  struct Options {
    double turn_threshold_deg = 10.0;
    double dash_power = 100.0;
    double kick_power = 100.0;
    double kickable_distance = 1.085 - 0.055;  // what the kickable feature shows (SPEC 11.3)
  };
  DeterministicTeacher() = default;
  explicit DeterministicTeacher(const Options& options) : options_(options) {}

  world::Action Act(const world::WorldState& state) override;
  std::string_view name() const override { return "deterministic"; }

 private:
  Options options_;
};

}  // namespace mimic::policies
