// The HFO environment interface, close to HFO's own API: Reset() starts a trial, State() is what
// the agent sees, Act() queues its action, Step() plays one cycle and returns the trial status.
// Unlike HFO, Step() leaves the true terminal observation in State() and takes no hidden extra
// steps; the next Reset() starts the next trial after exactly one dead cycle (Q19).
#pragma once

#include <cstdint>
#include <string>

#include "common/core/status.h"
#include "common/world/action.h"
#include "common/world/world_state.h"

namespace mimic::env {

class Environment {
 public:
  virtual ~Environment() = default;
  // Places the ball and players for a new trial and plays the dead cycle.
  virtual Status Reset() = 0;
  // The offense agent's view of the current cycle.
  virtual const world::WorldState& State() const = 0;
  // Queues the agent's action for the next Step().
  virtual void Act(const world::Action& action) = 0;
  // Plays one cycle. kInGame while the trial goes on; a terminal status once; kServerDown (with a
  // Status in last_error()) when the server is gone.
  virtual world::TrialStatus Step() = 0;
  // Steps taken in the current trial.
  virtual int trial_steps() const = 0;
  virtual const Status& last_error() const = 0;
  // The keeper's view (keeper task), for pictures of trials.
  virtual const world::WorldState* KeeperState() const { return nullptr; }
};

}  // namespace mimic::env
