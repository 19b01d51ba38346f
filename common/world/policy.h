// A Policy maps what an agent knows (WorldState, its own frame) to one Action per cycle.
// Teachers, the keeper and the mimic network all implement it; environments only see this.
#pragma once

#include <string_view>

#include "common/world/action.h"
#include "common/world/world_state.h"

namespace mimic::world {

class Policy {
 public:
  virtual ~Policy() = default;
  // Called at the start of every trial: forget per-trial memory.
  virtual void BeginTrial() {}
  // The action for this cycle.
  virtual Action Act(const WorldState& state) = 0;
  virtual std::string_view name() const = 0;
};

}  // namespace mimic::world
